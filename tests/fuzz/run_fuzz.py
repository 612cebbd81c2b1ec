"""The longer fuzz run (not part of the default suite): many generated valid and mutated maps,
policy files and configurations, special files on the command line, and the environment's
arguments, reset options and actions; prints
how many inputs of each kind were tried and how each ended.

    PYTHONPATH=src python -m tests.fuzz.run_fuzz [--examples N] [--seed S]

Outcomes: ``ok`` (read), ``refused`` (one AbsprobError naming the file on every line),
``FAILED`` (another exception, a message not naming the file, or a hang beyond TIME_BOUND s).
Exit status 1 if any input FAILED; the first failures are printed in full.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from hypothesis import HealthCheck, given, seed, settings

from absprob.domains.navigation import load_map
from absprob.experiments.config import load_config
from absprob.policies import AbstractPolicy, load_library

from .inputs import (config_texts, env_actions, env_kwargs, env_outcome, mutated_text, outcome, policy_texts,
                     reset_options, valid_maps)

COMMAND_BOUND = 60  # seconds for one command in a subprocess, the interpreter's start-up included (a loaded machine)

KINDS = {
    "valid map": (valid_maps(), ".map", lambda p: load_map(p)),
    "mutated map": (mutated_text(valid_maps()), ".map", lambda p: load_map(p)),
    "policy file": (policy_texts(), ".json", lambda p: AbstractPolicy.load(p)),
    "library file": (policy_texts(), ".json", lambda p: load_library(p)),
    "configuration": (config_texts(), ".toml", lambda p: load_config(p)),
}


def fuzz_kind(kind: str, examples: int, folder: Path, counts: Counter, failures: list, rng_seed: int) -> None:
    strategy, suffix, read = KINDS[kind]
    path = str(folder / f"input{suffix}")

    @seed(rng_seed)
    @settings(max_examples=examples, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(text=strategy)
    def run(text: str) -> None:
        Path(path).write_bytes(text.encode("utf-8", errors="surrogatepass"))
        try:
            counts[(kind, outcome(lambda: read(path), path))] += 1
        except Exception as e:  # noqa: BLE001 - counted and shown, not raised (no shrinking)
            counts[(kind, "FAILED")] += 1
            failures.append((kind, text[:300], f"{type(e).__name__}: {e}"[:500]))

    run()


def fuzz_env(examples: int, counts: Counter, failures: list, rng_seed: int) -> None:
    """NavigationEnv keyword arguments, reset options and actions: a result or one line."""
    from hypothesis import strategies as st

    from absprob.envs import NavigationEnv

    env = NavigationEnv(map="fv2006", goal="S1")

    @seed(rng_seed)
    @settings(max_examples=examples, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(kwargs=env_kwargs(), options=reset_options(), actions=st.lists(env_actions(), max_size=4))
    def run(kwargs, options, actions) -> None:
        calls = [("env arguments", repr(kwargs), lambda: NavigationEnv(map="fv2006", **kwargs)),
                 ("env reset", repr(options), lambda: env.reset(seed=0, options=options))]
        calls += [("env step", repr(a), lambda a=a: env.step(a)) for a in actions]
        for kind, shown, call in calls:
            try:
                counts[(kind, env_outcome(call))] += 1
            except Exception as e:  # noqa: BLE001 - counted and shown, not raised (no shrinking)
                counts[(kind, "FAILED")] += 1
                failures.append((kind, shown[:300], f"{type(e).__name__}: {e}"[:500]))

    run()


def special_files(folder: Path, counts: Counter, failures: list) -> None:
    """A FIFO, /dev/zero, a folder and binary data given to every command that reads a file."""
    fifo = folder / "fifo"
    os.mkfifo(fifo)
    binary = folder / "binary"
    binary.write_bytes(bytes(range(256)) * 4)
    cli = [sys.executable, "-c", "import sys; from absprob.cli import main; sys.exit(main())"]
    for target in (fifo, Path("/dev/zero"), folder, binary):
        for argv in (["policy", "show", str(target), "--goal", "T1"], ["learn", "--goal", "T1", "--policy", str(target)],
                     ["learn", "--goal", "T1", "--library", str(target)], ["reproduce", "--config", str(target),
                     "--out", str(folder / "out")], ["map", "check", str(target)], ["map", "show", str(target)]):
            start = time.monotonic()
            try:  # the bound includes the interpreter's start and the imports
                done = subprocess.run(cli + argv, capture_output=True, text=True, timeout=COMMAND_BOUND)
            except subprocess.TimeoutExpired:
                counts[("special file", "FAILED")] += 1
                failures.append(("special file", " ".join(argv), "hang"))
                continue
            lines = (done.stderr or done.stdout).strip().splitlines()
            ok = done.returncode == 1 and "Traceback" not in done.stderr and lines and str(target) in lines[0]
            counts[("special file", "refused" if ok else "FAILED")] += 1
            if not ok:
                failures.append(("special file", " ".join(argv), f"status {done.returncode}: {done.stderr[-400:]}"))
            counts[("special file", "seconds")] = max(counts[("special file", "seconds")], time.monotonic() - start)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--examples", type=int, default=300, help="inputs per generated kind (default 300)")
    parser.add_argument("--seed", type=int, default=12)
    args = parser.parse_args(argv)
    counts: Counter = Counter()
    failures: list = []
    start = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for kind in KINDS:
            fuzz_kind(kind, args.examples, folder, counts, failures, args.seed)
        special_files(folder, counts, failures)
    fuzz_env(args.examples, counts, failures, args.seed)
    kinds = list(KINDS) + ["special file", "env arguments", "env reset", "env step"]
    print(f"{'kind':<16} {'tried':>6} {'ok':>6} {'refused':>8} {'FAILED':>7}")
    for kind in kinds:
        row = [counts[(kind, o)] for o in ("ok", "refused", "FAILED")]
        print(f"{kind:<16} {sum(row):>6} {row[0]:>6} {row[1]:>8} {row[2]:>7}")
    slowest = counts.pop(("special file", "seconds"), 0)
    print(f"{sum(counts.values())} inputs in {time.monotonic() - start:.0f} s; the slowest command on a special "
          f"file took {slowest:.1f} s, start-up included (hang bound {COMMAND_BOUND} s)")
    for kind, text, error in failures[:10]:
        print(f"\nFAILED {kind}: {error}\n  input: {text!r}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
