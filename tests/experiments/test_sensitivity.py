"""The sensitivity study: --vary parsing and refusals, the verdict aggregation over placements
on hand-made tables, and a tiny study end to end through the command line, resumed."""

from __future__ import annotations

import json
from collections import Counter

import pytest

from absprob.cli import main
from absprob.errors import ParameterError
from absprob.experiments.config import save_config
from absprob.experiments.sensitivity import (
    count_verdicts, default_variants, has_field, split_values, study_runs, vary, verdict_moves,
)

from .conftest import tiny_config


def test_values_split_on_commas_outside_lists_and_quotes():
    assert split_values("first") == ["first"]
    assert split_values("0.01, 0.1") == ["0.01", "0.1"]
    assert split_values('["T1", "T2"],["T3"]') == ['["T1", "T2"]', '["T3"]']
    assert split_values('"a,b",c') == ['"a,b"', "c"]


def test_vary_builds_checked_configurations():
    base = tiny_config()
    runs = vary(base, "knowledge.epsilon=0.01,0.1")
    assert [r.name for r in runs] == ["knowledge.epsilon=0.01", "knowledge.epsilon=0.1"]
    assert [r.config.knowledge.epsilon for r in runs] == [0.01, 0.1]
    assert runs[0].config.replace(knowledge=base.knowledge) == base  # nothing else changed
    assert vary(base, "knowledge.ties=reverse")[0].config.knowledge.ties == "reverse"  # a bare string
    assert vary(base, "seed=8")[0].config.seed == 8  # a top-level field
    assert vary(base, "learning.ties=first")[0].config.learning.ties == "first"  # a learning switch
    assert [r.config.learning.reuse_score for r in vary(base, "learning.reuse_score=average,undiscounted")] == \
        ["average", "undiscounted"]
    assert vary(base, 'fig10.targets=["T2"]')[0].config.fig10.targets == ("T2",)


@pytest.mark.parametrize(("item", "message"), [
    ("learning.tiez=first", "--vary learning.tiez=first: unknown key 'learning.tiez' (known keys here: episodes,"),
    ("knowledge.ties=sideways", "--vary knowledge.ties=sideways: knowledge.ties = 'sideways' is not a tie rule"),
    ("knowledge.epsilon=1.5", "--vary knowledge.epsilon=1.5: knowledge.epsilon = 1.5 is out of range"),
    ("fig10.executions=many", "--vary fig10.executions=many: fig10.executions must be an integer, got a string"),
    ("knowledge.own_iterations=0", "--vary knowledge.own_iterations=0: knowledge.own_iterations = 0 must be an integer >= 1"),
    ("nosuch=1", "--vary nosuch=1: unknown key 'nosuch'"),
    ("knowledge", "--vary 'knowledge': expected KEY=V1,V2"),
    ("learning.mu=", "--vary 'learning.mu=': expected KEY=V1,V2"),
    ("scale=paper", "--vary scale: scale is a label, not an input of the results"),
    ("learning.ties=sideways", "--vary learning.ties=sideways: learning: ties = 'sideways' is not one of"),
    ("learning.reuse_score=mean", "--vary learning.reuse_score=mean: learning: reuse_score = 'mean' is not one of"),
])
def test_bad_vary_is_one_line_naming_the_key(item, message):
    with pytest.raises(ParameterError) as info:
        vary(tiny_config(), item)
    assert str(info.value).startswith(message) and "\n" not in str(info.value)


def test_default_variants_cover_the_switches_this_version_has():
    base = tiny_config()
    runs, skipped = default_variants(base)
    names = {r.name for r in runs}
    assert {"knowledge.ties=reverse", "knowledge.own_iterations=1000", "knowledge.epsilon=0.01",
            "learning.delta_tau=0.05"} <= names
    for item in skipped:  # left out only when the field does not exist (yet)
        assert item.endswith("(no such field in this version)") and not has_field(base, item.partition("=")[0])
    assert {"learning.ties=first", "learning.reuse_score=average", "learning.reuse_score=undiscounted",
            "learning.q_init=1.0"} <= names  # the learning switches exist
    assert len(runs) >= 8


def test_study_runs_baseline_variants_placements():
    runs, _ = study_runs(tiny_config(), ["learning.delta_tau=0.05"], 2)
    assert [(r.name, r.kind) for r in runs] == [("baseline", "baseline"), ("learning.delta_tau=0.05", "variant"),
                                                ("placement-1", "placement"), ("placement-2", "placement")]
    assert [r.config.placement.seed for r in runs] == [None, None, 1, 2]
    with pytest.raises(ParameterError, match="--vary learning.delta_tau=0.05 is given twice"):
        study_runs(tiny_config(), ["learning.delta_tau=0.05", "learning.delta_tau=0.05"], 0)


def test_verdicts_counted_over_placements():
    tables = [{"A": "holds", "B": "unclear"}, {"A": "holds", "B": "does not hold"},
              {"A": "unclear", "B": "does not hold"}, {"A": "holds"}]
    counts = count_verdicts(tables)
    assert counts == {"A": Counter({"holds": 3, "unclear": 1}), "B": Counter({"does not hold": 2, "unclear": 1})}
    assert counts["B"]["holds"] == 0
    with pytest.raises(ParameterError, match="unknown verdict 'maybe'"):
        count_verdicts([{"A": "maybe"}])


def test_verdict_moves_name_the_flipping_switch():
    def run(name, verdict, value):
        return {"name": name, "numbers": {"claims": [["C", "text", verdict, "margin", value]]}}

    moves = verdict_moves(run("baseline", "holds", 0.2), [run("x=1", "holds", 0.1), run("y=2", "unclear", -0.05)])
    assert moves["C"] == [{"run": "x=1", "verdict": "holds", "value": 0.1, "flips": False},
                          {"run": "y=2", "verdict": "unclear", "value": -0.05, "flips": True}]


def test_tiny_study_end_to_end_and_resumed(tmp_path, capsys):
    save_config(tiny_config(experiments=("10", "sizes")), tmp_path / "c.toml")
    out = tmp_path / "study"
    argv = ["sensitivity", "--config", str(tmp_path / "c.toml"), "--vary", "learning.ties=first",
            "knowledge.own_iterations=3", "--placements", "2", "--jobs", "1", "--out", str(out), "--no-progress"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "5 runs; report:" in printed
    assert "[1/5] baseline: scale quick, experiments 10, sizes: 28 cells, 84 learning executions" in printed
    text = (out / "SENSITIVITY.md").read_text()
    data = json.loads((out / "sensitivity.json").read_text())
    runs = {r["name"]: r for r in data["runs"]}
    assert list(runs) == ["baseline", "learning.ties=first", "knowledge.own_iterations=3", "placement-1", "placement-2"]
    # a [learning] variant re-plans nothing; an own-policy variant reuses the no-transfer and
    # generalized cells; every cell of the baseline was computed once
    cells = runs["baseline"]["computed"]
    assert runs["baseline"]["reused"] == 0 and runs["learning.ties=first"]["computed"] == cells
    # 2 methods x 2 targets x 2 orderings, and LG's 4 cells: its groups here are all of
    # several sources, planned as before whatever the own policies
    assert runs["knowledge.own_iterations=3"]["reused"] == 8 + 4
    assert len(list((out / "records" / "planning" / "own").glob("*.json"))) == 3 * 4  # base, own=3, 2 placements
    assert (out / "figures" / "sensitivity.png").stat().st_size > 1000
    for heading in ("## Verdicts", "## Fig. 10: c_10 / c_40 per method", "## What moves which verdict",
                    "## Over 2 random goal placements", "Total run time"):
        assert heading in text
    assert "| Fig. 10: every transfer method beats no transfer on average (c_40) |" in text
    assert (out / "runs" / "placement-1" / "maps" / "fv2006-placement1.map").exists()
    # started again: every cell of every run is reused
    assert main(argv) == 0
    again = json.loads((out / "sensitivity.json").read_text())["runs"]
    assert all(r["computed"] == 0 for r in again)
    assert [r["numbers"]["claims"] for r in again] == [r["numbers"]["claims"] for r in data["runs"]]


def test_bad_vary_is_refused_before_any_work(tmp_path, capsys):
    out = tmp_path / "study"
    assert main(["sensitivity", "--vary", "learning.tiez=first", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("absprob sensitivity: error: --vary learning.tiez=first: unknown key 'learning.tiez'")
    assert err.count("\n") == 1 and not out.exists()


def test_a_run_folder_of_another_configuration_stops_the_study_before_any_work(tmp_path, capsys):
    from absprob.experiments.store import Store

    save_config(tiny_config(experiments=("sizes",)), tmp_path / "c.toml")
    out = tmp_path / "study"
    Store(out / "runs" / "placement-1", {"something": "else"})
    argv = ["sensitivity", "--config", str(tmp_path / "c.toml"), "--vary", "learning.mu=0.1", "--placements", "1",
            "--jobs", "1", "--out", str(out), "--no-progress"]
    assert main(argv) == 1
    assert "placement-1 holds results of another configuration" in capsys.readouterr().err
    assert not (out / "records").exists()


def test_a_default_variant_whose_value_is_refused_is_left_out_not_fatal(monkeypatch):
    import absprob.experiments.sensitivity as sensitivity

    monkeypatch.setattr(sensitivity, "DEFAULT_VARIANTS", ("knowledge.ties=sideways", "learning.mu=0.1"))
    runs, skipped = default_variants(tiny_config())
    assert [r.name for r in runs] == ["learning.mu=0.1"]
    assert skipped == ["knowledge.ties=sideways (refused: --vary knowledge.ties=sideways: knowledge.ties = 'sideways' "
                       "is not a tie rule (choose from class-order, reverse))"]


@pytest.mark.parametrize(("value", "message"), [
    ("0", "--placement-fig11 '0': n = 0 is out of range: it must lie in [1, 20] (the source tasks)"),
    ("-3", "--placement-fig11 '-3': n = -3 is out of range: it must lie in [1, 20] (the source tasks)"),
    ("99", "--placement-fig11 '99': n = 99 is out of range: it must lie in [1, 20] (the source tasks)"),
    ("1,1", "--placement-fig11 '1,1' repeats a value"),
    ("1.5", "--placement-fig11 '1.5': expected 'all' or comma-separated integers"),
    ("1,2,3", "--placement-fig11 '1,2,3' keeps 1 of the baseline's Fig. 11 n values (1, 5, 20); "
              "name at least three of them, or 'all'"),
])
def test_placement_fig11_is_checked_before_any_work(tmp_path, capsys, value, message):
    out = tmp_path / "study"
    assert main(["sensitivity", "--placement-fig11", value, "--out", str(out)]) == 1
    assert capsys.readouterr().err == f"absprob sensitivity: error: {message}\n" and not out.exists()


def test_placement_fig11_values_that_run_are_kept():
    from absprob.commands.sensitivity import _fig11_n
    from absprob.experiments.config import scale_config

    quick = scale_config("quick")
    assert _fig11_n("1,5,20", quick) == (1, 5, 20) and _fig11_n(" all ", quick) is None
    runs, _ = study_runs(quick, [], 1, _fig11_n("20,5,1,2", quick))
    assert runs[-1].config.fig11.n_values == (1, 5, 20)
