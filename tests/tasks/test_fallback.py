"""The fallback for abstract states a policy never saw (docs/transfer.md)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from absprob.domains import domain_class
from absprob.errors import AbsprobError, PolicyFileError
from absprob.tasks.fallback import counterparts, existential_key, same_choices, same_situation, similarity
from absprob.learning import LearningConfig, run_learning
from absprob.planning import evaluate
from absprob.planning.fallback import coverage, with_fallback
from absprob.tasks.policies import AbstractPolicy, load_library
from absprob.relational.domain_class import ground_choices_of
from absprob.tasks.compiled import Task, compile_task
from tests.recorded import close, exact_when_locked

DATA = Path(__file__).parents[1] / "data"
NAV = domain_class("navigation")
ACTIONS = NAV.abstract_actions


def sigma(text: str) -> tuple:
    return NAV.parse_abstract(text).key


def dist(**probs: float) -> np.ndarray:
    p = np.zeros(len(ACTIONS))
    for name, v in probs.items():
        p[ACTIONS.index(name)] = v
    return p


# a corridor cell seeing one empty cell towards the goal, one away, and a door towards the goal
UNSEEN = sigma("inCorridor(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2) "
               "& seeDoor(X3) & closeGoal(X3) & nearGoal")
NEAR = sigma("inCorridor(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2) "
             "& seeDoor(X3) & closeGoal(X3)")  # all of UNSEEN but nearGoal: 7 of 8 atoms shared
FAR = sigma("inCorridor(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2) "
            "& seeEmptySpace(X3) & farGoal(X3) & seeDoor(X4) & closeGoal(X4)")  # 7 shared of 10 in the union
ROOM = sigma("inRoom(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2) "
             "& seeDoor(X3) & closeGoal(X3) & nearGoal")  # the same but in a room: no counterpart of X0
THREE_ACTIONS = ("goToDoorAppGoal", "goToEmptyAppGoal", "goToEmptyAwayGoal")


def test_similarity_by_hand():
    assert similarity(UNSEEN, UNSEEN) == 1.0
    assert similarity(UNSEEN, NEAR) == pytest.approx(7 / 8)
    # FAR has 9 atoms, 7 of them in UNSEEN after the best renaming: |∪| = 8 + 9 - 7 = 10
    assert similarity(UNSEEN, FAR) == pytest.approx(7 / 10)
    # ROOM differs only by inRoom for inCorridor: |∩| = 7, |∪| = 9
    assert similarity(UNSEEN, ROOM) == pytest.approx(7 / 9)
    assert counterparts(UNSEEN, NEAR) and counterparts(UNSEEN, FAR)
    assert not counterparts(UNSEEN, ROOM)  # inCorridor(X0) has no counterpart in a room state


# UNSEEN with one more empty cell away from the goal (a junction where UNSEEN is a straight
# corridor): goToEmptyAwayGoal has two ground actions here, one in UNSEEN
WIDER = sigma("inCorridor(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2) "
              "& seeEmptySpace(X3) & farGoal(X3) & seeDoor(X4) & closeGoal(X4) & nearGoal")


def test_ground_choices_by_hand():
    assert ground_choices_of(NAV, UNSEEN) == {"goToDoorAppGoal": 1, "goToEmptyAppGoal": 1, "goToEmptyAwayGoal": 1}
    assert ground_choices_of(NAV, WIDER) == {"goToDoorAppGoal": 1, "goToEmptyAppGoal": 1, "goToEmptyAwayGoal": 2}
    assert ground_choices_of(NAV, FAR) == {"goToDoorAppGoal": 1, "goToEmptyAppGoal": 1, "goToEmptyAwayGoal": 2}


def test_nearest_never_drops_the_goal_atom():
    # NEAR is UNSEEN without nearGoal, the most similar state of all (7/8): it must not stand in
    near = dist(goToDoorAppGoal=0.05, goToEmptyAppGoal=0.05, goToEmptyAwayGoal=0.9)
    policy = AbstractPolicy(NAV, {NEAR: near, FAR: near}, fallback="nearest")
    assert not same_situation(UNSEEN, NEAR) and same_situation(UNSEEN, WIDER)
    assert policy.fallback_lookup().nearest(UNSEEN) is None
    p, how = policy.fallback_lookup().resolve(UNSEEN)
    assert how == "uniform"
    np.testing.assert_array_equal(p, dist(**{a: 1 / 3 for a in THREE_ACTIONS}))


def test_nearest_picks_the_known_match_and_carries_its_distribution():
    door = dist(goToDoorAppGoal=0.9, goToEmptyAppGoal=0.05, goToEmptyAwayGoal=0.05)
    room = dist(goToEmptyAppGoal=0.9, goToDoorAppGoal=0.05, goToEmptyAwayGoal=0.05)
    table = {NEAR: room, WIDER: door, ROOM: room}
    policy = AbstractPolicy(NAV, table, fallback="nearest")
    from absprob.relational import AbstractState

    # NEAR (7/8) lacks nearGoal and ROOM (7/9) has no counterpart of X0: WIDER (8/10) it is
    assert policy.fallback_lookup().nearest(UNSEEN) == WIDER
    assert similarity(UNSEEN, WIDER) == pytest.approx(8 / 10)
    # WIDER prefers the door, one ground action in both: carried as it is
    assert same_choices(NAV, UNSEEN, WIDER, door)
    np.testing.assert_array_equal(policy.probabilities(AbstractState(UNSEEN)), door)
    # the uniform fallback (the paper's) ignores them all
    uniform = AbstractPolicy(NAV, table).probabilities(AbstractState(UNSEEN))
    np.testing.assert_array_equal(uniform, dist(**{a: 1 / 3 for a in THREE_ACTIONS}))


def test_nearest_needs_the_same_choices_where_the_match_prefers():
    # WIDER prefers going away from the goal, which it can do two ways and UNSEEN one way: the
    # carried 0.9 would be one forced move the sources never tried, so UNSEEN backs off to uniform
    away = dist(goToEmptyAwayGoal=0.9, goToDoorAppGoal=0.05, goToEmptyAppGoal=0.05)
    assert not same_choices(NAV, UNSEEN, WIDER, away)
    policy = AbstractPolicy(NAV, {WIDER: away}, fallback="nearest")
    assert policy.fallback_lookup().nearest(UNSEEN) == WIDER
    p, how = policy.fallback_lookup().resolve(UNSEEN)
    assert how == "uniform"
    np.testing.assert_array_equal(p, dist(**{a: 1 / 3 for a in THREE_ACTIONS}))
    # a share at or below uniform (1/3) is no preference: its count may differ
    mild = dist(goToEmptyAwayGoal=1 / 3, goToDoorAppGoal=0.5, goToEmptyAppGoal=1 / 6)
    assert same_choices(NAV, UNSEEN, WIDER, mild)


def test_nearest_lowers_no_target_of_a_generated_building():
    # building(150, seed=4): before the two checks, nearest lowered 4 of its 10 targets by more
    # than 0.01 (by up to 0.09) below the uniform fallback (benchmarks/bench_fallback.py)
    from absprob.domains.navigation.generate import building
    from absprob.planning import absprob_pi_multiple

    sources = [compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]
    generalized = absprob_pi_multiple(sources).policy
    nearest = with_fallback(generalized, sources, "nearest")
    path = Path(__file__).parents[1] / "data" / "building150s4.map"
    assert path.read_text() == building(150, 4, sources=0, targets=10)
    gains = []
    for g in range(1, 11):
        task = compile_task(Task(str(path), f"T{g}"))
        gains.append(evaluate(task, nearest).W - evaluate(task, generalized).W)
    assert min(gains) > -0.01
    assert max(gains) > 0.04  # and it still helps: T7 0.175 -> 0.221


def test_nearest_needs_the_same_abstract_actions():
    only_empty = sigma("inCorridor(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2)")
    policy = AbstractPolicy(NAV, {only_empty: dist(goToEmptyAppGoal=1.0)}, fallback="nearest")
    p, how = policy.fallback_lookup().resolve(UNSEEN)
    assert how == "uniform"
    np.testing.assert_array_equal(p, dist(**{a: 1 / 3 for a in THREE_ACTIONS}))


def test_existential_reading_of_an_unseen_state():
    seen = sigma("inRoom(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & closeGoal(X2)")
    unseen = sigma("inRoom(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & closeGoal(X2) "
                   "& seeEmptySpace(X3) & closeGoal(X3)")
    e = existential_key(NAV, seen)
    assert e == existential_key(NAV, unseen) and len(e) == 3  # inRoom, seeEmptySpace, closeGoal
    p = dist(goToEmptyAppGoal=1.0)
    policy = AbstractPolicy(NAV, {seen: p}, fallback="existential", existential_table={e: p})
    assert policy.fallback_lookup().resolve(unseen) == (pytest.approx(p), "existential")


def test_policy_file_round_trip_and_defaults_write_no_new_field(tmp_path):
    old = AbstractPolicy.load(DATA / "policy_without_fallback_fields.json")
    assert "fallback" not in old.to_dict() and "existential_policy" not in old.to_dict()
    sources = [compile_task(Task("fv2006", g)) for g in ("S1", "S2")]
    backed = with_fallback(old, sources, "existential")
    assert backed.existential_table and backed.fallback == "existential"
    backed.save(tmp_path / "p.json")
    again = AbstractPolicy.load(tmp_path / "p.json")
    assert again == backed and again.fallback == "existential"
    data = json.loads((tmp_path / "p.json").read_text())
    data["fallback"] = "closest"
    (tmp_path / "bad.json").write_text(json.dumps(data))
    with pytest.raises(PolicyFileError, match="field 'fallback' is \"closest\""):
        AbstractPolicy.load(tmp_path / "bad.json")
    with pytest.raises(AbsprobError, match="not a fallback"):
        old.with_fallback("closest")


def test_files_without_the_fallback_fields_give_the_recorded_numbers():
    # Both files are in the format without the fallback fields, written by
    #   absprob plan --goals S1,S2 --max-iterations 5 --out policy_without_fallback_fields.json
    #   absprob library --goals S1,S2,S3 --delta 1 --max-iterations 5 --out library_without_fallback_fields.json
    # and the numbers below printed by the code that wrote them on newdomain:T1 (W, exact; the sum of the gains
    # of 3 executions x 30 episodes of PRQ-learning with the library, seed 5).
    policy = AbstractPolicy.load(DATA / "policy_without_fallback_fields.json")
    library = load_library(DATA / "library_without_fallback_fields.json")
    assert policy.fallback == "uniform" and not policy.existential_table
    task = compile_task(Task("newdomain", "T1"))
    # printed on earlier library versions: equal to tests/recorded.REL everywhere, and bit for bit
    # (the last W of the library differs there in its last bit) in the locked environment
    close(evaluate(task, policy).W, 0.035003555400793016)
    members = [evaluate(task, p).W for p in library]
    for W, recorded in zip(members, [0.027749004201145632, 0.033813907455128564, 0.032529359392671084]):
        close(W, recorded)
    exact_when_locked(members, [0.027749004201145632, 0.033813907455128564, 0.0325293593926711])
    result = run_learning(task, library, LearningConfig(episodes=30), executions=3, seed=5, threads=1)
    close(float(result.gains.sum()), 2.6130752408667597)
    exact_when_locked(float(result.gains.sum()), 2.6130752408667597)


def test_coverage_counts_and_shares():
    policy = AbstractPolicy.load(DATA / "policy_without_fallback_fields.json")
    task = compile_task(Task("newdomain", "T1"))
    cov = coverage(policy, task)
    sigmas = {int(s) for s in task.sigma[~task.terminal]}
    unseen = {s for s in sigmas if task.registry.state(s).key not in policy.table}
    assert (cov.abstract_states, cov.unseen) == (len(sigmas), len(unseen)) and cov.unseen > 0
    C = evaluate(task, policy).C
    in_unseen = np.isin(task.sigma, list(unseen)) & ~task.terminal
    assert cov.unseen_visits == pytest.approx(C[in_unseen].sum() / C[~task.terminal].sum())
    assert str(cov).startswith(f"{len(unseen)} of {len(sigmas)} abstract states of newdomain:T1 unseen by the policy (")
    assert str(cov).endswith("of its discounted visits); fallback: uniform")
    full = coverage(policy, compile_task(Task("fv2006", "S1")))
    assert full.unseen == 0 and full.unseen_visits == 0.0


def test_existential_table_is_the_occupancy_weighted_mean():
    from absprob.planning.fallback import existential_table, occupancy

    policy = AbstractPolicy.load(DATA / "policy_without_fallback_fields.json")
    sources = [compile_task(Task("fv2006", g)) for g in ("S1", "S2")]
    table = existential_table(policy, sources)
    weight = occupancy(policy, sources)
    members: dict = {}
    for key in policy.table:
        members.setdefault(existential_key(NAV, key), []).append(key)
    assert set(table) == set(members)
    merged = [e for e, keys in members.items() if len(keys) > 1 and sum(weight.get(k, 0) for k in keys) > 0]
    assert merged  # some readings do gather several abstract states
    for e in merged:
        keys = members[e]
        expected = sum(weight.get(k, 0.0) * policy.table[k] for k in keys) / sum(weight.get(k, 0.0) for k in keys)
        np.testing.assert_allclose(table[e], expected, rtol=1e-12)
        assert table[e].sum() == pytest.approx(1.0)
