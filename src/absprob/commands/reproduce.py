"""``absprob reproduce``: run the paper's experiments (docs/experiments.md) and write REPORT.md.

Starting again with the same configuration and output folder resumes: finished cells and
planning results are read back, only the missing ones are computed.
"""

from __future__ import annotations

import argparse
import dataclasses

from ..errors import ParameterError
from ..domains import module_digest
from . import add_backend_options, add_domain_options, add_trust_option, base_config, import_domain_module, jobs_of, plural
from ..support import files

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
                        help="comma-separated names among 10,11,12,sizes and the configuration's own "
                             "[experiment.NAME] tables (default: the configuration's experiments, all four unless set)")
    add_backend_options(parser, "reproduction",
                        "address of a running Ray cluster (host:6379 or auto) or Dask scheduler (tcp://host:8786)")
    parser.add_argument("--config", default=None, metavar="FILE", help="a TOML configuration (see docs/experiments.md)")
    add_domain_options(parser, domain=False)
    add_trust_option(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..experiments.run.cells import check_run, work_line
    from ..experiments.run.lock import FolderLock
    from ..experiments.report.document import write_report
    from ..experiments.run.runner import reproduce

    files.check_folder(args.out, "--out")
    import_domain_module(args)  # before the configuration is read: it may name the module's domain class
    config = base_config(args)
    module = args.domain_module if args.domain_module is not None else config.domain_module
    if module is not None:  # kept in the run's config.toml with its source's hash: a resume finds the class,
        # and a resume against another file is refused
        config = dataclasses.replace(config, domain_module=module, domain_module_sha256=module_digest(module))
    if args.experiments is not None:
        chosen = tuple(e.strip() for e in args.experiments.split(",") if e.strip())
        for e in chosen:  # the paper's and those the configuration declares ([experiment.NAME])
            if e not in config.names():
                raise ParameterError(f"--experiments: unknown experiment {e!r} (choose from {', '.join(config.names())})")
        config = dataclasses.replace(config, experiments=chosen)
    jobs = jobs_of(args)
    print(work_line(config), flush=True)
    check_run(config, f"--config {args.config}" if args.config else f"the {config.scale} scale", args.allow_long, jobs)
    with FolderLock(args.out) as lock:  # the cells and the report: one run per folder at a time
        summary = reproduce(config, args.out, backend=args.backend, jobs=jobs, address=args.address,
                            progress=not args.no_progress)
        report = write_report(summary, args.out)
        lock.check()  # the report went into the folder the run started in
    print(f"{plural(summary.computed, 'cell')} computed, {summary.reused} reused, {summary.seconds:.1f} s; report: {report}")
    return 0
