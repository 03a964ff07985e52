"""Inverse kinematics of the tip centre (the start state of a scenario, model notes).

Damped Gauss-Newton on ``p_tip(q) = target`` from a seed, so that the branch (elbow up for the
paper's finger) is chosen by the seed, not by special cases. An unreachable target raises
:class:`KinematicsError` with the distance to the workspace, estimated as the smallest residual
reached from the seed and from a spread of further starts.
"""

from __future__ import annotations

import numpy as np

from .errors import KinematicsError
from .robot.finger import Finger


def _newton(finger: Finger, target: np.ndarray, q: np.ndarray, iters: int = 200,
            limits: bool = True):
    """Damped Gauss-Newton; ``limits`` keeps q within the URDF joint limits."""
    if limits:
        lo, hi = finger.model.lowerPositionLimit, finger.model.upperPositionLimit
    else:
        lo = hi = None
    for _ in range(iters):
        err = target - finger.tip_position(q)
        if np.linalg.norm(err) < 1e-13:
            break
        J = finger.tip_jacobian(q)
        lam2 = 1e-10 + 1e-4 * float(err @ err)
        dq = J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(3), err)
        q = q + dq if lo is None else np.clip(q + dq, lo, hi)
    return q, float(np.linalg.norm(target - finger.tip_position(q)))


def solve_tip_position(
    finger: Finger, target: np.ndarray, seed: np.ndarray, tol: float = 1e-10
) -> np.ndarray:
    """Joint angles [rad] that put the tip centre o_tip at ``target`` [m], starting at ``seed``.

    Raises:
        KinematicsError: the target is out of reach (message gives the distance to the workspace).
    """
    target = np.asarray(target, dtype=float)
    seed = np.asarray(seed, dtype=float)
    if seed.shape != (finger.n,):
        raise KinematicsError(f"ik_seed must have {finger.n} joint values, got {seed.shape}")
    q, res = _newton(finger, target, seed.copy())
    if res <= tol:
        return q
    best = res
    rng = np.random.default_rng(0)
    lo = np.maximum(finger.model.lowerPositionLimit, -np.pi)
    hi = np.minimum(finger.model.upperPositionLimit, np.pi)
    for _ in range(20):
        _, r = _newton(finger, target, rng.uniform(lo, hi), iters=100)
        best = min(best, r)
    raise KinematicsError(
        f"start target {np.round(target, 6).tolist()} m is out of reach of {finger.source}: "
        f"the closest tip position found is {best:.4g} m away (distance to the workspace)"
    )
