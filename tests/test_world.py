"""The engines' adapters: model calls agree with the simulated dynamics, frames and scene primitives (boxes, masses,
contacts, friction, attachment) behave; on both engines (the ``engine`` fixture of conftest.py) but where only
PyBullet has what a test needs, and the two engines model the same robot and start the tasks alike."""

import functools
import inspect
import subprocess
import sys

import numpy as np
import pytest

from pastil.errors import ConfigError
from pastil.sim import panda
from pastil.sim.engines import ENGINES, world_class
from pastil.sim.impedance import task_model
from pastil.sim.protocol import World as World_protocol
from pastil.sim.rotations import orientation_error_one
from pastil.sim.world import World


@pytest.fixture
def world():
    """A PyBullet world, for what only PyBullet has (its model calls' trap, boxes, contacts, visual meshes)."""
    with World() as w:
        yield w


@pytest.fixture
def any_world(engine):
    """A world of each engine."""
    with world_class(engine)() as w:
        yield w


def test_a_seven_dof_mass_matrix_call_is_refused(world):
    q9 = list(world.state().q) + [0.02, 0.02]
    assert np.array(world.mass_matrix_of(q9)).shape == (9, 9)
    with pytest.raises(ValueError, match="9 movable DOFs"):
        world.mass_matrix_of(q9[:7])


def test_gravity_is_on_and_the_bias_torque_holds_the_arm(any_world):
    world = any_world
    s0 = world.state()
    for _ in range(200):
        world.step(world.state().bias)
    assert np.abs(world.state().q - s0.q).max() < 1e-6
    for _ in range(200):
        world.step(np.zeros(7))
    assert np.abs(world.state().q - s0.q).max() > 1e-2


def test_ee_twist_is_the_velocity_of_the_control_frame(any_world):
    world = any_world
    world.step(world.state().bias + np.array([3.0, -2.0, 1.0, 2.0, 0.5, -0.5, 0.3]))
    s0 = world.state()
    world.step(s0.bias)
    s1 = world.state()
    np.testing.assert_allclose((s1.ee_pos - s0.ee_pos) / world.dt_s, s1.ee_twist[:3], rtol=0.02, atol=1e-4)


def test_end_effector_force_is_reapplied_every_step_at_the_control_frame(any_world):
    world = any_world
    # From rest under gravity compensation, a constant force F accelerates the frame by Λ⁻¹ F.
    s = world.state()
    force = np.array([0.0, 5.0, -8.0])
    world.apply_end_effector_force(force)
    n = 20
    for _ in range(n):
        world.step(world.state().bias)
    expected = np.linalg.solve(task_model(s.jacobian, s.mass_matrix).inertia, np.r_[force, 0, 0, 0])[:3]
    np.testing.assert_allclose(world.state().ee_twist[:3], expected * n * world.dt_s, rtol=0.03)


def test_inverse_kinematics_reaches_the_pose_and_restores_the_state(any_world):
    world = any_world
    before = world.state().q
    target = np.array([0.55, 0.1, 0.3])
    q = world.inverse_kinematics(target, panda.GRIPPER_DOWN_XYZW, panda.HOME_Q7)
    np.testing.assert_array_equal(world.state().q, before)
    world.reset_arm(q)
    s = world.state()
    np.testing.assert_allclose(s.ee_pos, target, atol=1e-4)
    assert abs(abs(np.dot(s.ee_quat, panda.GRIPPER_DOWN_XYZW)) - 1.0) < 1e-4


def test_boxes_rest_on_the_floor_touch_it_and_follow_the_gripper_when_attached(any_world):
    world = any_world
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
    before, ee_before = world.body_position(hanging), world.state().ee_pos
    world.step(world.state().bias + np.array([0, 0, 0, -3.0, 0, 0, 0]))
    np.testing.assert_allclose(world.body_position(hanging) - world.state().ee_pos, [0, 0, -0.05], atol=3e-3)
    velocity = (world.body_position(hanging) - before) / world.dt_s
    assert np.linalg.norm(velocity - (world.state().ee_pos - ee_before) / world.dt_s) < 0.05


def _push(world, box, force_n) -> None:
    """Push a box at its centre for the next step: what the protocol has no call for (the tasks push with the
    robot), each engine's own."""
    if isinstance(world, World):
        from pastil.sim.world import p

        p.applyExternalForce(box, -1, list(force_n), world.body_position(box).tolist(), p.WORLD_FRAME,
                             physicsClientId=world._c)
    else:
        world.data.xfrc_applied[box, :3] = force_n


@pytest.mark.parametrize(("on", "friction"), [("table", 0.5 * 0.5), ("floor", 0.5 * 1.0)])
def test_a_pushed_box_slides_against_the_product_of_the_two_frictions(engine, on, friction):
    # Bullet multiplies the two bodies' lateral frictions (the boxes' 0.5; the floor's plane.urdf gives 1); the MuJoCo
    # world sets each contact pair to that product. A 1 kg box pushed at 1.5 mu m g accelerates at 0.5 mu g (measured:
    # Bullet's friction up to 1 % above the product, MuJoCo's within 0.3 %); held at 0.8 mu m g it sticks (creeps
    # 10-34 µm in 0.4 s).
    with world_class(engine)() as world:
        top_m = 0.0
        if on == "table":
            top_m = 0.4
            world.add_box((0.3, 0.6, 0.2), (0.7, 0.0, 0.2), 0.0, fixed=True)
        box = world.add_box((0.05,) * 3, (0.7, -0.4, top_m + 0.05), 1.0)
        for _ in range(100):
            world.step(world.state().bias)
        for share, moved_m in ((0.8, 1e-4), (1.5, None)):
            y = []
            for _ in range(400):
                _push(world, box, [0.0, share * friction * 9.81, 0.0])
                world.step(world.state().bias)
                y.append(world.body_position(box)[1])
            if moved_m is not None:
                assert y[-1] - y[0] < moved_m
        t = np.arange(400) * world.dt_s
        acceleration = np.polyfit(t[200:], y[200:], 2)[0] * 2
        assert 1.5 * friction - acceleration / 9.81 == pytest.approx(friction, rel=0.02)
        # MuJoCo's soft contacts rock a box sliding on the floor, 0.45 mm high on average; Bullet's sinks it 10 µm
        assert world.body_position(box)[2] == pytest.approx(top_m + 0.05, abs=2e-3)


def test_changing_a_mass_keeps_the_state(any_world):
    # MuJoCo's constants derived from the masses are recomputed on a scratch copy of the data (mj_setConst resets
    # the data it is given to the reference configuration)
    world = any_world
    box = world.add_box((0.05,) * 3, (0.6, 0.2, 0.05), 1.0)
    for _ in range(50):
        world.step(world.state().bias + 0.5)
    before, at = world.state(), world.body_position(box)
    world.set_mass(box, 2.5)
    np.testing.assert_array_equal(world.state().q9, before.q9)
    np.testing.assert_array_equal(world.state().dq, before.dq)
    np.testing.assert_array_equal(world.body_position(box), at)


def test_the_mujoco_inverse_kinematics_refuses_a_pose_out_of_reach_and_restores_the_state():
    # PyBullet's solver returns its best effort; MuJoCo's world checks it in its own kinematics and says so instead
    # (the Panda reaches about 0.85 m)
    pytest.importorskip("mujoco", reason="MuJoCo is not installed (pip install 'pastil[mujoco]')")
    with world_class("mujoco")() as w:
        before = w.state()
        with pytest.raises(ValueError, match=r"pose \[1.5, 0.0, 0.4\] not reached \(residual 0.\d+ m"):
            w.inverse_kinematics([1.5, 0.0, 0.4], panda.GRIPPER_DOWN_XYZW, panda.HOME_Q7)
        np.testing.assert_array_equal(w.state().q9, before.q9)
        np.testing.assert_array_equal(w.state().jacobian, before.jacobian)


@pytest.mark.parametrize("task_name", ["push", "lift", "reuse"])
def test_both_engines_start_a_task_at_the_same_joint_configuration(task_name):
    # One solver for both (PyBullet's): the redundant arm's own solvers of the two engines picked starts up to
    # 0.6 rad apart in the nullspace; the start reached in MuJoCo's kinematics as closely as in PyBullet's
    pytest.importorskip("mujoco", reason="MuJoCo is not installed (pip install 'pastil[mujoco]')")
    from pastil.tasks import make_task
    from pastil.tasks.base import REST_Q

    task = make_task(task_name)
    target = np.asarray(getattr(task.config, "start_ee_m", None) or task.demonstration()[1][0, :3], dtype=float)
    quat = np.asarray(task.nominal_orientation_xyzw)
    starts = {}
    for name in ENGINES:
        with world_class(name)() as w:
            starts[name] = w.inverse_kinematics(target, quat, np.asarray(REST_Q))
            w.reset_arm(starts[name])
            s = w.state()
            np.testing.assert_allclose(s.ee_pos, target, atol=1e-5)
            assert np.linalg.norm(orientation_error_one(quat.tolist(), s.ee_quat.tolist())) < 1e-5
    np.testing.assert_array_equal(starts["mujoco"], starts["pybullet"])


def test_bad_joint_vector_is_refused(any_world):
    with pytest.raises(ValueError, match="7 finite"):
        any_world.reset_arm([0.0] * 6)


@pytest.mark.parametrize("robot_model", ["bundled", "identified-damped"])
def test_the_two_engines_model_the_same_robot(robot_model):
    # The same URDF through two importers: at random configurations the control frame's pose, J, M and the bias
    # agree to rounding (M to 1e-9: MuJoCo stores each inertia in its principal axes; the pose to 1e-7, PyBullet's
    # own precision: the norm of its link state's quaternion is 1 ± 4e-8).
    pytest.importorskip("mujoco", reason="MuJoCo is not installed (pip install 'pastil[mujoco]')")
    from pastil.sim.mujoco_world import MujocoWorld

    rng = np.random.default_rng(7)
    with World(robot_model=robot_model) as bullet, MujocoWorld(robot_model=robot_model) as mj:
        for _ in range(5):
            q9 = np.r_[panda.HOME_Q7 + rng.normal(0.0, 0.3, 7), rng.uniform(0.0, 0.04, 2)]
            bullet.reset_joints(q9)
            mj.reset_joints(q9)
            a, b = bullet.state(), mj.state()
            np.testing.assert_array_equal(b.q9, a.q9)
            np.testing.assert_allclose(b.ee_pos, a.ee_pos, atol=1e-7)
            assert abs(abs(np.dot(a.ee_quat, b.ee_quat)) - 1.0) < 1e-7
            np.testing.assert_allclose(b.jacobian, a.jacobian, atol=1e-12)
            np.testing.assert_allclose(b.mass_matrix, a.mass_matrix, atol=1e-9)
            np.testing.assert_allclose(b.bias, a.bias, atol=1e-9)


@pytest.mark.parametrize("robot_model, moved_rad, atol_rad, atol_rad_s",
                         [("bundled", 0.1, 1e-6, 1e-5), ("identified-damped", 0.01, 1e-4, 3e-3)])
def test_the_two_engines_move_the_arm_alike_in_free_space(robot_model, moved_rad, atol_rad, atol_rad_s):
    # The same torques for 0.3 s from the same configuration: the two engines stay together (measured 3.6e-8 rad
    # and 1.3e-7 rad/s on the bundled arm, which turns 0.14 rad; 1.7e-5 rad and 3.1e-4 rad/s on the damped one,
    # which turns 0.02 rad: its Coulomb friction is a constraint that each engine's solver resolves its own way).
    pytest.importorskip("mujoco", reason="MuJoCo is not installed (pip install 'pastil[mujoco]')")
    from pastil.sim.mujoco_world import MujocoWorld

    rng = np.random.default_rng(7)
    q9 = np.r_[panda.HOME_Q7 + rng.normal(0.0, 0.3, 7), 0.02, 0.02]
    extra = rng.normal(0.0, 2.0, 7)
    with World(robot_model=robot_model) as bullet, MujocoWorld(robot_model=robot_model) as mj:
        for w in (bullet, mj):
            w.reset_joints(q9)
        for k in range(300):
            tau = bullet.state().bias + extra * np.sin(k / 30)
            bullet.step(tau)
            mj.step(tau)
        a, b = bullet.state(), mj.state()
    assert np.abs(a.q - q9[:7]).max() > moved_rad
    np.testing.assert_allclose(b.q, a.q, atol=atol_rad)
    np.testing.assert_allclose(b.dq, a.dq, atol=atol_rad_s)


def _protocol_members() -> dict[str, inspect.Signature | None]:
    """Every member the World protocol declares: a method's signature, or None for a data attribute."""
    members = {name: None for name in World_protocol.__annotations__}
    for name, value in vars(World_protocol).items():
        if callable(value) and (not name.startswith("_") or name in ("__enter__", "__exit__")):
            members[name] = inspect.signature(value)
    return members


@pytest.mark.parametrize("engine_name", list(ENGINES))
def test_each_engine_has_every_member_of_the_protocol_with_its_parameters_first(engine_name):
    if engine_name == "mujoco":
        pytest.importorskip("mujoco", reason="MuJoCo is not installed (pip install 'pastil[mujoco]')")
    cls = world_class(engine_name)
    members = _protocol_members()
    assert {"dt_s", "robot", "state", "step", "add_box", "inverse_kinematics"} <= set(members)
    with cls() as w:
        for name, signature in members.items():
            assert hasattr(w, name), f"{cls.__name__} has no {name}"
            if signature is not None:
                # an engine may add parameters of its own (with defaults) after the protocol's
                expected = list(signature.parameters)[1:]
                got = list(inspect.signature(getattr(w, name)).parameters)
                assert got[:len(expected)] == expected, (cls.__name__, name, got)


def test_choosing_pybullet_does_not_load_mujoco():
    code = ("import sys; from pastil.sim.engines import world_class; from pastil.episode import execute; "
            "world_class('pybullet')().close(); assert 'mujoco' not in sys.modules, 'mujoco loaded'")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]


def test_an_engine_is_chosen_by_name_from_one_table():
    assert set(ENGINES) == {"pybullet", "mujoco"}
    assert world_class("pybullet") is World
    with pytest.raises(ConfigError, match="unknown engine 'bullet'; expected one of: pybullet, mujoco"):
        world_class("bullet")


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
        monkeypatch.setattr(run_module, "world_class", lambda engine, visuals=visuals: functools.partial(
            World, visuals=visuals))
        runs[visuals] = execute_task(task, demo, k, {"mass_kg": 2.5}, task.oracle(0), cfg)
    assert any(name == "contact_start" for name, _ in runs[True].events)
    assert runs[True].events == runs[False].events
    for name in ("pose", "teacher_force_n", "torque_nm"):
        assert np.array_equal(getattr(runs[True], name), getattr(runs[False], name))
    assert np.array_equal(runs[True].bodies["cube"], runs[False].bodies["cube"])
    with World() as headless, pytest.raises(ValueError, match="without the robot's visual meshes"):
        headless.render([0, 0, 0], 1.0, 0.0, -30.0, 8, 8)


def test_the_mujoco_engine_without_its_package_says_how_to_install_it(monkeypatch):
    import pastil.sim.mujoco_world as mujoco_world
    from pastil.errors import MissingDependencyError

    monkeypatch.setattr(mujoco_world, "mujoco", None)  # as the module finds it without the extra
    with pytest.raises(MissingDependencyError, match=r"pip install 'pastil\[mujoco\]'"):
        world_class("mujoco")()
