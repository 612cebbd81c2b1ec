"""Claims as records: the summary.json form, the older rows, and refusal of a broken entry."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from absprob.errors import ResultsError
from absprob.experiments.claims.record import GAIN, SUCCESS, Claim, read_claims

COMMITTED = Path(__file__).resolve().parents[3] / "docs" / "reproduction" / "summary.json"


def test_a_claim_round_trips_through_its_dict_with_nan_as_null():
    claim = Claim("Fig. 10: A beats B", "Fig. 10", SUCCESS, "A +0.1", "holds", "a rule", "margin", 0.1,
                  estimate=0.1, low=0.05, high=0.15, p=0.01, positive=3, targets=4)
    data = json.loads(json.dumps({"claims": [claim.to_dict()]}))
    assert data["claims"][0]["fixed_low"] is None
    back = read_claims(data)[0]
    assert back.text == claim.text and back.reading == SUCCESS and back.positive == 3 and math.isnan(back.margin)
    assert back.key == "Fig. 10: A beats B [success rate]"


def test_older_rows_read_as_the_gain_reading():
    old = {"claims": [["Fig. 11: L100 declines for large n", "max 0.3", "unclear", "drop", None],
                      ["library sizes after 20 tasks are 1, 5, 11, 20", "|L0| = 1", "holds", "size", 0.0]]}
    first, second = read_claims(old)
    assert (first.figure, first.reading, first.verdict, first.key) == ("Fig. 11", GAIN, "unclear", first.text)
    assert math.isnan(first.value) and second.figure == "sizes" and second.value == 0.0


def test_the_committed_summary_loads_with_both_readings_of_every_claim():
    claims = read_claims(json.loads(COMMITTED.read_text(encoding="utf-8")))
    texts = {c.text for c in claims}
    assert len(texts) >= 10
    assert {(c.text, c.reading) for c in claims} == {(t, r) for t in texts for r in (GAIN, SUCCESS)}


@pytest.mark.parametrize("entry", [["too", "short"], ["C", "m", "maybe", "d", 1.0], {"text": "C"}])
def test_a_broken_entry_names_its_index(entry):
    with pytest.raises(ResultsError, match=r"claims\[0\] is not a claim"):
        read_claims({"claims": [entry]})
