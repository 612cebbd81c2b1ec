"""Methods as records: the name grammar, what each method asks of the planning and hands to its
cells, the oracle library's choice, and the per-execution readings of the cells."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.errors import ConfigError, ParameterError
from absprob.experiments.run.cells import needed_groupings, needed_knowledge
from absprob.experiments.run.config import BaselinesConfig, TransferConfig, parse_config
from absprob.experiments.methods import Method, parse_method
from absprob.experiments.report.document import write_report
from absprob.experiments.run.runner import best_member, cell_job_args, reproduce
from absprob.experiments.run.store import CellResult, Store
from absprob.learning import LearningConfig
from absprob.planning.evaluation import evaluate, optimal_values
from absprob.tasks.policies import AbstractPolicy
from absprob.tasks.compiled import Task, compile_task

from .conftest import tiny_config

DELTAS = (0.0, 0.25, 0.5, 1.0)


@pytest.mark.parametrize("name, record", [
    ("generalized", Method("generalized", "generalized")),
    ("L25", Method("L25", "library", delta=0.25)),
    ("L100-ucb", Method("L100-ucb", "library", delta=1.0, selector="ucb")),
    ("generalized-thompson", Method("generalized-thompson", "generalized", selector="thompson")),
    ("L25-softmax", Method("L25-softmax", "library", delta=0.25, selector="softmax")),
    ("L0-oracle", Method("L0-oracle", "oracle", delta=0.0)),
    ("LG", Method("LG", "grouped", groups="auto")),
    ("LG3", Method("LG3", "grouped", groups=3)),
    ("no_transfer", Method("no_transfer", "no_transfer")),
    ("count_bonus", Method("count_bonus", "count_bonus")),
    ("optimistic", Method("optimistic", "optimistic")),
])
def test_names_parse_into_their_records(name, record):
    assert parse_method(name, DELTAS, 20) == record
    assert record.paper == (name in ("generalized", "L25", "no_transfer"))
    assert record.uses_knowledge == (record.kind not in ("no_transfer", "count_bonus", "optimistic"))


@pytest.mark.parametrize("name, words", [
    ("L30", "unknown method 'L30'"), ("L25-greedy", "suffix -greedy"), ("generalized-oracle", "suffix -oracle"),
    ("L25-fast", "suffix -fast"), ("Q", "unknown method 'Q'"), ("LG30", "more groups than the 20"), (3, "must be a string"),
])
def test_bad_names_are_refused_in_one_line(name, words):
    with pytest.raises(ParameterError, match=words) as e:
        parse_method(name, DELTAS, 20, "fig10.methods")
    assert "\n" not in str(e.value) and str(e.value).startswith("fig10.methods")


def test_a_bad_name_in_a_file_names_its_line():
    with pytest.raises(ConfigError) as e:
        parse_config('scale = "quick"\n[fig10]\nmethods = ["generalized", "L25-oracl"]\n', "c.toml")
    assert "c.toml:3" in str(e.value) and "L25-oracl" in str(e.value) and "\n" not in str(e.value)


def test_each_method_changes_only_its_own_learning_parameters():
    base = LearningConfig()
    assert parse_method("L25", DELTAS, 20).learning(base, BaselinesConfig(0.1, 1.0)) is base
    assert parse_method("L25-ucb", DELTAS, 20).learning(base, BaselinesConfig(0.1, 1.0)) == base.replace(selector="ucb")
    assert parse_method("count_bonus", DELTAS, 20).learning(base, BaselinesConfig(0.1, 1.0)) == \
        base.replace(count_bonus=0.1, q_init=0.1 / (1 - 0.95))
    assert parse_method("optimistic", DELTAS, 20).learning(base, BaselinesConfig(0.1, 0.75)) == base.replace(q_init=0.75)


def test_a_selector_suffix_takes_its_sides_constant_from_the_baselines():
    base = LearningConfig()
    tuned = BaselinesConfig(generalized_delta_tau=0.05, generalized_ucb_c=0.3, generalized_thompson_sd=0.2,
                            library_delta_tau=0.002, library_ucb_c=3.0, library_thompson_sd=0.1)
    learning = {m: parse_method(m, DELTAS, 20).learning(base, tuned)
                for m in ("generalized", "generalized-softmax", "generalized-ucb", "generalized-thompson",
                          "L25", "L0-softmax", "L100-ucb", "L50-thompson")}
    assert learning["generalized"] is base and learning["L25"] is base  # the paper's names: the paper's schedule
    assert learning["generalized-softmax"] == base.replace(selector="softmax", delta_tau=0.05)
    assert learning["generalized-ucb"] == base.replace(selector="ucb", ucb_c=0.3)
    assert learning["generalized-thompson"] == base.replace(selector="thompson", thompson_sd=0.2)
    assert learning["L0-softmax"] == base.replace(delta_tau=0.002)
    assert learning["L100-ucb"] == base.replace(selector="ucb", ucb_c=3.0)
    assert learning["L50-thompson"] == base.replace(selector="thompson", thompson_sd=0.1)
    # at the defaults a suffix only sets its selector: the records (and keys) of before
    assert parse_method("L25-ucb", DELTAS, 20).learning(base, BaselinesConfig()).to_dict() == \
        base.replace(selector="ucb").to_dict()
    assert parse_method("L25-softmax", DELTAS, 20).learning(base, BaselinesConfig()) == base


def test_the_selector_constants_are_range_checked_where_they_are_written():
    with pytest.raises(ConfigError, match=r"c.toml:2.*baselines.library_thompson_sd = 0"):
        parse_config('[baselines]\nlibrary_thompson_sd = 0.0\n', "c.toml")
    with pytest.raises(ConfigError, match=r"c.toml:2.*baselines.generalized_ucb_c = -1"):
        parse_config('[baselines]\ngeneralized_ucb_c = -1.0\n', "c.toml")


def test_planning_needs_follow_the_records():
    methods = ("generalized-ucb", "L25-oracle", "count_bonus", "LG2", "no_transfer")  # no_transfer plans nothing
    config = tiny_config(fig10=TransferConfig(targets=("T1",), n=3, executions=2, methods=methods),
                         experiments=("10",))
    assert needed_knowledge(config) == {3} and needed_groupings(config) == {("LG2", 3)}


def test_the_oracle_reuses_the_member_of_the_highest_exact_W():
    task = compile_task(Task("fv2006", "T1", 0.95))
    from absprob.planning.absprob_pi import AbsProbPIConfig, absprob_pi

    own = {g: absprob_pi(compile_task(Task("fv2006", g, 0.95)), AbsProbPIConfig(max_iterations=10)).policy
           for g in ("S1", "T1")}
    members = [own["S1"].to_dict(), own["T1"].to_dict()]
    W = [evaluate(task, own[g]).W for g in ("S1", "T1")]
    assert W[1] > W[0]  # T1's own policy is the best member on T1, by the independent evaluation
    target = ("fv2006", "T1", 0.95, False)
    assert best_member(target, ("a", "b"), members) == 1
    assert best_member(target, ("b", "a"), members[::-1]) == 0
    assert best_member(target, ("a", "a2"), [members[0], members[0]]) == 0  # equals: the first


@pytest.fixture(scope="module")
def baseline_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("baselines")
    methods = ("generalized", "L25", "L25-ucb", "L25-oracle", "count_bonus", "optimistic", "no_transfer")
    config = tiny_config(experiments=("10",), fig10=TransferConfig(targets=("T1", "T2"), n=3, executions=4,
                                                                    methods=methods),
                         baselines=BaselinesConfig(count_beta=0.1, optimistic_q_init=1.0))
    return out, reproduce(config, out, jobs=1, progress=False)


def test_oracle_cells_reuse_one_member_of_their_library(baseline_run):
    _, run = baseline_run
    for cell in run.results:
        if cell.method == "L25-oracle":
            key, args = cell_job_args(run.config, run.knowledge, cell)
            library = run.knowledge.policies(run.config.method("L25"), cell.ordering, cell.n)
            assert len(args[5]) == 1 and args[5][0] in library
            task = compile_task(Task("fv2006", cell.target, 0.95))
            values = [evaluate(task, AbstractPolicy.from_dict(p)).W for p in library]
            assert evaluate(task, AbstractPolicy.from_dict(args[5][0])).W == max(values)


def test_cells_carry_steps_and_greedy_quality_and_the_report_shows_them(baseline_run):
    out, run = baseline_run
    for result in run.results.values():
        assert result.episode_steps is not None and result.greedy_ratio is not None
        assert ((1 <= result.episode_steps) & (result.episode_steps <= 100)).all()
        assert ((0 <= result.greedy_ratio) & (result.greedy_ratio <= 1 + 1e-9)).all()
    # one cell checked against a run of its own: same steps, and W/W* of its greedy policies
    from absprob.experiments.run.runner import learn_job

    cell = next(c for c in run.results if c.method == "count_bonus")
    _, args = cell_job_args(run.config, run.knowledge, cell)
    assert args[4]["count_bonus"] == 0.1
    from absprob.learning import run_learning

    task = compile_task(Task("fv2006", cell.target, 0.95))
    result = run_learning(task, None, LearningConfig(**{**args[4], "episodes": cell.episodes}),
                          executions=cell.executions, seed=args[6], threads=1)
    np.testing.assert_array_equal(run.results[cell].episode_steps, result.steps.mean(axis=1))
    from absprob.planning.evaluation import evaluate_ground_policy

    W = [evaluate_ground_policy(task, P).W / optimal_values(task)[1] for P in result.greedy_move_probabilities()]
    np.testing.assert_allclose(run.results[cell].greedy_ratio, W, rtol=0, atol=1e-12)
    assert learn_job(*args)[1].greedy_ratio.tolist() == run.results[cell].greedy_ratio.tolist()
    text = write_report(run, out).read_text(encoding="utf-8")
    assert "greedy W/W*" in text and "| L25-oracle |" in text


def test_cells_stored_without_readings_load_and_the_report_says_so(baseline_run, tmp_path):
    _, run = baseline_run
    cell, result = next(iter(run.results.items()))
    key, _ = cell_job_args(run.config, run.knowledge, cell)
    old = CellResult(result.mean, result.m2, result.final, result.steps, result.success, windows=result.windows,
                     window_gain=result.window_gain, window_success=result.window_success)
    with Store(tmp_path, run.config.fingerprint()) as store:
        store.save_cell(cell, key, old)
        loaded = store.load_cell(cell, key, run.config.evaluation.windows_for(cell.episodes))
    assert loaded is not None and loaded.episode_steps is None and loaded.greedy_ratio is None
    results = {c: (old if c.method == cell.method else r) for c, r in run.results.items()}
    from dataclasses import replace

    text = write_report(replace(run, results=results), tmp_path / "report").read_text(encoding="utf-8")
    assert "not recorded: these cells were stored before the readings existed" in text
