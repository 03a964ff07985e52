"""Print the paper finger's M, h and J (Eq. 12, 29) at the paper's start configuration.

python examples/print_finger_terms.py
"""

import numpy as np

from softslip.build import build
from softslip.scenario import load_scenario

np.set_printoptions(precision=6, suppress=True, linewidth=110)

setup = build(load_scenario("paper-s1"))
finger = setup.plant
q_r = setup.x0.q_r
d = float(finger.tip_position(q_r)[2] - setup.system.obj.W)
q = np.append(q_r, d)
v = np.zeros(finger.n + 1)
print(f"start configuration q = [q1, q2, q3, d] = {q}  (rad, rad, rad, m)")
print(
    f"tip centre o_tip = {finger.tip_position(q_r)} m, N_c = N_el(d) = {finger.tip.N_el(d):.6g} N"
)
print("\nM (Eq. 12, zero last row/column) [kg m^2]:\n", finger.mass_matrix(q))
print(
    "\nh (Eq. 12: RNEA terms, then C_eq d' - N_el(d)) [N m, N]:\n", finger.nonlinear_effects(q, v)
)
print(
    "\nJ (Eq. 29, rows v_x, v_y, omega_z, v_z; columns q1', q2', q3', d'):\n",
    finger.contact_jacobian(q),
)
print("\nJ_t (Eq. 15, tip-centre linear Jacobian) [m/rad]:\n", finger.tip_jacobian(q_r))
