"""The PyBullet adapter: model calls agree with the simulated dynamics, frames and scene primitives behave."""

import numpy as np
import pytest

from pastil.sim import panda
from pastil.sim.impedance import task_model
from pastil.sim.world import World


@pytest.fixture
def world():
    with World() as w:
        yield w


def test_a_seven_dof_mass_matrix_call_is_refused(world):
    q9 = list(world.state().q) + [0.02, 0.02]
    assert np.array(world.mass_matrix_of(q9)).shape == (9, 9)
    with pytest.raises(ValueError, match="9 movable DOFs"):
        world.mass_matrix_of(q9[:7])


def test_gravity_is_on_and_the_bias_torque_holds_the_arm(world):
    s0 = world.state()
    for _ in range(200):
        world.step(world.state().bias)
    assert np.abs(world.state().q - s0.q).max() < 1e-6
    for _ in range(200):
        world.step(np.zeros(7))
    assert np.abs(world.state().q - s0.q).max() > 1e-2


def test_ee_twist_is_the_velocity_of_the_control_frame(world):
    world.step(world.state().bias + np.array([3.0, -2.0, 1.0, 2.0, 0.5, -0.5, 0.3]))
    s0 = world.state()
    world.step(s0.bias)
    s1 = world.state()
    np.testing.assert_allclose((s1.ee_pos - s0.ee_pos) / world.dt_s, s1.ee_twist[:3], rtol=0.02, atol=1e-4)


def test_end_effector_force_is_reapplied_every_step_at_the_control_frame(world):
    # From rest under gravity compensation, a constant force F accelerates the frame by Λ⁻¹ F.
    s = world.state()
    force = np.array([0.0, 5.0, -8.0])
    world.apply_end_effector_force(force)
    n = 20
    for _ in range(n):
        world.step(world.state().bias)
    expected = np.linalg.solve(task_model(s.jacobian, s.mass_matrix).inertia, np.r_[force, 0, 0, 0])[:3]
    np.testing.assert_allclose(world.state().ee_twist[:3], expected * n * world.dt_s, rtol=0.03)


def test_inverse_kinematics_reaches_the_pose_and_restores_the_state(world):
    before = world.state().q
    target = np.array([0.55, 0.1, 0.3])
    q = world.inverse_kinematics(target, panda.GRIPPER_DOWN_XYZW, panda.HOME_Q7)
    np.testing.assert_array_equal(world.state().q, before)
    world.reset_arm(q)
    s = world.state()
    np.testing.assert_allclose(s.ee_pos, target, atol=1e-4)
    assert abs(abs(np.dot(s.ee_quat, panda.GRIPPER_DOWN_XYZW)) - 1.0) < 1e-4


def test_boxes_rest_on_the_floor_touch_it_and_follow_the_gripper_when_attached(world):
    box = world.add_box([0.03, 0.03, 0.03], [0.8, 0.3, 0.2], 0.5)
    world.set_mass(box, 1.0)
    for _ in range(600):
        world.step(world.state().bias)
    assert world.body_position(box)[2] == pytest.approx(0.03, abs=1e-3)
    assert world.in_contact(box, world.floor)
    assert not world.in_contact(box, world.robot)
    hanging = world.add_box([0.02, 0.02, 0.02], world.state().ee_pos - [0, 0, 0.05], 0.2)
    world.attach_to_end_effector(hanging)
    for _ in range(300):
        world.step(world.state().bias + np.array([0, 0, 0, -3.0, 0, 0, 0]))
    np.testing.assert_allclose(world.body_position(hanging) - world.state().ee_pos, [0, 0, -0.05], atol=3e-3)
    assert np.linalg.norm(world.body_velocity(hanging) - world.state().ee_twist[:3]) < 0.05


def test_bad_joint_vector_is_refused(world):
    with pytest.raises(ValueError, match="7 finite"):
        world.reset_arm([0.0] * 6)


def test_a_world_without_visual_meshes_simulates_bit_for_bit_the_same(monkeypatch):
    # 1.5 s of Push's demonstration with its oracle: the hand meets the cube, so contacts are compared too
    import pastil.run as run_module
    from pastil.run import execute_task, resolve_config
    from pastil.tasks import make_task

    cfg = resolve_config("push", "ha-pastil")
    task = make_task("push", cfg.task)
    _, demo = task.demonstration(rate_hz=1.0 / cfg.control_dt_s)
    demo = demo[:1500]
    k = np.full((len(demo), 3), 200.0)
    runs = {}
    for visuals in (True, False):
        monkeypatch.setattr(run_module, "World", lambda visuals=visuals, **kw: World(visuals=visuals, **kw))
        runs[visuals] = execute_task(task, demo, k, {"mass_kg": 2.5}, task.oracle(0), cfg)
    assert any(name == "contact_start" for name, _ in runs[True].events)
    assert runs[True].events == runs[False].events
    for name in ("pose", "teacher_force_n", "torque_nm"):
        assert np.array_equal(getattr(runs[True], name), getattr(runs[False], name))
    assert np.array_equal(runs[True].bodies["cube"], runs[False].bodies["cube"])
    with World() as headless, pytest.raises(ValueError, match="without the robot's visual meshes"):
        headless.render([0, 0, 0], 1.0, 0.0, -30.0, 8, 8)
