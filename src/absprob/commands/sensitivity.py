"""``absprob sensitivity``: the reproduction again with each unforced choice switched, and on
random goal placements; SENSITIVITY.md says which choice moves which verdict.

Every run and every configuration is checked before any work; starting the same command again
resumes (each run has its own folder, all runs share one records folder).
"""

from __future__ import annotations

import argparse

from . import add_backend_options, add_trust_option, base_config, jobs_of
import shlex
from ..errors import ParameterError
from ..support import files
from ..support.checks import LIMITS, check_options, integer

ORDER = 55


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "sensitivity", help="the verdicts under each switch of an unforced choice and on random goal placements",
        description="Run the baseline reproduction, each --vary variant changed one at a time and N random goal "
                    "placements, and write SENSITIVITY.md under --out: every claim's verdict in every run, c_10 and "
                    "c_K per method, a figure, what moves which verdict, and the verdicts over the placements. "
                    "Resumable: start it again with the same options.")
    parser.add_argument("--scale", choices=("quick", "paper"), default=None,
                        help="the baseline's scale: quick (default) or paper; or the scale of --config")
    parser.add_argument("--config", default=None, metavar="FILE", help="a TOML baseline configuration (docs/experiments.md)")
    parser.add_argument("--vary", nargs="+", action="extend", default=None, metavar="KEY=V1,V2",
                        help="a field of any section and the values to try, e.g. learning.ties=first "
                             "knowledge.epsilon=0.01,0.1 (default: the default variant set, docs/experiments.md)")
    parser.add_argument("--factorial", nargs="+", action="extend", default=None, metavar="KEY=V1,V2",
                        help="a full factorial design over these fields, every combination of their levels (two "
                             "or more each, one of them the baseline's value), e.g. learning.ties=first,last "
                             "learning.q_init=0.0,1.0; SENSITIVITY.md then has the main effects and two-way "
                             "interactions (no default variants unless --vary is given too)")
    parser.add_argument("--placements", type=integer, default=10, metavar="N",
                        help="random goal placements, seeds 1..N (default 10; 0: none)")
    parser.add_argument("--placement-rule", choices=("rooms", "cells"), default="rooms",
                        help="how a placement draws the goals: rooms (default: each room keeps its number of goals) "
                             "or cells (distinct cells among all room cells, so which rooms hold goals varies)")
    parser.add_argument("--placement-fig11", default=None, metavar="LIST",
                        help="Fig. 11's n values in the placement runs: comma-separated, distinct, at least three of "
                             "the baseline's; or 'all' for the baseline's (default 1,2,3,5,8,12,16,20: the study's "
                             "budget knob, docs/experiments.md)")
    add_backend_options(parser, "sensitivity", "address of a running Ray cluster or Dask scheduler")
    add_trust_option(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..experiments.run.cells import check_run
    from ..experiments.studies.sensitivity import (DEFAULT_VARIANTS, PLACEMENT_FIG11_N, check_design, factorial_runs,
                                                   run_study, study_runs)

    check_options(args, {"placements": LIMITS["placements"]})
    files.check_folder(args.out, "--out")
    jobs = jobs_of(args)
    base = base_config(args)
    fig11_n = PLACEMENT_FIG11_N if args.placement_fig11 is None else _fig11_n(args.placement_fig11, base)
    items = [] if args.factorial and args.vary is None else args.vary  # a design alone runs no default variants
    check_design(base, DEFAULT_VARIANTS if items is None else items, args.factorial or [], args.placements,
                 args.allow_long, jobs)  # counted before any configuration is built
    levels, factorial = factorial_runs(base, args.factorial) if args.factorial else ({}, [])
    runs, skipped = study_runs(base, items, args.placements, fig11_n, factorial, args.placement_rule, levels)
    for r in runs:  # every run before the first: a long one would stop the study half-way
        named = {"variant": f"--vary {r.name}", "factorial": f"--factorial run {r.name}"}.get(r.kind, f"run {r.name}")
        check_run(r.config, named, args.allow_long, jobs)
    for item in skipped:
        print(f"left out of the default variants: {item}")
    command = _command_line(args)
    path = run_study(runs, args.out, backend=args.backend, jobs=jobs, address=args.address,
                     progress=not args.no_progress, skipped=skipped, command=command, levels=levels)
    print(f"{len(runs)} runs; report: {path}")
    return 0


def _fig11_n(text: str, base) -> tuple[int, ...] | None:
    """--placement-fig11 checked against the baseline: 'all', or distinct n values in
    [1, number of sources] of which at least three are among the baseline's Fig. 11 n values
    (the placement runs keep those; with fewer they would silently run them all)."""
    option = f"--placement-fig11 {text!r}"
    if text.strip() == "all":
        return None
    try:
        ns = tuple(int(n) for n in text.split(","))
    except ValueError:
        raise ParameterError(f"{option}: expected 'all' or comma-separated integers") from None
    sources = len(base.knowledge.sources)
    if bad := [n for n in ns if not 1 <= n <= sources]:
        raise ParameterError(f"{option}: n = {bad[0]} is out of range: it must lie in [1, {sources}] (the source tasks)")
    if len(set(ns)) != len(ns):
        raise ParameterError(f"{option} repeats a value")
    kept = [n for n in base.fig11.n_values if n in ns]
    if len(kept) < 3:
        baseline = ", ".join(map(str, base.fig11.n_values))
        raise ParameterError(f"{option} keeps {len(kept)} of the baseline's Fig. 11 n values ({baseline}); "
                             "name at least three of them, or 'all'")
    return ns


def _command_line(args: argparse.Namespace) -> str:
    """The command as typed, rebuilt from the parsed options (for SENSITIVITY.md)."""
    words = ["absprob", "sensitivity"]
    for option in ("scale", "config", "placements", "placement_rule", "placement_fig11", "jobs", "backend", "address",
                   "out"):
        value = getattr(args, option)
        if value is not None and (option, value) not in (("backend", "loky"), ("placement_rule", "rooms")):
            words += [f"--{option.replace('_', '-')}", str(value)]
    if args.vary:
        words += ["--vary", *args.vary]
    if args.factorial:
        words += ["--factorial", *args.factorial]
    return " ".join(shlex.quote(w) for w in words)
