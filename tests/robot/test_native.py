"""The native Pinocchio pass (softslip.robot.native) against Pinocchio's Python API.

The native pass rebuilds the finger's model in C++ from the Python model's numbers and runs
Pinocchio's own algorithm templates there, compiled here rather than in Pinocchio's wheel. Two
routes to the same terms: they must agree to round-off (Eigen's vectorised reductions may add
in another order under another compiler: 1 ulp was seen on a perturbed paper finger, none on
the built-in fingers), for every built-in finger, a perturbed one, joint kinds the built-in
fingers do not use (prismatic, unaligned axes) and armature. Where the native pass cannot be
built the finger must say why and still compute through the Python API.
"""

from __future__ import annotations

import copy
import os
import pickle
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from softslip.build import build
from softslip.robot import native
from softslip.robot.finger import Finger
from softslip.scenario import load_scenario
from softslip.simulator import Simulator
from softslip.tip import SoftTip

needs_native = pytest.mark.skipif(
    native.load() is None, reason=f"native pass unavailable: {native.status()}"
)
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
FINGERS = ("paper-s1", "two-link", "four-link", "allegro-index", "finger-edu")


def _python_terms(model, data, fid, q, v):
    """Finger.compute's eight Pinocchio calls through the Python bindings."""
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.computeJointJacobians(model, data)
    p = pin.updateFramePlacement(model, data, fid).translation.copy()
    J6 = pin.getFrameJacobian(model, data, fid, _LWA).copy()
    acc = pin.getFrameClassicalAcceleration(model, data, fid, _LWA).vector.copy()
    w = pin.getFrameVelocity(model, data, fid, _LWA).angular.copy()
    M = pin.crba(model, data, q).copy()
    nle = pin.nonLinearEffects(model, data, q, v).copy()
    return M, nle, J6, acc, w, p


def _native_terms(plant, n, q, v):
    from softslip import _native_kernels

    out = (np.zeros((n, n)), np.zeros(n), np.zeros((6, n)), np.zeros(6), np.zeros(3), np.zeros(3))
    _native_kernels.plant_terms(plant.handle, q, v, *out)
    return out


def _close(a, b, name):
    """Equal to round-off: within 8 ulp of the array's largest entry."""
    scale = max(float(np.max(np.abs(b))), 1e-300)
    np.testing.assert_allclose(a, b, rtol=0.0, atol=8 * np.finfo(float).eps * scale, err_msg=name)


def _assert_same(model, fid, rng, states=50):
    plant = native.plant_for(model, fid)
    assert plant is not None
    data = model.createData()
    for _ in range(states):
        q = rng.uniform(-np.pi, np.pi, model.nv)
        v = rng.uniform(-5.0, 5.0, model.nv)
        for name, a, b in zip(
            ("M", "nle", "J6", "acc", "omega", "p_tip"),
            _native_terms(plant, model.nv, q, v),
            _python_terms(model, data, fid, q, v),
        ):
            _close(a, b, name)


@needs_native
@pytest.mark.parametrize("name", FINGERS)
def test_native_terms_equal_pinocchio_python_api(name):
    """Every output of the native pass equals the Python API's at random states."""
    finger = build(load_scenario(name)).system.finger
    _assert_same(finger.model, finger.frame_id, np.random.default_rng(7))


@needs_native
def test_native_terms_of_a_perturbed_finger():
    """A finger with scaled link lengths and masses (a paper-s3 plant: numbers with all their
    bits, where the two compilations differ by an ulp)."""
    from softslip.robot.perturb import perturb_finger

    finger = build(load_scenario("paper-s1")).system.finger
    plant = perturb_finger(finger, [1.0169, 1.0193, 0.9174], [1.0018, 0.9055, 1.0080])
    _assert_same(plant.model, plant.frame_id, np.random.default_rng(8))


def _odd_chain():
    """A 3-DOF chain with joint kinds the built-in fingers lack: an unaligned revolute joint, a
    prismatic joint along y and an unaligned prismatic joint, with armature and a rotated tip."""
    model = pin.Model()
    rng = np.random.default_rng(5)
    joints = (
        pin.JointModelRevoluteUnaligned(np.array([0.3, -0.5, 0.81]) / np.linalg.norm([0.3, -0.5, 0.81])),
        pin.JointModelPY(),
        pin.JointModelPrismaticUnaligned(np.array([0.6, 0.0, 0.8])),
    )
    parent = 0
    for k, joint in enumerate(joints):
        R = pin.utils.rotate("x", 0.3 * k) @ pin.utils.rotate("z", -0.2)
        place = pin.SE3(R, np.array([0.01, 0.02 * k, 0.05]))
        parent = model.addJoint(parent, joint, place, f"j{k}")
        I = rng.uniform(1e-5, 2e-5, 3)
        model.appendBodyToJoint(
            parent, pin.Inertia(0.05 + 0.01 * k, rng.uniform(-0.01, 0.01, 3), np.diag(I)), pin.SE3.Identity()
        )
    model.armature = np.array([1e-4, 2e-4, 0.0])
    fid = model.addFrame(
        pin.Frame("tip", parent, pin.SE3(pin.utils.rotate("y", 0.4), np.array([0.0, 0.0, 0.03])), pin.FrameType.OP_FRAME)
    )
    return model, fid


@needs_native
def test_native_terms_equal_python_for_prismatic_and_unaligned_joints():
    model, fid = _odd_chain()
    _assert_same(model, fid, np.random.default_rng(9))


def test_a_joint_the_native_pass_lacks_leaves_the_python_api():
    """A spherical joint is not a finger joint the native pass builds: no plant."""
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    model.appendBodyToJoint(j, pin.Inertia.Random(), pin.SE3.Identity())
    fid = model.addFrame(pin.Frame("tip", j, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    assert native.plant_for(model, fid) is None


@needs_native
@pytest.mark.parametrize("name", ("paper-s1", "finger-edu"))
def test_finger_compute_native_equals_python_path(name):
    """Finger.compute through the native pass (one compiled call) and through the Python API
    give the same terms, with d from the contact constraint and with d given."""
    finger = build(load_scenario(name)).system.finger
    python = copy.deepcopy(finger)
    python._native_tried, python._native = True, None
    assert finger._native_pass() is not None
    rng = np.random.default_rng(1)
    for _ in range(30):
        q, v = rng.uniform(-1.0, 1.0, finger.n), rng.uniform(-3.0, 3.0, finger.n)
        for args in ((None, None, finger.tip.R * 0.2), (0.4 * finger.tip.R, 0.01, 0.0)):
            a, b = finger.compute(q, v, *args), python.compute(q, v, *args)
            for key in ("M", "h", "J", "Jdot_v", "J_t", "Jt_dot_v", "p_tip", "omega", "d", "d_dot"):
                _close(getattr(a, key), getattr(b, key), key)
    # a strided view is not handed to the compiled pass: the Python API takes it
    q2 = np.repeat(q, 2)[::2]
    c0 = finger.n_compute
    np.testing.assert_array_equal(finger.compute(q2, v).M, python.compute(q, v).M)
    assert finger.n_compute == c0 + 1


@needs_native
def test_finger_pickles_without_its_native_plant():
    """A Finger sent to a worker process rebuilds its native plant there (a C++ address is not
    picklable), and computes the same terms."""
    finger = build(load_scenario("paper-s1")).system.finger
    q, v = np.array([0.1, 0.4, -0.9]), np.array([0.3, -0.2, 0.5])
    before = {k: np.array(x, copy=True) for k, x in vars(finger.compute(q, v)).items()}
    clone = pickle.loads(pickle.dumps(finger))
    assert clone._native_tried is False
    after = clone.compute(q, v)
    assert clone._native is not None and clone._native[1] != finger._native[1]
    for key, val in before.items():
        np.testing.assert_array_equal(np.asarray(getattr(after, key)), val, err_msg=key)


@needs_native
@pytest.mark.parametrize("name, t_end", [("paper-s1", 0.3), ("paper-s2-mu0.3", 2.0), ("finger-edu", 0.3)])
def test_compiled_rk4_equals_the_python_stages(name, t_end):
    """A run with the RK4 trial steps and the frozen solves compiled (System.paper_rk4,
    System.paper_solve) and with the per-stage Python path: every recorded array and every
    counter identical (paper-s2-mu0.3 over 2 s: halved sub-steps, stiff-stop tests and two
    located friction-band edges)."""
    from softslip.system import System

    setup = build(load_scenario(name).with_overrides({"sim.t_end": t_end}))
    runs = []
    for compiled in (True, False):
        sim = Simulator(setup.system, setup.controller)
        if not compiled:
            sim_kernel = System.paper_rk4_kernel
            System.paper_rk4_kernel = lambda self: None
        try:
            run = sim.run(setup.x0, setup.dt, setup.t_end)
        finally:
            if not compiled:
                System.paper_rk4_kernel = sim_kernel
        assert run.ok, run.status
        assert (sim._fast_rk4 is not None) is compiled
        runs.append(run)
    fast, slow = runs
    assert fast.arrays.keys() == slow.arrays.keys()
    for key in fast.arrays:
        np.testing.assert_array_equal(fast.arrays[key], slow.arrays[key], err_msg=key)
    assert fast.extra_counts() == slow.extra_counts()


def _status_in_subprocess(env: dict) -> str:
    code = "from softslip.robot import native; print(native.status())"
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env={**os.environ, **env},
        timeout=120, check=True,
    )
    return res.stdout.strip()


def test_switched_off_native_pass_names_the_switch():
    assert _status_in_subprocess({"SOFTSLIP_NATIVE": "off"}).startswith("off (SOFTSLIP_NATIVE=off")


def test_a_failing_compiler_falls_back_and_leaves_no_library(tmp_path):
    """A compiler that fails: the status names the failed build, nothing half-written stays in
    the cache, and a finger still computes (Python API)."""
    fake = tmp_path / "fake-c++"
    fake.write_text(
        '#!/bin/sh\nif [ "$1" = --version ]; then echo "fake c++ 1.0"; exit 0; fi\n'
        'echo "fake c++: error: this compiler compiles nothing" >&2; exit 1\n'
    )
    fake.chmod(0o755)
    cache = tmp_path / "cache"
    status = _status_in_subprocess({"SOFTSLIP_CACHE_DIR": str(cache), "CXX": str(fake)})
    assert status.startswith("unavailable (build of pin_terms-"), status
    assert "this compiler compiles nothing" in status and "Pinocchio's Python API" in status
    leftovers = [p.name for p in (cache / "native").iterdir() if not p.name.endswith(".lock")]
    assert leftovers == []


def test_no_compiler_is_named(tmp_path):
    status = _status_in_subprocess(
        {"SOFTSLIP_CACHE_DIR": str(tmp_path), "CXX": "/nonexistent/c++-compiler"}
    )
    assert status.startswith("unavailable (no C++ compiler found"), status


def test_finger_without_native_pass_still_computes():
    """SoftTip and model as usual; with the native pass switched off for this finger, the Python
    API gives the terms (the test above checks they equal the native ones)."""
    finger = build(load_scenario("two-link")).system.finger
    assert isinstance(finger, Finger) and isinstance(finger.tip, SoftTip)
    finger._native_tried, finger._native = True, None
    t = finger.compute(np.zeros(finger.n), np.zeros(finger.n))
    assert np.all(np.isfinite(t.M)) and np.all(np.diag(t.M)[: finger.n] > 0.0)


class _PythonLoop(Simulator):
    """The step loop without the compiled run of event-free steps (Simulator._compiled_run)."""

    def _run_kernel_for(self, n_steps):
        return None


def _kernel_steps(monkeypatch):
    """Count the grid steps the compiled run takes (System.paper_run's j - k0)."""
    from softslip.system import System

    taken = {"steps": 0, "calls": 0}
    run = System.paper_run

    def counted(self, prepared, k0, *a, **k):
        j = run(self, prepared, k0, *a, **k)
        taken["calls"] += 1
        taken["steps"] += max(0, (j or k0) - k0)
        return j

    monkeypatch.setattr(System, "paper_run", counted)
    return taken


@needs_native
@pytest.mark.parametrize(
    "name, t_end", [("paper-s1", 2.0), ("paper-s2-mu0.3", 2.0), ("finger-edu", 1.0)]
)
def test_compiled_run_equals_the_python_step_loop(name, t_end, monkeypatch):
    """The compiled run of event-free grid steps (softslip._native_kernels.paper_run) and the
    Python step loop give every recorded array and counter bit for bit: paper-s1 has halved
    trials inside grid steps (0.27-0.30 s) and a stick event after them, which the compiled run
    hands back whole; paper-s2-mu0.3 crosses friction-band edges; finger-edu's path has no
    compiled form (tables at the grid's stage times). Most steps are the compiled run's."""
    setup = build(load_scenario(name).with_overrides({"sim.t_end": t_end}))
    taken = _kernel_steps(monkeypatch)
    fast = Simulator(setup.system, setup.controller).run(setup.x0, setup.dt, setup.t_end)
    slow = _PythonLoop(setup.system, setup.controller).run(setup.x0, setup.dt, setup.t_end)
    assert fast.ok and slow.ok, (fast.status, slow.status)
    assert fast.arrays.keys() == slow.arrays.keys()
    for key in fast.arrays:
        np.testing.assert_array_equal(fast.arrays[key], slow.arrays[key], err_msg=key)
    assert fast.extra_counts() == slow.extra_counts()
    assert fast.extra["events"] == slow.extra["events"]
    assert taken["steps"] >= 0.8 * fast.n_steps, (taken, fast.n_steps)


@needs_native
def test_a_stop_inside_the_compiled_run_is_named_as_the_python_loop_names_it(monkeypatch):
    """A sanity bound that a grid point inside the compiled run breaks (the joint torque bound,
    set below paper-s1's torques after 0.5 s): the compiled run hands that grid point back
    unrecorded, and the Python checks stop the run there with the same status and records."""
    from softslip.guards import Bounds

    setup = build(load_scenario("paper-s1"))
    ref = Simulator(setup.system, setup.controller).run(setup.x0, setup.dt, setup.t_end)
    late = ref.arrays["t"] > 0.5
    tau_max = 0.9 * float(np.abs(ref.arrays["tau"][late]).max())
    assert tau_max > float(np.abs(ref.arrays["tau"][~late]).max())  # the stop comes late
    runs = []
    for cls in (Simulator, _PythonLoop):
        sim = cls(setup.system, setup.controller)
        sim.bounds = Bounds(torque_max=tau_max)
        runs.append(sim.run(setup.x0, setup.dt, setup.t_end))
    fast, slow = runs
    assert not fast.ok and "torque" in fast.status, fast.status
    assert fast.status == slow.status
    assert 0.5 < fast.arrays["t"][-1] < setup.t_end
    for key in fast.arrays:
        np.testing.assert_array_equal(fast.arrays[key], slow.arrays[key], err_msg=key)


@needs_native
def test_terms_in_gives_compute_s_layout():
    """Finger.terms_in(buf) views a copy of the finger's buffer with compute's layout: the
    same terms as the finger's own (the compiled run keeps a grid point's terms this way)."""
    setup = build(load_scenario("paper-s1"))
    finger = setup.system.finger
    rng = np.random.default_rng(5)
    t = finger.compute(setup.x0.q_r + 0.01 * rng.standard_normal(3), rng.standard_normal(3),
                       plane_z=setup.system.plane_z)
    kept = finger.terms_in(finger._buf.copy(), t.d, t.d_dot)
    for key, val in vars(t).items():
        np.testing.assert_array_equal(np.asarray(getattr(kept, key)), np.asarray(val), err_msg=key)
