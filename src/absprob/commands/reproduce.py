"""``absprob reproduce``: run the paper's experiments (SPEC §7) and write REPORT.md.

Starting again with the same configuration and output folder resumes: finished cells and
planning results are read back, only the missing ones are computed.
"""

from __future__ import annotations

import argparse
import dataclasses

from ..errors import ParameterError
from . import plural

ORDER = 50


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "reproduce", help="reproduce the paper's experiments (Figs. 10-12, library sizes)",
        description="Reproduce §VI of Koga, Freire & Costa (2014): plan the knowledge on the source tasks, run "
                    "PRQ-learning on the targets, and write figures and REPORT.md under --out. An interrupted "
                    "run resumes when started again with the same options.")
    parser.add_argument("--scale", choices=("quick", "paper"), default=None,
                        help="quick (the paper's structure with fewer targets and executions) or paper (the full size); "
                             "default quick, or the file's scale (run times: docs/experiments.md)")
    parser.add_argument("--experiments", default=None, metavar="LIST",
                        help="comma-separated subset of 10,11,12,sizes (default: all)")
    parser.add_argument("--jobs", type=int, default=None, metavar="N", help="parallel workers (default: all CPUs)")
    parser.add_argument("--backend", choices=("loky", "ray", "dask"), default="loky",
                        help="loky: local processes (default); ray or dask: a cluster at --address or a local one")
    parser.add_argument("--address", default=None,
                        help="address of a running Ray cluster (host:6379 or auto) or Dask scheduler (tcp://host:8786)")
    parser.add_argument("--out", default="reproduction", metavar="DIR", help="output folder (default ./reproduction)")
    parser.add_argument("--config", default=None, metavar="FILE", help="a TOML configuration (see docs/experiments.md)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import os

    from ..arguments import check_options
    from ..experiments.config import EXPERIMENTS, load_config, scale_config
    from ..experiments.lock import FolderLock
    from ..experiments.report import write_report
    from ..experiments.runner import reproduce

    if args.config:
        config = load_config(args.config, scale_config(args.scale) if args.scale else None)
    else:
        config = scale_config(args.scale or "quick")
    if args.experiments is not None:
        chosen = tuple(e.strip() for e in args.experiments.split(",") if e.strip())
        for e in chosen:
            if e not in EXPERIMENTS:
                raise ParameterError(f"--experiments: unknown experiment {e!r} (choose from {', '.join(EXPERIMENTS)})")
        config = dataclasses.replace(config, experiments=chosen)
    check_options(args, {"jobs": (1, 4096)})
    jobs = args.jobs if args.jobs is not None else (os.cpu_count() or 1)
    with FolderLock(args.out):  # the cells and the report: one run per folder at a time
        summary = reproduce(config, args.out, backend=args.backend, jobs=jobs, address=args.address,
                            progress=not args.no_progress)
        report = write_report(summary, args.out)
    print(f"{plural(summary.computed, 'cell')} computed, {summary.reused} reused, {summary.seconds:.1f} s; report: {report}")
    return 0
