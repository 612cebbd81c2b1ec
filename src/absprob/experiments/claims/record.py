"""A claim of the report as a record: what the paper says, what was measured, the verdict, the
rule that decided it (in words) and the one number the verdict turns on.

``value`` (named by ``decider``) is that number, e.g. the smallest margin of the transfer
methods over no transfer, so that a sensitivity study can say by how much a switch moved a
verdict. The interval fields carry the headline comparison of the claim when it has one: the
paired per-target difference with its interval and p, how many targets are positive, and the
fixed-effect interval beside it.

``summary.json`` keeps the claims as :meth:`Claim.to_dict` objects; :func:`read_claims` also
reads the older rows ``[claim, measured, verdict, decider, value]``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Sequence

from ...errors import ResultsError
from .verdicts import NOT_TESTED, VERDICTS

GAIN = "discounted gain"
SUCCESS = "success rate"
READINGS = (GAIN, SUCCESS)
"""The two readings of the paper's "rewards": every claim is judged on both."""

NAN = float("nan")


@dataclass(frozen=True)
class Claim:
    """One claim of the paper judged on one reading."""

    text: str
    """The claim, as the report's table names it."""
    figure: str
    """The experiment it belongs to: Fig. 10, Fig. 11, Fig. 12 or sizes."""
    reading: str
    """What is compared: the discounted gain (c_k) or the success rate."""
    measured: str
    """The measured numbers, in words."""
    verdict: str
    """holds, does not hold, unclear or not tested at this scale."""
    rule: str
    """In words, the rule that decided the verdict."""
    decider: str
    """What ``value`` is."""
    value: float
    """The one number the verdict turns on (NaN when not measured)."""
    estimate: float = NAN
    """The headline paired per-target difference (method minus comparator)."""
    low: float = NAN
    high: float = NAN
    p: float = NAN
    positive: int | None = None
    """How many targets have a positive difference."""
    targets: int | None = None
    """How many targets the difference is taken over."""
    fixed_low: float = NAN
    """The fixed-effect interval (executions as the unit), shown beside the headline."""
    fixed_high: float = NAN
    margin: float = NAN
    """The equivalence margin of a "cannot be told apart" claim (TOST)."""
    extra: bool = False
    """A row of a method beyond the paper (not one of the paper's claims)."""
    details: tuple[str, ...] = ()
    """Each comparison of the claim in words (difference, interval, p, targets; or TOST)."""

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"claim {self.text!r}: unknown verdict {self.verdict!r}")
        if self.reading not in READINGS:
            raise ValueError(f"claim {self.text!r}: unknown reading {self.reading!r}")

    @property
    def key(self) -> str:
        """The claim's name across runs: its text, and the reading unless it is the gain."""
        return self.text if self.reading == GAIN else f"{self.text} [{self.reading}]"

    def to_dict(self) -> dict[str, Any]:
        return {f.name: _plain(getattr(self, f.name)) for f in dataclasses.fields(self)}


def _plain(x: Any) -> Any:
    return None if isinstance(x, float) and not math.isfinite(x) else x


def untested(text: str, figure: str, needs: str, decider: str, reading: str = GAIN) -> Claim:
    """The claim of a claim the configuration lacks the methods, episodes or n values for."""
    return Claim(text, figure, reading, f"not measured: needs {needs}", NOT_TESTED,
                 "the configuration lacks what the claim needs", decider, NAN)


def figure_of(text: str) -> str:
    for name in ("Fig. 10", "Fig. 11", "Fig. 12"):
        if text.startswith(name):
            return name
    return "sizes"


def read_claims(numbers: dict[str, Any], where: str = "summary.json") -> list[Claim]:
    """The claims of a summary.json: objects of :meth:`Claim.to_dict`, or the older rows
    [claim, measured, verdict, decider, value] (read as the gain reading)."""
    out = []
    for i, entry in enumerate(numbers.get("claims", [])):
        try:
            if isinstance(entry, dict):
                fields = {f.name for f in dataclasses.fields(Claim)}
                data: dict[str, Any] = {k: (NAN if v is None and k not in ("positive", "targets") else v)
                        for k, v in entry.items() if k in fields}
                data["details"] = tuple(data.get("details", ()))
                out.append(Claim(**data))
            else:
                text, measured, verdict, decider, value = entry
                out.append(Claim(text, figure_of(text), GAIN, measured, verdict, "", decider,
                                 NAN if value is None else float(value)))
        except (TypeError, ValueError) as e:
            raise ResultsError(f"claims[{i}] is not a claim ({e})", where) from None
    return out


def by_key(claims: Sequence[Claim]) -> dict[str, Claim]:
    return {c.key: c for c in claims}
