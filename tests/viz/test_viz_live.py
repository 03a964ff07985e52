"""The live viewer: renders the scene at 127.0.0.1, refuses other addresses, stops cleanly."""

from __future__ import annotations

import re
import socket

import numpy as np
import pytest
from viz_helpers import (
    box_mask,
    centroid,
    finger_mask,
    listening_sockets,
    non_loopback_addresses,
    pid_alive,
    port_listening,
    screenshot,
    seek,
    wait_gone,
    wait_ready,
)

from softslip_viz import load_run, serve, write_static_html


def test_live_viewer_renders_the_same_scene(page, run_dir, artifacts, tmp_path):
    run = load_run(run_dir)
    with serve(run_dir) as live:
        assert re.fullmatch(r"http://127\.0\.0\.1:\d+/static/", live.url)
        pid = live.server_pid
        ports = [port for _, port in listening_sockets(pid)]
        page.goto(live.url)
        wait_ready(page)
        assert page.evaluate("() => viewer.animator.duration") == pytest.approx(run.duration)
        seek(page, run.duration)
        live_img = screenshot(page, artifacts / "replay_live.png")
    assert wait_gone(pid), "the meshcat server outlived serve()"
    assert ports and not any(port_listening(p) for p in ports)

    # the static page of the same run, at the same time, shows the same picture
    html = write_static_html(run_dir, tmp_path / "replay.html")
    page.goto(html.as_uri())
    wait_ready(page)
    seek(page, run.duration)
    static_img = screenshot(page)
    assert finger_mask(live_img).sum() > 200 and box_mask(live_img).sum() > 500
    shift = np.linalg.norm(centroid(box_mask(live_img)) - centroid(box_mask(static_img)))
    assert shift < 2.0, f"live and static box differ by {shift:.1f} px"
    f_live, f_static = finger_mask(live_img).sum(), finger_mask(static_img).sum()
    assert abs(f_live - f_static) <= 0.05 * f_static


def test_server_listens_on_loopback_only(run_dir):
    with serve(run_dir) as live:
        server = live.server
        socks = listening_sockets(live.server_pid)  # from /proc/net/tcp{,6}
        assert sorted(p for _, p in socks) == sorted([server.http_port, server.zmq_port])
        assert {addr for addr, _ in socks} == {"127.0.0.1"}, socks
        for _, port in socks:  # reachable on loopback ...
            socket.create_connection(("127.0.0.1", port), timeout=5).close()
        addresses = non_loopback_addresses()
        print(f"non-loopback addresses tried: {addresses or 'none on this machine'}")
        for addr in addresses:  # ... and refused on every other address of this machine
            for _, port in socks:
                with pytest.raises(ConnectionRefusedError):
                    socket.create_connection((addr, port), timeout=5).close()
        assert pid_alive(live.server_pid)
