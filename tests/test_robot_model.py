"""The robot models: identified parameters reach PyBullet, the controller holds on them, joint losses really act; the
simulated physics on both engines (the ``engine`` fixture of conftest.py), the parameters as PyBullet reads them."""

import os

import numpy as np
import pytest

from pastil.episode import execute
from pastil.sim import panda
from pastil.sim import robot_model as rm
from pastil.sim.engines import world_class
from pastil.sim.world import World, p

Q_NOM = panda.GRIPPER_DOWN_XYZW
TASK_POSITION_M = np.array([0.55, 0.0, 0.35])  # as tests/test_controller_physics.py
ARM_LINKS = [f"panda_link{i}" for i in range(1, 8)]


def link_indices(w: World) -> dict[str, int]:
    n = p.getNumJoints(w.robot, physicsClientId=w._c)
    return {p.getJointInfo(w.robot, j, physicsClientId=w._c)[12].decode(): j for j in range(n)}


def task_world(robot_model: str, engine: str = "pybullet") -> tuple[World, np.ndarray]:
    w = world_class(engine)(robot_model=robot_model)
    w.reset_arm(w.inverse_kinematics(TASK_POSITION_M, Q_NOM, panda.HOME_Q7))
    s = w.state()
    return w, np.r_[s.ee_pos, 0.0, 0.0, 0.0]


def hold(x0, steps):
    return np.tile(x0, (steps, 1))


def deflection_over_expected(robot_model: str, axis: int, k_n_per_m: float, engine: str = "pybullet") -> float:
    """Static deflection under a force of 0.02 K along ``axis``, divided by F/K (1 for an ideal spring)."""
    w, x0 = task_world(robot_model, engine)
    force = np.zeros(3)
    force[axis] = 0.02 * k_n_per_m
    with w:
        rec = execute(w, hold(x0, 2500), np.full((2500, 3), k_n_per_m), q_nominal=Q_NOM,
                      force_fn=lambda t, pos, vel: force)
    return (rec.pose[-20:, axis].mean() - x0[axis]) / 0.02


# -- the parameters ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["identified", "identified-damped"])
def test_pybullet_reads_back_the_tabled_masses_coms_and_full_inertia_tensors(name):
    model = rm.robot_model(name)
    assert set(ARM_LINKS) <= set(model.inertials)
    with World(robot_model=name) as w:
        index = link_indices(w)
        for link, expected in model.inertials.items():
            mass, _, principal, com, orn, *_ = p.getDynamicsInfo(w.robot, index[link], physicsClientId=w._c)
            # PyBullet keeps the tensor as principal moments in a rotated inertial frame: rebuild it.
            rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
            assert mass == pytest.approx(expected.mass_kg, abs=1e-9), link
            np.testing.assert_allclose(com, expected.com_m, atol=1e-9, err_msg=link)
            np.testing.assert_allclose(rot @ np.diag(principal) @ rot.T, expected.tensor(), atol=1e-7, err_msg=link)


def test_the_identified_arm_is_two_kilograms_heavier_than_the_bundled_one():
    masses = {}
    for name in ("bundled", "identified"):
        with World(robot_model=name) as w:
            index = link_indices(w)
            masses[name] = sum(p.getDynamicsInfo(w.robot, index[link], physicsClientId=w._c)[0] for link in ARM_LINKS)
    assert masses["identified"] == pytest.approx(16.062132, abs=1e-6)  # Gaz et al. 2019, links 1-7
    assert masses["bundled"] == pytest.approx(14.05, abs=1e-6)
    assert masses["identified"] - masses["bundled"] > 1.5


def test_the_generated_urdf_is_deterministic_content_addressed_and_its_meshes_resolve():
    path = rm.urdf_path("identified")
    assert rm.urdf_path("identified-damped") == path  # same dynamics file; the losses are applied by World
    assert rm.urdf_path("bundled").endswith(os.path.join("franka_panda", "panda.urdf"))
    text = rm._generated_urdf_text(rm.urdf_path("bundled"), rm.robot_model("identified").inertials)
    with open(path, encoding="utf-8") as f:
        assert f.read() == text
    meshes = [line.split('filename="')[1].split('"')[0] for line in text.splitlines() if "filename=" in line]
    assert len(meshes) == 22 and all(os.path.isabs(m) and os.path.isfile(m) for m in meshes)


def test_an_unknown_model_is_refused_with_the_valid_names_on_one_line():
    with pytest.raises(ValueError, match="expected one of: bundled, identified, identified-damped$"):
        World(robot_model="gazebo")


# -- the controller on the identified model ---------------------------------------------------------------------
@pytest.mark.parametrize("model", ["bundled", "identified"])
def test_mass_matrix_and_bias_predict_the_simulated_acceleration(model, engine):
    # M q̈ = τ − (g + c): one step of a random torque from a moving state, semi-implicit Euler in both engines; the
    # inertial frames each engine builds from either URDF agree with its model calls.
    rng = np.random.default_rng(0)
    with world_class(engine)(robot_model=model) as w:
        w.step(w.state().bias + rng.normal(0, 0.5, 7))
        s = w.state()
        tau = s.bias + rng.normal(0, 2.0, 7)
        w.step(tau)
        ddq = (w.state().dq - s.dq) / w.dt_s
    np.testing.assert_allclose(s.mass_matrix @ ddq, tau - s.bias, atol=2e-3 * np.abs(tau - s.bias).max())


@pytest.mark.parametrize("k_n_per_m", [100.0, 1500.0])
@pytest.mark.parametrize("axis", [0, 1, 2])
def test_static_deflection_is_force_over_stiffness_on_the_identified_model(k_n_per_m, axis, engine):
    assert deflection_over_expected("identified", axis, k_n_per_m, engine) == pytest.approx(1.0, rel=0.05)


def test_the_step_response_is_critically_damped_on_the_identified_model(engine):
    w, x0 = task_world("identified", engine)
    target = x0 + np.r_[0.03, 0, 0, 0, 0, 0]
    with w:
        rec = execute(w, hold(target, 1500), np.full((1500, 3), 500.0), q_nominal=Q_NOM, log_every=1)
    x = rec.pose[:, 0]
    assert abs(x[-1] - target[0]) < 1e-3
    assert (x.max() - target[0]) / 0.03 < 0.05  # measured -0.1 %: no overshoot


# -- the joint losses of the damped model -----------------------------------------------------------------------
def test_the_controller_model_does_not_know_the_joint_losses():
    states = []
    for name in ("identified", "identified-damped"):
        with World(robot_model=name) as w:
            w.reset_arm(panda.HOME_Q7)
            for j, v in zip(panda.ARM_JOINTS, np.linspace(-0.5, 0.5, 7)):
                p.resetJointState(w.robot, j, panda.HOME_Q7[j], v, physicsClientId=w._c)
            states.append(w.state())
    np.testing.assert_array_equal(states[0].mass_matrix, states[1].mass_matrix)
    np.testing.assert_array_equal(states[0].bias, states[1].bias)


def test_sliding_joints_obey_m_qdd_equals_tau_minus_bias_damping_and_coulomb_friction():
    d, f = rm.JOINT_DAMPING_NMS_PER_RAD, rm.JOINT_FRICTION_NM
    rng = np.random.default_rng(3)
    with World(robot_model="identified-damped") as w:
        for _ in range(3):
            w.reset_arm(panda.HOME_Q7)
            # Fast enough that one step of friction cannot stop any joint (the constraint would then stick it).
            dq0 = rng.choice([-1.0, 1.0], 7) * rng.uniform(0.3, 0.8, 7)
            for j, v in zip(panda.ARM_JOINTS, dq0):
                p.resetJointState(w.robot, j, panda.HOME_Q7[j], v, physicsClientId=w._c)
            s = w.state()
            tau = s.bias + rng.normal(0, 2.0, 7)
            w.step(tau)
            ddq = (w.state().dq - s.dq) / w.dt_s
            expected = tau - s.bias - d * s.dq - f * np.sign(s.dq)
            np.testing.assert_allclose(s.mass_matrix @ ddq, expected, atol=2e-3 * np.abs(expected).max())


@pytest.mark.parametrize("fraction, moves", [(0.9, False), (1.1, True)])
def test_a_joint_sticks_below_its_coulomb_friction_and_slides_above_it(fraction, moves, engine):
    # One joint at a time: pushed together, the joints' inertial coupling can hold one of them still.
    moved = np.zeros(7)
    with world_class(engine)(robot_model="identified-damped") as w:
        for j in range(7):
            w.reset_arm(panda.HOME_Q7)
            push = np.zeros(7)
            push[j] = fraction * rm.JOINT_FRICTION_NM[j]
            for _ in range(200):
                w.step(w.state().bias + push)
            moved[j] = abs(w.state().q[j] - panda.HOME_Q7[j])
    if moves:
        assert moved.min() > 5e-4  # 10 % above f every joint turns in 0.2 s (measured 0.8-5 mrad)
    else:
        assert moved.max() < 1e-4  # 10 % below f: only the constraint solver's creep (measured < 3.1e-5 rad)


def test_joint_friction_makes_a_dead_band_for_the_impedance_controller(engine):
    # The controller does not compensate the friction, so a small push stays inside it: at K = 500 N/m a 10 N push
    # along x deflects 25 % of F/K on the damped plant (measured), the full F/K without the losses.
    assert deflection_over_expected("identified-damped", 0, 500.0, engine) < 0.5
    assert deflection_over_expected("identified", 0, 500.0, engine) == pytest.approx(1.0, rel=0.05)
