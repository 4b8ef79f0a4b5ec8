"""The impedance controller in simulation, against analytic values: F/K deflection, damping, holding, limits; on
both engines (the ``engine`` fixture of conftest.py) wherever the test needs free space only."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pastil.episode import ControllerConfig, SafetyMonitor, execute
from pastil.errors import UnstableSimulationError
from pastil.sim import panda
from pastil.sim.engines import world_class
from pastil.sim.impedance import task_model
from pastil.sim.protocol import World

Q_NOM = panda.GRIPPER_DOWN_XYZW
#: A pose the tasks use: gripper down above the table area.
TASK_POSITION_M = np.array([0.55, 0.0, 0.35])


def task_world(engine: str = "pybullet") -> tuple[World, np.ndarray]:
    w = world_class(engine)()
    w.reset_arm(w.inverse_kinematics(TASK_POSITION_M, Q_NOM, panda.HOME_Q7))
    s = w.state()
    return w, np.r_[s.ee_pos, 0.0, 0.0, 0.0]


def hold(x0, steps):
    return np.tile(x0, (steps, 1))


@pytest.mark.parametrize("k_n_per_m", [100.0, 500.0, 1500.0])
@pytest.mark.parametrize("axis", [0, 1, 2])
def test_static_deflection_is_force_over_stiffness(k_n_per_m, axis, engine):
    w, x0 = task_world(engine)
    force = np.zeros(3)
    force[axis] = 0.02 * k_n_per_m  # 2 cm expected
    with w:
        rec = execute(w, hold(x0, 2500), np.full((2500, 3), k_n_per_m), q_nominal=Q_NOM,
                      force_fn=lambda t, p, v: force)
    deflection = rec.pose[-20:, axis].mean() - x0[axis]
    assert deflection == pytest.approx(force[axis] / k_n_per_m, rel=0.05)


def overshoot(damping_ratio: float, engine: str, **controller) -> float:
    w, x0 = task_world(engine)
    target = x0 + np.r_[0.03, 0, 0, 0, 0, 0]
    with w:
        rec = execute(w, hold(target, 1500), np.full((1500, 3), 500.0), q_nominal=Q_NOM,
                      controller=ControllerConfig(damping_ratio=damping_ratio, **controller), log_every=1)
    x = rec.pose[:, 0]
    assert abs(x[-1] - target[0]) < 1e-3  # it settles on the target
    return (x.max() - target[0]) / 0.03


def test_step_response_is_critically_damped_and_halved_damping_overshoots(engine):
    critical = overshoot(1.0, engine)
    halved = overshoot(0.5, engine)
    # A single mass at ζ = 0.5 would overshoot 16 %; the x-step also excites the rotational modes coupled through
    # Λ, which the factorization design damps too, so the measured overshoot is smaller (about 6.5 %).
    assert critical < 0.05
    assert halved > 0.05 and halved - critical > 0.04


def test_holds_the_pose_within_a_millimetre_at_the_lowest_stiffness(engine):
    w, x0 = task_world(engine)
    with w:
        rec = execute(w, hold(x0, 2000), np.full((2000, 3), 10.0), q_nominal=Q_NOM)
    assert np.linalg.norm(rec.pose[:, :3] - x0[:3], axis=1).max() < 1e-3
    assert np.abs(rec.pose[:, 3:]).max() < 1e-3


@pytest.mark.parametrize("force_n, expected_z_m", [(50.0, 0.4 - 50.0 / 1500.0), (297.0, 0.0)])
def test_the_appendix_c_push_deflects_by_f_over_k_below_the_spring_cap_and_beyond_it_reaches_the_floor(
        force_n, expected_z_m, engine):
    # Appendix C's push along -Z (rising over 0.25 s, then held) at the first pose, K = 1500 N/m: 50 N deflects by
    # F/K; 297 N is beyond the 100 N spring cap, so the arm yields until the floor stops the hand (the control frame
    # between the fingertips ends 6 mm above it on both engines; the arm's speed on the way down reaches 8-9 times
    # its rated limit, which is why Appendix C's trials declare only divergence unstable).
    from pastil.studies.interaction_forces import LIMITS, RISE_S

    w = world_class(engine)()
    w.reset_arm(w.inverse_kinematics(np.array([0.5, 0.0, 0.4]), Q_NOM, panda.HOME_Q7))
    x0 = np.r_[w.state().ee_pos, 0.0, 0.0, 0.0]
    push = np.array([0.0, 0.0, -force_n])
    with w:
        rec = execute(w, hold(x0, 2000), np.full((2000, 3), 1500.0), q_nominal=Q_NOM, controller=LIMITS,
                      force_fn=lambda t, p, v: push * min(t / RISE_S, 1.0))
    assert rec.pose[-20:, 2].mean() == pytest.approx(expected_z_m, abs=0.01 if force_n > 100.0 else 1e-3)


def test_torques_never_exceed_the_panda_limits_even_when_saturated(engine):
    w, x0 = task_world(engine)
    with w:
        rec = execute(w, hold(x0, 600), np.full((600, 3), 1500.0), q_nominal=Q_NOM, log_every=1,
                      force_fn=lambda t, p, v: np.array([0.0, 0.0, -400.0]),
                      controller=ControllerConfig(max_joint_speed_ratio=10.0, max_saturation_s=10.0))
    assert rec.limits[1] == 1.0  # the clamp was active: the largest torque ratio
    assert np.all(np.abs(rec.torque_nm) <= panda.TORQUE_LIMITS_NM)


def test_a_joint_speed_beyond_the_limits_is_reported_as_unstable(engine):
    w, x0 = task_world(engine)
    with w, pytest.raises(UnstableSimulationError, match="speed") as info:
        execute(w, hold(x0, 500), np.full((500, 3), 500.0), q_nominal=Q_NOM,
                controller=ControllerConfig(max_joint_speed_ratio=1.0),
                force_fn=lambda t, p, v: np.array([500.0, 0.0, 0.0]) * (t < 0.05))
    assert 0.0 < info.value.time_s < 0.1


def test_the_safety_monitor_allows_exactly_max_saturation_s_of_saturated_torques():
    # No simulator: 1 ms steps, the window of 0.005 s is 5 saturated steps; an unsaturated step resets the count.
    monitor = SafetyMonitor(ControllerConfig(max_saturation_s=0.005), dt_s=0.001)
    over = panda.TORQUE_LIMITS_NM * np.r_[2.0, -3.0, 0, 0, 0, 0, 0]
    for k in range(5):
        clamped = monitor.limit_torque(over, k * 1e-3)
    np.testing.assert_array_equal(clamped[:2], panda.TORQUE_LIMITS_NM[:2] * [1.0, -1.0])
    monitor.limit_torque(0.5 * panda.TORQUE_LIMITS_NM, 0.005)
    for k in range(5):
        monitor.limit_torque(over, 0.006 + k * 1e-3)
    with pytest.raises(UnstableSimulationError, match="saturated for more than 0.005 s"):
        monitor.limit_torque(over, 0.011)
    assert monitor.max_torque_ratio == 1.0


def test_the_safety_monitor_names_the_fast_joint_and_refuses_nan():
    monitor = SafetyMonitor(ControllerConfig(max_joint_speed_ratio=1.0), dt_s=0.001)
    dq = 0.5 * panda.VELOCITY_LIMITS_RAD_S
    monitor.check_speed(dq, 0.0)
    assert monitor.max_joint_speed_ratio == pytest.approx(0.5)
    dq[3] *= 2.2
    with pytest.raises(UnstableSimulationError, match="joint 4 speed"):
        monitor.check_speed(dq, 0.001)
    with pytest.raises(UnstableSimulationError, match="non-finite joint velocity"):
        monitor.check_speed(np.r_[np.nan, np.zeros(6)], 0.002)
    with pytest.raises(UnstableSimulationError, match="non-finite torque"):
        monitor.limit_torque(np.r_[np.inf, np.zeros(6)], 0.003)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", range(7))
def test_the_safety_monitor_refuses_a_non_finite_value_at_any_joint_among_small_ones(bad, where):
    # Python's max() does not propagate NaN as numpy's reductions do (max([0.1, nan]) is 0.1): the checks' finite
    # sum must catch it wherever it sits
    monitor = SafetyMonitor(ControllerConfig(max_joint_speed_ratio=1.0), dt_s=0.001)
    dq, tau = 0.1 * panda.VELOCITY_LIMITS_RAD_S, 0.1 * panda.TORQUE_LIMITS_NM
    dq[where] = tau[where] = bad
    with pytest.raises(UnstableSimulationError, match="non-finite joint velocity"):
        monitor.check_speed(dq, 0.0)
    with pytest.raises(UnstableSimulationError, match="non-finite torque"):
        monitor.limit_torque(tau, 0.0)
    assert monitor.max_joint_speed_ratio == monitor.max_torque_ratio == 0.0  # nothing recorded from them


def test_the_safety_monitor_keeps_numpys_ratios_to_the_bit():
    rng = np.random.default_rng(3)
    monitor = SafetyMonitor(ControllerConfig(), dt_s=0.001)
    for _ in range(50):
        dq = rng.normal(0.0, 1.0, 7)
        tau = rng.normal(0.0, 0.3, 7) * panda.TORQUE_LIMITS_NM
        monitor.check_speed(dq, 0.0)
        monitor.limit_torque(tau, 0.0)
    dqs = np.random.default_rng(3)
    speeds, torques = [], []
    for _ in range(50):
        dq = dqs.normal(0.0, 1.0, 7)
        tau = dqs.normal(0.0, 0.3, 7) * panda.TORQUE_LIMITS_NM
        speeds.append(np.max(np.abs(dq) * (1.0 / panda.VELOCITY_LIMITS_RAD_S)))
        torques.append(min(np.max(np.abs(tau) / panda.TORQUE_LIMITS_NM), 1.0))
    assert monitor.max_joint_speed_ratio == max(speeds) and monitor.max_torque_ratio == max(torques)


def moving_execution(engine: str):
    """A 0.4 s execution on ``engine``: a reference moving 5 cm along three axes, a sinusoidal force along y."""
    w, x0 = task_world(engine)
    ref = hold(x0, 400) + np.linspace(0, 0.05, 400)[:, None] * np.r_[1, 1, -1, 0, 0, 0]
    with w:
        return execute(w, ref, np.full((400, 3), 300.0), q_nominal=Q_NOM,
                       force_fn=lambda t, p, v: np.array([0.0, 10.0 * np.sin(20 * t), 0.0]))


def test_same_commands_give_bit_identical_episodes(engine):
    records = [moving_execution(engine) for _ in range(2)]
    np.testing.assert_array_equal(records[0].pose, records[1].pose)
    np.testing.assert_array_equal(records[0].torque_nm, records[1].torque_nm)


def test_one_execution_is_bit_identical_in_two_processes(engine):
    # Each process builds its engine from nothing (no state shared through a module or a cache); the float64
    # values are compared as their exact hex strings.
    code = ("import json, sys; from test_controller_physics import moving_execution; "
            "r = moving_execution(sys.argv[1]); "
            "print(json.dumps([[x.hex() for x in a.ravel().tolist()] for a in (r.pose, r.torque_nm, r.q)]))")
    outputs = [json.loads(subprocess.run([sys.executable, "-c", code, engine], capture_output=True, text=True,
                                         check=True, cwd=Path(__file__).parent).stdout) for _ in range(2)]
    assert len(outputs[0][0]) == 40 * 6
    assert outputs[0] == outputs[1]


def test_refreshing_the_dynamics_every_ten_steps_changes_tracking_by_micrometres(engine):
    poses = []
    for every in (1, 10):
        w, x0 = task_world(engine)
        s = np.linspace(0.0, 1.0, 2000)[:, None]
        ref = hold(x0, 2000) + np.hstack([0.1 * np.sin(np.pi * s) ** 2, 0.1 * np.sin(2 * np.pi * s),
                                          np.zeros((2000, 4))])
        with w:
            poses.append(execute(w, ref, np.full((2000, 3), 500.0), q_nominal=Q_NOM,
                                 controller=ControllerConfig(dynamics_every=every)).pose)
    assert np.abs(poses[0] - poses[1]).max() < 5e-5  # measured 1.2e-5 m / 2.3e-5 rad on a 0.2 m motion


UNIT = dict(inertia="unit", max_spring_force_n=None)  # the thesis's law (eq. 2.2 with K_M = I, h_e unmeasured)


@pytest.mark.parametrize("k_n_per_m", [100.0, 1000.0])
@pytest.mark.parametrize("axis", [0, 2])
def test_unit_inertia_law_deflects_by_lambda_k_inverse_f(k_n_per_m, axis, engine):
    w, x0 = task_world(engine)
    s = w.state()
    inertia = task_model(s.jacobian, s.mass_matrix).inertia
    stiffness = np.r_[np.full(3, k_n_per_m), np.full(3, ControllerConfig.rotational_stiffness_nm_per_rad)]
    force = np.zeros(6)
    force[axis] = 5.0
    expected = np.linalg.solve(inertia @ np.diag(stiffness), force)[:3]  # (Λ K)⁻¹ F, coupled through Λ
    with w:
        rec = execute(w, hold(x0, 2500), np.full((2500, 3), k_n_per_m), q_nominal=Q_NOM,
                      controller=ControllerConfig(**UNIT), force_fn=lambda t, p, v: force[:3])
    deflection = rec.pose[-20:, :3].mean(axis=0) - x0[:3]
    assert np.linalg.norm(deflection - expected) < 0.05 * np.linalg.norm(expected)
    # and it is not F/K: Λ is far from 1 kg at this pose
    assert abs(deflection[axis] - force[axis] / k_n_per_m) > 0.2 * abs(force[axis] / k_n_per_m)


def test_unit_inertia_step_at_its_damping_overshoots_under_5_percent_and_halved_more(engine):
    critical = overshoot(1.0, engine, **UNIT)
    halved = overshoot(0.5, engine, **UNIT)
    assert critical < 0.05
    assert halved > 0.05 and halved - critical > 0.04
