"""A reproduction survives being killed: SIGKILL at random moments of a small
``absprob reproduce``, then a resume, gives summary.json byte for byte as an uninterrupted
run, leaves no temporary and no worker behind; a second run on the folder is refused; a
multi-threaded Dask worker gives the same summary; broken stored cells are recomputed."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import absprob
from absprob.errors import ResultsError
from absprob.experiments.run.config import TransferConfig, config_toml
from absprob.experiments.run.lock import FolderLock
from absprob.experiments.run.store import CellResult, Store

from ..conftest import tiny_config

SOURCE = str(Path(absprob.__file__).resolve().parents[1])
SEED = int(os.environ.get("ABSPROB_CRASH_SEED", "20261213"))  # random kill delays, the same on every run


def small():
    """Fig. 10 on one target and the library sizes of the tiny configuration: seconds of work."""
    return tiny_config(experiments=("10", "sizes"), fig10=TransferConfig(targets=("T1",), n=3, executions=6))


def command(config: Path, out: Path) -> list[str]:
    return [sys.executable, "-c", "import sys; from absprob.cli import main; sys.exit(main())", "reproduce",
            "--config", str(config), "--out", str(out), "--jobs", "2", "--no-progress"]


def environment() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = SOURCE + os.pathsep + env.get("PYTHONPATH", "")
    return env


def children_of(pid: int) -> set[int]:
    """Every live descendant of pid (Linux /proc)."""
    parents: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if fields[0] != "Z":
                parents[int(entry.name)] = int(fields[1])
    out, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, parent in parents.items() if parent in frontier} - out
        out |= frontier
    return out


def alive(pids: set[int]) -> set[int]:
    live = set()
    for p in pids:
        try:
            state = Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            live.add(p)
    return live


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The configuration file and summary.json of one uninterrupted run."""
    root = tmp_path_factory.mktemp("reference")
    config = root / "tiny.toml"
    config.write_text(config_toml(small()), encoding="utf-8")
    subprocess.run(command(config, root / "out"), env=environment(), check=True, capture_output=True, timeout=300)
    return config, (root / "out" / "summary.json").read_bytes()


def planned(out: Path) -> bool:
    return any((out / "planning").rglob("*.json"))


def some_cells(out: Path) -> bool:
    return any((out / "cells").rglob("*.npz"))


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="finds the workers through /proc")
def test_killed_runs_resume_to_the_same_summary_without_temporaries_or_orphans(reference, tmp_path):
    # moments chosen by what the run has done, so they fall in planning, among the cells and
    # near a cell write whatever the machine's speed; a random delay after each event
    rng = random.Random(SEED)
    kill_and_resume(reference, tmp_path, [(planned, rng.uniform(0.0, 0.5)), (some_cells, rng.uniform(0.0, 0.3))])


@pytest.mark.long
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="finds the workers through /proc")
def test_a_run_killed_at_many_moments_resumes_to_the_same_summary(reference, tmp_path):
    rng = random.Random(SEED + 1)
    kill_and_resume(reference, tmp_path, [(event, rng.uniform(0.0, 1.0)) for event in (planned, some_cells) * 4])


def kill_and_resume(reference, tmp_path: Path, moments) -> None:
    """Start the run, SIGKILL it ``delay`` s after each ``event`` of ``moments`` (no worker
    may outlive it by 5 s), then resume it: the uninterrupted run's summary, no temporaries."""
    config, expected = reference
    out = tmp_path / "out"
    interrupted = 0
    for event, delay in moments:
        process = subprocess.Popen(command(config, out), env=environment(), stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
        workers: set[int] = set()
        deadline = None
        while process.poll() is None and (deadline is None or time.monotonic() < deadline):
            workers |= children_of(process.pid)
            if deadline is None and event(out):
                deadline = time.monotonic() + delay
            time.sleep(0.02)
        interrupted += process.poll() is None  # killed while working (a fast machine may finish first)
        process.send_signal(signal.SIGKILL)
        process.wait()
        gone_by = time.monotonic() + 5.0  # no worker outlives its parent by more than a few seconds
        while alive(workers) and time.monotonic() < gone_by:
            time.sleep(0.1)
        assert alive(workers) == set(), f"workers alive 5 s after their parent was killed ({event.__name__})"
    done = subprocess.run(command(config, out), env=environment(), capture_output=True, timeout=300, text=True)
    assert done.returncode == 0, done.stderr
    assert interrupted >= 1 and " reused" in done.stdout
    assert (out / "summary.json").read_bytes() == expected
    assert [p for p in out.rglob("*") if p.name.endswith(".tmp")] == []


def test_a_second_run_on_the_folder_is_refused(reference, tmp_path):
    config, _ = reference
    out = tmp_path / "out"
    with FolderLock(out):  # this process holds the folder
        second = subprocess.run(command(config, out), env=environment(), capture_output=True, timeout=120, text=True)
    assert second.returncode == 1
    assert second.stderr.strip().splitlines() == [
        f"absprob reproduce: error: {out}: the output folder {out} is in use by another absprob run "
        f"(process {os.getpid()}): wait for it to finish, or choose another --out"]


def test_dask_worker_with_four_threads_gives_the_same_summary(reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    from absprob.experiments.report.document import write_report
    from absprob.experiments.run.runner import reproduce

    _, expected = reference
    with distributed.LocalCluster(n_workers=1, threads_per_worker=4, processes=True, dashboard_address=None,
                                  silence_logs=50) as cluster:
        summary = reproduce(small(), tmp_path, backend="dask", jobs=1, address=cluster.scheduler_address,
                            progress=False)
    write_report(summary, tmp_path)
    assert (tmp_path / "summary.json").read_bytes() == expected


def test_broken_stored_cells_are_recomputed_naming_the_file(tiny, tmp_path, capsys):
    from absprob.experiments.run.cells import all_cells

    cell = all_cells(tiny)[0]
    key = {"k": 1}
    result = CellResult(np.zeros(cell.episodes), np.zeros(cell.episodes), np.zeros(cell.executions), 5,
                        np.zeros(cell.executions))
    store = Store(tmp_path, tiny.fingerprint())
    path = store.save_cell(cell, key, result)
    assert store.load_cell(cell, key) is not None
    for header in ('{"format": "absprob-results"}', "[1, 2]", "null", '{"checksums": null}'):
        arrays = result.arrays()
        np.savez(path, header=np.array(header), **arrays)
        assert store.load_cell(cell, key) is None
        assert f"absprob: warning: {path}: its header is broken" in capsys.readouterr().err
    path.write_bytes(b"PK\x03\x04 not a zip")
    assert store.load_cell(cell, key) is None
    assert f"{path}: unreadable" in capsys.readouterr().err
    path.unlink()
    path.mkdir()
    with pytest.raises(ResultsError, match=f"{path} is not a regular file"):
        store.load_cell(cell, key)
    store.close()


def _command_line(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode("utf-8", "replace")
    except OSError:
        return ""


# the two agents a raylet starts, as their command lines read: process titles in today's Ray,
# the scripts' paths in older releases (Ray 2.30)
RAY_AGENTS = (("DashboardAgent", "ray/dashboard/agent.py"), ("RuntimeEnvAgent", "runtime_env/agent/main.py"))


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="finds the run's processes through /proc")
def test_no_ray_process_outlives_a_killed_run_by_10_s(tmp_path):
    pytest.importorskip("ray", reason="the ray back-end is not installed (pip install 'absprob[ray]')")
    config = tmp_path / "tiny.toml"
    config.write_text(config_toml(small()), encoding="utf-8")
    process = subprocess.Popen(command(config, tmp_path / "out")[:-3] + ["--jobs", "1", "--backend", "ray", "--no-progress"],
                               env=environment(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    started: set[int] = set()
    try:
        deadline = time.monotonic() + 120
        up = 0  # how many of the two agents have been seen
        while process.poll() is None and time.monotonic() < deadline and up < 2:
            started |= children_of(process.pid)
            lines = [_command_line(p) for p in started]
            up = sum(any(name in line for line in lines for name in names) for names in RAY_AGENTS)
            time.sleep(0.1)
        time.sleep(1.0)  # the reaper looks every 0.5 s: the agents are now on its list
        started |= children_of(process.pid)
        assert process.poll() is None and up == 2, "the run ended before its Ray agents were up"
        process.send_signal(signal.SIGKILL)
        process.wait()
        gone_by = time.monotonic() + 10.0
        while alive(started) and time.monotonic() < gone_by:
            time.sleep(0.2)
        survivors = {p: _command_line(p)[:300] for p in alive(started)}
        assert not survivors, "alive 10 s after the kill:\n" + "\n".join(f"{p}: {c}" for p, c in survivors.items())
    finally:
        process.kill()
        for pid in alive(started):  # the test's own clean-up, whatever the outcome
            os.kill(pid, signal.SIGKILL)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="finds the workers through /proc")
def test_a_killed_worker_ends_the_run_in_one_line_saying_how_to_resume(tmp_path):
    config = tmp_path / "tiny.toml"
    config.write_text(config_toml(small()), encoding="utf-8")
    out = tmp_path / "out"
    process = subprocess.Popen(command(config, out), env=environment(), stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    workers: set[int] = set()
    while process.poll() is None and time.monotonic() < deadline and not workers:
        workers = {p for p in children_of(process.pid) if "popen_loky_posix" in _command_line(p)}
        time.sleep(0.05)
    assert workers, "the run ended before its workers were up"
    os.kill(min(workers), signal.SIGKILL)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 1, stdout
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("absprob reproduce: error: a worker process died during the run "
                                                   "(TerminatedWorkerError: "), stderr
    assert "SIGKILL" in lines[0]
    assert lines[0].endswith(f"start the same command again to resume (absprob reproduce --config {out / 'config.toml'} "
                             f"--out {out})")
