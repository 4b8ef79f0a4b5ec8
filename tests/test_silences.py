"""Settings where the thesis is silent: the contact friction and the controller's command link (issue 23 §2)."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from pastil.run import resolve_config
from pastil.sim.command_link import CommandLink
from pastil.sim.impedance import ControllerConfig
from pastil.sim.world import World

G = 9.81


@pytest.mark.parametrize("friction", [0.5, 1.0])
def test_a_sliding_box_stops_after_v2_over_2_mu_g_with_bullet_s_product_of_the_two_coefficients(friction):
    v0 = 1.0
    with World(box_friction=friction) as world:
        far = -2.0  # away from the arm, which hangs unactuated here
        world.add_box((0.5, 0.5, 0.05), (far, 0.0, 0.05), mass_kg=0.0, fixed=True)
        box = world.add_box((0.05, 0.05, 0.05), (far - 0.3, 0.0, 0.1501), mass_kg=1.0)
        for _ in range(50):  # settle on the table
            world.step(np.zeros(7))
        start = world.body_position(box)
        p.resetBaseVelocity(box, [v0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=world._c)
        for _ in range(800):
            world.step(np.zeros(7))
        slid = world.body_position(box)[0] - start[0]
        assert np.linalg.norm(world.body_velocity(box)) < 1e-3
    mu = friction * friction  # Bullet combines a contact's friction as the product of the bodies' coefficients
    assert slid == pytest.approx(v0**2 / (2 * mu * G), rel=0.1)


def test_the_run_s_friction_reaches_every_task_body_and_only_the_setting_changes_it():
    from pastil.tasks import make_task

    for friction in (0.5, 1.0):
        cfg = resolve_config("reuse", "pastil", assignments=[f"contact_friction={friction}"])
        task = make_task("reuse", cfg.task)
        with World(box_friction=cfg.contact_friction) as world:
            scene = task.build(world, task.draw(np.random.default_rng(0)))
            for body in scene.bodies.values():
                assert p.getDynamicsInfo(body, -1, physicsClientId=world._c)[1] == friction
    assert resolve_config("push", "pastil").contact_friction == 0.5  # PyBullet's default, today's runs
    with pytest.raises(ValueError, match="contact_friction"):
        resolve_config("push", "pastil", assignments=["contact_friction=-1"])


def _link(period, delay_s, seed=0):
    return CommandLink(period, delay_s, 0.001, np.random.default_rng(seed))


def _applied(link, n):
    """What the plant gets at each step when the node sends its step number as the command."""
    out = []
    for k in range(n):
        if link.computes_at(k):
            link.send(k, np.array([float(k)]))
        out.append(float(link.applied(k)[0]))
    return np.array(out)


def test_a_periodic_command_is_held_until_the_next():
    np.testing.assert_array_equal(_applied(_link(5, 0.0), 12), [0] * 5 + [5] * 5 + [10] * 2)


def test_a_delayed_command_acts_from_the_first_step_after_its_arrival_in_order_of_arrival():
    rng = np.random.default_rng(3)
    delays = rng.uniform(0.0, 0.004, size=200)  # the link draws one delay per command after the first
    got = _applied(CommandLink(1, 0.004, 0.001, np.random.default_rng(3)), 201)
    arrivals = np.arange(1, 201) * 0.001 + delays
    for k in range(201):
        arrived = np.flatnonzero(arrivals <= k * 0.001 + 1e-15)
        # the last command to arrive by step k, by arrival time (a later command may overtake an earlier one)
        expected = 0.0 if arrived.size == 0 else float(1 + arrived[np.argmax(arrivals[arrived])])
        assert got[k] == expected
    assert np.any(np.diff(got) < 0)  # an overtaken command did arrive after the newer one, and acted


def test_the_ideal_loop_is_the_default_and_a_delayed_one_is_bit_identical_given_its_seed():
    from pastil.run import execute_task
    from pastil.tasks import make_task

    cfg = resolve_config("push", "pastil", assignments=["controller.max_command_delay_s=0.003",
                                                        "controller.command_period_steps=2"])
    assert (ControllerConfig().command_period_steps, ControllerConfig().max_command_delay_s) == (1, 0.0)
    task = make_task("push", cfg.task)
    t = np.arange(600) * cfg.control_dt_s
    ref = np.tile(np.concatenate([task.config.start_ee_m, np.zeros(3)]), (t.size, 1))
    ref[:, 1] += 0.05 * np.minimum(t / 0.3, 1.0)  # a 5 cm step in Y, ramped
    k = np.full((t.size, 3), 300.0)

    def pose(seed):
        return execute_task(task, ref, k, {"mass_kg": 2.5}, None, cfg, command_seed=seed).pose

    a, b, c = pose((0, 0, 0)), pose((0, 0, 0)), pose((1, 0, 0))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    ideal = execute_task(task, ref, k, {"mass_kg": 2.5}, None, resolve_config("push", "pastil")).pose
    assert 0 < np.abs(a - ideal).max() < 0.01  # a 3 ms delay moves the response, but not by centimetres
