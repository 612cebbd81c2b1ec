"""Experiment configurations: defaults, scales, TOML round trip, errors naming the key."""

from __future__ import annotations

import re

import pytest

from absprob.errors import ConfigError, ParameterError
from absprob.experiments.run.config import (
    PAPER_DELTAS, ReproductionConfig, config_toml, load_config, parse_config, save_config, scale_config,
)
from absprob.planning.grouping import TEST_ITERATIONS


def test_paper_defaults():
    c = scale_config("paper")
    assert c.knowledge.sources == tuple(f"S{i}" for i in range(1, 21)) and c.knowledge.orderings == 4
    assert c.knowledge.deltas == PAPER_DELTAS
    assert c.fig10.targets == tuple(f"T{i}" for i in range(1, 16)) and c.fig10.executions == 100
    assert c.fig11.n_values == tuple(range(1, 21)) and c.fig11.episodes == 1000
    assert c.fig12.map == "newdomain" and len(c.fig12.targets) == 10
    assert c.learning.episodes == 2000 and c.learning.delta_tau == 0.005


def test_lg_is_an_extra_method_and_the_fallback_stays_the_papers():
    from absprob.experiments.run.config import group_count, is_grouped

    c = scale_config("paper")
    assert c.knowledge.fallback == "uniform"
    assert "LG" in c.fig10.methods and "LG" in c.fig11.methods and "LG" in c.fig12.methods
    assert parse_config('[fig10]\nmethods = ["LG3", "generalized"]\n').fig10.methods == ("LG3", "generalized")
    assert [is_grouped(m) for m in ("LG", "LG12", "LG0", "L25", "generalized")] == [True, True, False, False, False]
    assert (group_count("LG"), group_count("LG12")) == ("auto", 12)


def test_quick_keeps_the_structure():
    q, p = scale_config("quick"), scale_config("paper")
    assert q.knowledge == p.knowledge and q.learning == p.learning
    assert set(q.fig10.targets) < set(p.fig10.targets)
    # the quick scale runs the paper's methods; LG, the extra one, only at the paper scale
    for exp in ("fig10", "fig11", "fig12"):
        assert getattr(q, exp).methods == tuple(m for m in getattr(p, exp).methods if m != "LG")
    assert "LG" in p.fig10.methods and "LG" in p.fig11.methods and "LG" in p.fig12.methods


@pytest.mark.parametrize("scale", ["quick", "paper"])
def test_toml_round_trip(tmp_path, scale):
    c = scale_config(scale)
    save_config(c, tmp_path / "c.toml")
    assert load_config(tmp_path / "c.toml") == c


def test_missing_keys_keep_the_base():
    c = parse_config('scale = "quick"\n[fig10]\nexecutions = 8\n')
    assert c.fig10.executions == 8 and c.fig10.targets == scale_config("quick").fig10.targets


@pytest.mark.parametrize(("text", "message"), [
    ("[fig10]\nexecutionz = 3\n", "a.toml:2: unknown key 'fig10.executionz'"),
    ("seed = 1\nbolck = 3\n", "a.toml:2: unknown key 'bolck'"),
    ('[fig10]\nexecutions = "many"\n', "a.toml:2: fig10.executions must be an integer, got a string 'many'"),
    ("[knowledge]\ndeltas = 0.5\n", "a.toml:2: knowledge.deltas must be a list of a number"),
    ("[fig11]\nn_values = [1, 2.5]\n", "a.toml:2: fig11.n_values must be an integer"),
    ('[fig10]\nmethods = ["generalized", "L7"]\n', "a.toml:2: fig10.methods: unknown method 'L7'"),
    ('experiments = ["10", "13"]\n', "a.toml:1: experiments: unknown experiment '13'"),
    ("[learning]\nmu = 3\n", "a.toml:2: learning: mu = 3.0 is out of range"),
    ("fig10 = 3\n", "fig10 must be a table"),
    ("[fig10]\nexecutions = 1\n", "fig10.executions = 1 must be an integer >= 2"),
    ("[fig11]\nexecutions = 1\n", "fig11.executions = 1 must be an integer >= 2"),
    ("[fig10\n", "a.toml:1: not valid TOML"),
    ('[fig10]\nmethods = ["LG0"]\n', "a.toml:2: fig10.methods: unknown method 'LG0'"),
    ('[fig11]\nmethods = ["LGx"]\n', "a.toml:2: fig11.methods: unknown method 'LGx'"),
    ('[knowledge]\nfallback = "closest"\n', "knowledge.fallback = 'closest' is not a fallback"),
    ("[knowledge]\ngroup_share = 2\n", "knowledge.group_share"),
    ('[knowledge]\nties = "sideways"\n', "a.toml:2: knowledge.ties = 'sideways' is not a tie rule"),
    ('[knowledge]\ngeneralized_order = "sorted"\n',
     "a.toml:2: knowledge.generalized_order = 'sorted' is not an order of the generalized policies' tasks"),
    ("[knowledge]\nown_iterations = 0\n", "a.toml:2: knowledge.own_iterations = 0 must be an integer >= 1"),
    ("[knowledge]\nown_iterations = 2.5\n", "a.toml:2: knowledge.own_iterations must be an integer"),
    ("[knowledge]\ngroup_test_iterations = -1\n", "a.toml:2: knowledge.group_test_iterations = -1 must be 0 (each "
     "merge test the union's full plan) or an iteration cap from 1 to 10000000"),
    ('[knowledge]\ngroup_test_iterations = "50"\n', "a.toml:2: knowledge.group_test_iterations must be an integer"),
    ("[placement]\nseed = -3\n", "placement.seed = -3 must be an integer >= 0"),
    ('[learning]\nselector = "greedy"\n',
     "a.toml:2: learning: selector = 'greedy' is not one of 'softmax', 'ucb', 'thompson'"),
    ("[learning]\nselector = 1\n", "a.toml:2: learning.selector must be a string"),
])
def test_bad_config_names_the_key(text, message):
    with pytest.raises(ConfigError) as info:
        parse_config(text, "a.toml")
    assert message in str(info.value)


def test_unreadable_file(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "missing.toml")


def test_direct_construction_is_checked():
    with pytest.raises(ParameterError, match="unknown scale"):
        scale_config("huge")
    with pytest.raises(ParameterError, match="block = 0"):
        ReproductionConfig(block=0)
    assert "[fig12]" in config_toml(ReproductionConfig())


def test_repeated_entries_and_unknown_goals_are_refused() -> None:
    import dataclasses

    from absprob.errors import ParameterError
    from absprob.experiments.run.config import scale_config

    quick = scale_config("quick")
    with pytest.raises(ParameterError, match=r"fig10.targets = \['T1', 'T1'\] repeats a goal"):
        dataclasses.replace(quick, fig10=dataclasses.replace(quick.fig10, targets=("T1", "T1")))
    with pytest.raises(ParameterError, match="fig11.n_values = .* repeats a value"):
        dataclasses.replace(quick, fig11=dataclasses.replace(quick.fig11, n_values=(1, 5, 5)))
    with pytest.raises(ParameterError, match="fig12.methods = .* repeats a method"):
        dataclasses.replace(quick, fig12=dataclasses.replace(quick.fig12, methods=("generalized", "generalized")))
    wrong = dataclasses.replace(quick, fig12=dataclasses.replace(quick.fig12, targets=("T1", "T99")))
    with pytest.raises(ParameterError, match="fig12.targets: unknown goal 'T99' on map newdomain"):
        wrong.check_goals()


def test_knowledge_switches_and_placement_round_trip(tmp_path):
    c = parse_config('scale = "quick"\n[knowledge]\nties = "reverse"\nown_iterations = 1000\n[placement]\nseed = 4\n')
    assert (c.knowledge.ties, c.knowledge.own_iterations, c.placement.seed) == ("reverse", 1000, 4)
    save_config(c, tmp_path / "c.toml")
    assert load_config(tmp_path / "c.toml") == c
    assert c.knowledge.planner(own=True) == {"epsilon": 0.05, "max_iterations": 1000, "tolerance": 1e-9,
                                             "patience": 10, "ties": "reverse"}
    assert c.knowledge.planner()["max_iterations"] == 200


def test_lgs_merge_tests_have_a_budget_and_0_makes_each_the_full_plan(tmp_path):
    quick = scale_config("quick")
    k = quick.knowledge
    assert k.group_test_iterations == TEST_ITERATIONS < k.max_iterations and k.test_budget() == TEST_ITERATIONS
    assert k.planner(test=True) == {**k.planner(), "max_iterations": TEST_ITERATIONS}
    assert "group_test_iterations" not in config_toml(quick)  # left out at its default: the fingerprints stay
    other = 30 if TEST_ITERATIONS != 30 else 20
    # 0, or a cap at or above max_iterations: each test is the full plan (no budget)
    for text, budget in (("0", None), (str(other), other), ("200", None), ("5000", None)):
        c = parse_config(f'scale = "quick"\n[knowledge]\ngroup_test_iterations = {text}\n')
        save_config(c, tmp_path / "c.toml")
        assert load_config(tmp_path / "c.toml") == c
        assert c.knowledge.test_budget() == budget
        assert c.knowledge.planner(test=True) == {**k.planner(), "max_iterations": 200 if budget is None else budget}
        assert c.knowledge.planner() == c.knowledge.planner(own=True) == k.planner()
        assert c.fingerprint() != quick.fingerprint()
    short = parse_config(f'scale = "quick"\n[knowledge]\nmax_iterations = {TEST_ITERATIONS}\n').knowledge
    assert short.test_budget() is None and short.planner(test=True) == short.planner()


def test_switches_at_their_defaults_add_nothing_to_the_planning_keys():
    # at their defaults the switches stay out of the planning records' keys: these four settings alone
    k = scale_config("paper").knowledge
    assert k.planner() == k.planner(own=True) == {"epsilon": 0.05, "max_iterations": 200, "tolerance": 1e-9, "patience": 10}
    assert "own_iterations" not in config_toml(scale_config("paper")) and "[placement]" in config_toml(scale_config("paper"))


def test_knowledge_step_reaches_the_planner():
    from absprob.experiments.run.config import parse_config

    config = parse_config('[knowledge]\nstep = "line-search"\n')
    assert config.knowledge.step == "line-search"
    assert parse_config("").knowledge.step == "paper"
    with pytest.raises(ConfigError, match="knowledge.step = 'newton'"):
        parse_config('[knowledge]\nstep = "newton"\n')


def test_knowledge_gap_tolerance_reaches_the_planner_only_when_set():
    assert "gap_tolerance" not in parse_config("").knowledge.planner()  # keys of earlier records kept
    config = parse_config('[knowledge]\nstep = "line-search"\ngap_tolerance = 1e-4\n')
    assert config.knowledge.planner()["gap_tolerance"] == 1e-4 and config.knowledge.planner(own=True)["gap_tolerance"] == 1e-4
    with pytest.raises(ConfigError, match="knowledge.gap_tolerance"):
        parse_config("[knowledge]\ngap_tolerance = -1.0\n")


@pytest.mark.parametrize("text", ["", "seed = 2014\n", "[fig10]\nexecutions = 20\n"])
def test_a_file_without_scale_is_read_over_the_quick_scale(text):
    # what --help says of --scale: the default is quick
    config = parse_config(text)
    assert config.scale == "quick" and config == scale_config("quick")


def test_a_file_naming_a_scale_is_read_over_it():
    assert parse_config('scale = "paper"\n') == scale_config("paper")
    assert parse_config('scale = "quick"\n', base=scale_config("quick")) == scale_config("quick")


@pytest.mark.parametrize(("text", "message"), [
    ('scale = "tiny"\n', "a.toml:1: scale = 'tiny' is not a scale (choose from quick, paper)"),
    ('seed = 1\nscale = "Paper"\n', "a.toml:2: scale = 'Paper' is not a scale (choose from quick, paper)"),
    ("scale = 2\n", "a.toml:1: scale = 2 is not a scale (choose from quick, paper)"),
])
def test_unknown_scales_are_refused(text, message):
    with pytest.raises(ConfigError) as info:
        parse_config(text, "a.toml")
    assert str(info.value) == message


def test_a_scale_of_a_thousand_digits_is_shown_cut():
    """Found by the fuzzed configurations: the whole value made the error line 1,001 characters."""
    with pytest.raises(ConfigError) as info:
        parse_config("scale = " + "1" * 1000 + "\n", "a.toml")
    message = str(info.value)
    assert message.startswith("a.toml:1: scale = an integer of 1000 digits is not a scale") and len(message) < 120


def test_a_scale_contradicting_the_base_is_refused():
    with pytest.raises(ConfigError, match=r"a.toml:1: scale = 'paper' here, but the configuration is read over the "
                                          r"quick scale \(--scale\): drop one of the two"):
        parse_config('scale = "paper"\n[fig10]\nexecutions = 8\n', "a.toml", scale_config("quick"))
    with pytest.raises(ParameterError, match=r"scale = 'tiny' is not a scale \(choose from quick, paper\)"):
        ReproductionConfig(scale="tiny")


def test_the_work_line_counts_cells_executions_and_episodes():
    from absprob.experiments.run.cells import work_line

    # quick: Fig. 10 6 methods x 4 targets x 20 executions in blocks of 10 (2 per ordering x 4
    # orderings: 5 each, one cell per ordering) = 96 cells; Fig. 11 4 methods x 3 n x 4 = 48;
    # Fig. 12 6 x 3 x 4 = 72; 20 executions per (method, target or n) of 2000 / 1000 episodes
    assert work_line(scale_config("quick")) == ("scale quick, experiments 10, 11, 12, sizes: 216 cells, "
                                                "1,080 learning executions, 1,920,000 episodes in all")
    assert work_line(scale_config("quick").replace(experiments=("sizes",))) == (
        "scale quick, experiments sizes: 0 cells, 0 learning executions, 0 episodes in all")


def test_the_learning_selector_round_trips_and_is_left_out_at_its_default(tmp_path):
    import json
    from pathlib import Path

    from absprob.experiments.run.store import sha256

    paper = scale_config("paper")
    # the shipped paper-scale run recorded its fingerprint before the selector existed
    recorded = json.loads((Path(__file__).parents[3] / "docs/reproduction/run.json").read_text())["fingerprint"]
    assert sha256(paper.fingerprint()) == sha256(recorded)
    assert "selector" not in config_toml(paper) and "selector" not in paper.fingerprint()["learning"]
    c = parse_config('scale = "paper"\n[learning]\nselector = "thompson"\n')
    assert c.learning.selector == "thompson" and c.fingerprint()["learning"]["selector"] == "thompson"
    assert sha256(c.fingerprint()) != sha256(paper.fingerprint())
    save_config(c, tmp_path / "c.toml")
    assert load_config(tmp_path / "c.toml") == c
    assert parse_config('scale = "paper"\n[learning]\nselector = "softmax"\n').fingerprint() == paper.fingerprint()


@pytest.mark.parametrize("text, message", [
    ("[evaluation]\nwindows = [[1, 10], [20, 5]]\n", ":2: evaluation.windows: [20, 5] is not a window [a, b] of episodes"),
    ("[evaluation]\nwindows = []\n", ":2: evaluation.windows is empty"),
    ("[evaluation]\nmargin = 0\n", ":2: evaluation.margin = 0.0 is out of range"),
    ("[evaluation]\nresamples = 10\n", ":2: evaluation.resamples = 10"),
    ("[evaluation]\nalpha = 0.7\n", ":2: evaluation.alpha = 0.7 is out of range"),
    ("[evaluation]\ntrend = \"median\"\n", ":2: evaluation.trend = 'median' is not one of difference, slope, peak"),
    ("[evaluation]\nrise_n = [5, 1]\n", ":2: evaluation.rise_n = [5, 1] is not a window [a, b] of n"),
    ("[evaluation]\ndecline_n = [12]\n", ":2: evaluation.decline_n = [12] is not a window [a, b] of n"),
])
def test_evaluation_table_refuses_bad_values_naming_the_line(text, message):
    from absprob.experiments.run.config import parse_config

    with pytest.raises(ConfigError, match=re.escape(message)):
        parse_config(text, "e.toml")


def test_evaluation_windows_are_clipped_and_left_out_of_the_fingerprint():
    from absprob.experiments.run.config import EvaluationConfig, ReproductionConfig

    e = EvaluationConfig()
    assert e.windows_for(2000) == e.windows and e.windows_for(40) == ((1, 10), (11, 40))
    assert e.windows_for(1000) == ((1, 10), (11, 100), (101, 1000)) and e.windows_for(5) == ((1, 5),)
    other = ReproductionConfig(evaluation=EvaluationConfig(windows=((1, 2000),), margin=0.5))
    assert other.fingerprint() == ReproductionConfig().fingerprint()
    assert e.resampling().resamples == 2000 and e.resampling().seed == 2014


def test_the_declared_tests_of_a_rise_are_left_out_of_a_configuration_at_their_defaults():
    from absprob.experiments.run.config import EvaluationConfig, ReproductionConfig, config_toml, parse_config

    assert "trend" not in config_toml(ReproductionConfig()) and "rise_n" not in config_toml(ReproductionConfig())
    other = ReproductionConfig(evaluation=EvaluationConfig(trend="slope", rise_n=(1, 4), decline_n=(10, 20)))
    text = config_toml(other)
    assert 'trend = "slope"' in text and parse_config(text) == other.replace(scale="paper")
    assert other.fingerprint() == ReproductionConfig().fingerprint()  # a test of the claims changes no result


def test_the_knowledge_starts_from_the_planners_defaults():
    from dataclasses import fields as fields_of

    from absprob.experiments.run.config import KnowledgeConfig
    from absprob.planning import AbsProbPIConfig

    shared = {f.name for f in fields_of(AbsProbPIConfig)} & {f.name for f in fields_of(KnowledgeConfig)}
    assert shared == {"epsilon", "max_iterations", "tolerance", "patience", "ties", "step", "gap_tolerance"}
    assert KnowledgeConfig().planner_config() == AbsProbPIConfig()
    assert KnowledgeConfig().planner() == {"epsilon": 0.05, "max_iterations": 200, "tolerance": 1e-9, "patience": 10}
    changed = KnowledgeConfig(max_iterations=30, own_iterations=5, step="line-search")
    assert changed.planner_config(own=True) == AbsProbPIConfig(max_iterations=5, step="line-search")


@pytest.mark.parametrize("methods", ['["LG"]', '["LG2", "count_bonus"]', '["generalized-ucb"]'])
def test_an_experiment_with_none_of_the_papers_methods_is_refused_before_any_cell(methods):
    with pytest.raises(ConfigError, match=r"a.toml:3: fig10.methods = .* holds none of the paper's methods"):
        parse_config(f'scale = "quick"\n[fig10]\nmethods = {methods}\n', "a.toml")
