"""The causal sentences of why.md and the README claim only what the committed studies measure:
effects with their intervals, never a switch "sufficient" or "necessary" for a verdict flip (the
words the studies used before they measured effects), and no switch named the cause."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def _text(path: Path) -> str:
    return " ".join(path.read_text(encoding="utf-8").split())


@pytest.mark.parametrize("path", [ROOT / "docs" / "reproduction" / "why.md", ROOT / "README.md",
                                  ROOT / "docs" / "sensitivity" / "SENSITIVITY.md",
                                  ROOT / "docs" / "sensitivity" / "factorial" / "SENSITIVITY.md"])
def test_no_verdict_flip_is_read_as_a_cause(path):
    text = _text(path)
    assert not re.search(r"\b(sufficient|necessary)\b", text, re.IGNORECASE), path.name
    for phrase in ("single choice explains", "That is why", "finds the cause", "is the cause of"):
        assert phrase not in text, (path.name, phrase)


def test_why_states_the_effects_rule_before_it_reads_them():
    text = _text(ROOT / "docs" / "reproduction" / "why.md")
    rule = text.index("Holm's adjustment over each claim's table of effects")
    assert rule < text.index("**1.") and "only when a TOST puts the effect inside the declared margin" in text
