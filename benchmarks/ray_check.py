"""A local multi-node Ray cluster on this machine (a head with no CPUs of its own and worker
nodes of one CPU each, every node its own raylet), the overheads study_costs.py's model takes,
and one study run through it with 1 worker node and then 2, each wall beside the model's.

    PYTHONPATH=src python benchmarks/ray_check.py --out docs/runtime/ray-check.json [--nodes 1,2]

The cluster's processes are ended by their process ids (those whose command line names the
cluster's own temporary folder), never by ``ray stop``, which ends every Ray process of the
machine, other people's clusters too. The study is docs/reproduction/config.toml unless
--config gives another; REPORT.md's "Run time" line gives the run's wall (the report itself
is written after it and is not timed).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RAY = str(Path(sys.executable).with_name("ray"))
RUN_TIME = re.compile(r"^Run time: ([\d.]+) s \((\d+) cells computed", re.M)


def free_ports(count: int) -> list[int]:
    sockets, ports = [], []
    for _ in range(count):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        sockets.append(s)
        ports.append(s.getsockname()[1])
    for s in sockets:
        s.close()
    return ports


def node_ports(ports: list[int]) -> list[str]:
    """A node's own ports (several raylets share this host, so none may be a default)."""
    names = ("--node-manager-port", "--object-manager-port", "--metrics-export-port", "--runtime-env-agent-port",
             "--dashboard-agent-listen-port", "--dashboard-agent-grpc-port")
    out = [f"{name}={port}" for name, port in zip(names, ports)]
    return out + [f"--min-worker-port={ports[6]}", f"--max-worker-port={ports[6] + 40}"]


def worker_range() -> int:
    """The start of 41 free ports in a row (a node's worker ports)."""
    while True:
        base = free_ports(1)[0]
        if base + 40 < 65535 and all(_free(base + i) for i in range(41)):
            return base


def _free(port: int) -> bool:
    with socket.socket() as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


class Cluster:
    """A head and worker nodes started with ``ray start``; :meth:`stop` ends their processes by id."""

    def __init__(self, niceness: int | None = None) -> None:
        self.temp = tempfile.mkdtemp(prefix="rc-", dir="/tmp")  # short: Ray's socket paths
        self.port = free_ports(1)[0]
        self.address = f"127.0.0.1:{self.port}"
        self.nodes = 0
        env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
        if niceness is not None:  # Ray's raylet starts its workers at niceness 15 unless told otherwise
            env["RAY_worker_niceness"] = str(niceness)
        self.env = env
        try:
            self._start(["--head", f"--port={self.port}", "--num-cpus=0", f"--temp-dir={self.temp}",
                         "--include-dashboard=false"])
        except BaseException:
            self.stop()
            raise

    def _start(self, args: list[str]) -> None:
        ports = free_ports(6) + [worker_range()]
        command = [RAY, "start", "--node-ip-address=127.0.0.1", "--disable-usage-stats", *args, *node_ports(ports)]
        done = subprocess.run(command, env=self.env, capture_output=True, text=True, timeout=120)
        if done.returncode != 0:
            raise RuntimeError(f"{' '.join(command)} failed:\n{done.stdout}\n{done.stderr}")

    def add_node(self) -> None:
        self._start([f"--address={self.address}", "--num-cpus=1"])
        self.nodes += 1

    def pids(self) -> list[int]:
        """The processes of this cluster: their command line names its temporary folder."""
        out = []
        for entry in Path("/proc").iterdir():
            if entry.name.isdigit() and int(entry.name) != os.getpid():
                try:
                    line = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
                except OSError:
                    continue
                if self.temp in line or f"--gcs-address=127.0.0.1:{self.port}" in line \
                        or f"--address=127.0.0.1:{self.port}" in line:
                    out.append(int(entry.name))
        return out

    def stop(self) -> list[int]:
        ended = self.pids()
        for sig in (signal.SIGTERM, signal.SIGKILL):
            for pid in self.pids():
                try:
                    os.kill(pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + 10
            while self.pids() and time.monotonic() < deadline:
                time.sleep(0.2)
        shutil.rmtree(self.temp, ignore_errors=True)
        return ended


def nothing(i: int) -> int:
    return i


def measure_overheads(address: str, jobs: int = 400) -> dict:
    """Through the runner's own back-end and dispatcher: Ray's start-up and end per runner
    call; a call of ``run`` with one job (each call is a ``joblib.Parallel`` of its own, so a
    new pool of Ray workers: every planning batch and the learning pay it); and ``jobs``
    no-op jobs in one call, per chunk of 2 per worker (each chunk waits for its last job).
    With one CPU joblib runs the jobs in the driver itself (n_jobs = 1), not on Ray."""
    import joblib

    from absprob.experiments.run.backends import open_backend
    from absprob.experiments.run.runner import _dispatcher

    start = time.perf_counter()
    with open_backend("ray", 1, address) as n:
        opened = time.perf_counter() - start
        run = _dispatcher(n)
        list(run([joblib.delayed(nothing)(0)], desc=None, total=None, progress=False))
        calls = []
        for _ in range(3):
            t = time.perf_counter()
            list(run([joblib.delayed(nothing)(0)], desc=None, total=None, progress=False))
            calls.append(time.perf_counter() - t)
        t = time.perf_counter()
        list(run([joblib.delayed(nothing)(i) for i in range(jobs)], desc=None, total=None, progress=False))
        many = time.perf_counter() - t
        closing = time.perf_counter()
    closed = time.perf_counter() - closing
    calls.sort()
    chunks = -(-jobs // (2 * n))
    return {"workers": n, "startup": opened + closed, "call": calls[len(calls) // 2],
            "chunk": max(0.0, many - calls[len(calls) // 2]) / chunks, "jobs": jobs, "many_seconds": many}


def run_study(address: str, config: str, out: Path) -> dict:
    before = os.getloadavg()
    start = time.perf_counter()
    command = [sys.executable, "-m", "absprob", "reproduce", "--backend", "ray", "--address", address,
               "--config", config, "--out", str(out), "--no-progress"]
    done = subprocess.run(command, capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
    whole = time.perf_counter() - start
    after = os.getloadavg()
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stdout[-2000:]}\n{done.stderr[-4000:]}")
    m = RUN_TIME.search((out / "REPORT.md").read_text(encoding="utf-8"))
    assert m is not None
    return {"command": " ".join(["absprob", *command[3:]]), "run_seconds": float(m[1]), "cells": int(m[2]),
            "with_report_seconds": whole, "load": [before[0], after[0]]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--config", default="docs/reproduction/config.toml")
    parser.add_argument("--nodes", default="1,2", help="worker nodes of each run, comma-separated, increasing")
    parser.add_argument("--overhead-only", action="store_true")
    parser.add_argument("--niceness", type=int, default=None, help="the workers' niceness (Ray's default: 15)")
    parser.add_argument("--append", action="store_true", help="add the runs to --out's (its overhead stays)")
    args = parser.parse_args()
    record: dict = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "cpus": os.cpu_count(),
                    "config": args.config, "runs": []}
    cluster = Cluster(args.niceness)
    try:
        record["head"] = f"ray start --head --port {cluster.port} --num-cpus 0 (and every node its own ports)"
        for nodes in (int(x) for x in args.nodes.split(",")):
            while cluster.nodes < nodes:
                cluster.add_node()
            time.sleep(2)
            overhead = measure_overheads(cluster.address)
            overhead["load"] = os.getloadavg()[0]
            record["overhead"] = overhead  # the model's: measured with the most workers
            result: dict = {"nodes": nodes, "overhead": overhead, "worker_niceness": args.niceness,
                            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
            print(result, flush=True)
            if not args.overhead_only:
                with tempfile.TemporaryDirectory(dir="/tmp") as folder:
                    result.update(run_study(cluster.address, args.config, Path(folder) / "run"))
                print(result, flush=True)
            record["runs"].append(result)
    finally:
        record["ended_pids"] = len(cluster.stop())
        record["left_running"] = len(cluster.pids())
    if args.append:
        earlier = json.loads(Path(args.out).read_text(encoding="utf-8"))
        earlier["runs"] += record["runs"]
        earlier["left_running"] = max(earlier["left_running"], record["left_running"])
        earlier["ended_pids"] += record["ended_pids"]
        record = earlier
    Path(args.out).write_text(json.dumps(record, indent=1) + "\n")
    print(f"ended {record['ended_pids']} processes of the cluster; {record['left_running']} left")


if __name__ == "__main__":
    main()
