"""absprob plan / library / policy show end to end, and their bad-input errors."""

import json

import pytest

from absprob.cli import main
from absprob.tasks.policies import AbstractPolicy, load_library


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_plan_writes_a_policy_and_prints_the_table(tmp_path, capsys):
    out_file = tmp_path / "g.json"
    status, out, err = run(capsys, "plan", "--goals", "S1,S5", "--max-iterations", "15", "--out", str(out_file))
    assert status == 0, err
    first = out.splitlines()[0]
    assert first.startswith("AbsProb-PI-multiple on 2 source tasks: stopped after 15 iterations (the limit; set it "
                            "with --max-iterations); ")
    assert first.endswith(" % of the sum of W") and "--max-iterations ..." not in first and "of it" not in first
    rows = [line.split() for line in out.splitlines() if line.startswith("fv2006:")]
    assert [r[0] for r in rows] == ["fv2006:S1", "fv2006:S5"]
    for _, generalized, own, star in rows:
        assert 0 < float(generalized) <= float(star) and 0 < float(own) <= float(star)
    policy = AbstractPolicy.load(out_file)
    assert policy.metadata["source_tasks"] == ["fv2006:S1", "fv2006:S5"]
    assert policy.metadata["epsilon"] == 0.05 and policy.metadata["iterations"] == 15


def test_library_prints_entries_and_writes_the_library(tmp_path, capsys):
    out_file = tmp_path / "lib.json"
    status, out, err = run(capsys, "library", "--goals", "S1,S5,S9", "--order", "S9,S1,S5", "--delta", "0",
                           "--max-iterations", "10", "--out", str(out_file))
    assert status == 0, err
    assert "library for delta = 0: 1 of 3 policies" in out
    names = [line.split()[0] for line in out.splitlines() if line.startswith("fv2006:")]
    assert names == ["fv2006:S9", "fv2006:S1", "fv2006:S5"]
    assert len(load_library(out_file)) == 1
    status, out, _ = run(capsys, "library", "--goals", "S1,S5,S9", "--order", "4", "--delta", "1", "--max-iterations", "10")
    assert status == 0 and "of 3 policies" in out


def test_policy_show(tmp_path, capsys):
    policy_file, png = tmp_path / "p.json", tmp_path / "p.png"
    assert run(capsys, "plan", "--goals", "S2", "--max-iterations", "10", "--out", str(policy_file))[0] == 0
    status, out, err = run(capsys, "policy", "show", str(policy_file), "--goal", "S2", "--png", str(png))
    assert status == 0, err
    grid = out.splitlines()[:21]
    assert grid[0] == "#" * 24 and sum(line.count("G") for line in grid) == 1
    assert sum(line.count(a) for line in grid for a in "^>v<") == 285  # every non-goal state acts
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv, message", [
    (["plan", "--goals", "S1,X9"], "unknown goal 'X9' on map fv2006"),
    (["plan", "--goals", ","], "names no goal"),
    (["plan", "--goals", "S1", "--epsilon", "1.0"], "epsilon = 1.0 is out of range"),
    (["plan", "--goals", "S1", "--gamma", "1.5"], "gamma = 1.5 is out of range"),
    (["library", "--goals", "S1", "--delta", "2"], "--delta = 2.0 is out of range"),
    (["library", "--goals", "S1,S2", "--order", "S1,S3", "--delta", "0.5"], "must list exactly the goals"),
    (["plan", "--map", "nowhere.map", "--goals", "S1"], "nowhere.map"),
    (["plan", "--goals", "S1", "--gap-tolerance", "-0.5"], "--gap-tolerance = -0.5 is out of range"),
])
def test_bad_input(capsys, argv, message):
    status, out, err = run(capsys, *argv)
    assert status == 1
    assert message in err and err.startswith(f"absprob {argv[0]}: error:")


def test_malformed_policy_file(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    status, _, err = run(capsys, "policy", "show", str(bad), "--goal", "S1")
    assert status == 1 and "bad.json:1:2: not valid JSON" in err
    bad.write_text(json.dumps({"format": "absprob-policy", "version": 1}))
    status, _, err = run(capsys, "policy", "show", str(bad), "--goal", "S1")
    assert status == 1 and "missing field 'domain_class'" in err


def test_negative_order_seed_is_a_clear_error(capsys):
    status, _, err = run(capsys, "library", "--goals", "S1,S2", "--order", "-1", "--delta", "0.5")
    assert status == 1 and err.startswith("absprob library: error:") and "--order" in err and "-1" in err


@pytest.mark.parametrize("command", [["plan"], ["library", "--delta", "0.5"]])
def test_unwritable_out_is_refused_before_planning(tmp_path, capsys, command):
    for bad in (tmp_path / "no" / "such" / "p.json", tmp_path):  # a missing folder; a folder itself
        status, out, err = run(capsys, *command, "--goals", "S1", "--max-iterations", "2", "--out", str(bad))
        assert status == 1 and err.startswith(f"absprob {command[0]}: error: --out {bad}"), err
        assert out == ""  # refused before any work or printing


def test_policy_show_of_an_existential_policy(tmp_path, capsys):
    from absprob.planning.absprob_pi import AbsProbPIConfig, absprob_pi
    from absprob.tasks.compiled import Task, compile_task

    path = tmp_path / "ex.json"
    task = compile_task(Task("fv2006", "S2"), existential=True)
    absprob_pi(task, AbsProbPIConfig(max_iterations=3)).policy.save(path)
    status, out, err = run(capsys, "policy", "show", str(path), "--goal", "S2")
    assert status == 0, err
    assert "fv2006:S2: W = " in out


def test_plan_with_the_existential_reading(tmp_path, capsys):
    from absprob.tasks.policies import AbstractPolicy

    out = tmp_path / "p.json"
    assert main(["plan", "--goals", "S1,S2", "--existential", "--max-iterations", "5", "--out", str(out)]) == 0
    policy = AbstractPolicy.load(out)
    assert policy.existential
    # the keys are cores: no two variables of an abstract state carry the same predicates
    for key in policy.table:
        patterns = {}
        for a in key:
            for v in a.args:
                patterns.setdefault(v, set()).add(a.predicate)
        shapes = [frozenset(ps) for ps in patterns.values()]
        assert len(shapes) == len(set(shapes)), key


def test_generalized_library_and_coverage_in_policy_show(tmp_path, capsys):
    out_file = tmp_path / "LG.json"
    status, out, err = run(capsys, "library", "--generalized", "--groups", "2", "--goals", "S1,S5,S9",
                           "--max-iterations", "10", "--out", str(out_file))
    assert status == 0, err
    assert "library of generalized policies (2 groups): 2 groups of 3 source tasks" in out
    library = load_library(out_file)
    data = json.loads(out_file.read_text())
    assert len(library) == 2 and data["metadata"]["kind"] == "generalized"
    assert sorted(n for g in data["metadata"]["groups"] for n in g) == ["fv2006:S1", "fv2006:S5", "fv2006:S9"]
    assert all(p.fallback == "nearest" and p.existential_table for p in library)  # the measured default
    policy = tmp_path / "p.json"
    AbstractPolicy.save(library[0], policy)
    status, out, err = run(capsys, "policy", "show", str(policy), "--map", "newdomain", "--goal", "T1", "--mark-unseen")
    assert status == 0, err
    line = out.splitlines()[-1]
    assert "abstract states of newdomain:T1 unseen by the policy (" in line and "fallback: nearest" in line
    assert "?" in out  # unseen cells marked
    status, out, err = run(capsys, "library", "--generalized", "--groups", "0", "--goals", "S1,S5")
    assert status == 1 and "--groups '0' must be an integer >= 1 or 'auto'" in err


def test_generalized_library_tests_merges_on_their_own_budget(tmp_path, capsys):
    from absprob.planning import AbsProbPIConfig, plan_own_policies
    from absprob.planning.grouping import group_sources
    from absprob.tasks.compiled import Task, compile_task

    out_file = tmp_path / "LG.json"
    status, out, err = run(capsys, "library", "--generalized", "--goals", "S1,S2,S5", "--max-iterations", "10",
                           "--test-iterations", "3", "--fallback", "uniform", "--out", str(out_file))
    assert status == 0, err
    tasks = [compile_task(Task("fv2006", g)) for g in ("S1", "S2", "S5")]
    config = AbsProbPIConfig(max_iterations=10)
    expected = group_sources(tasks, "auto", config, own_policies=plan_own_policies(tasks, config=config),
                             test_config=AbsProbPIConfig(max_iterations=3))
    data = json.loads(out_file.read_text())
    assert data["metadata"]["groups"] == [list(g) for g in expected.groups]
    assert [p.to_dict() for p in load_library(out_file)] == [p.to_dict() for p in expected.policies]
    for bad, why in ((["--groups", "2"], "--groups 2 makes none"), (["--test-iterations", "-1"], "--test-iterations = -1")):
        status, out, err = run(capsys, "library", "--generalized", "--goals", "S1,S5", "--test-iterations", "3", *bad)
        assert status == 1 and why in err, err
    status, out, err = run(capsys, "library", "--delta", "0.5", "--goals", "S1,S5", "--test-iterations", "3")
    assert status == 1 and "--test-iterations sets the trial merges of --generalized --groups auto" in err


def test_generalized_library_tests_on_lgs_budget_by_default_and_in_full_with_0(tmp_path, capsys):
    from absprob.planning import AbsProbPIConfig, plan_own_policies
    from absprob.planning.grouping import TEST_ITERATIONS, group_sources
    from absprob.tasks.compiled import Task, compile_task

    tasks = [compile_task(Task("fv2006", g)) for g in ("S1", "S2", "S5")]
    cap = TEST_ITERATIONS + 10  # above LG's budget, so that the budget applies
    config = AbsProbPIConfig(max_iterations=cap)
    own = plan_own_policies(tasks, config=config)
    for option, tests in (([], AbsProbPIConfig(max_iterations=TEST_ITERATIONS)), (["--test-iterations", "0"], None)):
        out_file = tmp_path / "LG.json"
        status, out, err = run(capsys, "library", "--generalized", "--goals", "S1,S2,S5", "--max-iterations", str(cap),
                               *option, "--fallback", "uniform", "--out", str(out_file))
        assert status == 0, err
        expected = group_sources(tasks, "auto", config, own_policies=own, test_config=tests)
        assert [p.to_dict() for p in load_library(out_file)] == [p.to_dict() for p in expected.policies]


def test_plan_with_the_papers_fallback_writes_a_file_without_fallback_fields(tmp_path, capsys):
    from pathlib import Path

    out_file = tmp_path / "g.json"
    status, _, err = run(capsys, "plan", "--goals", "S1,S2", "--max-iterations", "5", "--fallback", "uniform",
                         "--out", str(out_file))
    assert status == 0, err
    before = json.loads((Path(__file__).parents[1] / "data" / "policy_without_fallback_fields.json").read_text())
    now = json.loads(out_file.read_text())  # see tests/tasks/test_fallback.py for how the data file was made
    # the same fields and probabilities, no fallback field; the metadata may only have grown
    # (the data file has no planner step rule or gap)
    assert {k: v for k, v in now.items() if k != "metadata"} == {k: v for k, v in before.items() if k != "metadata"}
    assert {k: now["metadata"][k] for k in before["metadata"]} == before["metadata"]


def test_parser_defaults_agree_with_the_planner_config():
    # plan.py writes them out so that the parser imports no SciPy
    from absprob.commands import plan
    from absprob.planning.absprob_pi import STEPS, AbsProbPIConfig

    assert plan.STEPS == STEPS
    assert plan.PLANNER_DEFAULTS == {k: getattr(AbsProbPIConfig(), k) for k in plan.PLANNER_DEFAULTS}
    from absprob.planning.absprob_pi import LINE_SEARCH_GAP_TOLERANCE

    assert plan.LINE_SEARCH_GAP_TOLERANCE == LINE_SEARCH_GAP_TOLERANCE
    from absprob.planning.grouping import TEST_ITERATIONS

    assert plan.LG_TEST_ITERATIONS == TEST_ITERATIONS


def test_the_plan_summary_says_why_the_planner_stopped():
    from absprob.commands.plan import why_stopped
    from absprob.planning.absprob_pi import AbsProbPIConfig, absprob_pi_multiple
    from absprob.tasks.compiled import Task, compile_task

    tasks = [compile_task(Task("fv2006", g)) for g in ("S1", "S2")]
    expected = {
        AbsProbPIConfig(max_iterations=3): ("iterations", "stopped after 3 iterations (the limit; set it with "
                                                          "--max-iterations)"),
        AbsProbPIConfig(gap_tolerance=0.5): ("gap", "converged after 2 iterations: the Frank-Wolfe gap fell below 50 % "
                                                    "of the sum of W (--gap-tolerance 0.5)"),
        AbsProbPIConfig(tolerance=1.0, patience=2): ("patience", "converged after 2 iterations: the sum of W rose by "
                                                                 "no more than 1 in 2 iterations"),
    }
    for config, (stop, text) in expected.items():
        result = absprob_pi_multiple(tasks, config)
        assert (result.stop, why_stopped(result, config)) == (stop, text)
        assert result.converged == (stop != "iterations")
    line_search = AbsProbPIConfig(step="line-search", max_iterations=100)
    result = absprob_pi_multiple(tasks, line_search)
    assert result.stop == "gap" and why_stopped(result, line_search).endswith(
        "fell below 0.0001 % of the sum of W (--gap-tolerance 1e-06)")


def test_help_and_map_check_import_no_numpy_scipy_or_numba():
    """Start-up: ``--help`` and ``map check`` of a small map import none of them (a small grid
    is checked in pure Python; large ones with numpy and scipy.ndimage, docs/decisions.md),
    and ``map show`` prints its first line before it imports numpy."""
    import subprocess
    import sys

    code = ("import sys; from absprob.cli import main\n"
            "try: main(['--help'])\nexcept SystemExit: pass\n"
            "print('after help:', sorted(m for m in ('numpy', 'scipy', 'numba') if m in sys.modules))\n"
            "main(['map', 'check', sys.argv[1]])\n"
            "print('after check:', sorted(m for m in ('numpy', 'scipy', 'numba') if m in sys.modules))\n"
            "out, seen = sys.stdout, []\n"
            "class First:\n"
            "    def write(self, text):\n"
            "        seen.append('numpy' in sys.modules)\n"
            "        return out.write(text)\n"
            "    def flush(self):\n"
            "        out.flush()\n"
            "sys.stdout = First()\n"
            "main(['map', 'show', 'fv2006'])\n"
            "sys.stdout = out\n"
            "print('show: numpy before the first line:', seen[0], 'later:', seen[-1])")
    from absprob.domains.navigation import shipped_maps

    out = subprocess.run([sys.executable, "-c", code, str(shipped_maps()["fv2006"])], capture_output=True, text=True,
                         check=True).stdout.strip().splitlines()
    assert "after help: []" in out and "after check: []" in out
    assert out[-1] == "show: numpy before the first line: False later: True"


@pytest.fixture(scope="module")
def library_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("lib") / "lib.json"
    assert main(["library", "--goals", "S1,S5,S9", "--delta", "1", "--max-iterations", "10", "--out", str(path)]) == 0
    return path


def test_library_show_lists_members_with_sources_and_W(library_file, capsys):
    capsys.readouterr()
    status, out, _ = run(capsys, "library", "show", str(library_file))
    members = load_library(library_file)
    assert status == 0 and f"{len(members)} member" in out and "delta 1.0, map fv2006, order S1,S5,S9" in out
    for k, p in enumerate(members):
        assert f"{k:>6}  {p.metadata['source_tasks'][0]:<24} {p.metadata['objective']:>24.6f}" in out


def test_policy_show_takes_a_library_member(library_file, capsys):
    status, _, err = run(capsys, "policy", "show", str(library_file), "--goal", "T1")
    assert status == 1 and "is a library of" in err and "choose one with --member K" in err
    status, out, _ = run(capsys, "policy", "show", str(library_file), "--goal", "T1", "--member", "1")
    assert status == 0 and "fv2006:T1: W = " in out
    status, _, err = run(capsys, "policy", "show", str(library_file), "--goal", "T1", "--member", "9")
    assert status == 1 and "--member 9 is out of range" in err


def test_library_needs_delta_or_show(capsys):
    status, _, err = run(capsys, "library", "--goals", "S1")
    assert status == 1 and "--delta is needed to build a library" in err
    status, _, err = run(capsys, "library", "list", "x.json")
    assert status == 1 and "give 'show FILE'" in err


def test_plan_counts_in_the_singular(capsys):
    status, out, _ = run(capsys, "plan", "--goals", "S1", "--max-iterations", "1")
    assert status == 0 and "on 1 source task: stopped after 1 iteration (the limit" in out


def test_plan_stops_on_the_gap_tolerance_given(tmp_path, capsys):
    out = tmp_path / "g.json"
    assert main(["plan", "--goals", "S1,S2", "--step", "line-search", "--gap-tolerance", "0.01", "--out", str(out)]) == 0
    meta = json.loads(out.read_text())["metadata"]
    assert meta["step"] == "line-search" and meta["iterations"] < 200 and meta["gap"] <= 0.01 * meta["objective"]
