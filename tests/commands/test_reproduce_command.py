"""``absprob reproduce``: a tiny run through the command line, and its bad-input errors."""

from __future__ import annotations

import sys
import time

import pytest

from absprob.cli import main
from absprob.experiments.run.config import save_config

from ..experiments.conftest import tiny_config


def _error(capsys, argv) -> str:
    assert main(argv) == 1
    return capsys.readouterr().err


def test_tiny_run_through_the_command(tmp_path, capsys):
    save_config(tiny_config(experiments=("10", "sizes")), tmp_path / "c.toml")
    out = tmp_path / "out"
    assert main(["reproduce", "--config", str(tmp_path / "c.toml"), "--out", str(out), "--jobs", "1", "--no-progress"]) == 0
    printed = capsys.readouterr().out
    # before the work: the scale and its size (7 methods x 2 targets x 2 orderings of 3 executions of 40 episodes)
    assert printed.splitlines()[0] == ("scale quick, experiments 10, sizes: 28 cells, 84 learning executions, "
                                       "3,360 episodes in all")
    assert "report:" in printed
    assert (out / "REPORT.md").exists() and (out / "config.toml").exists()
    assert "Fig. 10: the generalized policy is best on average" in (out / "REPORT.md").read_text()
    # the same folder with another configuration is refused, naming what differs
    save_config(tiny_config(experiments=("10",), seed=8), tmp_path / "d.toml")
    err = _error(capsys, ["reproduce", "--config", str(tmp_path / "d.toml"), "--out", str(out), "--no-progress"])
    assert "holds results of another configuration (seed: 8 here, 7 there)" in err


def test_bad_config_key(tmp_path, capsys):
    (tmp_path / "c.toml").write_text("[fig10]\nexecutionz = 3\n")
    err = _error(capsys, ["reproduce", "--config", str(tmp_path / "c.toml"), "--out", str(tmp_path / "o")])
    assert f"absprob reproduce: error: {tmp_path / 'c.toml'}:2: unknown key 'fig10.executionz'" in err


def test_unknown_experiment(tmp_path, capsys):
    err = _error(capsys, ["reproduce", "--experiments", "10,13", "--out", str(tmp_path / "o")])
    assert "--experiments: unknown experiment '13' (choose from 10, 11, 12, sizes)" in err


def test_unknown_method_in_config(tmp_path, capsys):
    (tmp_path / "c.toml").write_text('[fig12]\nmethods = ["generalized", "L33"]\n')
    err = _error(capsys, ["reproduce", "--config", str(tmp_path / "c.toml"), "--out", str(tmp_path / "o")])
    assert "fig12.methods: unknown method 'L33'" in err


@pytest.mark.parametrize(("backend", "module", "extra"), [("ray", "ray", "absprob[ray]"), ("dask", "distributed", "absprob[dask]")])
def test_missing_backend_names_the_extra(tmp_path, capsys, monkeypatch, backend, module, extra):
    monkeypatch.setitem(sys.modules, module, None)  # makes `import module` fail as if not installed
    save_config(tiny_config(experiments=("sizes",)), tmp_path / "c.toml")
    err = _error(capsys, ["reproduce", "--config", str(tmp_path / "c.toml"), "--backend", backend, "--out", str(tmp_path / "o")])
    assert f"install {extra}" in err


def test_address_that_does_not_answer(tmp_path, capsys):
    pytest.importorskip("distributed", reason="the dask back-end is not installed (pip install 'absprob[dask]')")
    save_config(tiny_config(experiments=("sizes",)), tmp_path / "c.toml")
    start = time.perf_counter()
    err = _error(capsys, ["reproduce", "--config", str(tmp_path / "c.toml"), "--backend", "dask",
                          "--address", "tcp://127.0.0.1:9", "--out", str(tmp_path / "o")])
    assert "--address tcp://127.0.0.1:9: 127.0.0.1 refuses connections on port 9 (nothing listens there)" in err
    assert time.perf_counter() - start < 15


def test_address_whose_name_does_not_resolve_says_so():
    from absprob.experiments.run.backends import BackendError, check_address

    with pytest.raises(BackendError, match="the host name 'no-such-host.invalid' does not resolve"):
        check_address("tcp://no-such-host.invalid:8786", 1.0, default_port=8786)


def test_rays_context_warning_is_dropped_and_other_records_kept(caplog):
    import logging

    from absprob.experiments.run.backends import RAY_POOL_LOGGER, _quiet_ray_pool

    _quiet_ray_pool()
    logger = logging.getLogger(RAY_POOL_LOGGER)
    with caplog.at_level(logging.WARNING, logger=RAY_POOL_LOGGER):
        logger.warning("The 'context' argument is not supported using ray. Please refer to the documentation")
        logger.warning("another warning")
    assert [r.getMessage() for r in caplog.records] == ["another warning"]


def test_address_needs_a_cluster_backend(tmp_path, capsys):
    err = _error(capsys, ["reproduce", "--address", "127.0.0.1:6379", "--out", str(tmp_path / "o")])
    assert "needs --backend ray or dask" in err


def _serve(handler) -> tuple[str, object]:
    """A server of another kind on 127.0.0.1 (a free port), answering each connection with ``handler``."""
    import socket
    import threading

    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen()

    def accept() -> None:
        while True:
            try:
                connection, _ = listener.accept()
            except OSError:
                return
            threading.Thread(target=serve, args=(connection,), daemon=True).start()

    def serve(connection) -> None:
        try:
            handler(connection)
        except OSError:  # the client hung up first
            pass

    threading.Thread(target=accept, daemon=True).start()
    return f"tcp://127.0.0.1:{listener.getsockname()[1]}", listener


def _http(connection) -> None:
    """What an HTTP server does: wait for a request line, answer it."""
    with connection:
        data = b""
        while b"\r\n" not in data:
            chunk = connection.recv(4096)
            if not chunk:
                return
            data += chunk
        connection.sendall(b"HTTP/1.0 400 Bad Request\r\n\r\n")


def _junk(connection) -> None:
    with connection:
        connection.sendall(b"\xff" * 64 + b"junk" * 256)
        connection.recv(4096)


@pytest.mark.parametrize("server", [_http, _junk])
def test_an_address_answered_by_something_else_is_refused_in_time(server):
    pytest.importorskip("distributed", reason="the dask back-end is not installed (pip install 'absprob[dask]')")
    from absprob.experiments.run.backends import BackendError, open_backend

    address, listener = _serve(server)
    start = time.perf_counter()
    try:
        with pytest.raises(BackendError) as caught:  # a short timeout, for the test's run time (the command's is 10 s)
            with open_backend("dask", 1, address, timeout=2.0):
                pass
    finally:
        listener.close()
    assert time.perf_counter() - start < 3.5
    expected = "no Dask scheduler answered in time" if server is _http else "is not a Dask scheduler"
    assert str(caught.value).startswith(f"--address {address}: ") and expected in str(caught.value)


def test_junk_at_the_address_is_one_line_through_the_command(tmp_path, capsys):
    pytest.importorskip("distributed", reason="the dask back-end is not installed (pip install 'absprob[dask]')")
    from absprob.experiments.run.backends import CONNECT_TIMEOUT

    address, listener = _serve(_junk)
    save_config(tiny_config(experiments=("sizes",)), tmp_path / "c.toml")
    try:
        err = _error(capsys, ["reproduce", "--config", str(tmp_path / "c.toml"), "--backend", "dask",
                              "--address", address, "--out", str(tmp_path / "o")])
    finally:
        listener.close()
    assert err.splitlines() == [f"absprob reproduce: error: --address {address}: what answers there is not a Dask "
                                "scheduler (Maximum allowed dimension exceeded)"]
    assert CONNECT_TIMEOUT == 10.0  # the promise of docs/experiments.md


def _grpc(connection) -> None:
    """What a gRPC server (Ray's head) does first: its SETTINGS frame."""
    with connection:
        connection.sendall(bytes([0, 0, 0x18, 4, 0, 0, 0, 0, 0]))
        connection.recv(4096)


@pytest.mark.parametrize("server", [_http, _junk, _grpc])
def test_a_ray_address_must_answer_as_a_grpc_server(server):
    from absprob.experiments.run.backends import BackendError, check_ray_head

    address, listener = _serve(server)
    start = time.perf_counter()
    try:
        if server is _grpc:
            check_ray_head(address.removeprefix("tcp://"), time.monotonic() + 2.0)
        else:
            with pytest.raises(BackendError) as caught:
                check_ray_head(address.removeprefix("tcp://"), time.monotonic() + 2.0)
            assert str(caught.value).startswith(f"--address {address.removeprefix('tcp://')}: what answers there is "
                                                "not a Ray head (no gRPC server; it answered b")
    finally:
        listener.close()
    assert time.perf_counter() - start < 2.5


def test_a_silent_ray_address_is_refused_by_the_deadline():
    from absprob.experiments.run.backends import BackendError, check_ray_head

    address, listener = _serve(lambda connection: time.sleep(5) or connection.close())
    start = time.perf_counter()
    try:
        with pytest.raises(BackendError, match="something listens there, but no Ray head answered in time"):
            check_ray_head(address, time.monotonic() + 1.0)
    finally:
        listener.close()
    assert time.perf_counter() - start < 1.5


def test_a_broken_run_folder_is_refused_in_one_line(tmp_path, capsys):
    import os

    save_config(tiny_config(experiments=("sizes",)), tmp_path / "c.toml")
    out = tmp_path / "o"
    out.mkdir()
    os.mkfifo(out / ".lock")
    argv = ["reproduce", "--config", str(tmp_path / "c.toml"), "--out", str(out), "--no-progress"]
    assert _error(capsys, argv).splitlines() == [
        f"absprob reproduce: error: {out / '.lock'}: the lock file {out / '.lock'} is a pipe, device or socket, "
        "not a regular file: remove it, and start the run again"]
    (out / ".lock").unlink()
    (out / "cells").write_text("not a folder")
    assert _error(capsys, argv).splitlines() == [
        f"absprob reproduce: error: {out / 'cells'}: a file stands where absprob keeps a folder: move it away, "
        "or choose another --out"]
