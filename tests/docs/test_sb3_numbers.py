"""docs/minigrid.md's section on Stable-Baselines3 against the data examples/sb3_minigrid.py wrote
(docs/minigrid/sb3-curves.json): its tables are the example's tables of the data, the summaries
are the runs' curves summarised again, no layout seed is held out of the development range, and
every number of the section's prose is the data's (tests/docs/prose.py)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from .prose import CONST, problems

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "minigrid.md").read_text(encoding="utf-8")
SECTION = DOC[DOC.index("### Stable-Baselines3 with the abstract policy"):DOC.index("## The fallbacks on imported layouts")]
DATA = json.loads((ROOT / "docs" / "minigrid" / "sb3-curves.json").read_text(encoding="utf-8"))
sys.path.insert(0, str(ROOT / "examples"))
import sb3_minigrid  # noqa: E402


def test_the_tables_are_the_examples_tables_of_the_data():
    assert sb3_minigrid.table(DATA) in SECTION


def test_the_summaries_are_the_runs_summarised_again():
    config = sb3_minigrid.Config(**{**DATA["settings"], "envs": tuple(DATA["settings"]["envs"]),
                                    "seeds": tuple(DATA["settings"]["seeds"]),
                                    "train_layouts": tuple(DATA["settings"]["train_layouts"]),
                                    "eval_layouts": tuple(DATA["settings"]["eval_layouts"])})
    again = json.loads(json.dumps(sb3_minigrid.aggregate(DATA["runs"], config)))
    for key in ("curves", "summary", "differences"):
        assert again[key] == DATA[key]
    assert len(DATA["runs"]) == len(config.envs) * len(sb3_minigrid.METHODS) * len(config.seeds)


def test_the_committed_run_is_the_declared_one():
    s = DATA["settings"]
    assert DATA["command"] == "PYTHONPATH=src python examples/sb3_minigrid.py"  # the defaults, not a quick look
    assert max(s["train_layouts"] + s["eval_layouts"]) < sb3_minigrid.HELD_OUT
    assert not set(s["train_layouts"]) & set(s["eval_layouts"])
    assert DATA["versions"]["code changed since the commit"] is False
    assert DATA["seconds"] < 600  # the bound: under 10 minutes on 2 cores


def _row(rows, **keys):
    (row,) = [r for r in rows if all(r[k] == v for k, v in keys.items())]
    return row


def _interval(x):
    return [x["mean"], x["low"], x["high"]]


def test_the_prose_quotes_the_data():
    fr, mr = "MiniGrid-FourRooms-v0", "MiniGrid-MultiRoom-N2-S4-v0"
    mask = {env: _row(DATA["differences"], env=env, without="MaskablePPO") for env in (fr, mr)}
    dqn = {env: _row(DATA["differences"], env=env, without="DQN") for env in (fr, mr)}
    s = DATA["settings"]
    text = SECTION[SECTION.index("The extra `absprob[sb3]`"):]
    text = text[:text.index("<!-- docs-test")] + text[text.index("The example puts"):]
    text = text[:text.index("![")] + text[text.index("Success rates on the held-out"):]
    quotes = [
        ("tested with 2.9.2 and torch 2.13.0", [CONST(2.9), CONST(2.13)]),
        ("fv2006's 20 sources", [CONST(20)]),
        ("the paper's Fig. 6", []),
        ("ψ0 = 1, v = 0.95", [CONST(s["psi0"]), CONST(s["v"])]),
        ("ψ = ψ0 at", []),
        ("from seeds 0-79", [s["train_layouts"][0], s["train_layouts"][-1]]),
        ("layout 80-99, every 2,000 of 12,000", [s["eval_layouts"][0], s["eval_layouts"][-1], s["eval_every"],
                                                 s["steps"]]),
        ("5 seeds", [len(s["seeds"])]),
                ("DQN SB3's defaults scaled to 12,000 steps", [s["steps"]]),
        ("Student's t 95 %", [CONST(95)]),
        ("excludes 0", [CONST(0)]),
        ("clipped to [0, 1]", [CONST(0), CONST(1)]),
        ("before any update (+0.47 [+0.36, +0.58])", _interval(mask[fr]["start"])),
        ("(+0.45 [+0.37, +0.53])", _interval(mask[fr]["end"])),
        ("(0.60, mean over", [float(np.mean(DATA["policy_alone"][fr]))]),
        ("in 12,000 steps PPO", [s["steps"]]),
        ("includes 0 at", [CONST(0)]),
        ("(+0.04 [-0.07, +0.15])", _interval(mask[mr]["end"])),
        ("(+0.41 on FourRooms, +0.16 on MultiRoom-N2-S4", [dqn[fr]["training_mean"]["mean"],
                                                          dqn[mr]["training_mean"]["mean"]]),
        ("(+0.03 [-0.11, +0.17] at the end)", _interval(dqn[fr]["end"])),
        ("(−0.56 [−0.69, −0.43] at the end", _interval(dqn[mr]["end"])),
        (f"The run took {DATA['seconds']:.0f} s on 2 cores", [DATA["seconds"], CONST(2)]),
        (f"was {DATA['load_average_before'][0]:.2f})", [DATA["load_average_before"][0]]),
    ]
    assert problems(text, quotes) == []


def test_the_first_half_of_the_run_is_as_the_prose_says():
    """"after rising with DQN's in the first half of the run": on MultiRoom-N2-S4 π-guided DQN's
    mean success is within the interval of DQN's or above it at every evaluation up to half of
    the steps, and below DQN's interval at the end."""
    mr = "MiniGrid-MultiRoom-N2-S4-v0"
    plain, guided = (_row(DATA["curves"], env=mr, method=m) for m in ("DQN", "DQN π-guided"))
    half = [i for i, step in enumerate(plain["steps"]) if step <= DATA["settings"]["steps"] // 2]
    assert all(guided["points"][i]["mean"] >= plain["points"][i]["low"] for i in half)
    assert guided["points"][-1]["mean"] < plain["points"][-1]["low"]
