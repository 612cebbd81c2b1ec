"""The sensitivity study: --vary parsing and refusals, the verdict aggregation over placements
on hand-made tables, and a tiny study end to end through the command line, resumed."""

from __future__ import annotations

import json
import shutil
from collections import Counter

import numpy as np
import pytest

from absprob.cli import main
from absprob.errors import ParameterError
from absprob.experiments.run.config import save_config
from absprob.experiments.studies.sensitivity import (
    count_verdicts, default_variants, has_field, split_values, study_runs, vary,
)

from ..conftest import files_holding, tiny_config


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
    for heading in ("## Verdicts", "## Fig. 10: c_10 / c_40 per method", "## How far each variant moves each claim",
                    "## Over 2 random goal placements", "Total run time"):
        assert heading in text
    assert "| Fig. 10: every transfer method beats no transfer on average (c_40) |" in text
    assert (out / "runs" / "placement-1" / "maps" / "fv2006-placement1.map").exists()
    # started again: every cell of every run is reused
    assert main(argv) == 0
    again = json.loads((out / "sensitivity.json").read_text())["runs"]
    assert all(r["computed"] == 0 for r in again)
    assert [r["numbers"]["claims"] for r in again] == [r["numbers"]["claims"] for r in data["runs"]]


def test_a_copied_study_resumes_with_nothing_computed(tmp_path, capsys):
    # a variant that places the goals and a placement run: their maps live in their run folders
    save_config(tiny_config(experiments=("10",)), tmp_path / "c.toml")
    first, second = tmp_path / "first", tmp_path / "second"

    def study(out):
        argv = ["sensitivity", "--config", str(tmp_path / "c.toml"), "--vary", "placement.seed=3", "--placements", "1",
                "--jobs", "1", "--out", str(out), "--no-progress"]
        assert main(argv) == 0
        return json.loads((out / "sensitivity.json").read_text())["runs"]

    done = study(first)
    assert [r["name"] for r in done] == ["baseline", "placement.seed=3", "placement-1"]
    assert all(r["computed"] > 0 for r in done[1:])  # the placed runs share no cell with the baseline
    shutil.copytree(first, second)
    shutil.rmtree(first)
    again = study(second)  # the resume: the same command on the copied folder
    assert [r["computed"] for r in again] == [0, 0, 0]
    assert [r["numbers"] for r in again] == [r["numbers"] for r in done]
    assert (second / "runs" / "placement.seed=3" / "maps" / "fv2006-placement3.map").exists()
    assert files_holding(second, str(first)) == []


def test_bad_vary_is_refused_before_any_work(tmp_path, capsys):
    out = tmp_path / "study"
    assert main(["sensitivity", "--vary", "learning.tiez=first", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("absprob sensitivity: error: --vary learning.tiez=first: unknown key 'learning.tiez'")
    assert err.count("\n") == 1 and not out.exists()


def test_a_run_folder_of_another_configuration_stops_the_study_before_any_work(tmp_path, capsys):
    from absprob.experiments.run.store import Store

    save_config(tiny_config(experiments=("sizes",)), tmp_path / "c.toml")
    out = tmp_path / "study"
    Store(out / "runs" / "placement-1", {"something": "else"})
    argv = ["sensitivity", "--config", str(tmp_path / "c.toml"), "--vary", "learning.mu=0.1", "--placements", "1",
            "--jobs", "1", "--out", str(out), "--no-progress"]
    assert main(argv) == 1
    assert "placement-1 holds results of another configuration" in capsys.readouterr().err
    assert not (out / "records").exists()


def test_a_default_variant_whose_value_is_refused_is_left_out_not_fatal(monkeypatch):
    import absprob.experiments.studies.sensitivity as sensitivity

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
    from absprob.experiments.run.config import scale_config

    quick = scale_config("quick")
    assert _fig11_n("1,5,20", quick) == (1, 5, 20) and _fig11_n(" all ", quick) is None
    runs, _ = study_runs(quick, [], 1, _fig11_n("20,5,1,2", quick))
    assert runs[-1].config.fig11.n_values == (1, 5, 20)


def test_factorial_runs_build_every_design_point_reference_first():
    from absprob.experiments.studies.sensitivity import factorial_runs

    base = tiny_config()
    levels, runs = factorial_runs(base, ["learning.ties=first,random", "learning.q_init=0.0,1.0"])
    assert levels == {"learning.ties": ("random", "first"), "learning.q_init": ("0.0", "1.0")}  # the baseline's first
    assert [(r.name, r.kind) for r in runs] == [
        ("factorial:learning.q_init=1.0", "factorial"), ("factorial:learning.ties=first", "factorial"),
        ("factorial:learning.ties=first+learning.q_init=1.0", "factorial")]
    last = runs[-1].config
    assert (last.learning.ties, last.learning.q_init) == ("first", 1.0)
    assert last.replace(learning=base.learning) == base  # nothing else changed
    assert dict(runs[0].point) == {"learning.ties": "random", "learning.q_init": "1.0"}
    all_runs, _ = study_runs(base, [], 0, factorial=runs, levels=levels)
    assert dict(all_runs[0].point) == {"learning.ties": "random", "learning.q_init": "0.0"}  # the baseline's point
    assert len(all_runs) == 4


@pytest.mark.parametrize(("items", "message"), [
    (["learning.ties=random"], "--factorial learning.ties=random: a factor needs two or more levels"),
    (["learning.q_init=0.0,0"], "--factorial learning.q_init=0.0,0: two levels give the same configuration"),
    (["learning.ties=random,first", "learning.ties=first,random"], "--factorial learning.ties is given twice"),
    (["learning.q_init=0.5,1.0"], "--factorial learning.q_init=0.5,1.0: no level is the baseline's own value"),
    (["learning.tiez=a,b"], "--factorial learning.tiez=a: unknown key 'learning.tiez'"),
    (["learning.ties"], "--factorial 'learning.ties': expected KEY=V1,V2"),
])
def test_bad_factorial_is_one_line(items, message):
    from absprob.experiments.studies.sensitivity import factorial_runs

    with pytest.raises(ParameterError) as info:
        factorial_runs(tiny_config(), items)
    assert str(info.value).startswith(message) and "\n" not in str(info.value)


def test_pooled_placements_bootstrap_over_placements_then_targets():
    from absprob.experiments.studies.factorial_study import pooled_placements

    def run(name, values, other):
        return {"name": name, "deciding": {"C": {"pairs": [
            {"method": "A", "comparator": "B", "per_target": values},
            {"method": "A", "comparator": "D", "per_target": other}]}}}

    placements = [run("p1", {"T1": [0.1, 0.3], "T2": [0.2, 0.2]}, {"T1": [1.0, 1.0], "T2": [1.0, 1.0]}),
                  run("p2", {"T1": [-0.1, -0.1], "T2": [0.0, 0.2]}, {"T1": [3.0, 3.0], "T2": [3.0, 3.0]})]
    pooled = pooled_placements(placements, "C")
    assert list(pooled) == ["A − B", "A − D"]  # every pair, in the claim's order
    est = pooled["A − B"]
    # per placement the mean over targets of the mean over orderings: 0.2 and 0.0
    assert est.estimate == pytest.approx(0.1) and list(est.per_target) == pytest.approx([0.2, 0.0])
    assert est.low < 0.1 < est.high and est.positive == 1
    assert pooled["A − D"].estimate == pytest.approx(2.0)
    assert pooled_placements([*placements, {"name": "p3", "deciding": {}}], "C") is None


def test_tiny_factorial_end_to_end_plans_once(tmp_path, capsys):
    from absprob.experiments.stats.factorial import factorial_effects
    from absprob.experiments.studies.factorial_study import design_runs
    from absprob.experiments.run.runner import reproduce

    config = tiny_config(experiments=("10",))
    save_config(config, tmp_path / "c.toml")
    out = tmp_path / "study"
    argv = ["sensitivity", "--config", str(tmp_path / "c.toml"), "--factorial", "learning.ties=random,first",
            "learning.q_init=0.0,1.0", "--placements", "0", "--jobs", "1", "--out", str(out), "--no-progress"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "Total run time (this invocation):" in printed and "4 runs; report:" in printed
    data = json.loads((out / "sensitivity.json").read_text())
    levels = {k: tuple(v) for k, v in data["factorial"]["levels"].items()}
    assert levels == {"learning.ties": ("random", "first"), "learning.q_init": ("0.0", "1.0")}
    # the four design points share one planning: as many planning records as one run of the baseline
    reproduce(config, tmp_path / "alone", jobs=1, progress=False)
    planned = sorted(p.name for p in (out / "records" / "planning").rglob("*.json"))
    assert planned == sorted(p.name for p in (tmp_path / "alone" / "planning").rglob("*.json")) and planned
    # an effect is the contrast of the four runs' values of a pair, worked out here from the runs' records
    from absprob.experiments.claims.deciding import pair_name
    from absprob.experiments.studies.effects import EFFECT_RESAMPLING

    runs = design_runs(data["runs"], levels)
    claim = "Fig. 10: the generalized policy is best on average (c_40)"
    pair = runs[0]["deciding"][claim]["pairs"][0]
    name = pair_name(pair)
    assert name == "generalized − L0"

    def value(r):
        p = next(p for p in r["deciding"][claim]["pairs"] if pair_name(p) == name)
        return np.mean([np.mean(v) for v in p["per_target"].values()])

    v = [value(r) for r in runs]  # 00, 01, 10, 11
    points = [{t: [np.array([x]) for x in xs] for t, xs in next(
        p for p in r["deciding"][claim]["pairs"] if pair_name(p) == name)["per_target"].items()} for r in runs]
    effects = {e.name: e.estimate for e in factorial_effects(levels, points, EFFECT_RESAMPLING)}
    ties = effects["learning.ties=first"]
    assert ties.estimate == pytest.approx((v[2] + v[3] - v[0] - v[1]) / 2, abs=1e-12)
    assert effects["learning.ties=first × learning.q_init=1.0"].estimate == pytest.approx(
        (v[3] - v[2] - v[1] + v[0]) / 2, abs=1e-12)
    assert ties.se > 0 and ties.low < ties.estimate < ties.high  # the crossed t interval
    text = (out / "SENSITIVITY.md").read_text()
    assert "## Factorial design: 4 runs" in text and f"### {claim}" in text
    assert "| effect | generalized − L0 | generalized − L25 |" in text
    section = text[text.index("## Factorial design"):]
    section = section[section.index(f"### {claim}\n"):]
    row = next(line for line in section.splitlines() if line.startswith("| learning.ties=first | "))
    assert f"{ties.estimate:+.4f} [{ties.low:+.4f}, {ties.high:+.4f}]" in row.split(" | ")[1]
    assert "sufficient" not in text.lower() and "necessary" not in text.lower()
    assert main(argv) == 0  # resumed: nothing computed again
    assert all(r["computed"] == 0 for r in json.loads((out / "sensitivity.json").read_text())["runs"])


def test_placements_by_the_cells_rule_are_runs_of_their_own():
    runs, _ = study_runs(tiny_config(), [], 2, rule="cells")
    assert [(r.name, r.config.placement.seed, r.config.placement.rule) for r in runs[1:]] == [
        ("placement-cells-1", 1, "cells"), ("placement-cells-2", 2, "cells")]
    assert study_runs(tiny_config(), [], 1)[0][1].config.placement.rule == "rooms"  # the default rule


def test_bad_factorial_is_refused_by_the_command_before_any_work(tmp_path, capsys):
    out = tmp_path / "study"
    assert main(["sensitivity", "--factorial", "learning.q_init=0.5,1.0", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("absprob sensitivity: error: --factorial learning.q_init=0.5,1.0: no level is the "
                          "baseline's own value") and err.count("\n") == 1 and not out.exists()


def test_a_studys_design_is_counted_before_any_configuration_is_built(monkeypatch):
    """Six factors of eleven levels (1.8 million points) are refused at once, from the items; a
    thousand values of one --vary item pass the count but not the one-hour rule of the whole
    study; and the count is what the study then builds."""
    from absprob.experiments.run.config import scale_config
    from absprob.experiments.studies import sensitivity
    from absprob.experiments.studies.sensitivity import MAX_RUNS, check_design, study_runs

    base = scale_config("quick")
    built = []
    monkeypatch.setattr(sensitivity, "_configured", lambda *a, **k: built.append(1) or pytest.fail("built"))
    levels = ",".join(str(0.05 * i) for i in range(1, 12))
    factors = [f"learning.{k}={levels}" for k in ("mu", "epsilon", "v", "psi0", "delta_tau", "gamma")]
    assert MAX_RUNS == 10_000  # the bound docs/experiments.md names
    with pytest.raises(ParameterError, match=f"more than {MAX_RUNS:,} runs are too many"):
        check_design(base, [], factors, 0)
    values = ",".join(str(0.0001 * i) for i in range(1, 1001))
    with pytest.raises(ParameterError, match="the study's 1,001 runs, each about as much work as the baseline's "
                                             r"implies up to about .* give --allow-long"):
        check_design(base, [f"learning.mu={values}"], [], 0, workers=2)
    assert check_design(base, [f"learning.mu={values}"], [], 0, allow_long=True) == 1001
    # what docs/experiments.md says: the paper-scale study of the default variants and placements needs --allow-long
    from absprob.experiments.studies.sensitivity import DEFAULT_VARIANTS

    with pytest.raises(ParameterError, match="give --allow-long"):
        check_design(scale_config("paper"), DEFAULT_VARIANTS, [], 10, workers=2)
    assert not built
    monkeypatch.undo()
    items = ["learning.ties=first", "learning.mu=0.1,0.2"]
    runs, _ = study_runs(base, items, 2)
    assert check_design(base, items, [], 2) == len(runs) == 1 + 3 + 2


def test_a_second_study_on_a_folder_in_use_is_refused_before_any_run(tmp_path):
    """The study's folder is locked from the start: another process holding it stops this
    study at once, before any run's folder is made."""
    import subprocess
    import sys
    from pathlib import Path

    import absprob
    from absprob.errors import ResultsError
    from absprob.experiments.studies.sensitivity import Run, run_study

    out = tmp_path / "study"
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time; from absprob.experiments.run.lock import FolderLock; "
        f"lock = FolderLock({str(out)!r}); print('held', flush=True); time.sleep(60)")],
        stdout=subprocess.PIPE, text=True,
        env={"PYTHONPATH": str(Path(absprob.__file__).resolve().parents[1]), "PATH": ""})
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(ResultsError, match="is in use by another absprob run"):
            run_study([Run("baseline", "baseline", tiny_config())], out, progress=False)
        assert sorted(p.name for p in out.iterdir()) == [".lock"]
    finally:
        holder.kill()
        holder.wait()
