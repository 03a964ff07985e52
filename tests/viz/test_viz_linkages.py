"""Every shipped finger's run replays in a real browser (the replay test, once per finger)."""

from __future__ import annotations

import numpy as np
import pytest
from viz_helpers import project, screenshot, seek, wait_ready

from softslip.cli import main
from softslip_viz import load_run, write_static_html

FINGERS = ["paper-s1", "four-link", "two-link", "finger-edu", "allegro-index"]


@pytest.mark.parametrize("scenario", FINGERS)
def test_each_finger_replays_in_the_browser(scenario, page, tmp_path, artifacts):
    out = tmp_path / scenario
    assert main(["run", scenario, "--t-end", "0.4", "--out", str(out), "--quiet"]) == 0
    html = write_static_html(out, out / "replay.html")
    run = load_run(out)
    page.goto(html.as_uri())
    wait_ready(page)
    assert page.evaluate("() => viewer.animator.duration") == pytest.approx(run.duration, abs=1e-6)
    n_finger = page.evaluate(
        "() => { const f = viewer.scene.getObjectByName('finger'); let n = 0;"
        " f.traverse(o => { if (o.isMesh) n += 1; }); return n; }"
    )
    assert n_finger >= len(run.summary["scene"]["finger"]["joint_names"])  # the links are drawn
    for name in ("force_normal", "force_tangential", "box"):
        assert page.evaluate(f"() => viewer.scene.getObjectByName('{name}') !== undefined")
    positions = []
    for k, t in enumerate((0.0, run.duration)):
        seek(page, t)
        img = screenshot(page, artifacts / f"replay_{scenario}_{k}.png")
        assert img.std() > 5.0  # not a blank page
        positions.append(project(page, "box"))
    moved_m = np.linalg.norm(run.q_o[-1, :2] - run.q_o[0, :2])
    assert moved_m > 1e-3
    assert np.linalg.norm(positions[1] - positions[0]) > 1.0  # the box moved on the screen
