"""No meshcat server outlives its command: normal end, Ctrl-C, SIGTERM, SIGKILL, exceptions.

The CLI runs as ``python -m softslip_viz`` in a subprocess; its server is found in /proc by its
command line (``_bridge.py --parent-pid <cli pid>``), its ports in /proc/net/tcp.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from viz_helpers import (
    bridge_pids,
    listening_sockets,
    port_listening,
    read_line,
    wait_gone,
)

import softslip_viz
from softslip_viz import serve, write_static_html
from softslip_viz.server import _LIVE, MeshcatServer

REPO = Path(__file__).resolve().parents[2]
URL = r"http://127\.0\.0\.1:(\d+)/static/"


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(REPO / "src"), str(REPO / "viz"), env.get("PYTHONPATH", "")) if p
    )
    return env


@contextlib.contextmanager
def cli(*args: str) -> Iterator[subprocess.Popen]:
    """``python -m softslip_viz ARGS`` in its own session; killed (group) if a test fails."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "softslip_viz", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=_env(),
        start_new_session=True,
    )
    try:
        yield proc
    finally:
        if proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
        for pid in bridge_pids(proc.pid):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(pid, signal.SIGKILL)
        proc.wait(timeout=30)
        proc.stdout.close()
        proc.stderr.close()


def _started(proc: subprocess.Popen) -> tuple[int, list[int]]:
    """Wait for the URL line; return the server pid and its listening ports."""
    port = int(read_line(proc, URL, timeout=45).group(1))
    (server,) = bridge_pids(proc.pid)
    ports = [p for _, p in listening_sockets(server)]
    assert port in ports and len(ports) == 2
    return server, ports


def _assert_cleaned(server: int, ports: list[int]) -> None:
    assert wait_gone(server, timeout=10), f"meshcat server {server} outlived the command"
    # the kernel may list a dead process's listening sockets for a moment (seen once in CI
    # under load): poll, bounded, instead of one snapshot
    deadline = time.monotonic() + 10.0
    while any(port_listening(p) for p in ports) and time.monotonic() < deadline:
        time.sleep(0.1)
    still = [p for p in ports if port_listening(p)]
    assert not still, f"ports {still} still listening 10 s after the server exited"


def test_normal_end_stops_the_server(run_dir):
    with cli(str(run_dir), "--timeout", "1") as proc:
        server, ports = _started(proc)
        assert proc.wait(timeout=30) == 0
        _assert_cleaned(server, ports)


@pytest.mark.parametrize(
    ("sig", "code", "word"),
    [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")],
)
def test_signal_stops_the_server(run_dir, sig, code, word):
    with cli(str(run_dir), "--timeout", "60") as proc:
        server, ports = _started(proc)
        os.kill(proc.pid, sig)  # Ctrl-C in a terminal sends SIGINT to the CLI
        assert proc.wait(timeout=30) == code
        assert word in proc.stderr.read().decode()
        _assert_cleaned(server, ports)


def test_server_exits_when_its_parent_is_killed(run_dir):
    with cli(str(run_dir), "--timeout", "60") as proc:
        server, ports = _started(proc)
        os.kill(proc.pid, signal.SIGKILL)  # no cleanup code runs in the CLI
        proc.wait(timeout=30)
        _assert_cleaned(server, ports)


def test_error_after_the_server_started(scratch_run):
    """An unknown tip frame fails in build_scene, after the server started: exit 2, none left."""
    import json

    summary = json.loads((scratch_run / "summary.json").read_text())
    summary["scene"]["finger"]["tip_frame"] = "no_such_frame"
    (scratch_run / "summary.json").write_text(json.dumps(summary))
    with cli(str(scratch_run), "--timeout", "30") as proc:
        assert proc.wait(timeout=60) == 2
        err = proc.stderr.read().decode().strip().splitlines()
        assert len(err) == 1 and "'no_such_frame'" in err[0], err
        assert err[0].startswith("softslip replay: error: ")
        assert bridge_pids(proc.pid) == []


# --- in-process: the same guarantees for the Python API ---------------------------------------


def _spy_servers() -> list[MeshcatServer]:
    return list(_LIVE)


def test_exception_inside_serve(run_dir):
    with pytest.raises(RuntimeError, match="boom"), serve(run_dir) as live:
        pid, ports = live.server_pid, [p for _, p in listening_sockets(live.server_pid)]
        raise RuntimeError("boom")
    _assert_cleaned(pid, ports)
    assert not _LIVE


@pytest.mark.parametrize("exc", [RuntimeError("scene failed"), KeyboardInterrupt()])
def test_failure_while_building_the_live_scene(run_dir, monkeypatch, exc):
    seen: list[tuple[int, list[int]]] = []

    def failing_build(vis, run):
        (server,) = _spy_servers()
        seen.append((server.pid, [p for _, p in listening_sockets(server.pid)]))
        raise exc

    monkeypatch.setattr(softslip_viz.live, "build_scene", failing_build)
    with pytest.raises(type(exc)):
        softslip_viz.LiveReplay(run_dir).start()
    ((pid, ports),) = seen
    _assert_cleaned(pid, ports)


def test_failure_while_writing_html(run_dir, monkeypatch, tmp_path):
    seen: list[tuple[int, list[int]]] = []

    def failing_animate(vis, run, fps):
        (server,) = _spy_servers()
        seen.append((server.pid, [p for _, p in listening_sockets(server.pid)]))
        raise RuntimeError("animation failed")

    monkeypatch.setattr(softslip_viz.static, "animate", failing_animate)
    target = tmp_path / "out.html"
    with pytest.raises(RuntimeError, match="animation failed"):
        write_static_html(run_dir, target)
    ((pid, ports),) = seen
    _assert_cleaned(pid, ports)
    assert not target.exists() and not list(tmp_path.glob(".*.tmp"))


def test_write_static_html_stops_its_server(run_dir, tmp_path, monkeypatch):
    started: list[MeshcatServer] = []
    real_start = MeshcatServer.start

    def spy(self):
        started.append(self)
        return real_start(self)

    monkeypatch.setattr(MeshcatServer, "start", spy)
    out = write_static_html(run_dir, tmp_path / "a" / "b.html")
    assert out.is_file()
    (server,) = started
    assert server.proc is not None and server.proc.returncode is not None
    assert wait_gone(server.proc.pid)
    assert not port_listening(server.http_port) and not port_listening(server.zmq_port)
