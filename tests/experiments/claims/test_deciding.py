"""The claims' per-target deciding quantities: their mean over targets and orderings is the
deciding quantity the report computes its own way (summary.json), claim by claim."""

from __future__ import annotations

import json

import numpy as np
import pytest

from absprob.experiments.claims.record import read_claims
from absprob.experiments.claims.deciding import decisive, deciding_values
from absprob.experiments.report.document import write_report
from absprob.experiments.run.runner import reproduce

from ..conftest import tiny_config


def test_per_target_values_average_to_the_reports_deciding_quantity(tmp_path):
    config = tiny_config(experiments=("10", "12"))
    run = reproduce(config, tmp_path, jobs=1, progress=False)
    write_report(run, tmp_path)
    claims = {c.key: c.value for c in read_claims(json.loads((tmp_path / "summary.json").read_text()))}
    values = deciding_values(run)
    gain = {
        "Fig. 10: every transfer method beats no transfer early (c_10)",
        "Fig. 10: every transfer method beats no transfer on average (c_40)",
        "Fig. 10: the generalized policy is best on average (c_40)",
        "Fig. 10: L0 is the weakest transfer method (c_10)",
        "Fig. 10: L0 is the weakest transfer method (c_40)",
        "Fig. 12: every transfer method beats no transfer early (c_10)",
        "Fig. 12: every transfer method beats no transfer on average (c_40)",
        "Fig. 12: the generalized policy is best on average (c_40)",
    }  # Fig. 12 here lacks L50 and L100
    assert set(values) == gain | {f"{claim} [success rate]" for claim in gain}
    for claim, entry in values.items():
        for pair in entry["pairs"]:
            per_target = pair["per_target"]
            assert sorted(per_target) == list(config.fig10.targets if claim.startswith("Fig. 10") else config.fig12.targets)
            assert all(len(v) == config.knowledge.orderings for v in per_target.values())
        mean = np.mean([np.mean(v) for v in decisive(entry)["per_target"].values()])
        assert mean == pytest.approx(claims[claim], abs=1e-12), claim
        means = [np.mean([np.mean(v) for v in p["per_target"].values()]) for p in entry["pairs"]]
        assert min(means) == pytest.approx(claims[claim], abs=1e-12), claim  # no pair below the decisive one
    gen = values["Fig. 10: the generalized policy is best on average (c_40)"]
    assert {p["method"] for p in gen["pairs"]} == {"generalized"}
    # every other paper method is a comparator, none chosen (LG is ours, not among the paper's claims)
    assert [p["comparator"] for p in gen["pairs"]] == ["L0", "L25", "L50", "L100", "no_transfer"]
