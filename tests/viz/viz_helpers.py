"""Helpers of the replay tests: screen colours, the viewer page, processes and sockets (/proc)."""

from __future__ import annotations

import io
import os
import re
import selectors
import socket
import subprocess
import time
from pathlib import Path

import numpy as np
from PIL import Image

from softslip_viz.scene import COLORS

FINGER_BLUE = (0.15, 0.35, 0.85)  # the URDF's finger_blue

#: JavaScript: true once the replay page has run all its scene commands.
READY_JS = (
    "() => typeof viewer !== 'undefined' && viewer.animator && viewer.animator.duration > 0"
    " && viewer.scene.getObjectByName('box') !== undefined"
    " && viewer.scene.getObjectByName('box').getObjectByName('body') !== undefined"
    " && viewer.scene.getObjectByName('box').getObjectByName('body').children.length > 0"
    " && (window.softslipReplay === undefined || window.softslipReplay.ready === true)"
)


def wait_ready(page, timeout_ms: int = 30_000) -> None:
    """Wait until the page's meshcat viewer holds the replay scene and its animation."""
    page.wait_for_function(READY_JS, timeout=timeout_ms)


def seek(page, time_s: float) -> None:
    """Stop the animation at ``time_s`` (from the run's start) and render that frame."""
    page.evaluate(
        """(t) => { viewer.animator.play(); viewer.animator.pause();
                    viewer.animator.seek(t); viewer.render(); }""",
        time_s,
    )
    # Two animation frames, so that the canvas shows the seeked scene.
    page.evaluate(
        "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))"
    )


def screenshot(page, path: Path | None = None) -> np.ndarray:
    """A screenshot of the page as an (h, w, 3) uint8 array (also saved to ``path``)."""
    png = page.screenshot(path=str(path) if path else None)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def color_mask(
    img: np.ndarray, rgb: tuple[float, float, float], tol: float = 0.045, min_chroma: int = 35
) -> np.ndarray:
    """Pixels whose chromaticity (r, g, b) / (r + g + b) matches ``rgb`` within ``tol``.

    Lambert shading under white light scales a surface colour, so its chromaticity survives
    shading; ``min_chroma`` (max - min channel) drops greys and near-black pixels.
    """
    px = img.astype(float)
    total = px.sum(axis=2, keepdims=True)
    chroma = px / np.maximum(total, 1.0)
    ref = np.asarray(rgb, dtype=float)
    ref = ref / ref.sum()
    close = np.abs(chroma - ref).max(axis=2) < tol
    colourful = (px.max(axis=2) - px.min(axis=2)) > min_chroma
    return close & colourful


def centroid(mask: np.ndarray) -> np.ndarray:
    """(x, y) centroid of the true pixels of a mask."""
    ys, xs = np.nonzero(mask)
    return np.array([xs.mean(), ys.mean()])


def box_mask(img: np.ndarray) -> np.ndarray:
    return color_mask(img, COLORS["box"])


def finger_mask(img: np.ndarray) -> np.ndarray:
    return color_mask(img, FINGER_BLUE)


def project(page, name: str) -> np.ndarray:
    """Screen position (CSS pixels) of the world origin of the scene node ``name``."""
    xy = page.evaluate(
        """(name) => {
            const o = viewer.scene.getObjectByName(name);
            o.updateMatrixWorld(true);
            const p = new o.position.constructor();
            o.getWorldPosition(p);
            p.project(viewer.camera);
            const c = viewer.renderer.domElement;
            const w = c.clientWidth, h = c.clientHeight;
            return [(p.x + 1) / 2 * w, (1 - p.y) / 2 * h];
        }""",
        name,
    )
    return np.asarray(xy, dtype=float)


# --- processes and sockets -------------------------------------------------------------------


def pid_alive(pid: int) -> bool:
    """Whether ``pid`` exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            state = f.read().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False
    return state not in ("Z", "X")


def wait_gone(pid: int, timeout: float = 10.0) -> bool:
    """Wait until ``pid`` is gone; return whether it is."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not pid_alive(pid):
            return True
        time.sleep(0.05)
    return not pid_alive(pid)


def bridge_pids(parent_pid: int) -> list[int]:
    """Pids of softslip_viz meshcat servers started by process ``parent_pid``."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                args = f.read().split(b"\0")
        except OSError:
            continue
        if any(a.endswith(b"_bridge.py") for a in args) and str(parent_pid).encode() in args:
            i = args.index(b"--parent-pid") if b"--parent-pid" in args else -1
            if i >= 0 and args[i + 1] == str(parent_pid).encode() and pid_alive(int(entry)):
                found.append(int(entry))
    return found


def _socket_inodes(pid: int) -> set[str]:
    inodes = set()
    try:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            m = re.fullmatch(r"socket:\[(\d+)\]", target)
            if m:
                inodes.add(m.group(1))
    except OSError:
        pass
    return inodes


def _hex_addr(hexaddr: str) -> str:
    if len(hexaddr) == 8:
        return socket.inet_ntop(socket.AF_INET, bytes.fromhex(hexaddr)[::-1])
    raw = bytes.fromhex(hexaddr)
    words = b"".join(raw[i : i + 4][::-1] for i in range(0, 16, 4))
    return socket.inet_ntop(socket.AF_INET6, words)


def listening_sockets(pid: int | None = None) -> list[tuple[str, int]]:
    """(address, port) of TCP sockets in LISTEN state (of process ``pid`` only, if given)."""
    inodes = _socket_inodes(pid) if pid is not None else None
    out = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            with open(table) as f:
                rows = f.read().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            cols = row.split()
            local, state, inode = cols[1], cols[3], cols[9]
            if state != "0A":  # TCP_LISTEN
                continue
            if inodes is not None and inode not in inodes:
                continue
            addr, port = local.split(":")
            out.append((_hex_addr(addr), int(port, 16)))
    return out


def port_listening(port: int) -> bool:
    """Whether any process on this machine listens on TCP ``port``."""
    return any(p == port for _, p in listening_sockets())


def non_loopback_addresses() -> list[str]:
    """This machine's IPv4 / IPv6 addresses other than loopback (``hostname -I``, UDP trick)."""
    found: list[str] = []
    try:
        out = subprocess.run(
            ["hostname", "-I"], capture_output=True, text=True, timeout=5, check=False
        ).stdout
        found += out.split()
    except (OSError, subprocess.SubprocessError):
        pass
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.connect(("192.0.2.1", 9))  # TEST-NET-1: no packet is sent by a UDP connect
            found.append(s.getsockname()[0])
    except OSError:
        pass
    keep = []
    for addr in found:
        addr = addr.split("%")[0]
        if addr.startswith("127.") or addr in ("::1", "0.0.0.0", "::") or addr.startswith("fe80"):
            continue
        if addr not in keep:
            keep.append(addr)
    return keep


def read_line(proc: subprocess.Popen, pattern: str, timeout: float = 30.0) -> re.Match:
    """Read ``proc.stdout`` (bytes) until a line matches ``pattern``; fail after ``timeout``."""
    assert proc.stdout is not None
    deadline = time.monotonic() + timeout
    buffer = b""
    seen = []
    with selectors.DefaultSelector() as sel:
        sel.register(proc.stdout, selectors.EVENT_READ)
        while time.monotonic() < deadline:
            if not sel.select(timeout=0.2):
                if proc.poll() is not None:
                    break
                continue
            chunk = os.read(proc.stdout.fileno(), 4096)
            if not chunk:
                break
            buffer += chunk
            *lines, buffer = buffer.split(b"\n")
            for line in lines:
                text = line.decode("utf-8", "replace")
                seen.append(text)
                m = re.search(pattern, text)
                if m:
                    return m
    raise AssertionError(f"no line matching {pattern!r} within {timeout} s; stdout: {seen}")
