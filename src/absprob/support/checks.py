"""One set of checks for every value absprob is given, wherever it comes from: a command-line
option, a configuration table, a ``--vary`` value, a map, policy or library file, a cluster
address. Each value gets its type, a finite range that what runs downstream can hold (the
kernels count in 64-bit integers, numpy must allocate the arrays) and, for a whole run, the
memory and the time it implies, all before the first array is made. Messages name the value
where it was given (``--episodes``, ``learning.episodes``) and show it cut to a readable length.
"""

from __future__ import annotations

import argparse
import math
import numbers
import os
import re
from typing import Any, Mapping, cast
from urllib.parse import urlsplit

from ..errors import ParameterError

INT32 = 2**31 - 1
UINT64 = 2**64 - 1
CELL_PIXELS = (3, 1000)  # pixels per cell side of a picture: map show's --cell-pixels, the environments' cell_pixels
SHOWN = 80  # characters of a value a message shows at most
LIMITS: dict[str, tuple[int, int]] = {
    "executions": (1, 10**6), "episodes": (1, 10**9), "horizon": (1, INT32), "seed": (0, UINT64),
    "threads": (1, 4096), "jobs": (1, 4096), "max_iterations": (1, 10**7), "patience": (1, 10**7),
    "orderings": (1, 10**4), "block": (1, 10**6), "placements": (0, 10**4), "buildings": (1, 999),
}
"""The range of every integer absprob counts with, by the name it has as an option and as a
configuration key: what the kernels' 64-bit counters and the machine's memory can hold."""
VALUE_LIMITS: dict[str, tuple[float, float]] = {
    "tau0": (0.0, 1e6), "delta_tau": (0.0, 1e6), "q_init": (-1e6, 1e6), "count_bonus": (0.0, 1e6),
    "ucb_c": (0.0, 1e6), "thompson_sd": (0.0, 1e6),
}
"""The range of the learning parameters that are no probability, by their option's and key's
name: a temperature is never negative, and values a thousand times past any discounted gain of
a reward in [0, 1] keep every Q update's sum finite."""

STEP_SECONDS = 6e-8
"""Seconds per learning step on one core: the slowest row of ``benchmarks/bench_learning.py``
(run_learning with a 20-policy library, preparation included: 17.4 M steps/s on one idle core of
a 2-core machine, docs/learning.md), rounded up. The same machine shared with other work (load
average 14) ran ``absprob learn --goal T1 --executions 20 --episodes 20000 --threads 1
--library`` (5 policies, 8.1 M steps) at 2.7-6.9 M steps/s."""
ITERATION_SECONDS = 5e-4
"""Seconds per AbsProb-PI iteration and source task on one core: the paper-scale run planned
172,000 of them in 10.2 s on 2 idle cores (0.12 ms each, docs/experiments.md), rounded up for
the fixed cost of an iteration of a one-task plan. Under load 15, ``absprob plan
--max-iterations 200`` took 5.0 s for 20 tasks (1.3 ms each) and 1.9 s for one task."""
BYTES_PER_EPISODE = 8 * 6
"""Memory of one execution's episode while it learns: gains, steps, reached, chosen, c_k and a copy."""
LONG_SECONDS = 3600.0
"""A run whose work at these costs is estimated beyond this is refused without --allow-long."""
ALLOW_LONG = "--allow-long"


def shown(value: Any, limit: int = SHOWN) -> str:
    """``repr(value)`` for a message, cut to about ``limit`` characters; an integer too long to
    print (Python refuses beyond 4300 digits) is described by its length."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 3 * limit:
        digits = len(str(abs(value))) if value.bit_length() < 14_000 else "over 4000"  # str() stops at 4300
        return f"an integer of {digits} digits"
    if isinstance(value, str) and len(value) > limit:
        return repr(value[:limit - 20]) + f"... ({len(value)} characters)"
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 20] + f"... ({len(text)} characters)"


def cut(text: str, limit: int = SHOWN) -> str:
    """``text`` for a message without quotes, cut to about ``limit`` characters, a character that
    is not printable (a line break, a lone surrogate) escaped as ``repr`` does: one printable line."""
    head = text if len(text) <= limit else text[:limit - 20]
    if not head.isprintable():
        head = "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in head)
    return head if len(text) <= limit else head + f"... ({len(text)} characters)"


def integer(text: str) -> int:
    """An option's integer, in ASCII digits (``int`` would read ``'١'``, an Arabic-Indic one, as 1)."""
    if not text.isascii():
        raise ValueError(text)
    return int(text)


def number(text: str) -> float:
    """An option's number, in ASCII (``float`` would read other scripts' digits too)."""
    if not text.isascii():
        raise ValueError(text)
    return float(text)


def check_range(name: str, value: Any, low: float | None = None, high: float | None = None, *,
                low_open: bool = False, high_open: bool = False, integer: bool = False) -> None:
    """Raise ParameterError naming ``name`` unless ``value`` is a finite number (an integer if
    ``integer``) with low <= value <= high (bounds optional, or open)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral if integer else numbers.Real):
        raise ParameterError(f"{name} = {shown(value)} must be {'an integer' if integer else 'a number'}")
    if not isinstance(value, numbers.Integral) and not math.isfinite(value):
        raise ParameterError(f"{name} = {shown(value)} must be a finite number")
    bad, number = False, cast(float, value)  # an int is compared exactly, never made a float
    if low is not None:
        bad |= number <= low if low_open else number < low
    if high is not None:
        bad |= number >= high if high_open else number > high
    if bad:
        lo = "" if low is None else ("(" if low_open else "[") + f"{low}"
        hi = "" if high is None else f"{high}" + (")" if high_open else "]")
        interval = f"{lo or '(-inf'}, {hi or 'inf)'}"
        raise ParameterError(f"{name} = {shown(value)} is out of range: it must lie in {interval}")


def check_options(args: argparse.Namespace, ranges: Mapping[str, tuple[float, float]]) -> None:
    """``ranges`` maps an option's dest to [low, high]; options left unset (None) pass."""
    for dest, (low, high) in ranges.items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        option = "--" + dest.replace("_", "-")
        if isinstance(value, float) and not math.isfinite(value):
            raise ParameterError(f"{option} = {value!r} must be a finite number")
        if not low <= value <= high:
            raise ParameterError(f"{option} = {shown(value)} is out of range: it must lie in [{_fmt(low)}, {_fmt(high)}]")


def check_memory(nbytes: float, what: str) -> None:
    """Refuse work whose arrays alone would take more than the machine's memory."""
    available = physical_memory()
    if available and nbytes > available:
        raise ParameterError(f"{what} needs about {format_bytes(nbytes)} of memory, more than the "
                             f"{format_bytes(available)} of this machine")


def picture_bytes(height: int, width: int, cell_pixels: int) -> int:
    """What drawing a grid of cells takes: 3 bytes a pixel, three copies (the drawing, the
    picture handed out, its encoding or a wrapper's copy)."""
    return height * width * cell_pixels**2 * 3 * 3


def check_work(seconds: float, what: str, allow_long: bool, workers: int = 1) -> None:
    """Refuse a run estimated (at STEP_SECONDS and ITERATION_SECONDS on one core, spread over
    ``workers``) beyond LONG_SECONDS unless the user confirmed it with --allow-long."""
    wall = seconds / max(1, workers)
    if wall > LONG_SECONDS and not allow_long:
        on = f" on {workers} workers" if workers > 1 else " on one core"
        raise ParameterError(f"{what} implies up to about {_duration(wall)} of work{on}, beyond "
                             f"{_duration(LONG_SECONDS)}: give {ALLOW_LONG} to run it anyway")


def physical_memory() -> int:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # not POSIX: no check
        return 0


def lone_surrogate(text: str) -> int:
    """Index of the first lone surrogate in ``text`` (a JSON ``\\ud800`` escape gives one; it is
    not Unicode text and cannot be printed or written as UTF-8), or -1."""
    m = _SURROGATE.search(text)
    return m.start() if m else -1


_SURROGATE = re.compile("[\ud800-\udfff]")


def parse_address(address: Any, option: str = "--address", default_port: int | None = None) -> tuple[str, int | None]:
    """(host, port) of ``host[:port]`` or ``scheme://host[:port]``; ParameterError naming the
    address when it is not of that form or its port is not in 1..65535."""
    if not isinstance(address, str) or not address.strip():
        raise ParameterError(f"{option} = {shown(address)} is not host:port")
    if any(ch.isspace() or not ch.isprintable() for ch in address):
        raise ParameterError(f"{option} = {shown(address)} is not host:port: it holds a blank or control character")
    try:
        parsed = urlsplit(address if "://" in address else f"tcp://{address}")
        host, port = parsed.hostname, parsed.port
    except ValueError as e:  # a port that is no number or beyond 65535, a broken [IPv6] address
        raise ParameterError(f"{option} = {shown(address)} is not host:port ({e})") from None
    if not host:
        raise ParameterError(f"{option} = {shown(address)} is not host:port: it names no host")
    if port == 0:
        raise ParameterError(f"{option} = {shown(address)}: port 0 is not a port one can connect to")
    return host, port or default_port


def _duration(seconds: float) -> str:
    if seconds < 7200:
        return f"{seconds / 60:.0f} minutes"
    if seconds < 3 * 86400:
        return f"{seconds / 3600:.1f} hours"
    days = seconds / 86400
    return f"{days:.0f} days" if days < 1e6 else f"{days:.1e} days"


def format_bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024
    return f"{n:.1f} EiB"


def _fmt(x: float) -> str:
    return f"{x:g}" if isinstance(x, float) else f"{x}"
