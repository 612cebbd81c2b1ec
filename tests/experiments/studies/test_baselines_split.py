"""The baselines' families and halves: the family read from a method's kind whatever its
suffix, the orderings' halves, and the choice on the choosing half."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.errors import ResultsError
from absprob.experiments import methods
from absprob.experiments.studies.baselines_split import choose, families, halves, mean

DELTAS = [0.0, 0.25, 0.5]


def test_families_come_from_the_kinds_whatever_the_suffix(monkeypatch):
    """A suffix the library does not ship yet (-softmax, a tuned schedule) joins its base's
    family without a change here: the family is the kind's, not the name's."""
    monkeypatch.setattr(methods, "SUFFIX_SELECTORS", (*methods.SUFFIX_SELECTORS, "softmax"))
    names = ["generalized", "generalized-softmax", "generalized-ucb", "L0", "L25-softmax", "L50-thompson",
             "L25-oracle", "L0-oracle", "count_bonus", "no_transfer", "optimistic", "LG"]
    assert families(names, DELTAS, 20) == {
        "generalized": ["generalized", "generalized-softmax", "generalized-ucb"],
        "library": ["L0", "L25-softmax", "L50-thompson"],
        "oracle": ["L25-oracle", "L0-oracle"],
        "exploration": ["count_bonus", "optimistic"],
        "no_transfer": ["no_transfer"],
        "grouped": ["LG"],  # a kind of no named family is a family of its own
    }
    assert methods.parse_method("L25-softmax", DELTAS, 20).paper is False  # a suffix is never the paper's setting


def test_the_halves_are_the_even_and_the_odd_ordering_indices():
    orderings = {"T1": [[1.0, 2.0], [3.0], [4.0, 5.0], [6.0]], "T2": [[7.0], [8.0], [9.0], [10.0, 11.0]]}
    choosing, judging = halves(orderings, knowledge=True)
    assert {t: [a.tolist() for a in v] for t, v in choosing.items()} == {"T1": [[1, 2], [4, 5]], "T2": [[7], [9]]}
    assert {t: [a.tolist() for a in v] for t, v in judging.items()} == {"T1": [[3], [6]], "T2": [[8], [10, 11]]}
    # without knowledge the ordering index only spread the executions into blocks: one sample per half
    choosing, judging = halves(orderings, knowledge=False)
    assert {t: [a.tolist() for a in v] for t, v in judging.items()} == {"T1": [[3, 6]], "T2": [[8, 10, 11]]}
    assert mean(choosing) == pytest.approx((3.0 + 8.0) / 2)
    with pytest.raises(ResultsError, match="odd ordering index"):
        halves({"T1": [[1.0]]}, knowledge=True, method="L25")


def test_a_tie_goes_to_the_first_variant():
    same = {"T1": [np.array([0.5])]}
    assert choose({"a": same, "b": same}, ["b", "a"])[0] == "b"
