"""Compiled tasks: counts, stochastic rows, background knowledge, reachability, registry."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order

from absprob.domains.navigation import NAVIGATION, load_map
from absprob.errors import AbsprobError, ParameterError
from absprob.tasks.compiled import AbstractRegistry, Task, compile_task

SHIPPED = [("fv2006", g.name) for g in load_map("fv2006").goals] + [("newdomain", g.name) for g in load_map("newdomain").goals]


@pytest.fixture(scope="module")
def tasks():
    registry = AbstractRegistry(NAVIGATION)
    return [compile_task(Task(m, g), registry=registry) for m, g in SHIPPED]


def test_fv2006_counts() -> None:
    fv = load_map("fv2006")
    assert len(fv.cells) == 286 and len(fv.rooms) == 15 and len(fv.corridors) == 1 and len(fv.doors) == 15
    assert compile_task(Task("fv2006", "S1")).n_states == 286


def test_every_row_is_a_distribution(tasks) -> None:
    for task in tasks:
        sums = np.asarray(task.T.sum(axis=1)).ravel().reshape(task.n_states, task.n_moves)
        live = task.avail & ~task.terminal[:, None]
        assert np.allclose(sums[live], 1.0), task.name
        assert np.all(sums[~live] == 0.0), task.name


def test_every_state_reaches_its_goal(tasks) -> None:
    for task in tasks:
        S, M = task.n_states, task.n_moves
        # reverse reachability from the goal on the graph s -> s' of any move
        coo = task.T.tocoo()
        graph = sp.csr_matrix((np.ones(coo.nnz), (coo.col, coo.row // M)), shape=(S, S))
        reached = breadth_first_order(graph, task.goals[0], return_predecessors=False)
        assert len(reached) == S, task.name


def test_abstract_actions_match_entries(tasks) -> None:
    for task in tasks:
        for s in range(0, task.n_states, 7):
            alphas = task.alpha_id[task.alpha_ptr[s]:task.alpha_ptr[s + 1]]
            assert tuple(alphas) == task.registry.actions(int(task.sigma[s]))
            moves = task.ground_move[task.ground_ptr[task.alpha_ptr[s]]:task.ground_ptr[task.alpha_ptr[s + 1]]]
            assert set(moves) == set(np.flatnonzero(task.avail[s]))


def test_registry_is_shared_and_keyed_by_canonical_form(tasks) -> None:
    registry = tasks[0].registry
    assert all(t.registry is registry for t in tasks)
    for t in tasks[:3]:
        for s in range(0, t.n_states, 11):
            sigma = t.abstract_state(s)
            assert registry.id_of(str(sigma)) == t.sigma[s]
            assert sigma == NAVIGATION.abstract(t.atoms(s))


def test_existential_reading_has_fewer_abstract_states() -> None:
    identity, existential = AbstractRegistry(NAVIGATION), AbstractRegistry(NAVIGATION, existential=True)
    for g in load_map("fv2006").goals:
        compile_task(Task("fv2006", g.name), registry=identity)
        compile_task(Task("fv2006", g.name), existential=True, registry=existential)
    assert 0 < len(existential) < len(identity)


def test_registry_refuses_another_reading() -> None:
    with pytest.raises(ParameterError, match="existential"):
        compile_task(Task("fv2006", "S1"), existential=True, registry=AbstractRegistry(NAVIGATION))


def test_bad_task_parameters() -> None:
    with pytest.raises(ParameterError, match=r"gamma = 1\.0 is out of range"):
        Task("fv2006", "S1", gamma=1.0)
    with pytest.raises(ParameterError, match="unknown goal 'Z9' on map fv2006"):
        compile_task(Task("fv2006", "Z9"))
    with pytest.raises(ParameterError, match="unknown domain class 'chess'"):
        compile_task(Task("fv2006", "S1", domain_class="chess"))
    with pytest.raises(AbsprobError, match="no such map file"):
        compile_task(Task("no/such/file.map", "S1"))


def test_a_state_breaking_the_background_knowledge_is_refused() -> None:
    from dataclasses import replace

    from absprob.domains.navigation import ground_model
    from absprob.errors import BackgroundKnowledgeError
    from absprob.relational import Atom
    from absprob.tasks.compiled import compile_model

    model = ground_model(load_map("fv2006"), "S1")
    s = model.labels.index((5, 5))
    broken = list(model.state_atoms)
    broken[s] = broken[s] - {Atom("closeGoal", ("m_3_5",))}
    with pytest.raises(BackgroundKnowledgeError, match=r"fv2006:S1 #\d+ \(5, 5\)") as info:
        compile_model(replace(model, state_atoms=tuple(broken)), registry=AbstractRegistry(NAVIGATION))
    assert "object m_3_5 is observed but has 0 position atoms" in str(info.value)
    assert "closeGoal(m_3_5) does not hold" in str(info.value)


def test_a_map_whose_only_cell_is_the_goal_has_no_start() -> None:
    """b0 is uniform over the non-goal states (docs/map-format.md): with none there is no task to start."""
    import warnings

    from absprob.domains.navigation import ground_model, parse_map
    from absprob.tasks.compiled import compile_model

    from absprob.errors import MapError

    # the map check refuses it, naming the goal line ...
    with pytest.raises(MapError, match=r"one.map:4:8: goal G at \(1, 1\) is the only free cell"):
        parse_map("###\n#.#\n###\ngoal G 1 1\n", path="one.map")
    # ... and the compiler refuses such a ground model from any domain class
    navmap = parse_map("####\n#..#\n####\ngoal G 1 1\n", path="two.map")
    model = ground_model(navmap, "G")
    from dataclasses import replace

    only_goal = replace(model, labels=model.labels[:1], state_atoms=model.state_atoms[:1], actions=((),),
                        outcomes=(((),) * 4,), goals=(0,))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # not a NaN b0 with a RuntimeWarning
        with pytest.raises(AbsprobError, match=r"map:G has no non-goal state"):
            compile_model(only_goal, registry=AbstractRegistry(NAVIGATION))


def test_gamma_of_the_wrong_type() -> None:
    with pytest.raises(ParameterError, match="gamma = '0.9' must be a number"):
        Task("fv2006", "S1", gamma="0.9")


def test_an_available_move_without_outcome_and_a_bad_b0_are_refused() -> None:
    from dataclasses import replace

    from absprob.domains.navigation import ground_model
    from absprob.tasks.compiled import compile_model

    model = ground_model(load_map("fv2006"), "S1")
    s = model.labels.index((5, 5))
    outcomes = list(model.outcomes)
    outcomes[s] = ((),) + outcomes[s][1:]  # N is available at (5, 5), through door d2
    with pytest.raises(AbsprobError, match=r"move N is available in state \(5, 5\) but has no outcome"):
        compile_model(replace(model, outcomes=tuple(outcomes)), registry=AbstractRegistry(NAVIGATION))
    with pytest.raises(AbsprobError, match="b0 must be 286 non-negative probabilities summing to 1"):
        compile_model(replace(model, b0=(1.0,) * 286), registry=AbstractRegistry(NAVIGATION))
    on_goal = [0.0] * 286
    on_goal[model.goals[0]] = 1.0
    with pytest.raises(AbsprobError, match="b0 puts probability on a goal state"):
        compile_model(replace(model, b0=tuple(on_goal)), registry=AbstractRegistry(NAVIGATION))


def test_a_relative_map_path_is_cached_by_its_absolute_path(tmp_path, monkeypatch) -> None:
    text = "#####\n#...#\n#####\ngoal G 1 1\n"
    for folder, width in (("a", 3), ("b", 2)):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "m.map").write_text(text.replace("...", "." * width + "#" * (3 - width)))
    monkeypatch.chdir(tmp_path / "a")
    in_a = compile_task(Task("m.map", "G"))
    assert in_a.n_states == 3 and in_a.name == f"{tmp_path / 'a' / 'm'}:G"
    monkeypatch.chdir(tmp_path / "b")
    in_b = compile_task(Task("m.map", "G"))
    assert in_b.n_states == 2 and in_b.name == f"{tmp_path / 'b' / 'm'}:G"


def test_two_maps_of_one_stem_in_two_folders_have_two_names(tmp_path, monkeypatch) -> None:
    text = "#####\n#...#\n#####\ngoal G 1 1\n"
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "seed0.map").write_text(text)
    monkeypatch.chdir(tmp_path)
    a, b = Task("a/seed0.map", "G"), Task(str(tmp_path / "b" / "seed0.map"), "G")
    assert a.name == f"{tmp_path / 'a' / 'seed0'}:G" and b.name == f"{tmp_path / 'b' / 'seed0'}:G"
    assert compile_task(a).name == a.name and compile_task(b).name == b.name
    # the same file spelled another way is the same name
    assert Task("./a/../a/seed0.map", "G").name == a.name
    # a name line names the map (and so its tasks), wherever its file is
    (tmp_path / "a" / "house.map").write_text("name house\n" + text)
    named = Task("a/house.map", "G")
    assert named.name == compile_task(named).name == "house:G"


def test_task_names_of_shipped_maps_are_unchanged() -> None:
    for map_name, goal, expected in (("fv2006", "S1", "fv2006:S1"), ("newdomain", "T3", "newdomain:T3")):
        task = Task(map_name, goal)
        assert task.name == compile_task(task).name == expected
    for goal in ("goal", "R"):  # a terrain map's one goal, by either name
        task = Task("task2", goal, domain_class="terrain")
        assert task.name == compile_task(task).name == "task2:goal"
