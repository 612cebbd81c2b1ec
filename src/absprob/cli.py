"""The ``absprob`` command line.

Each sub-command lives in a module of :mod:`absprob.commands` that defines ``ORDER`` (its
place in the help) and ``register(subparsers)``; this file only finds them and turns every
:class:`~absprob.errors.AbsprobError` into a one-paragraph message and exit status 1
(argparse's usage errors exit with 2).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from . import __version__, commands
from .errors import AbsprobError, interrupted


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="absprob",
        description="Transfer in reinforcement learning through stochastic abstract policies "
        "(Koga, Freire & Costa, 2014).",
    )
    parser.add_argument("--version", action="version", version=f"absprob {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    modules = [importlib.import_module(f"{commands.__name__}.{m.name}") for m in pkgutil.iter_modules(commands.__path__)
               if not m.name.startswith("_")]  # a private module is a helper of the commands, not one
    for module in sorted(modules, key=lambda m: (getattr(m, "ORDER", 99), m.__name__)):
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except AbsprobError as e:
        print(f"absprob {args.command}: error: {e}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # output piped into head and the like
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print(f"absprob {args.command}: interrupted", file=sys.stderr)
        return 130
    except SystemError as e:  # Ctrl-C seen as a compiled loop returned: numba wraps the KeyboardInterrupt
        if not interrupted(e):
            raise
        print(f"absprob {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
