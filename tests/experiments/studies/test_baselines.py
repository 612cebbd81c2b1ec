"""The baselines document: verdicts of "What explains the generalized policy's lead" on data
whose answers are known, the tuning's choice, and the committed document against its data."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from absprob.experiments.studies import baselines
from absprob.experiments.studies import tuning
from absprob.experiments.stats.inference import hierarchical_mean

from ..conftest import tiny_config

DOCS = Path(__file__).resolve().parents[3] / "docs" / "baselines"
FINAL = {"generalized": 0.5, "L25": 0.3, "L50": 0.2, "L25-ucb": 0.5, "L25-oracle": 0.4, "count_bonus": 0.2,
         "no_transfer": 0.25}


def synthetic() -> dict:
    """Two targets, two orderings of three executions; every reading constant per method, so
    every interval is the value itself and every verdict is known."""
    values = {m: {r: {t: [[v] * 3, [v] * 3] for t in ("T1", "T2")} for r in baselines.READINGS}
              for m, v in FINAL.items()}
    return {"fig10": {"map": "fv2006", "n": 20, "episodes": 2000, "deltas": [0.25, 0.5], "sources": 20,
                      "targets": ["T1", "T2"], "methods": list(FINAL), "values": values}}


def test_each_explanation_gets_the_verdict_its_numbers_call_for():
    text, numbers = baselines.render(synthetic(), "", "cmd")
    found = numbers["fig10"]["explanation"]
    assert found["best_library"] == "L25" and found["lead"]["estimate"] == pytest.approx(0.2)
    explained = found["explanations"]
    # L25-ucb equals the generalized policy: residual 0, its interval reaches 0
    assert explained["a better selector (UCB1, Thompson)"]["verdict"] == "closes the lead"
    # the oracle: 0.1 behind the generalized policy, 0.1 above L25: half the lead
    oracle = explained["the oracle library"]
    assert oracle["verdict"] == "narrows the lead" and oracle["share"] == pytest.approx(0.5)
    # the best exploration baseline (no_transfer 0.25) is below L25
    assert explained["exploration without transfer"] == {**explained["exploration without transfer"],
                                                         "best": "no_transfer", "verdict": "does not explain it"}
    assert "**closes the lead**" in text and "| L25-oracle | 0.400 [0.400, 0.400]" in text


def test_the_tuning_chooses_the_best_score_on_the_sources_only(monkeypatch):
    config = tiny_config(learning=tiny_config().learning.replace(episodes=30))
    monkeypatch.setattr(tuning, "EXECUTIONS", 3)
    result = tuning.tune(config, "optimistic")
    assert result.grid == tuning.GRIDS["optimistic"] and len(result.scores) == tuning.GRID_SIZE
    assert result.chosen == result.grid[int(np.argmax(result.scores))]
    # one score again by hand: the mean over the sources of each one's mean c_K
    from absprob.experiments.run.cells import derived_seed
    from absprob.experiments.run.runner import compiled
    from absprob.experiments.stats.statistics import cumulative_average
    from absprob.learning import run_learning

    learning = config.learning.replace(q_init=0.5)
    finals = [cumulative_average(run_learning(compiled("fv2006", s, 0.95, False), None, learning, 3,
                                              derived_seed(config.seed, f"tuning/optimistic/0.5/{s}")).gains,
                                 axis=1)[:, -1].mean() for s in config.knowledge.sources]
    assert result.scores[1] == pytest.approx(np.mean(finals), abs=1e-15)


@pytest.mark.skipif(not (DOCS / "data.json").is_file(), reason="docs/baselines has no data yet")
def test_the_committed_document_holds_the_numbers_of_its_data():
    data = baselines.load_data(DOCS / "data.json")
    numbers = json.loads((DOCS / "numbers.json").read_text(encoding="utf-8"))
    text = (DOCS / "BASELINES.md").read_text(encoding="utf-8")
    exp = data["fig10"]
    for method in ("generalized", "L25", "no_transfer"):  # recomputed from the data, as rendered
        e = hierarchical_mean(baselines.nested(exp, method, "final"), baselines.RESAMPLING)
        assert numbers["fig10"]["methods"][method]["final"]["estimate"] == pytest.approx(e.estimate, abs=1e-12)
        assert numbers["fig10"]["methods"][method]["final"]["low"] == pytest.approx(e.low, abs=1e-12)
        assert f"| {method} | " in text and f"{e.estimate:.3f} [{e.low:.3f}, {e.high:.3f}]" in text
    lead = numbers["fig10"]["explanation"]["lead"]
    assert f"{lead['estimate']:+.4f} [{lead['low']:+.4f}, {lead['high']:+.4f}]" in text
    for found in (numbers[k]["explanation"] for k in numbers):
        for entry in found["explanations"].values():
            assert f"**{entry['verdict']}**" in text
    assert re.search(r"hierarchical-bootstrap percentile interval \(2000 resamples", text)
