"""The longer fuzz run of the input contract (tests/commands/test_input_contract.py; not part of the default suite): many generated valid and
mutated maps (goal coordinates of any length too), maps of safe and unsafe names, policy files
(metadata too), configurations (their implied work too), ``--vary`` items and cluster addresses,
special files on the command line to read, special destinations to write (a device node when
run as root, a FIFO, a socket, a folder, symbolic links), and the environment's arguments, reset
options and actions; prints how many inputs of each kind were tried and how each ended.

    PYTHONPATH=src python -m tests.fuzz.run_fuzz [--examples N] [--seed S]

Outcomes: ``ok`` (read, and a configuration's run passed the checks within the hour counted
cell by cell), ``refused`` (one AbsprobError naming the file or option on every line, lines
short), ``FAILED`` (another exception, a message not naming where, a line too long, a hang
beyond TIME_BOUND s, a run of implied hours let through; a map read under an unsafe name; a
special destination changed, or refused other than in one line naming it).
Exit status 1 if any input FAILED; the first failures are printed in full.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from hypothesis import HealthCheck, given, seed, settings

from absprob.support.checks import parse_address
from absprob.domains.navigation import load_map
from absprob.domains.terrain.mapfile import load_terrain
from absprob.errors import AbsprobError
from absprob.experiments.run.config import load_config, parse_config
from absprob.experiments.studies.sensitivity import vary
from absprob.tasks.policies import AbstractPolicy, load_library

from absprob.support.files import name_problem

from .inputs import (
    MARKER_MODULE, MARKER_SOURCE, VALID_CONFIG, addresses, config_texts, configs_with_a_module, env_actions, env_kwargs, env_outcome, maps_with_long_coordinates,
    mutated_text, named_maps, outcome, policy_texts, quoted_secret, reset_options, run_checked, secret_files, time_bound,
    valid_maps, vary_items,
)

COMMAND_BOUND = 60  # seconds for one command in a subprocess, the interpreter's start-up included (a loaded machine)



def _configuration(path: str) -> None:
    outcome(lambda: load_config(path), path)  # refused: raises the same error again below
    run_checked(load_config(path), path)


def _vary(path: str) -> None:
    base = parse_config(VALID_CONFIG, "base.toml")
    for run in vary(base, Path(path).read_text(encoding="utf-8", errors="surrogatepass")):
        run_checked(run.config, f"run {run.name[:40]}")


def _no_secret(read):
    """``read``, whose refusal must not quote the file's SECRET (a file named as a map)."""
    def checked(path: str) -> None:
        try:
            read(path)
        except AbsprobError as e:
            if quoted_secret(str(e)):
                raise RuntimeError(f"the message quotes the file's content: {str(e)[:200]}") from None
            raise
    return checked


def _configured_module(path: str) -> None:
    """A configuration naming a module: refused (nothing imported) without consent, whatever
    else the file holds; the module would leave a marker beside itself."""
    marker = Path(path).with_name("ran.marker")
    try:
        load_config(path)
    finally:
        if marker.exists():
            marker.unlink()
            raise RuntimeError("the configuration's module ran without consent")
    raise RuntimeError("a configuration naming a module was read without consent")


def _address(path: str) -> None:
    host, port = parse_address(Path(path).read_text(encoding="utf-8", errors="surrogatepass"))
    assert host and (port is None or 1 <= port <= 65535), (host, port)


# kind: (generated text, file suffix, what reads the file, where a refusal must say it was given
# (None: the file itself))
KINDS = {
    "valid map": (valid_maps(), ".map", lambda p: load_map(p), None),
    "mutated map": (mutated_text(valid_maps()), ".map", lambda p: load_map(p), None),
    "named map": (named_maps().map(lambda case: case[0]), ".map", lambda p: _safely_named(load_map(p)), None),
    "goal coordinate": (maps_with_long_coordinates(), ".map", lambda p: load_map(p), None),
    "policy file": (policy_texts(), ".json", lambda p: AbstractPolicy.load(p), None),
    "library file": (policy_texts(), ".json", lambda p: load_library(p), None),
    "configuration": (config_texts(), ".toml", _configuration, None),
    "module config": (configs_with_a_module(), ".toml", _configured_module, None),
    "secret as map": (secret_files(), ".map", _no_secret(load_map), None),
    "secret terrain": (secret_files(), ".map", _no_secret(load_terrain), None),
    "--vary item": (vary_items(), ".txt", _vary, "--vary"),
    "address": (addresses(), ".txt", _address, "--address"),
}


def _safely_named(navmap):
    if (problem := name_problem(navmap.name)) is not None:
        raise RuntimeError(f"read under an unsafe name: {problem}")
    return navmap


def fuzz_kind(kind: str, examples: int, folder: Path, counts: Counter, failures: list, rng_seed: int) -> None:
    strategy, suffix, read, where = KINDS[kind]
    path = str(folder / f"input{suffix}")
    (folder / f"{MARKER_MODULE}.py").write_text(MARKER_SOURCE, encoding="utf-8")

    @seed(rng_seed)
    @settings(max_examples=examples, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(text=strategy)
    def run(text: str) -> None:
        Path(path).write_bytes(text.encode("utf-8", errors="surrogatepass"))
        try:
            counts[(kind, outcome(lambda: read(path), where or path))] += 1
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


def fuzz_cells(examples: int, folder: Path, counts: Counter, failures: list, rng_seed: int) -> None:
    """A stored cell's bytes cut, overwritten, or given a member that declares far more than it
    holds: the resume computes it again (one warning) or reads it, never fails nor inflates it."""
    from hypothesis import strategies as st

    from absprob.experiments.run.store import Store
    from tests.experiments.run.test_store import CELL, KEY, result

    store = Store(folder / "store", {"a": 1})
    path = store.save_cell(CELL, KEY, result())
    valid = path.read_bytes()

    @seed(rng_seed)
    @settings(max_examples=examples, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(cut=st.integers(0, len(valid)), edits=st.lists(st.tuples(st.integers(0, len(valid) - 1),
                                                                     st.integers(0, 255)), max_size=6))
    def run(cut: int, edits: list[tuple[int, int]]) -> None:
        data = bytearray(valid)
        for at, byte in edits:
            data[at] = byte
        path.write_bytes(bytes(data[:cut] if edits == [] else data))
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        try:
            with time_bound():
                back = store.load_cell(CELL, KEY)
            grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - peak  # kB
            assert grown < 200_000, f"reading a {len(data)}-byte cell grew the process by {grown} kB"
            counts[("stored cell", "ok" if back is not None else "refused")] += 1
        except Exception as e:  # noqa: BLE001 - counted and shown, not raised (no shrinking)
            counts[("stored cell", "FAILED")] += 1
            failures.append(("stored cell", f"cut {cut}, edits {edits}", f"{type(e).__name__}: {e}"[:500]))

    with contextlib.redirect_stderr(io.StringIO()):  # the store's warning for each broken cell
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


def special_destinations(folder: Path, counts: Counter, failures: list) -> None:
    """Every writing option aimed at a destination absprob did not make: each must be refused in
    one line naming it, and left as it was."""
    import socket
    import stat

    made = {"fifo": folder / "out-fifo", "socket": folder / "out-sock", "folder": folder / "out-dir",
            "link": folder / "out-link", "dangling": folder / "out-dangling"}
    os.mkfifo(made["fifo"])
    with socket.socket(socket.AF_UNIX) as server:
        server.bind(str(made["socket"]))
    made["folder"].mkdir()
    (folder / "real.json").write_text("kept")
    made["link"].symlink_to(folder / "real.json")
    made["dangling"].symlink_to(folder / "nowhere.json")
    if os.geteuid() == 0:
        made["device"] = folder / "out-nulldev"
        os.mknod(made["device"], 0o600 | stat.S_IFCHR, os.makedev(1, 3))
    cli = [sys.executable, "-c", "import sys; from absprob.cli import main; sys.exit(main())"]
    for target in made.values():
        before = os.lstat(target)
        for argv in (["plan", "--goals", "S1", "--out", str(target)], ["library", "--goals", "S1", "--delta", "0.5", "--out", str(target)],
                     ["map", "show", "fv2006", "--png", str(target)], ["learn", "--goal", "T1", "--save", str(target)],
                     ["learn", "--goal", "T1", "--png", str(target)]):
            try:
                done = subprocess.run(cli + argv, capture_output=True, text=True, timeout=COMMAND_BOUND)
            except subprocess.TimeoutExpired:
                counts[("special output", "FAILED")] += 1
                failures.append(("special output", " ".join(argv), "hang"))
                continue
            after = os.lstat(target)
            same = (stat.S_IFMT(after.st_mode), after.st_ino, after.st_rdev) == \
                (stat.S_IFMT(before.st_mode), before.st_ino, before.st_rdev)
            ok = done.returncode == 1 and done.stderr.count("\n") == 1 and str(target) in done.stderr and same
            counts[("special output", "refused" if ok else "FAILED")] += 1
            if not ok:
                failures.append(("special output", " ".join(argv), f"status {done.returncode}, untouched {same}: "
                                                                     f"{done.stderr[-400:]}"))
    if (folder / "real.json").read_text() != "kept" or (folder / "nowhere.json").exists():
        counts[("special output", "FAILED")] += 1
        failures.append(("special output", "links", "a link's target was written"))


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
        fuzz_cells(args.examples, folder, counts, failures, args.seed)
        special_files(folder, counts, failures)
        special_destinations(folder, counts, failures)
    fuzz_env(args.examples, counts, failures, args.seed)
    kinds = list(KINDS) + ["stored cell", "special file", "special output", "env arguments", "env reset", "env step"]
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
