"""Re-check the hand-made mutations of issue 16: each must be killed by its named test.

Not part of the test suite (pytest does not collect this file) and not run in CI: it edits the
source tree, one mutation at a time, and always restores it (also on Ctrl-C). Run it from a clean
checkout (``git status`` empty), with the project's venv:

    .venv/bin/python tests/mutation/hand_mutations.py            # all (about 2 min)
    .venv/bin/python tests/mutation/hand_mutations.py results    # those whose file matches

Each row: (source file, exact text, its replacement, the test that must fail). The script prints
KILLED or SURVIVED per mutation and exits 1 if any survived. The first 13 groups are the
surviving classes of the audit in issue 16; the rest were added while closing the gaps.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

T_METRICS = "tests/test_results_metrics.py"
T_DEFAULTS = "tests/test_paper_defaults.py"
T_BRANCHES = "tests/test_simulator_branches.py"

MUTATIONS: list[tuple[str, str, str, str]] = [
    # 1-3. metric formulas
    ("src/softslip/results.py", "float(np.sqrt(np.mean(err**2)))", "float(np.mean(err))",
     f"{T_METRICS}::test_compute_metrics_of_a_toy_run_match_the_hand_computed_values"),
    ("src/softslip/results.py",
     '"tip_compression_min_m": float((R - d).min()),\n'
     '        "tip_compression_max_m": float((R - d).max()),',
     '"tip_compression_min_m": float((R - d).max()),\n'
     '        "tip_compression_max_m": float((R - d).min()),',
     f"{T_METRICS}::test_compute_metrics_of_a_toy_run_match_the_hand_computed_values"),
    ("src/softslip/results.py", '"peak_abs_M_c": float(np.abs(M_c).max()),',
     '"peak_abs_M_c": float(M_c.max()),',
     f"{T_METRICS}::test_compute_metrics_of_a_toy_run_match_the_hand_computed_values"),
    ("src/softslip/results.py", 'np.abs(despike(arrays["F_c"][:, 2], w)).max()',
     'despike(arrays["F_c"][:, 2], w).max()',
     f"{T_METRICS}::test_filtered_peaks_remove_a_one_sample_spike_and_keep_the_sign_free_peak"),
    ("src/softslip/results.py", "return w if w % 2 else w + 1", "return w",
     f"{T_METRICS}::test_median_width_spans_5_ms_with_an_odd_count"),
    # 4-5. result writing
    ("src/softslip/results.py",
     "    atomic_write_bytes(path, npz_bytes(arrays))",
     "    np.savez_compressed(path, **arrays)",
     "tests/test_results_atomic.py::test_failed_write_leaves_no_file"),
    ("src/softslip/results.py",
     "    path = Path(path)\n    path.parent.mkdir(parents=True, exist_ok=True)",
     "    path = Path(path)\n    path.write_bytes(data)\n    return",
     f"{T_METRICS}::test_a_result_npz_that_fails_before_its_rename_leaves_the_old_file_intact"),
    ("src/softslip/results.py",
     '        _write(target / "diagnostics.npz",\n'
     '               lambda p: atomic_write_bytes(p, encoding.diagnostics.result()))\n',
     "",
     f"{T_METRICS}::test_write_run_files_writes_the_diagnostics_with_every_non_contract_array"),
    # 6. stick-to-slip location disabled
    ("src/softslip/simulator.py",
     "        if STATIONARY not in modes:\n            return None\n        sol1, m1",
     "        return None\n        sol1, m1",
     f"{T_BRANCHES}::test_ramped_push_locates_its_stick_to_slip_crossing_inside_the_step"),
    # 7. a 90-degree turn accepted as a stop
    ("src/softslip/simulator.py",
     "            if self._dot(s_ev[i], s_ev[i], lam) > 0.01 * self._dot(s0[i], s0[i], lam):\n"
     "                return True",
     "            pass",
     f"{T_BRANCHES}::test_a_crossing_that_turns_the_twist_is_not_taken_for_a_stop"),
    # 8. no projection at a located stick event
    ("src/softslip/simulator.py",
     "            if which:\n                loss = self._project(y_new, stuck)\n", "",
     f"{T_BRANCHES}::test_a_located_stick_event_zeroes_the_slip_at_the_event"),
    # 9. guards
    ("src/softslip/simulator.py", "        if r_ratio > R_BOTTOM_OUT:", "        if False:",
     f"{T_BRANCHES}::test_tip_bottom_out_stops_just_past_a_contact_radius_of_0_99_R"),
    ("src/softslip/simulator.py", "        if r_ratio > R_BOTTOM_OUT:",
     "        if r_ratio > 0.999:",
     f"{T_BRANCHES}::test_tip_bottom_out_stops_just_past_a_contact_radius_of_0_99_R"),
    ("src/softslip/simulator.py", "        if not 0.0 < sol.d < R:\n            raise",
     "        if False:\n            raise", f"{T_BRANCHES}::test_d_outside_0_R_stops_the_run"),
    ("src/softslip/simulator.py",
     "        if abs(xl) > 0.5 * sys.obj.a or abs(yl) > 0.5 * sys.obj.b:",
     "        if abs(xl) > 0.5 * sys.obj.a:",
     f"{T_BRANCHES}::test_the_contact_centre_leaving_the_top_face_stops_the_run"),
    ("src/softslip/simulator.py", "        xl, yl = c * dx + s * dy, -s * dx + c * dy",
     "        xl, yl = dx, dy",
     f"{T_BRANCHES}::test_the_contact_centre_leaving_the_top_face_stops_the_run"),
    ("src/softslip/simulator.py",
     '        raise _Stop(\n            f"stopped at t = {t:.6g} s: more than {MAX_SUBSTEPS} sub-steps "',
     '        return y\n        raise _Stop(\n'
     '            f"stopped at t = {t:.6g} s: more than {MAX_SUBSTEPS} sub-steps "',
     f"{T_BRANCHES}::test_more_sub_steps_than_the_limit_stop_the_run_as_chattering"),
    ("src/softslip/simulator.py", "        if not np.all(np.isfinite(y)):", "        if False:",
     f"{T_BRANCHES}::test_a_non_finite_state_or_wrench_is_named_a_divergence"),
    ("src/softslip/guards.py", '    named = [("state", y), ("F_c", sol.F_c), ("F_g", sol.F_g)]',
     '    named = [("state", y), ("F_g", sol.F_g)]',
     f"{T_BRANCHES}::test_a_non_finite_state_or_wrench_is_named_a_divergence"),
    # 10. slip_kinematics = "paper" falling back to the consistent G
    ("src/softslip/system.py", '        if self.slip_kinematics == "paper":\n            return g\n',
     "",
     f"{T_DEFAULTS}::test_paper_slip_kinematics_uses_G_identity_and_consistent_the_lever_arm"),
    ("src/softslip/build.py", 'slip_kinematics=sim["slip_kinematics"],',
     'slip_kinematics="consistent",', f"{T_DEFAULTS}::test_the_scenario_option_reaches_the_system"),
    # 11-12. defaults off Table 2 by 1 %
    ("src/softslip/tip.py", "    c: float = 0.012", "    c: float = 0.01212",
     f"{T_DEFAULTS}::test_soft_tip_defaults_are_table_2"),
    ("src/softslip/scenarios/paper-s1.toml", "c = 0.012 ", "c = 0.01212 ",
     f"{T_DEFAULTS}::test_paper_s1_scenario_is_table_2"),
    ("src/softslip/control/controller.py", "    K_Tp: float = 100.0", "    K_Tp: float = 101.0",
     f"{T_DEFAULTS}::test_controller_gain_defaults_are_the_papers"),
    ("src/softslip/scenario.py", '"K_Tp": (_nonneg, _NONNEG + " [1/s^2]", 100.0),',
     '"K_Tp": (_nonneg, _NONNEG + " [1/s^2]", 101.0),',
     f"{T_DEFAULTS}::test_controller_gain_defaults_are_the_papers"),
    # Eq. 22
    ("src/softslip/control/controller.py", "N_des = self.N_ini + g.K_s * Phi",
     "N_des = self.N_ini + g.K_s * self.delta_s(slip)",
     f"{T_DEFAULTS}::test_N_des_is_N_ini_plus_K_s_times_the_running_maximum_of_delta_s"),
    ("src/softslip/control/controller.py", "            self.Phi = delta_s", "            pass",
     f"{T_DEFAULTS}::test_N_des_is_N_ini_plus_K_s_times_the_running_maximum_of_delta_s"),
    # 13. plant perturbation
    ("src/softslip/robot/perturb.py", "I_c = inertia.inertia * (s_m * s_l * s_l)",
     "I_c = inertia.inertia * s_m",
     f"{T_DEFAULTS}::test_perturbed_links_have_the_thin_rod_inertia_of_their_new_length_and_mass"),
    ("src/softslip/build.py", "pin.Inertia(I.mass * scale, I.lever, I.inertia * scale)",
     "pin.Inertia(I.mass * scale, I.lever, I.inertia)",
     f"{T_DEFAULTS}::test_object_mass_scale_scales_the_box_mass_and_its_yaw_inertia"),
    # tests that asserted little, and the never-tested parts
    ("src/softslip/planar_object.py",
     "        if not (math.isfinite(self._M3[2, 2]) and self._M3[2, 2] > 0):",
     "        if not math.isfinite(self._M3[2, 2]):",
     "tests/test_slide.py::test_bad_inertia_of_a_hand_built_object_is_rejected"),
    ("src/softslip/control/controller.py",
     "J_pinv = (Vt.T * (sv / (sv * sv + rho2))) @ U.T",
     "J_pinv = (Vt.T * (sv / (sv * sv + 2 * rho2))) @ U.T",
     "tests/test_damped_inverse.py"),
    ("src/softslip/control/controller.py", "            null = _eye(n) - J_pinv @ J_t",
     "            null = _eye(n)", "tests/test_damped_inverse.py"),
    # (the built-in paths are evaluated by softslip._kernels.path_values since 2026-12-20)
    ("src/softslip/_kernels.py", "    yd = a1 + t * (2 * a2 + 3 * a3 * t)",
     "    yd = a1 + t * (2 * a2 + 2 * a3 * t)", "tests/test_paths.py"),
    ("src/softslip/_kernels.py", "    sdd = 60 * tau * u * (1 - 2 * tau)",
     "    sdd = 60 * tau * u * u", "tests/test_paths.py"),
    ("src/softslip/robot/loader.py", "    fixed = np.trace(sigma) * np.eye(3) - sigma",
     "    fixed = 0.5 * np.trace(sigma) * np.eye(3) - sigma",
     "tests/robot/test_repair_inertia.py"),
    ("src/softslip/simulator.py", "        if not ground.regions:\n            return None\n        iy",
     "        return None\n        iy", "tests/test_paper_s2_band.py"),
    # survivors of the sampled mutmut smoke runs (tests/mutation/run_mutmut.py), now killed
    ("src/softslip/robot/perturb.py", "        tip=finger.tip,", "        tip=None,", T_DEFAULTS),
    ("src/softslip/robot/perturb.py", "        locked_joints=dict(finger.locked_joints),\n", "",
     T_DEFAULTS),
    ("src/softslip/tip.py", "        if not N > 0.0:", "        if not N >= 0.0:",
     "tests/test_tip_law.py"),
    ("src/softslip/results.py", "            out[name] = installed_version(name)",
     "            out[name] = None", T_METRICS),
    ("src/softslip/simulator.py", 'or getattr(self.drive, "step_start_keeps_output", False)',
     'or getattr(self.drive, "XXstep_start_keeps_outputXX", False)',
     f"{T_BRANCHES}::test_reusing_the_grid_solve_for_the_first_stage_saves_solves_and_changes_nothing"),
    ("src/softslip/guards.py", "    if np.max(np.abs(v_o)) > b.object_speed_max:",
     "    if np.max(np.abs(v_o)) >= b.object_speed_max:", "tests/test_guards.py"),
    ("src/softslip/guards.py", "    if N_c > b.N_max:", "    if N_c >= b.N_max:",
     "tests/test_guards.py"),
    ("src/softslip/guards.py", "if a.size > 1 else", "if a.size > 2 else", "tests/test_guards.py"),
    # seed-19 survivors (on 9793d07), each killed by a new test
    ("src/softslip/system.py", "            x = _solve(A, b)  # numpy's LAPACK path decides",
     "            x = _solve(A)  # numpy's LAPACK path decides",
     "tests/test_coupled_system.py::test_a_joint_without_inertia_or_effect_on_the_contact_is_a_singular_eq_26"),
    ("src/softslip/system.py", "        self.n_solves += 1\n        if command is None:",
     "        self.n_solves += 2\n        if command is None:",
     "tests/test_coupled_system.py::test_n_solves_counts_each_solve_of_eq_26_once"),
    ("src/softslip/contact/base.py",
     "max(float(np.abs(G).max()), float(np.abs(a0).max()) / mu_N, 1e-300)",
     "max(float(np.abs(G).max()), 1e-300)",
     "tests/test_contact_layer.py::test_ellipsoid_max_dissipation_of_an_almost_immobile_contact_is_the_closed_form"),
    ("src/softslip/contact/base.py", "        mu_N = mu * N\n        if not mu_N > 0.0:",
     "        mu_N = mu * N\n        if not mu_N >= 0.0:",
     "tests/test_contact_layer.py::test_ellipsoid_max_dissipation_of_an_almost_immobile_contact_is_the_closed_form"),
    ("src/softslip/contact/contact.py", 'self.mu = _check(f"{self.name} friction coefficient mu"',
     "self.mu = _check(None", "tests/test_contact_layer.py::test_a_bad_friction_coefficient_is_refused_naming_the_contact"),
    ("src/softslip/contact/registry.py", "elif mu_s < mu:", "elif mu_s <= mu:",
     "tests/test_lugre.py::test_mu_s_equal_to_mu_is_plain_coulomb_bristles"),
    ("src/softslip/contact/lugre.py", "return Table1Row(1.0, 0.0, _ZERO3)", "return Table1Row(1.0, 0.0, None)",
     "tests/test_lugre.py::test_lugres_table_1_rows_are_the_static_ellipsoids"),
    ("src/softslip/contact/patch.py", "return math.inf if (f[0] or f[1] or f[2]) else 0.0",
     "return math.inf if (f[0] or f[1] or f[3]) else 0.0",
     "tests/test_patch_law.py::test_load_ratio_without_capacity_is_infinite_for_any_wrench_and_zero_for_none"),
    ("src/softslip/contact/patch.py", "else D * (np.asarray(a0) + np.asarray(G) @ f_e)",
     "else D / (np.asarray(a0) + np.asarray(G) @ f_e)",
     "tests/test_patch_law.py::test_max_dissipation_converges_for_ill_conditioned_mobilities"),
    ("src/softslip/control/robust.py",
     '"dob_bandwidth"):\n            value = getattr(self, name)\n            if not (isinstance(value, (int, float)) and',
     '"dob_bandwidth"):\n            value = getattr(self, name)\n            if not (isinstance(value, (int, float)) or',
     "tests/control/test_robust_controller.py::test_force_gains_refuse_negative_and_non_finite_values_by_name"),
    ("src/softslip/control/robust.py",
     'if self.normal_force == "sensor" and self.reading != "delayed":',
     'if self.normal_force == "sensor" and self.reading != "DELAYED":',
     "tests/control/test_robust_controller.py::test_the_sensor_normal_force_needs_the_delayed_reading"),
    ("src/softslip/control/robust.py", "else float(sol.F_c[3])", "else float(None)",
     "tests/control/test_robust_controller.py::test_with_the_sensor_the_held_normal_force_is_the_solved_N_c"),
    ("src/softslip/control/robust.py", "and d == sol.d and d_dot == sol.d_dot:",
     "and d == sol.d or d_dot == sol.d_dot:",
     "tests/control/test_robust_controller.py::test_the_model_terms_of_a_grid_state_are_those_of_that_state"),
    ("src/softslip/control/robust.py", "            self.n_dob_skipped += 1",
     "            self.n_dob_skipped = 1",
     "tests/control/test_robust_controller.py::test_every_grid_state_the_observer_cannot_use_is_counted"),
    ("src/softslip/control/robust.py",
     "q_post = self.q_post if self.q_post is not None else np.zeros(n)",
     "q_post = self.q_post if (self.q_post is not None) or True else np.zeros(n)",
     "tests/control/test_robust_controller.py::test_a_four_joint_finger_without_a_posture_holds_the_zero_posture"),
    ("src/softslip/control/controller.py", "            K = np.ascontiguousarray(-mt.J[:, :n].T)",
     "            K = None",
     "tests/test_damped_inverse.py::test_a_four_joint_finger_gets_the_exact_model_torque_through_the_svd_path"),
    ("src/softslip/_kernels.py", "    if u <= 0.0:", "    if u < 0.0:",
     "tests/test_paths.py::test_at_the_ellipses_vertex_the_path_is_undefined_not_an_error"),
    # the Python loop's path values off the compiled loop's (both are path_values since 2026-12-20)
    ("src/softslip/control/paths.py", "        path_values(float(t), self._par, out)",
     "        path_values(float(t) + 1e-9, self._par, out)",
     "tests/robot/test_native.py::test_compiled_run_equals_the_python_step_loop"),
    ("src/softslip/robot/finger.py", "        Jt_dot_v=views[5],", "        Jt_dot_v=views[6],",
     "tests/robot/test_closed_form_dynamics.py::test_the_terms_of_one_pass_are_separate_quantities"),
    ("src/softslip/robot/finger.py", "        self.n_compute = 0  #", "        self.n_compute = 1  #",
     "tests/robot/test_closed_form_dynamics.py::test_the_terms_of_one_pass_are_separate_quantities"),
    ("src/softslip/system.py", "    out[0], out[1], out[2], out[3], out[4] = row.beta_1, row.beta_21, beta_22[0]",
     "    out[0], out[1], out[2], out[3], out[4] = row.beta_1, row.beta_21, beta_22[1]",
     "tests/test_coupled_system.py::test_a_law_without_compiled_rows_gives_the_compiled_ellipsoids_run"),
    ("src/softslip/system.py", "            if not hyp[0, 1]:\n                if command",
     "            if not hyp[1, 1]:\n                if command",
     "tests/test_coupled_system.py::test_a_law_without_compiled_rows_gives_the_compiled_ellipsoids_run"),
    ("src/softslip/system.py",
     "        return f_bar if f is None or not np.all(np.isfinite(f)) else f",
     "        return f_bar if (f is None or not np.all(np.isfinite(f))) and False else f",
     "tests/test_coupled_system.py::test_without_a_max_dissipation_wrench_the_incipient_contact_keeps_table_1s_direction"),
    ("src/softslip/simulator.py", "    k4 = self._deriv(t + h, y4, stuck, frozen)",
     "    k4 = self._deriv(t - h, y4, stuck, frozen)",
     "tests/test_lugre.py::test_the_etd_rk4_step_is_fourth_order_with_a_time_dependent_drive"),
    ("src/softslip/simulator.py", "    k3 = self._deriv(t + 0.5 * h, y3, stuck, frozen)",
     "    k3 = self._deriv(t + 1.5 * h, y3, stuck, frozen)",
     "tests/test_lugre.py::test_the_etd_rk4_step_is_fourth_order_with_a_time_dependent_drive"),
    ("src/softslip/simulator.py", "t.J.copy(), t.Jdot_v.copy(), t.J_t.copy()",
     "t.J.copy(), None, t.J_t.copy()",
     "tests/test_simulator_branches.py::test_a_kept_solutions_terms_are_a_full_copy_that_later_passes_leave_alone"),
    ("src/softslip/system.py",
     "                        self.tip.law if k == 0 else self.ground.law.at_pose(q_o),",
     "                        self.tip.law if (k == 0) or True else self.ground.law.at_pose(q_o),",
     "tests/test_coupled_system.py::test_an_incipient_grounds_max_dissipation_wrench_is_its_own_laws"),
    ("src/softslip/system.py", "            b[o : o + 3] = self.push", "            b[o : o + 3] = None",
     "tests/test_coupled_system.py::test_a_push_on_the_object_enters_the_coupled_eq_26_linearly"),
    ("src/softslip/simulator.py",
     "        given = tuple(x0.law_states) if x0.law_states is not None else (None, None)",
     "        given = tuple(x0.law_states) if x0.law_states is None else (None, None)",
     "tests/test_lugre.py::test_a_given_bristle_state_is_the_start_state"),
    # the step end's solve at the next grid time (the compiled loop's), not t_k + dt
    ("src/softslip/simulator.py", "t1 = t_next if h_left - h <= EVENT_TOL else t_loc + h",
     "t1 = t_next if h_left + h <= EVENT_TOL else t_loc + h",
     "tests/robot/test_native.py::test_compiled_run_equals_the_python_step_loop"),
    ("src/softslip/simulator.py", "            h = 1.0 / math.sqrt(w2)", "            h = 2.0 / math.sqrt(w2)",
     "tests/test_lugre.py::test_the_trial_step_limit_is_the_bristles_natural_period_and_damping_bound"),
    ("src/softslip/simulator.py",
     "        if self._zsl[0] is None and self._zsl[1] is None:\n            return False\n        for (_, a0)",
     "        if self._zsl[0] is not None and self._zsl[1] is None:\n            return False\n        for (_, a0)",
     "tests/test_simulator_branches.py::test_a_tip_bristle_whose_relaxation_rate_jumps_over_a_trial_is_unresolved"),
    ("src/softslip/simulator.py", "stuck = [bool(x0.stuck[0]) and n > 0", "stuck = [bool(None) and n > 0",
     "tests/test_simulator_branches.py::test_a_tip_listed_stuck_starts_at_zero_slip"),
    ("src/softslip/simulator.py", "            ke = 0.5 * float(y[s_vo] @ sys.obj._M3 @ y[s_vo])",
     "            ke = 1.5 * float(y[s_vo] @ sys.obj._M3 @ y[s_vo])",
     "tests/test_simulator_branches.py::test_sticking_the_object_alone_removes_exactly_its_kinetic_energy"),
]


def check(src: str, old: str, new: str, test: str) -> bool:
    path = REPO / src
    text = path.read_text(encoding="utf-8")
    if text.count(old) != 1:
        print(f"STALE    {src}: the text to mutate occurs {text.count(old)} times: {old!r}")
        return False
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    try:
        # a mutated kernel runs under numba's JIT: the AOT extension would be rebuilt per
        # mutant (softslip._aot; the JIT recompiles only what changed)
        env = dict(os.environ)
        if src in ("src/softslip/_kernels.py", "src/softslip/_native_kernels.py"):
            env["SOFTSLIP_AOT"] = "off"
        proc = subprocess.run(
            [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", test],
            cwd=REPO, capture_output=True, text=True, timeout=900, env=env,
        )
    finally:
        path.write_text(text, encoding="utf-8")
    killed = proc.returncode != 0
    print(f"{'KILLED ' if killed else 'SURVIVED'} {src}: {old.strip()[:60]!r} -> {test}")
    return killed


def main(argv: list[str]) -> int:
    rows = [m for m in MUTATIONS if not argv or any(a in m[0] for a in argv)]
    survived = [m for m in rows if not check(*m)]
    print(f"{len(rows) - len(survived)} of {len(rows)} killed")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
