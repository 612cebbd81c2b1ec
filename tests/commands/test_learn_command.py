"""``absprob learn`` end to end through absprob.cli.main."""

from __future__ import annotations

import json

import numpy as np
import pytest

from absprob.cli import main
from absprob.domains import domain_class
from absprob.tasks.policies import AbstractPolicy, save_library
from absprob.tasks.compiled import Task, compile_task

SMALL = ["--map", "fv2006", "--goal", "S1", "--episodes", "120", "--executions", "3", "--seed", "4"]


@pytest.fixture(scope="module")
def policy_file(tmp_path_factory):
    from absprob.planning.absprob_pi import absprob_pi

    path = tmp_path_factory.mktemp("pol") / "s1.json"
    absprob_pi(compile_task(Task("fv2006", "S1"))).policy.save(path)
    return path


def test_text_report_png_and_npz(tmp_path, capsys):
    png, npz = tmp_path / "curve.png", tmp_path / "run.npz"
    assert main(["learn", *SMALL, "--png", str(png), "--save", str(npz)]) == 0
    out = capsys.readouterr().out
    assert "no transfer (Q-learning); 3 executions x 120 episodes, seed 4" in out
    for k in (1, 10, 100, 120):
        assert f"k = {k:>6}:" in out
    assert "W* = 0.3581" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = np.load(npz)
    assert data["gains"].shape == (3, 120) and data["chosen"].shape == (3, 120)
    np.testing.assert_allclose(data["cumulative_average"][:, -1], data["gains"].mean(axis=1))
    assert json.loads(str(data["config"]))["episodes"] == 120


def test_json_only_and_reproducible(policy_file, capsys):
    assert main(["learn", *SMALL, "--policy", str(policy_file), "--json", "--threads", "1"]) == 0
    first = json.loads(capsys.readouterr().out)
    assert set(first) == {"c10", "c100", "c_last", "W", "W_star", "coverage"}
    for key in ("c10", "c100", "c_last"):
        assert set(first[key]) == {"mean", "lo", "hi"}
        assert first[key]["lo"] <= first[key]["mean"] <= first[key]["hi"]
    assert 0 < first["W"] <= first["W_star"] + 1e-9
    assert first["W_star"] == pytest.approx(0.35807005583180423)
    assert main(["learn", *SMALL, "--policy", str(policy_file), "--json", "--threads", "2"]) == 0
    assert json.loads(capsys.readouterr().out) == first


def test_library_and_single_execution_json(policy_file, tmp_path, capsys):
    library = tmp_path / "lib.json"
    pol = AbstractPolicy.load(policy_file)
    save_library([pol, pol], library)
    args = ["learn", "--goal", "T1", "--episodes", "5", "--executions", "1", "--library", str(library), "--json"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["c10"] is None and out["c100"] is None
    assert out["c_last"]["lo"] is None  # one execution: no interval
    assert main(args[:-1]) == 0
    assert "PRQ-learning with library" in capsys.readouterr().out


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--mu", "2"], "mu = 2.0 is out of range"),
        (["--gamma", "1"], "gamma = 1.0 is out of range"),
        (["--executions", "0"], "executions = 0"),
        (["--episodes", "0"], "episodes = 0"),
        (["--goal", "T99"], "unknown goal 'T99' on map fv2006"),
        (["--save", "/no/such/folder/x.npz"], "--save /no/such/folder/x.npz: folder /no/such/folder does not exist"),
        (["--policy", "/no/such/policy.json"], "cannot read policy file"),
    ],
)
def test_bad_input_is_a_clear_error(extra, message, capsys):
    assert main(["learn", *SMALL, *extra]) == 1
    err = capsys.readouterr().err
    assert err.startswith("absprob learn: error: ")
    assert message in err
    assert "Traceback" not in err


def test_policy_of_another_domain_class_is_refused(tmp_path, capsys):
    path = tmp_path / "terrain.json"
    AbstractPolicy(domain_class("terrain"), {}).save(path)
    assert main(["learn", *SMALL, "--policy", str(path)]) == 1
    err = capsys.readouterr().err
    assert "policy 0 is of domain class 'terrain', but task fv2006:S1 is of domain class 'navigation'" in err


def test_save_and_png_names_get_the_suffix_that_is_written(tmp_path, capsys) -> None:
    from absprob.cli import main

    assert main(["learn", "--goal", "T1", "--episodes", "5", "--executions", "2",
                 "--save", str(tmp_path / "run"), "--png", str(tmp_path / "curve")]) == 0
    out = capsys.readouterr().out
    assert f"arrays written to {tmp_path / 'run.npz'}" in out and (tmp_path / "run.npz").is_file()
    assert f"learning curve written to {tmp_path / 'curve.png'}" in out and (tmp_path / "curve.png").is_file()
    assert main(["learn", "--goal", "T1", "--episodes", "5", "--save", str(tmp_path)]) == 1
    assert "is a folder" in capsys.readouterr().err


def test_learn_names_the_default_map_both_scales_and_singular_counts(capsys):
    assert main(["learn", "--goal", "S1", "--episodes", "10", "--executions", "1"]) == 0
    out = capsys.readouterr().out
    assert "map fv2006 (the default map; choose another with --map), goal S1" in out
    assert "1 execution x 10 episodes" in out
    assert "best expected gain W*/γ = 0.3769" in out and "W* = 0.3581" in out  # W* / 0.95
    assert main(["learn", *SMALL]) == 0
    assert "the default map" not in capsys.readouterr().out


def test_learn_intervals_stay_inside_the_range_of_a_gain(capsys):
    # no transfer, few executions: early c_k are near 0, where a t interval would go below 0
    assert main(["learn", "--goal", "S1", "--episodes", "10", "--executions", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("c10", "c_last"):
        assert 0.0 <= out[key]["lo"] <= out[key]["mean"] <= out[key]["hi"] <= 1.0


def test_learning_switches_on_the_command_line(tmp_path, capsys):
    npz = tmp_path / "run.npz"
    assert main(["learn", *SMALL, "--json"]) == 0
    default = json.loads(capsys.readouterr().out)
    assert main(["learn", *SMALL, "--ties", "first", "--reuse-score", "average", "--q-init", "0.1",
                 "--save", str(npz), "--json"]) == 0
    switched = json.loads(capsys.readouterr().out)
    assert switched != default
    config = json.loads(str(np.load(npz)["config"]))
    assert (config["ties"], config["reuse_score"], config["q_init"]) == ("first", "average", 0.1)
    with pytest.raises(SystemExit):
        main(["learn", *SMALL, "--ties", "last"])
    assert "argument --ties: invalid choice: 'last'" in capsys.readouterr().err


def test_coverage_line_and_fallback_override(policy_file, capsys):
    # a policy planned on fv2006:S1 alone meets unseen abstract states on newdomain
    argv = ["learn", "--map", "newdomain", "--goal", "T1", "--episodes", "20", "--executions", "2",
            "--policy", str(policy_file)]
    assert main(argv) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if "unseen by the policy" in x)
    assert "abstract states of newdomain:T1 unseen by the policy (" in line
    assert line.endswith("fallback: uniform")
    assert main([*argv, "--fallback", "nearest", "--json"]) == 0
    (cov,) = json.loads(capsys.readouterr().out)["coverage"]
    assert cov["fallback"] == "nearest" and cov["task"] == "newdomain:T1" and 0 < cov["unseen"] <= cov["abstract_states"]
    assert 0 < cov["backed_off"] <= cov["unseen"] and 0 < cov["unseen_visits"] < 1


@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_learn_prints_no_scipy_warning_when_every_execution_ends_alike(capsys):
    # one step per episode: no execution reaches the goal, every greedy policy is the same and
    # so is its W; the t interval over those equal samples made SciPy warn on standard error
    assert main(["learn", "--goal", "T1", "--executions", "3", "--episodes", "2", "--horizon", "1"]) == 0
    out, err = capsys.readouterr()
    assert "Warning" not in err and "Warning" not in out
    line = next(line for line in out.splitlines() if line.startswith("final greedy policy"))
    W = line.split("gain): W = ")[1].split()[0]
    assert f"[{W}, {W}]" in line


def test_selector_ucb_with_a_library(policy_file, tmp_path, capsys):
    library, npz = tmp_path / "L.json", tmp_path / "run.npz"
    pol = AbstractPolicy.load(policy_file)
    save_library([pol, pol], library)
    args = ["learn", "--goal", "T1", "--library", str(library), "--selector", "ucb", "--executions", "10",
            "--episodes", "30", "--threads", "1"]
    assert main([*args, "--save", str(npz)]) == 0
    out = capsys.readouterr().out
    assert "PRQ-learning with library" in out and "(2 policies)" in out and "k =     30:" in out
    data = np.load(npz)
    assert json.loads(str(data["config"]))["selector"] == "ucb"
    assert (data["chosen"][:, :3] == [0, 1, 2]).all()  # UCB1 tries each option once, in order
    assert (data["U"].sum(axis=1) == 30).all()
    with pytest.raises(SystemExit) as e:
        main([*args, "--selector", "greedy"])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err == "absprob learn: error: argument --selector: invalid choice: 'greedy' (choose from 'softmax', 'ucb', 'thompson')"


def test_count_bonus_option(tmp_path, capsys):
    npz = tmp_path / "run.npz"
    args = ["learn", "--goal", "T1", "--executions", "2", "--episodes", "20", "--threads", "1"]
    assert main([*args, "--count-bonus", "0.01", "--save", str(npz)]) == 0
    assert json.loads(str(np.load(npz)["config"]))["count_bonus"] == 0.01
    capsys.readouterr()
    assert main([*args, "--count-bonus", "-1"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["absprob learn: error: count_bonus = -1.0 is out of range: it must lie in [0.0, 1000000.0]"]
