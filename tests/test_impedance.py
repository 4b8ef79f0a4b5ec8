"""The impedance law against a fake model (no PyBullet): Λ, damping design, torque terms, clamps, rotations."""

import numpy as np
import pytest

from pastil.sim.impedance import INERTIAS, ImpedanceGains, clamp_torque, damping_matrix, impedance_torque, task_model
from pastil.sim.rotations import (
    orientation_error,
    pose_from_position_quat,
    quat_conjugate,
    quat_from_pose,
    quat_from_rotvec,
    quat_multiply,
    rotvec_from_quat,
)


def fake_model(seed=0):
    """A random SPD mass matrix and a full-rank 6x7 Jacobian."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(7, 7))
    return rng.normal(size=(6, 7)), a @ a.T + 7 * np.eye(7)


def test_cartesian_inertia_is_the_inverse_of_j_minv_jt_not_j_m_jt():
    J, M = fake_model()
    m = task_model(J, M)
    np.testing.assert_allclose(m.inertia @ (J @ np.linalg.solve(M, J.T)), np.eye(6), atol=1e-9)
    np.testing.assert_allclose(m.inertia_sqrt @ m.inertia_sqrt, m.inertia, atol=1e-9)
    assert np.abs(m.inertia - J @ M @ J.T).max() > 1.0


def test_nullspace_torque_is_dynamically_consistent():
    # Nᵀ τ0 produces no end-effector acceleration: J M⁻¹ Nᵀ τ0 = 0.
    J, M = fake_model(1)
    m = task_model(J, M)
    tau0 = np.random.default_rng(2).normal(size=7)
    np.testing.assert_allclose(J @ np.linalg.solve(M, m.nullspace_t @ tau0), 0.0, atol=1e-10)


def test_damping_is_twice_root_k_m_for_a_scalar_inertia():
    k = np.array([100.0, 500.0, 1500.0, 10.0, 20.0, 30.0])
    d = damping_matrix(np.sqrt(3.0) * np.eye(6), k, damping_ratio=1.0)
    np.testing.assert_allclose(d, np.diag(2 * np.sqrt(3.0 * k)))
    np.testing.assert_allclose(damping_matrix(np.sqrt(3.0) * np.eye(6), k, 0.5), 0.5 * d)


def test_static_torque_is_jt_k_dx_plus_bias():
    J, M = fake_model(3)
    m = task_model(J, M)
    bias = np.arange(7.0)
    k = np.array([100.0, 200, 300, 50, 50, 50])
    dx = np.array([0.01, -0.02, 0.03, 0.0, 0.1, 0.0])
    z6, z7 = np.zeros(6), np.zeros(7)
    tau = impedance_torque(J, m, bias, dx, z6, z6, k, z7, z7, ImpedanceGains())
    np.testing.assert_allclose(tau, J.T @ (k * dx) + bias, atol=1e-12)


def test_the_spring_force_is_capped_in_norm_and_exact_below_the_cap():
    J, M = fake_model(4)
    m = task_model(J, M)
    z6, z7 = np.zeros(6), np.zeros(7)
    k = np.array([1500.0, 1500.0, 1500.0, 50.0, 50.0, 50.0])
    gains = ImpedanceGains(max_spring_force_n=100.0)
    far = np.array([0.3, -0.4, 0.0, 0.0, 0.0, 0.0])  # K dx = (450, -600, 0) N, norm 750 N
    tau = impedance_torque(J, m, z7, far, z6, z6, k, z7, z7, gains)
    np.testing.assert_allclose(tau, J.T @ np.r_[60.0, -80.0, 0.0, 0.0, 0.0, 0.0], atol=1e-9)
    near = far * (99.0 / 750.0)  # just below the cap: exactly J^T K dx
    np.testing.assert_allclose(impedance_torque(J, m, z7, near, z6, z6, k, z7, z7, gains), J.T @ (k * near),
                               atol=1e-12)


def test_torque_is_the_written_law_with_the_damping_matrix_on_random_states():
    # impedance_torque applies D without forming it; this pins it to eq. 2.1 written out with damping_matrix.
    rng = np.random.default_rng(6)
    gains = ImpedanceGains(rotational_stiffness_nm_per_rad=30.0, damping_ratio=0.7)
    for seed in range(20):
        J, M = fake_model(10 + seed)
        m = task_model(J, M)
        k = np.r_[rng.uniform(10, 1500, 3), np.full(3, 30.0)]
        bias, dx, dv, acc, dqn, dq = (rng.normal(size=n) for n in (7, 6, 6, 6, 7, 7))
        spring = k * dx
        spring[:3] *= min(1.0, 100.0 / np.linalg.norm(spring[:3]))  # the spring force's 100 N cap
        written = (J.T @ (spring + damping_matrix(m.inertia_sqrt, k, 0.7) @ dv + m.inertia @ acc) + bias
                   + m.nullspace_t @ (10.0 * dqn - 2.0 * dq))
        tau = impedance_torque(J, m, bias, dx, dv, acc, k, dqn, dq, gains)
        np.testing.assert_allclose(tau, written, rtol=1e-12, atol=1e-12 * np.abs(written).max())


def test_unit_inertia_law_is_lambda_times_the_accelerations_of_eq_2_2():
    # K_M = I, h_e = 0: τ = Jᵀ Λ (v̇_d + 2ζ√K Δv + K Δx) + bias + Nᵀ(...), written out by hand.
    rng = np.random.default_rng(8)
    gains = ImpedanceGains(inertia="unit", damping_ratio=0.8, max_spring_force_n=None)
    J, M = fake_model(30)
    m = task_model(J, M)
    k = np.r_[rng.uniform(10, 1500, 3), np.full(3, 50.0)]
    bias, dx, dv, acc, dqn, dq = (rng.normal(size=n) for n in (7, 6, 6, 6, 7, 7))
    written = (J.T @ (m.inertia @ (acc + 1.6 * np.sqrt(k) * dv + k * dx)) + bias
               + m.nullspace_t @ (10.0 * dqn - 2.0 * dq))
    np.testing.assert_allclose(impedance_torque(J, m, bias, dx, dv, acc, k, dqn, dq, gains), written,
                               rtol=1e-12, atol=1e-12 * np.abs(written).max())


def test_unit_and_robot_inertia_laws_coincide_for_a_unit_mass():
    # With Λ = I the two closed loops are the same system: D = ζ(Λ^½K^½ + K^½Λ^½) = 2ζ√K.
    J = np.hstack([np.eye(6), np.zeros((6, 1))])
    m = task_model(J, np.eye(7))
    rng = np.random.default_rng(9)
    k = np.r_[rng.uniform(10, 1500, 3), np.full(3, 50.0)]
    args = [rng.normal(size=n) * 0.01 for n in (7, 6, 6, 6)] + [k] + [rng.normal(size=7) for _ in range(2)]
    robot = impedance_torque(J, m, *args[:4], k, *args[5:], ImpedanceGains(inertia="robot"))
    unit = impedance_torque(J, m, *args[:4], k, *args[5:], ImpedanceGains(inertia="unit"))
    np.testing.assert_allclose(unit, robot, rtol=1e-12, atol=1e-12)


def test_unit_inertia_caps_the_commanded_spring_wrench_at_the_same_newtons():
    # Λ = 4 kg I: the spring wrench is 4 K Δx; capped at 100 N it is 100 N along Δx, and exact below.
    J = np.hstack([np.eye(6), np.zeros((6, 1))])
    m = task_model(J, np.diag([4.0] * 6 + [1.0]))
    z6, z7 = np.zeros(6), np.zeros(7)
    k = np.array([500.0, 500.0, 500.0, 50.0, 50.0, 50.0])
    far = np.array([0.03, -0.04, 0.0, 0.0, 0.0, 0.0])  # 4 K Δx = (60, -80, 0), norm 100 N: at the cap
    gains = ImpedanceGains(inertia="unit", max_spring_force_n=50.0)
    tau = impedance_torque(J, m, z7, far, z6, z6, k, z7, z7, gains)
    np.testing.assert_allclose(tau[:6], [30.0, -40.0, 0, 0, 0, 0], atol=1e-9)
    uncapped = impedance_torque(J, m, z7, far, z6, z6, k, z7, z7,
                                ImpedanceGains(inertia="unit", max_spring_force_n=None))
    np.testing.assert_allclose(uncapped[:6], [60.0, -80.0, 0, 0, 0, 0], atol=1e-9)


def simulate_point_mass(mass_kg, k_n_per_m, zeta, x0, force_n, steps=4000, dt=1e-3, inertia="robot"):
    """A 6-DOF point 'robot' (J = [I | 0], M = diag) under the law, integrated semi-implicitly; x history."""
    J = np.hstack([np.eye(6), np.zeros((6, 1))])
    M = np.diag([mass_kg] * 6 + [1.0])
    m = task_model(J, M)
    gains = ImpedanceGains(inertia=inertia, damping_ratio=zeta, nullspace_stiffness_nm_per_rad=0.0,
                           nullspace_damping_nms_per_rad=0.0)
    k = np.full(6, k_n_per_m)
    x, v, hist = np.zeros(7), np.zeros(7), []
    x[:6] = x0
    for _ in range(steps):
        tau = impedance_torque(J, m, np.zeros(7), -x[:6], -v[:6], np.zeros(6), k, np.zeros(7), v, gains)
        v = v + dt * (tau + np.r_[force_n, 0.0]) / np.diag(M)
        x = x + dt * v
        hist.append(x[:6].copy())
    return np.array(hist)


def test_point_mass_deflects_by_f_over_k_and_critical_damping_does_not_overshoot():
    f = np.array([5.0, -10.0, 20.0, 0, 0, 0])
    x = simulate_point_mass(2.0, 500.0, 1.0, np.zeros(6), f)
    np.testing.assert_allclose(x[-1, :3], f[:3] / 500.0, rtol=1e-3)
    step = simulate_point_mass(2.0, 500.0, 1.0, np.r_[0.05, 0, 0, 0, 0, 0], np.zeros(6))
    assert step[:, 0].min() > -1e-4 * 0.05
    under = simulate_point_mass(2.0, 500.0, 0.5, np.r_[0.05, 0, 0, 0, 0, 0], np.zeros(6))
    # ζ = 0.5 overshoots by exp(-πζ/√(1-ζ²)) ≈ 16 %.
    assert -under[:, 0].min() / 0.05 == pytest.approx(np.exp(-np.pi * 0.5 / np.sqrt(0.75)), rel=0.05)


def test_point_mass_under_the_unit_law_deflects_by_f_over_m_k_and_is_critically_damped():
    # Λ = m I: a static force F deflects the point by F / (m K); the closed loop ë + 2ζ√K ė + K e = 0 has no m.
    f = np.array([5.0, -10.0, 20.0, 0, 0, 0])
    x = simulate_point_mass(2.0, 500.0, 1.0, np.zeros(6), f, inertia="unit")
    np.testing.assert_allclose(x[-1, :3], f[:3] / (2.0 * 500.0), rtol=1e-3)
    step = simulate_point_mass(2.0, 500.0, 1.0, np.r_[0.05, 0, 0, 0, 0, 0], np.zeros(6), inertia="unit")
    assert step[:, 0].min() > -1e-4 * 0.05
    under = simulate_point_mass(2.0, 500.0, 0.5, np.r_[0.05, 0, 0, 0, 0, 0], np.zeros(6), inertia="unit")
    assert -under[:, 0].min() / 0.05 == pytest.approx(np.exp(-np.pi * 0.5 / np.sqrt(0.75)), rel=0.05)


def test_clamp_torque_respects_limits():
    limits = np.array([87.0] * 4 + [12.0] * 3)
    tau = clamp_torque(np.array([100.0, -100, 50, 0, 13, -13, 5]), limits)
    np.testing.assert_array_equal(tau, [87, -87, 50, 0, 12, -12, 5])


def test_rotations_round_trip_and_double_cover():
    rng = np.random.default_rng(4)
    r = rng.normal(size=(50, 3))
    r *= (rng.uniform(0, np.pi - 1e-3, 50) / np.linalg.norm(r, axis=1))[:, None]
    q = quat_from_rotvec(r)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0)
    np.testing.assert_allclose(rotvec_from_quat(q), r, atol=1e-9)
    np.testing.assert_allclose(rotvec_from_quat(-q), r, atol=1e-9)
    np.testing.assert_allclose(rotvec_from_quat(quat_from_rotvec([1e-9, 0, 0])), [1e-9, 0, 0], rtol=1e-9)
    # A half turn about z then a quarter turn about x, by hand: (x, y, z, w).
    qz = np.array([0, 0, 1.0, 0])
    qx = np.array([np.sin(np.pi / 4), 0, 0, np.cos(np.pi / 4)])
    np.testing.assert_allclose(quat_multiply(qx, qz), [0, -np.sin(np.pi / 4), np.cos(np.pi / 4), 0], atol=1e-12)
    np.testing.assert_allclose(quat_multiply(q, quat_conjugate(q))[:, 3], 1.0)


def test_orientation_error_takes_the_short_way_and_ignores_the_sign():
    q = quat_from_rotvec([0.0, 0.0, 3.0])
    target = quat_from_rotvec([0.0, 0.0, -3.0])
    np.testing.assert_allclose(orientation_error(target, q), [0, 0, 2 * np.pi - 6.0], atol=1e-9)
    np.testing.assert_allclose(orientation_error(-target, q), orientation_error(target, q), atol=1e-12)


def test_single_and_batched_orientation_errors_agree():
    rng = np.random.default_rng(5)
    a = quat_from_rotvec(rng.normal(size=(40, 3)))
    b = quat_from_rotvec(rng.normal(size=(40, 3))) * np.sign(rng.normal(size=(40, 1)))
    batched = orientation_error(a, b)
    single = np.array([orientation_error(x, y) for x, y in zip(a, b)])
    np.testing.assert_allclose(single, batched, atol=1e-12)
    assert np.linalg.norm(batched, axis=1).max() <= np.pi + 1e-12


def test_pose_convention_round_trips_through_the_nominal_orientation():
    q_nom = np.array([1.0, 0, 0, 0])
    pose = np.array([[0.5, 0.1, 0.4, 0.1, -0.2, 0.3]])
    quat = quat_from_pose(pose, q_nom)
    np.testing.assert_allclose(pose_from_position_quat(pose[:, :3], quat, q_nom), pose, atol=1e-12)
    np.testing.assert_allclose(pose_from_position_quat([0, 0, 0], q_nom, q_nom), np.zeros(6), atol=1e-12)


def test_gains_refuse_negative_values_and_unknown_inertias():
    with pytest.raises(ValueError, match="damping_ratio"):
        ImpedanceGains(damping_ratio=-1.0)
    with pytest.raises(ValueError, match="unknown inertia 'identity'; expected one of: robot, unit"):
        ImpedanceGains(inertia="identity")


def test_each_inertia_is_one_strategy_of_the_table_chosen_by_its_name():
    assert list(INERTIAS) == ["robot", "unit"]
    for name, wrench in INERTIAS.items():
        gains = ImpedanceGains(inertia=name)
        assert gains.task_wrench is wrench and gains.task_wrench is gains.task_wrench
    # the strategy looked up is no setting: equality and hashing of the gains ignore it
    looked_up = ImpedanceGains(inertia="unit")
    assert looked_up.task_wrench is INERTIAS["unit"]
    assert looked_up == ImpedanceGains(inertia="unit") and hash(looked_up) == hash(ImpedanceGains(inertia="unit"))
