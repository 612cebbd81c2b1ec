"""``absprob population``: the paper's Fig. 10 on a seeded population of generated buildings;
POPULATION.md says whether the generalized policy beats the best library beyond fv2006.

Every building's run is checked before any work; starting the same command again resumes
(each building has its own run folders, all share one records folder).
"""

from __future__ import annotations

import argparse

from . import add_backend_options, jobs_of
import shlex
from ..support import files
from ..support.checks import integer
from .plan import LG_TEST_ITERATIONS

ORDER = 57


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "population", help="the central claim on a seeded population of generated buildings",
        description="Generate N buildings (seeded: sizes, room layouts, 20 sources and 10 targets each) and/or 30 "
                    "MiniGrid layouts (--family), run the Fig. 10 methods on each through the experiment runner, and write POPULATION.md under --out: "
                    "the generalized-minus-best-library gap at c_10 and c_K per building and over the buildings "
                    "with bootstrap intervals, and its rank correlation with the similarity of targets to sources. "
                    "Resumable: start it again with the same options (docs/experiments.md).")
    parser.add_argument("--buildings", type=integer, default=30, metavar="N", help="how many buildings (default 30)")
    parser.add_argument("--family", default="buildings", metavar="buildings|minigrid|both",
                        help="which maps: the generated buildings (default), 30 layouts of MiniGrid's generators "
                             "(needs absprob[minigrid]), or both, each family reported apart and pooled")
    parser.add_argument("--scale", default="quick", metavar="quick|medium|paper",
                        help="executions per method and target: quick 8 (4 orderings × 2), medium 40 (4 × 10), paper "
                             "100 with LG (20 orderings × 5) (default quick)")
    parser.add_argument("--group-test-iterations", type=integer, default=None, metavar="N",
                        help="with --scale paper: LG's merge tests on plans of at most N updates, each final group "
                             f"then planned in full (default {LG_TEST_ITERATIONS}, LG's rule; 0: each test the "
                             "union's full plan; another N changes LG's numbers)")
    add_backend_options(parser, "population", "address of a running Ray cluster or Dask scheduler")
    parser.add_argument("--workers", type=integer, dest="jobs", metavar="W", help="the same as --jobs")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..experiments.studies.population import PopulationConfig, run_population

    config = PopulationConfig(buildings=args.buildings, family=args.family, scale=args.scale,
                              group_test_iterations=args.group_test_iterations)
    files.check_folder(args.out, "--out")
    jobs = jobs_of(args)
    path = run_population(config, args.out, backend=args.backend, jobs=jobs, address=args.address,
                          progress=not args.no_progress, allow_long=args.allow_long, command=_command_line(args))
    timing = next((line for line in path.read_text(encoding="utf-8").splitlines() if line.startswith("Run time:")), "")
    print(f"{timing}\nreport: {path}")
    return 0


def _command_line(args: argparse.Namespace) -> str:
    """The command as typed, rebuilt from the parsed options (for POPULATION.md)."""
    words = ["absprob", "population", "--buildings", str(args.buildings), "--scale", args.scale]
    if args.family != "buildings":
        words += ["--family", args.family]
    if args.group_test_iterations is not None:
        words += ["--group-test-iterations", str(args.group_test_iterations)]
    for option in ("jobs", "backend", "address", "out"):
        value = getattr(args, option)
        if value is not None and not (option == "backend" and value == "loky"):
            words += [f"--{option}", str(value)]
    return " ".join(shlex.quote(w) for w in words)
