"""Where the cells run: joblib with local processes (loky, the default), Ray or Dask.

Every back-end is entered as a context manager that yields a joblib ``parallel_config``; the
runner then only calls ``joblib.Parallel``. Each worker runs its kernels on one numba thread
(the parallelism is over cells), so results never depend on the back-end or worker count.
A back-end whose package is missing names the extra to install; an address that does not
answer fails within a timeout with the address in the message.
"""

from __future__ import annotations

import contextlib
import os
import logging
import socket
from typing import Iterator

import joblib

from ..checks import parse_address
from ..errors import AbsprobError, ParameterError
from .watchdog import watch_parent

BACKENDS = ("loky", "ray", "dask")
CONNECT_TIMEOUT = 10.0  # seconds to wait for a cluster address to answer


class BackendError(AbsprobError):
    """A back-end is not installed or its cluster does not answer."""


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
        # workers end with this process, even when it is killed (experiments/watchdog.py)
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
        import ray
        from ray.util.joblib import register_ray
    except ImportError:
        raise BackendError("the ray back-end needs the ray package: install absprob[ray] "
                           "(pip install 'absprob[ray]')") from None
    if address and address != "auto":  # "auto": Ray finds the cluster of this machine itself
        check_address(address, timeout, default_port=6379)
    started = not ray.is_initialized()
    if started:
        kwargs = {"address": address} if address else {"num_cpus": jobs, "include_dashboard": False}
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
        from distributed import Client, LocalCluster
    except ImportError:
        raise BackendError("the dask back-end needs dask.distributed: install absprob[dask] "
                           "(pip install 'absprob[dask]')") from None
    if address:
        check_address(address, timeout, default_port=8786)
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
