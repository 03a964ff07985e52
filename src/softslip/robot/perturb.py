"""Plant/model mismatch: a copy of a finger with scaled link lengths and masses (scenario 3).

Link i is the body of joint i. Scaling its length by s_l scales the placements of everything
attached to it (child joints, frames such as the tip frame) and its centre of mass lever;
scaling its mass by s_m scales the mass, and the rotational inertia about the COM by
s_m s_l^2 (exact for the paper's thin rods, a consistent choice for any link).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ..errors import ParameterError
from .finger import Finger


def perturb_finger(
    finger: Finger, length_scale: Sequence[float], mass_scale: Sequence[float]
) -> Finger:
    """A new Finger whose link i has length x length_scale[i] and mass x mass_scale[i]."""
    n = finger.n
    ls = np.asarray(length_scale, dtype=float)
    ms = np.asarray(mass_scale, dtype=float)
    for name, arr in (("link_length_scale", ls), ("link_mass_scale", ms)):
        if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
            raise ParameterError(f"{name} must be {n} finite numbers > 0, got {arr.tolist()}")
    model = finger.model.copy() if hasattr(finger.model, "copy") else copy.deepcopy(finger.model)
    for j in range(1, model.njoints):
        s_l, s_m = ls[j - 1], ms[j - 1]
        inertia = model.inertias[j]
        c = inertia.lever * s_l
        I_c = inertia.inertia * (s_m * s_l * s_l)
        model.inertias[j] = pin.Inertia(inertia.mass * s_m, c, I_c)
        for k in range(j + 1, model.njoints):
            if model.parents[k] == j:
                M = model.jointPlacements[k]
                model.jointPlacements[k] = pin.SE3(M.rotation, M.translation * s_l)
        for i in range(model.nframes):
            frame = model.frames[i]
            if frame.parentJoint == j:
                frame.placement = pin.SE3(
                    frame.placement.rotation, frame.placement.translation * s_l
                )
                model.frames[i] = frame
    return Finger(
        model=model,
        tip=finger.tip,
        tip_frame=finger.tip_frame,
        source=f"{finger.source} (lengths x {ls.tolist()}, masses x {ms.tolist()})",
        urdf_path=finger.urdf_path,
        package_dirs=list(finger.package_dirs),
        base_xyz=finger.base_xyz,
        base_rpy=finger.base_rpy,
        locked_joints=dict(finger.locked_joints),
        repairs=list(finger.repairs),
    )
