"""Where the cells run: joblib with local processes (loky, the default), Ray or Dask.

Every back-end is entered as a context manager that yields a joblib ``parallel_config``; the
runner then only calls ``joblib.Parallel``. Each worker runs its kernels on one numba thread
(the parallelism is over cells), so results never depend on the back-end or worker count.
A back-end whose package is missing names the extra to install; an address where nothing
listens, or something other than a Dask scheduler or a Ray head, fails within a timeout with
the address in the message. A worker that dies under a job is reported by :func:`lost_worker`
(the runner turns it into one line), and a local Ray cluster is ended by a reaper process if
this one is killed (experiments/run/reaper.py).
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import queue
import shutil
import logging
import socket
import tempfile
import threading
import time
from typing import Any, Callable, Coroutine, Iterator

import joblib

from ...support.checks import parse_address
from ...errors import AbsprobError, ParameterError
from .reaper import Reaper
from .watchdog import watch_parent

BACKENDS = ("loky", "ray", "dask")
CONNECT_TIMEOUT = 10.0  # seconds to wait for a cluster address to answer


class BackendError(AbsprobError):
    """A back-end is not installed, its cluster does not answer, or a worker died."""


# what each back-end raises when a worker process dies under a job (matched by name: the
# back-end's package need not be importable to recognise its errors)
LOST_WORKER = {"TerminatedWorkerError", "BrokenProcessPool", "KilledWorker", "WorkerCrashedError", "RayActorError",
               "ActorDiedError", "NodeDiedError", "LocalRayletDiedError", "ActorUnavailableError"}


def lost_worker(error: BaseException) -> str | None:
    """A short account of a worker's death when ``error`` reports one, else None."""
    if not any(kind.__name__ in LOST_WORKER for kind in type(error).__mro__):
        return None
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    detail = next((line for line in lines if "exit code" in line), lines[0] if lines else "")
    return f"{type(error).__name__}: {detail[:200]}" if detail else type(error).__name__


@contextlib.contextmanager
def open_backend(name: str = "loky", jobs: int = 1, address: str | None = None,
                 timeout: float = CONNECT_TIMEOUT) -> Iterator[int]:
    """Enter a joblib back-end; yields the number of parallel jobs to ask joblib for."""
    if name not in BACKENDS:
        raise ParameterError(f"--backend = {name!r} is unknown (choose from {', '.join(BACKENDS)})")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ParameterError(f"--jobs = {jobs!r} must be an integer >= 1")
    if name == "loky":
        if address:
            raise ParameterError(f"--address = {address!r} needs --backend ray or dask (loky runs on this machine)")
        # workers end with this process, even when it is killed (experiments/run/watchdog.py)
        with joblib.parallel_config(backend="loky", n_jobs=jobs, inner_max_num_threads=1,
                                    initializer=watch_parent, initargs=(os.getpid(),)):
            yield jobs
    elif name == "ray":
        with _ray(jobs, address, timeout) as n:
            yield n
    else:
        with _dask(jobs, address, timeout) as n:
            yield n


@contextlib.contextmanager
def _ray(jobs: int, address: str | None, timeout: float) -> Iterator[int]:
    try:
        # optional: the extra absprob[ray]
        import ray
        from ray.util.joblib import register_ray
    except ImportError:
        raise BackendError("the ray back-end needs the ray package: install absprob[ray] "
                           "(pip install 'absprob[ray]')") from None
    if address and address != "auto":  # "auto": Ray finds the cluster of this machine itself
        deadline = time.monotonic() + timeout  # both checks together: an answer or a refusal within timeout
        port = 10001 if address.startswith("ray://") else 6379  # Ray Client's port, the head's (GCS) port
        check_address(address, timeout, default_port=port)
        check_ray_head(address, deadline, default_port=port)
    started = not ray.is_initialized()
    local = started and not address
    # a local cluster is a tree of processes under this one: the reaper ends them if this one is killed,
    # and its session files (logs, sockets, spilled objects) go to a folder of ours, removed at the end
    reaper = Reaper() if local else None
    temporary = tempfile.mkdtemp(prefix=RAY_TEMP_PREFIX, dir=_ray_base()) if local else None
    try:
        if started:
            kwargs = ({"address": address} if address else
                      {"num_cpus": jobs, "include_dashboard": False, "_temp_dir": temporary})
            try:
                ray.init(log_to_driver=False, configure_logging=False,
                         runtime_env={"env_vars": {"NUMBA_NUM_THREADS": "1"}}, **kwargs)
            except Exception as e:  # ray raises ConnectionError, RuntimeError, ... on a bad cluster
                raise BackendError(f"cannot start or reach Ray{f' at {address}' if address else ''}: {e}") from None
        _quiet_ray_pool()
        register_ray()
        try:
            n = jobs if not address else max(1, int(ray.cluster_resources().get("CPU", jobs)))
            with joblib.parallel_config(backend="ray", n_jobs=n):
                yield n
        finally:
            if started:
                ray.shutdown()
    finally:
        if reaper is not None:
            reaper.stop()
        if temporary is not None:
            shutil.rmtree(temporary, ignore_errors=True)


RAY_TEMP_PREFIX = "absprob-ray-"
"""The prefix of the temporary folder of a local Ray cluster of ours (removed when the run ends)."""


def _ray_base() -> str | None:
    """Where Ray itself would put its files (RAY_TMPDIR, else /tmp): its socket paths must stay
    under the 107 bytes of AF_UNIX, which a long TMPDIR would pass."""
    base = os.environ.get("RAY_TMPDIR") or "/tmp"
    return base if os.path.isdir(base) else None
RAY_POOL_LOGGER = "ray.util.multiprocessing.pool"
RAY_CONTEXT_WARNING = "The 'context' argument is not supported"


def _drop_context_warning(record: logging.LogRecord) -> bool:
    return not str(record.msg).startswith(RAY_CONTEXT_WARNING)


def _quiet_ray_pool() -> None:
    """joblib hands Ray's Pool a multiprocessing context, which Ray ignores but warns about on
    every run; the warning says nothing to an absprob user, so it is dropped (only it)."""
    logger = logging.getLogger(RAY_POOL_LOGGER)
    if _drop_context_warning not in logger.filters:
        logger.addFilter(_drop_context_warning)


@contextlib.contextmanager
def _dask(jobs: int, address: str | None, timeout: float) -> Iterator[int]:
    try:
        from distributed import Client, LocalCluster  # optional: the extra absprob[dask]
    except ImportError:
        raise BackendError("the dask back-end needs dask.distributed: install absprob[dask] "
                           "(pip install 'absprob[dask]')") from None
    if address:
        deadline = time.monotonic() + timeout  # both checks together: an answer or a refusal within timeout
        check_address(address, timeout, default_port=8786)
        check_dask_scheduler(address, deadline)
    cluster = None
    try:
        if address:
            client = Client(address, timeout=f"{timeout}s")
        else:
            cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=50)
            client = Client(cluster, timeout=f"{timeout}s")
    except (OSError, TimeoutError) as e:
        if cluster is not None:
            cluster.close()
        raise BackendError(f"cannot reach the Dask scheduler{f' at {address}' if address else ''}: {e}") from None
    try:
        n = max(1, sum(client.nthreads().values())) if address else jobs
        with joblib.parallel_config(backend="dask", n_jobs=n):
            yield n
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def check_address(address: str, timeout: float, default_port: int) -> None:
    """Fail fast, naming the address, when nothing listens there."""
    host, port = parse_address(address, default_port=default_port)
    try:
        socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as e:
        raise BackendError(f"--address {address}: the host name {host!r} does not resolve ({e.strerror or e})") from None
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except ConnectionRefusedError:
        raise BackendError(f"--address {address}: {host} refuses connections on port {port} "
                           "(nothing listens there)") from None
    except TimeoutError:
        raise BackendError(f"--address {address}: nothing answers at {host}:{port} within {timeout:g} s") from None
    except OSError as e:
        raise BackendError(f"--address {address}: cannot connect to {host}:{port} ({e.strerror or e})") from None


# the opening of an HTTP/2 connection (RFC 9113, 3.4): the preface and an empty SETTINGS frame
HTTP2_PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + bytes([0, 0, 0, 4, 0, 0, 0, 0, 0])


def check_ray_head(address: str, deadline: float, default_port: int = 6379) -> None:
    """Fail by ``deadline`` (a ``time.monotonic()``), naming the address, unless a gRPC server
    answers there, as Ray's head (GCS) and Ray Client servers are: one answers the opening of
    an HTTP/2 connection with a SETTINGS frame. ``ray.init`` would wait minutes on anything else
    (an HTTP/1 server's reply, junk, silence)."""
    host, port = parse_address(address, default_port=default_port)
    head = b""
    try:
        with socket.create_connection((host, port), timeout=max(0.05, deadline - time.monotonic())) as peer:
            peer.sendall(HTTP2_PREFACE)
            while len(head) < 9:  # a frame header: length (3 bytes), type, flags, stream (4 bytes)
                peer.settimeout(max(0.05, deadline - time.monotonic()))
                chunk = peer.recv(9 - len(head))
                if not chunk:
                    break
                head += chunk
    except TimeoutError:
        raise BackendError(f"--address {address}: something listens there, but no Ray head answered in time") from None
    except OSError as e:
        raise BackendError(f"--address {address}: cannot talk to {host}:{port} ({e.strerror or e})") from None
    if len(head) < 9 or head[3] != 0x04 or head[4] & 0x01:  # the server's first frame: SETTINGS, not an ACK
        raise BackendError(f"--address {address}: what answers there is not a Ray head (no gRPC server; it "
                           f"answered {head[:24]!r})") from None


def check_dask_scheduler(address: str, deadline: float) -> None:
    """Fail by ``deadline`` (a ``time.monotonic()``), naming the address, unless a Dask scheduler
    answers there: a server of another kind may never answer Dask's handshake (an HTTP server
    waits for its request line) or answer bytes Dask cannot parse."""
    from distributed.comm import connect  # optional: the extra absprob[dask]

    timeout = max(0.1, deadline - time.monotonic())

    async def identity() -> object:
        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    async def bounded() -> object:
        return await asyncio.wait_for(identity(), max(0.05, timeout - 0.05))

    answer = _in_own_loop(bounded, timeout)
    if isinstance(answer, TimeoutError) or answer is _NO_ANSWER:
        raise BackendError(f"--address {address}: something listens there, but no Dask scheduler answered in "
                           "time") from None
    if isinstance(answer, BaseException):
        why = str(answer).splitlines()[0][:120] if str(answer) else type(answer).__name__
        raise BackendError(f"--address {address}: what answers there is not a Dask scheduler ({why})") from None
    if not isinstance(answer, dict) or answer.get("type") != "Scheduler":
        kind = answer.get("type") if isinstance(answer, dict) else type(answer).__name__
        raise BackendError(f"--address {address}: what answers there is not a Dask scheduler (a {kind})") from None


_NO_ANSWER = object()


def _in_own_loop(make: Callable[[], Coroutine[Any, Any, object]], wait: float) -> object:
    """The result (or the exception) of a coroutine run in its own event loop on a daemon
    thread, or _NO_ANSWER after ``wait`` seconds: the caller may be in a running loop itself,
    and a peer that never answers must not hold the process at exit."""

    out: queue.Queue = queue.Queue()

    def run() -> None:
        try:
            out.put(asyncio.run(make()))
        except BaseException as e:  # handed to the caller, which names it
            out.put(e)

    threading.Thread(target=run, name="absprob-address-check", daemon=True).start()
    try:
        return out.get(timeout=wait)
    except queue.Empty:
        return _NO_ANSWER
