"""The check of numbers quoted in prose against data: each listed phrase with the values its
numbers must round to, and no number of the prose outside every listed phrase.

A phrase's numbers are compared in their order of appearance with the listed values, each
rounded as the prose writes it; ``CONST`` marks a number of the design (a count of runs, a
parameter), checked equal to the value given.
"""

from __future__ import annotations

import re

NUMBER = re.compile(r"(?<![\w.|=])(?<!Fig\. )(?<!\*\*)[-−]?\d(?:[\d,]*\d)?(?:\.\d+)?(?![\w])")
"""A number of the prose: not part of a name (L25, c_2000, T1, v10), of a figure's name (Fig. 10),
of a library size's bars (|L50|), a numbered paragraph (**1.) or a switch's value
(`learning.q_init=1.0`)."""


class CONST(float):
    """A number of the design, not of the data."""


def numbers(text: str) -> list[tuple[str, float, int]]:
    """(as written, value, decimals) of each number of ``text``."""
    out = []
    for m in NUMBER.finditer(text):
        written = m.group().replace(",", "").replace("−", "-")
        decimals = len(written.split(".")[1]) if "." in written else 0
        out.append((m.group(), float(written), decimals))
    return out


def agrees(value: float, decimals: int, expected: float) -> bool:
    """A number written with ``decimals`` decimals is ``expected`` rounded so (a ``CONST`` within
    half a unit of its last decimal)."""
    if isinstance(expected, CONST):
        return abs(value - float(expected)) <= 0.5 * 10 ** -decimals
    return abs(round(float(expected), decimals) - value) < 1e-9


def flat(text: str) -> str:
    return " ".join(text.split())


def problems(text: str, quotes: list[tuple[str, list[float]]]) -> list[str]:
    """What in ``text`` disagrees with the data: a listed phrase missing, a quoted number the data
    do not give, a number outside every listed phrase."""
    prose, out = flat(text), []
    covered = prose
    for phrase, values in quotes:
        phrase = flat(phrase)
        if phrase not in prose:
            out.append(f"the phrase {phrase!r} is not in the prose")
            continue
        quoted = numbers(phrase)
        if len(quoted) != len(values):
            out.append(f"{phrase!r} quotes {len(quoted)} numbers, {len(values)} are checked")
        for (written, value, decimals), expected in zip(quoted, values):
            if not agrees(value, decimals, expected):
                out.append(f"{phrase!r} quotes {written}, the data give {float(expected):.6g}")
        covered = covered.replace(phrase, " ")
    unchecked = [w for w, _, _ in numbers(covered)]
    if unchecked:
        out.append(f"numbers quoted without a check against the data: {unchecked}")
    return out
