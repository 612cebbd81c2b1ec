"""The runner end to end on a tiny configuration: files, report numbers, workers, resume."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from absprob.experiments.run.config import load_config, save_config
from absprob.experiments.report.document import aggregate, write_report
from absprob.experiments.run.runner import reproduce
from absprob.experiments.stats.significance import stratified_bootstrap_ci

from ..conftest import tiny_config

SRC = str(Path(__file__).resolve().parents[3] / "src")


def _same(a, b) -> None:
    assert list(a.results) == list(b.results)
    for cell in a.results:
        np.testing.assert_array_equal(a.results[cell].mean, b.results[cell].mean, err_msg=cell.identity)
        np.testing.assert_array_equal(a.results[cell].final, b.results[cell].final, err_msg=cell.identity)


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run1")
    return out, reproduce(tiny_config(), out, jobs=1, progress=False)


@pytest.fixture(scope="module")
def first_report(first_run):
    """REPORT.md of the first run, written once into its folder (beside its summary.json)."""
    out, run = first_run
    return write_report(run, out)


def test_results_at_the_defaults_match_the_recorded_digest(first_run):
    # the digest of every cell's arrays (mean, m2, final, steps, in cell order) of the tiny
    # configuration at the defaults (script: reproduce(tiny_config(), out, jobs=1), then sha256
    # over each array's bytes); the pipeline's speed-ups must leave it as it is
    import hashlib

    _, run = first_run
    digest = hashlib.sha256()
    paper = {c: r for c, r in run.results.items() if c.method != "LG"}  # LG's cells: beyond the paper, their own seeds
    for result in paper.values():
        for a in (result.mean, result.m2, result.final, np.asarray(result.steps)):
            digest.update(np.ascontiguousarray(a).tobytes())
    assert (len(paper), sum(int(r.steps) for r in paper.values())) == (54, 502009)
    assert digest.hexdigest() == "82bb2e6ee47fed0402adac717407d1d9d27ed2067f23f083a9ab773545a8ab9b"


def test_end_to_end_files_and_report_numbers(first_run, first_report):
    out, run = first_run
    report = first_report
    assert run.computed == len(run.results) and run.reused == 0
    for name in ("fig10", "fig11", "fig12", "sizes", "fig8_map", "fig9_map"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 1000, name
    assert len(list((out / "cells").rglob("*.npz"))) == len(run.results)
    assert len(list((out / "planning" / "own").glob("*.json"))) == 3
    text = report.read_text()
    summary = json.loads((out / "summary.json").read_text())
    # the report's c_K of every Fig. 10 method is the stratified mean of the stored finals
    groups = aggregate(run)["10"]
    for method in run.config.fig10.methods:
        mean, lo, hi = stratified_bootstrap_ci([groups[(method, 3, t)].final for t in ("T1", "T2")])
        assert summary["fig10"][method]["mean"] == pytest.approx(mean)
        row = next(line for line in text.splitlines() if line.startswith(f"| {method} | {mean:.4f} | ["))
        assert row.split(" | ")[3] == f"[{lo:.4f}, {hi:.4f}]"  # the fixed-effect interval, beside the random-effects one
    # check the same mean from the raw stored cells, target by target
    by_target = {}
    for cell, r in run.results.items():
        if cell.experiment == "10" and cell.method == "generalized":
            by_target.setdefault(cell.target, []).append(r.final)
    direct = np.mean([np.concatenate(v).mean() for v in by_target.values()])
    assert summary["fig10"]["generalized"]["mean"] == pytest.approx(direct)
    assert "| library sizes after 3 tasks" in text and "## Claims of the paper" in text


def test_second_run_recomputes_nothing(first_run):
    out, run = first_run
    before = {p: p.stat().st_mtime_ns for p in (out / "cells").rglob("*.npz")}
    again = reproduce(tiny_config(), out, jobs=1, progress=False)
    assert again.computed == 0 and again.reused == len(run.results)
    assert {p: p.stat().st_mtime_ns for p in (out / "cells").rglob("*.npz")} == before
    _same(run, again)


def test_two_workers_give_the_same_results(first_run, tmp_path):
    _same(first_run[1], reproduce(tiny_config(), tmp_path, jobs=2, progress=False))


def test_corrupt_cell_is_recomputed(first_run, tmp_path):
    out, run = first_run
    import shutil
    shutil.copytree(out, tmp_path / "copy")
    victim = sorted((tmp_path / "copy" / "cells").rglob("*.npz"))[3]
    victim.write_bytes(victim.read_bytes()[:100])
    again = reproduce(tiny_config(), tmp_path / "copy", jobs=1, progress=False)
    assert again.computed == 1
    _same(run, again)


def test_resume_after_kill(first_run, tmp_path):
    config = tiny_config(experiments=("10", "11"), block=1)
    save_config(config, tmp_path / "c.toml")
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": SRC}
    proc = subprocess.Popen([sys.executable, "-m", "absprob.cli", "reproduce", "--config", str(tmp_path / "c.toml"),
                             "--out", str(out), "--jobs", "1", "--no-progress"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # kill as soon as the first cell is stored (an event, not a deadline: a loaded machine only
    # makes the wait longer); cells are written under a temporary name and renamed, so a file
    # that matches is complete
    while not any(out.rglob("*.npz")) and proc.poll() is None:
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run finished before it could be killed"
    kept = {p: p.stat().st_mtime_ns for p in out.rglob("*.npz")}
    assert kept
    # the configuration to resume with is there even though the run never finished
    assert load_config(out / "config.toml").fingerprint() == config.fingerprint()
    resumed = reproduce(config, out, jobs=1, progress=False)
    assert resumed.reused == len(kept) and resumed.computed == len(resumed.results) - len(kept) > 0
    assert {p: p.stat().st_mtime_ns for p in kept} == kept
    _same(resumed, reproduce(config, tmp_path / "fresh", jobs=1, progress=False))


@pytest.mark.parametrize("backend", ["dask", "ray"])
def test_cluster_backends_give_the_same_results(first_run, tmp_path, backend):
    pytest.importorskip({"dask": "distributed", "ray": "ray"}[backend],
                        reason=f"the {backend} back-end is not installed (pip install 'absprob[{backend}]')")
    config = tiny_config(experiments=("10",))
    _same(reproduce(config, tmp_path / "loky", jobs=1, progress=False),
          reproduce(config, tmp_path / backend, backend=backend, jobs=2, progress=False))


# Per (experiment, method), the sum of the final c_K of every execution, in cell order, for
# tiny_config() with one job and the paper's methods at the defaults.
PAPER_METHOD_FINALS = {
    ("10", "L0"): 0.6120852484302433, ("10", "L100"): 0.9351525551647402, ("10", "L25"): 0.6948217100598454,
    ("10", "L50"): 0.8635837296860971, ("10", "generalized"): 0.7185889321958525,
    ("10", "no_transfer"): 0.298247064715628, ("11", "L100"): 1.864116556608022, ("11", "L25"): 1.4545338965030066,
    ("11", "L50"): 1.5704279480619459, ("11", "generalized"): 1.480872917793448, ("12", "L25"): 0.18414982832890514,
    ("12", "generalized"): 0.132976507551681, ("12", "no_transfer"): 0.15880474521747057,
}


def test_lg_runs_beside_the_paper_methods_which_stay_bit_for_bit(first_run, tmp_path):
    out, run = first_run
    sums = {}
    for cell, r in run.results.items():
        key = (cell.experiment, cell.method)
        sums[key] = sums.get(key, 0.0) + float(np.sum(r.final))
    assert {k: v for k, v in sums.items() if k[1] != "LG"} == PAPER_METHOD_FINALS
    assert ("10", "LG") in sums and ("11", "LG") in sums
    for (method, o, n), payload in run.knowledge.grouped.items():
        assert method == "LG" and sorted(s for g in payload["groups"] for s in g) == \
            sorted(f"fv2006:{s}" for s in run.knowledge.orderings[o][:n])
    text = write_report(run, tmp_path).read_text()
    assert "Fig. 10 (extra, not a paper claim): LG beats the generalized policy and the best library" in text
    assert "| LG |" in text


def test_lg_with_fixed_groups_and_a_fallback_in_a_tiny_config(tmp_path):
    from absprob.experiments.run.config import KnowledgeConfig, SourceCountConfig, TransferConfig

    config = tiny_config(experiments=("10",), fig10=TransferConfig(targets=("T1",), n=3, executions=2,
                                                                   methods=("LG2", "L25")),
                         knowledge=KnowledgeConfig(sources=("S1", "S2", "S3"), orderings=2, max_iterations=10,
                                                   fallback="nearest"),
                         fig11=SourceCountConfig(n_values=(1,), executions=2, episodes=5))
    run = reproduce(config, tmp_path, jobs=1, progress=False)
    assert all(len(p["groups"]) == 2 for p in run.knowledge.grouped.values())
    assert all(p["fallback"] == "nearest" for payload in run.knowledge.grouped.values() for p in payload["policies"])
    assert {c.method for c in run.results} == {"LG2", "L25"}


def test_defaults_unchanged_bit_for_bit(first_run):
    # digest of every Fig. 10 cell's mean, M2 and finals, in cell order, of the tiny config with
    # every knowledge switch, placement and success rate at its default (the paper's)
    import hashlib

    digest = hashlib.sha256()
    cells = sorted(c for c in first_run[1].results if c.experiment == "10" and c.method != "LG")  # LG: beyond the paper
    for cell in cells:
        r = first_run[1].results[cell]
        digest.update(r.mean.tobytes() + r.m2.tobytes() + r.final.tobytes())
    assert len(cells) == 24 and digest.hexdigest()[:16] == "8f44181d6e0a1c62"
    assert float(first_run[1].results[cells[0]].final[0]) == 0.09876720704215725  # fig10/L0/n3/o0/T1/b0


def test_success_rate_is_the_share_of_episodes_that_reached_the_goal(first_run, first_report):
    from absprob.experiments.run.runner import cell_job_args, compiled, learn_job
    from absprob.learning import LearningConfig, run_learning
    from absprob.tasks.policies import AbstractPolicy

    out, run = first_run
    cell = next(c for c in sorted(run.results) if c.method == "L25")
    key, args = cell_job_args(run.config, run.knowledge, cell)
    _, result = learn_job(*args)
    *_, learning, policies, seed, _digests, _windows, _domain, _choice = args
    direct = run_learning(compiled(args[1], cell.target, args[2], args[3]), [AbstractPolicy.from_dict(p) for p in policies],
                          LearningConfig(**{**learning, "episodes": cell.episodes}), executions=cell.executions, seed=seed)
    np.testing.assert_array_equal(result.success, direct.reached.sum(axis=1) / cell.episodes)
    np.testing.assert_array_equal(run.results[cell].success, result.success)
    assert 0 < result.success.mean() < 1
    summary = json.loads((out / "summary.json").read_text())
    report = (out / "REPORT.md").read_text()
    assert "| method | c_K | 95% CI | fixed effects | success | 95% CI | fixed effects |" in report
    lg = summary["fig10"]["L25"]
    assert lg["random_lo"] <= lg["mean"] <= lg["random_hi"] and lg["random_hi"] - lg["random_lo"] >= lg["hi"] - lg["lo"]
    assert 0 <= summary["fig10"]["L25"]["success_lo"] <= summary["fig10"]["L25"]["success"] <= summary["fig10"]["L25"]["success_hi"] <= 1
    claims = {c["text"]: c for c in summary["claims"] if c["reading"] == "discounted gain"}
    row = claims["Fig. 10: every transfer method beats no transfer on average (c_40)"]
    assert row["verdict"] in ("holds", "does not hold", "unclear")
    t = summary["fig10"]
    paper = [m for m in t if m not in ("no_transfer", "LG")]  # LG is not in the paper's claims
    assert row["value"] == pytest.approx(min(t[m]["mean"] for m in paper) - t["no_transfer"]["mean"])
    assert "Fig. 12: every transfer method beats no transfer on average (c_40)" in claims


def test_own_iterations_replans_only_the_own_policies(first_run, tmp_path):
    import shutil

    out, run = first_run
    for part in ("planning", "cells"):  # a records folder holding the first run's records
        shutil.copytree(out / part, tmp_path / "records" / part)
    config = tiny_config(knowledge=dataclasses.replace(tiny_config().knowledge, own_iterations=3))
    again = reproduce(config, tmp_path / "run", jobs=1, progress=False, records=tmp_path / "records")
    assert not (tmp_path / "run" / "cells").exists()
    k = again.knowledge
    assert k.generalized == run.knowledge.generalized  # read back from the shared records
    assert all(k.own[s]["metadata"]["iterations"] <= 3 < run.knowledge.own[s]["metadata"]["iterations"] for s in k.own)
    # cells that use no own policy are shared with the first run: no transfer and generalized
    shared = {c for c in again.results if c.method in ("no_transfer", "generalized")}
    # and LG cells whose groups, all of several sources, are planned as before
    shared |= {c for c in again.results if c.method == "LG"
               and k.grouped[("LG", c.ordering, c.n)]["policies"] == run.knowledge.grouped[("LG", c.ordering, c.n)]["policies"]}
    assert again.reused == len(shared) and again.computed == len(again.results) - len(shared)


def test_each_policy_is_parsed_once_per_process(first_run):
    from absprob.experiments.run.runner import parsed_policy
    from absprob.tasks.policies import AbstractPolicy

    _, run = first_run
    data = next(iter(run.knowledge.own.values()))
    first = parsed_policy(data)
    assert parsed_policy(json.loads(json.dumps(data))) is first  # same content, same object
    assert first.to_dict() == AbstractPolicy.from_dict(data).to_dict()


def test_report_keeps_the_hand_written_reading_of_the_verdicts(first_run, tmp_path):
    _, run = first_run
    assert "## Why we differ from the paper" not in write_report(run, tmp_path).read_text()
    (tmp_path / "why.md").write_text("Because of *this*.\n", encoding="utf-8")
    text = write_report(run, tmp_path).read_text()
    claims, why, first_figure = (text.index(s) for s in ("## Claims", "## Why we differ from the paper\n\nBecause of *this*.\n", "## Fig. 10"))
    assert claims < why < first_figure


def test_claim_rows_keep_their_five_cells_when_the_measure_holds_bars(first_run, tmp_path):
    import re

    text = write_report(first_run[1], tmp_path).read_text()
    rows = [line for line in text.splitlines() if line.startswith("| library sizes")]
    assert rows and all(len(re.findall(r"(?<!\\)\|", row)) == 6 for row in rows)  # |L0| = 1 is escaped


def test_lg_of_shared_rounds_is_each_grouping_computed_alone(first_run):
    """The runner plans the unions of every grouping of the run together, each union once; each
    result must be what group_sources gives for that (ordering, n) alone, from scratch, with
    the unions planned in the order of the configuration's sources."""
    from absprob.planning.absprob_pi import AbsProbPIConfig
    from absprob.planning.grouping import group_sources
    from absprob.tasks.policies import AbstractPolicy
    from absprob.tasks.compiled import Task, compile_task

    _, run = first_run
    k = run.config.knowledge
    assert len({n for _, _, n in run.knowledge.grouped}) > 1  # several n per ordering shared one job
    for (method, o, n), payload in run.knowledge.grouped.items():
        assert method == "LG"
        goals = run.knowledge.orderings[o][:n]
        tasks = [compile_task(Task(k.map, g, run.config.learning.gamma)) for g in goals]
        alone = group_sources(tasks, "auto", AbsProbPIConfig(**k.planner()), share=k.group_share,
                              own_policies=[AbstractPolicy.from_dict(run.knowledge.own[g]) for g in goals],
                              rank=[k.sources.index(g) for g in goals])
        assert payload["groups"] == [list(g) for g in alone.groups]
        assert payload["policies"] == [p.to_dict() for p in alone.policies]


def test_planning_time_is_part_of_the_run_time(first_run):
    out, run = first_run
    assert 0.0 < run.planning_seconds < run.seconds
    again = reproduce(tiny_config(), out, jobs=1, progress=False)
    assert again.computed == 0 and 0.0 < again.planning_seconds <= again.seconds


def test_cells_keep_each_executions_window_means_of_gain_and_success(first_run):
    from absprob.experiments.run.runner import cell_job_args, compiled
    from absprob.learning import LearningConfig, run_learning
    from absprob.tasks.policies import AbstractPolicy

    _, run = first_run
    cell = next(c for c in sorted(run.results) if c.method == "L50" and c.experiment == "10")
    _, args = cell_job_args(run.config, run.knowledge, cell)
    *_, learning, policies, seed, _digests, windows, _domain, _choice = args
    assert windows == ((1, 10), (11, 40))  # the default windows clipped to the 40 episodes
    direct = run_learning(compiled(args[1], cell.target, args[2], args[3]), [AbstractPolicy.from_dict(p) for p in policies],
                          LearningConfig(**{**learning, "episodes": cell.episodes}), executions=cell.executions, seed=seed)
    stored = run.results[cell]
    np.testing.assert_array_equal(stored.windows, [[1, 10], [11, 40]])
    for w, (a, b) in enumerate(windows):
        np.testing.assert_allclose(stored.window_gain[:, w], direct.gains[:, a - 1:b].sum(axis=1) / (b - a + 1), rtol=1e-12)
        np.testing.assert_allclose(stored.window_success[:, w], direct.reached[:, a - 1:b].sum(axis=1) / (b - a + 1))
    # the area under c_k is not the window mean, but the last window ends at K: K c_K = Σ of the windows' sums
    np.testing.assert_allclose(stored.final * 40, stored.window_gain[:, 0] * 10 + stored.window_gain[:, 1] * 30, rtol=1e-12)


def test_other_windows_leave_the_learning_results_and_the_fingerprint_unchanged(first_run, tmp_path):
    from absprob.experiments.run.config import EvaluationConfig

    _, run = first_run
    config = run.config.replace(evaluation=EvaluationConfig(windows=((1, 40),)), experiments=("10",),
                                fig10=dataclasses.replace(run.config.fig10, methods=("L25",)))
    assert config.fingerprint() == run.config.replace(experiments=("10",), fig10=config.fig10).fingerprint()
    again = reproduce(config, tmp_path, jobs=1, progress=False)
    for cell, result in again.results.items():
        np.testing.assert_array_equal(result.final, run.results[cell].final)
        np.testing.assert_allclose(result.window_gain[:, 0], result.final, rtol=1e-12)


def test_lgs_full_plan_tests_keep_the_records_keys_and_a_budget_keys_its_own(first_run, tmp_path):
    """The tiny configuration's cap (10) is below LG's budget, so its merge tests are full plans:
    its records carry no "test_iterations", and ``group_test_iterations = 0`` (the full-plan
    rule asked for) reads every record and cell back. LG's budget where it applies keys them by N."""
    import shutil

    from absprob.planning.grouping import TEST_ITERATIONS

    out, run = first_run
    assert tiny_config().knowledge.max_iterations <= TEST_ITERATIONS and tiny_config().knowledge.test_budget() is None
    stored = [json.loads(p.read_text()) for p in (out / "planning" / "grouped").glob("*.json")]
    assert stored and all("test_iterations" not in r["key"] for r in stored)
    for part in ("planning", "cells"):
        shutil.copytree(out / part, tmp_path / "records" / part)
    config = tiny_config(knowledge=dataclasses.replace(tiny_config().knowledge, group_test_iterations=0))
    again = reproduce(config, tmp_path / "run", jobs=1, progress=False, records=tmp_path / "records")
    assert again.knowledge.grouped == run.knowledge.grouped and again.reused == len(again.results)
    wide = dataclasses.replace(tiny_config().knowledge, max_iterations=TEST_ITERATIONS + 1)
    assert wide.test_budget() == TEST_ITERATIONS and wide.planner(test=True)["max_iterations"] == TEST_ITERATIONS


def test_group_test_iterations_replans_only_lgs_groupings(first_run, tmp_path):
    import shutil

    from absprob.planning.absprob_pi import AbsProbPIConfig
    from absprob.planning.grouping import group_sources
    from absprob.tasks.policies import AbstractPolicy
    from absprob.tasks.compiled import Task, compile_task

    out, run = first_run
    for part in ("planning", "cells"):
        shutil.copytree(out / part, tmp_path / "records" / part)
    config = tiny_config(knowledge=dataclasses.replace(tiny_config().knowledge, group_test_iterations=2))
    again = reproduce(config, tmp_path / "run", jobs=1, progress=False, records=tmp_path / "records")
    k = again.knowledge
    assert k.own == run.knowledge.own and k.generalized == run.knowledge.generalized
    stored = [json.loads(p.read_text()) for p in (tmp_path / "records" / "planning" / "grouped").glob("*.json")]
    assert [r["key"].get("test_iterations") for r in stored].count(2) == len(k.grouped) > 0
    assert any(len(g) > 1 for payload in k.grouped.values() for g in payload["groups"])  # a final group planned
    kc = config.knowledge
    for (_method, o, n), payload in k.grouped.items():
        goals = k.orderings[o][:n]
        tasks = [compile_task(Task(kc.map, g, config.learning.gamma)) for g in goals]
        full = AbsProbPIConfig(**kc.planner())
        alone = group_sources(tasks, "auto", full, share=kc.group_share,
                              own_policies=[AbstractPolicy.from_dict(k.own[g]) for g in goals],
                              rank=[kc.sources.index(g) for g in goals],
                              test_config=AbsProbPIConfig(**kc.planner(test=True)))
        assert payload["groups"] == [list(g) for g in alone.groups]
        assert payload["policies"] == [p.to_dict() for p in alone.policies]
    # the cells of the other methods are shared with the first run
    shared = {c for c in again.results if c.method != "LG"}
    assert again.reused >= len(shared) and all(run.results[c].final.tobytes() == again.results[c].final.tobytes()
                                                for c in shared)


def test_libraries_computed_again_keep_their_place_and_entries(first_run, tmp_path):
    """A library record lost is built again from the cross-evaluation: the same entries as the
    first run's (built the same way, from the rows the groupings weigh), in the same order."""
    import shutil

    out, run = first_run
    shutil.copytree(out / "planning", tmp_path / "records" / "planning")
    lost = sorted((tmp_path / "records" / "planning" / "libraries").glob("o0-*.json"))
    assert lost
    before = {p.name: p.read_bytes() for p in lost}
    for p in lost:
        p.unlink()
    again = reproduce(tiny_config(), tmp_path / "run", jobs=1, progress=False, records=tmp_path / "records")
    assert list(again.knowledge.entered.items()) == list(run.knowledge.entered.items())
    assert {p.name: p.read_bytes() for p in (tmp_path / "records" / "planning" / "libraries").glob("o0-*.json")} == before


def test_a_local_ray_cluster_leaves_no_temporary_folder(tmp_path, monkeypatch):
    """Ray's session files (logs, sockets) of a cluster the run starts go to a folder of ours
    where Ray would put them, removed when the run ends (Ray's shared /tmp/ray gets none)."""
    pytest.importorskip("ray", reason="the ray back-end is not installed (pip install 'absprob[ray]')")
    import tempfile

    from absprob.experiments.run.backends import RAY_TEMP_PREFIX

    made = []
    real = tempfile.mkdtemp
    monkeypatch.setattr(tempfile, "mkdtemp", lambda *a, **k: made.append(real(*a, **k)) or made[-1])
    run = reproduce(tiny_config(experiments=("sizes",)), tmp_path / "out", backend="ray", jobs=1, progress=False)
    assert run.computed == 0 and len(made) == 1 and Path(made[0]).name.startswith(RAY_TEMP_PREFIX)
    assert not Path(made[0]).exists()


def test_a_map_that_cannot_be_read_is_refused_before_the_runs_folder_is_made(tmp_path, capsys):
    from absprob.cli import main

    (tmp_path / "secret.env").write_text("AWS_SECRET=abcdefghijklmnop\n", encoding="utf-8")
    (tmp_path / "k.toml").write_text(f'[knowledge]\nmap = "{tmp_path / "secret.env"}"\n', encoding="utf-8")
    assert main(["reproduce", "--config", str(tmp_path / "k.toml"), "--out", str(tmp_path / "run"), "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert "secret.env:1:1: not a navigation map" in err and "abcdef" not in err
    assert not (tmp_path / "run").exists()
