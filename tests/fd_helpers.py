"""Finite-difference references shared by the finger tests (imported as ``fd_helpers``)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def material_point_fd(finger, q_r, d, h=1e-6):
    """Central difference of the fingertip material point that sits at the contact centre now,
    held fixed in the tip frame, along each joint; the d column is the contact centre's
    geometric motion -e_z (row v_z) and nothing else."""
    model, data = finger.model, finger.data
    fid = finger.frame_id
    pin.framesForwardKinematics(model, data, q_r)
    oMf = data.oMf[fid].copy()
    c_world = oMf.translation - np.array([0.0, 0.0, d])
    c_local = oMf.rotation.T @ (c_world - oMf.translation)
    n = finger.n
    J = np.zeros((4, n + 1))
    for j in range(n):
        out = []
        for s in (+1, -1):
            q = q_r.copy()
            q[j] += s * h
            pin.framesForwardKinematics(model, data, q)
            M = data.oMf[fid]
            out.append((M.translation + M.rotation @ c_local, M.rotation.copy()))
        (p1, R1), (p0, R0) = out
        dp = (p1 - p0) / (2 * h)
        # yaw rate from the rotation difference: omega = vee(dR R^T) / (2h)
        W = (R1 - R0) @ oMf.rotation.T / (2 * h)
        J[0, j], J[1, j], J[3, j] = dp[0], dp[1], dp[2]
        J[2, j] = 0.5 * (W[1, 0] - W[0, 1])
    J[3, n] = -1.0
    return J

