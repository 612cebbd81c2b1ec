"""Sub-commands of the absprob command line, one module each (found by absprob.cli)."""

from ..support.checks import integer


def plural(n: int, word: str, many: str | None = None) -> str:
    """"1 corridor", "2 corridors" (``many`` for irregular plurals)."""
    return f"{n} {word if n == 1 else many or word + 's'}"


def add_backend_options(parser, out: str, address_help: str) -> None:
    """--jobs, --backend, --address, --out (default ./``out``), --no-progress and --allow-long:
    the options of every command that runs the experiments' runner."""
    parser.add_argument("--jobs", type=integer, default=None, metavar="N", help="parallel workers (default: all CPUs)")
    parser.add_argument("--backend", choices=("loky", "ray", "dask"), default="loky",
                        help="loky: local processes (default); ray or dask: a cluster at --address or a local one")
    parser.add_argument("--address", default=None, help=address_help)
    parser.add_argument("--out", default=out, metavar="DIR", help=f"output folder (default ./{out})")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    parser.add_argument("--allow-long", action="store_true",
                        help="run even when a run's work is estimated beyond an hour (docs/experiments.md)")


def add_trust_option(parser) -> None:
    """--trust-config: the commands that read a configuration file."""
    parser.add_argument("--trust-config", action="store_true",
                        help="import the module the configuration names (domain_module): its code runs; only for a "
                             "file you trust (docs/domains.md). Without it only --domain-module's module is imported")


MEMORY_HELP = ("refuse a map whose estimated memory passes SIZE, e.g. 800M or 16G (default: half of this "
               "machine's memory; docs/map-format.md)")


def add_memory_option(parser) -> None:
    """--max-memory: the bound of every command that compiles a map (absprob.domains.navigation.budget)."""
    parser.add_argument("--max-memory", metavar="SIZE", default=None, help=MEMORY_HELP)


def check_compile(args, tasks: int = 1, extra_bytes: float = 0.0, extra_per_cell: float = 0.0) -> None:
    """Refuse compiling ``tasks`` tasks of --map past the memory bound, before the map is parsed."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains.navigation.budget import check_cost, compile_cost

    check_cost(compile_cost(args.map, tasks, extra_bytes, extra_per_cell), args.max_memory)


def jobs_of(args) -> int:
    """--jobs, checked, or every CPU of the machine; --address is checked here too (its form,
    before any work; whether it answers is asked when the back-end starts)."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    import os

    from ..support.checks import LIMITS, check_options, parse_address

    check_options(args, {"jobs": LIMITS["jobs"]})
    if args.address is not None and args.address != "auto":
        parse_address(args.address)
    return args.jobs if args.jobs is not None else (os.cpu_count() or 1)


def base_config(args):
    """The configuration of --config (missing keys from --scale) or of --scale (default quick).
    A module the file names is imported only when --domain-module named it or --trust-config is
    given (domains.import_configured_module)."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains import trusted_modules
    from ..experiments.run.config import DEFAULT_SCALE, load_config, scale_config

    if args.config:
        with trusted_modules(getattr(args, "trust_config", False)):
            return load_config(args.config, scale_config(args.scale) if args.scale else None)
    return scale_config(args.scale or DEFAULT_SCALE)


def add_domain_options(parser, domain: bool = True) -> None:
    """--domain-module (and, where the command takes tasks, --domain): a user's domain class."""
    if domain:
        parser.add_argument("--domain", default=None, metavar="NAME",
                            help="the registered domain class of the tasks (default navigation; docs/domains.md)")
    parser.add_argument("--domain-module", default=None, metavar="MODULE|FILE.py",
                        help="import this module (a name on the Python path, or a .py file) first: its "
                             "register_domain(...) call makes its domain class known (docs/domains.md)")


def import_domain_module(args) -> None:
    """Import --domain-module (when given) before anything reads a domain class name."""
    if getattr(args, "domain_module", None) is not None:
        # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
        from ..domains import import_module_of

        args.domain_module = import_module_of(args.domain_module, "--domain-module")


def chosen_domain(args, default: str = "navigation") -> str:
    """The domain class of --domain (else ``default``), known after --domain-module is imported."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains import check_registers, domain_record
    from ..errors import ParameterError

    import_domain_module(args)
    name = args.domain if args.domain is not None else default
    if args.domain_module is not None:
        check_registers(args.domain_module, name, "--domain-module")
    try:
        domain_record(name)
    except ParameterError as e:
        raise ParameterError(f"--domain {name!r}: {e}") from None
    return name
