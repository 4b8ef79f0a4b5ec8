"""Conformance of every registered task: determinism, finite costs in range, human-level oracle, torque limits.

Episodes are shortened (the scene, oracle and cost code paths are the same as for 5.2 s) so the whole file stays
within seconds: Lift to 1.5 s, Push and Reuse to 2.5 s (their time cost needs more than its t_min of 2 s).
"""

import dataclasses

import numpy as np
import pytest

from pastil.policy import Policy, PolicyConfig
from pastil.run import RunConfig, execute_task
from pastil.sim import panda
from pastil.tasks import TASKS, make_task

DURATION_S = {"lift": 1.5, "push": 2.5, "reuse": 2.5}
DT_S = 0.001
#: A run's controller, robot and rates (1 kHz control, 100 Hz log).
RUN_CFG = RunConfig(task=None, learner=None, control_dt_s=DT_S)


def _episodes(name: str, seed: int):
    task = make_task(name, dataclasses.replace(TASKS[name][1](), duration_s=DURATION_S[name]))
    t_demo, demo = task.demonstration()
    policy = Policy.from_demonstration(t_demo, demo, config=PolicyConfig(initial_stiffness_n_per_m=200.0))
    t_ctrl = np.arange(int(round(DURATION_S[name] / DT_S))) * DT_S
    draws = task.draw(np.random.default_rng(seed))
    ref, k = policy.rollout(t_ctrl), policy.stiffness(t_ctrl)
    return task, [execute_task(task, ref, k, draws, oracle, RUN_CFG)
                  for oracle in (None, task.oracle(0))]


@pytest.fixture(scope="module", params=sorted(TASKS))
def task_episodes(request):
    return request.param, _episodes(request.param, seed=7)


def test_same_seed_gives_bit_identical_episodes(task_episodes):
    name, (task, first) = task_episodes
    _, again = _episodes(name, seed=7)
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a.pose, b.pose)
        np.testing.assert_array_equal(a.force_n, b.force_n)
        for body in a.bodies:
            np.testing.assert_array_equal(a.bodies[body], b.bodies[body])
        assert a.events == b.events


def test_costs_are_finite_and_within_their_ranges(task_episodes):
    name, (task, episodes) = task_episodes
    t_log = np.arange(episodes[0].pose.shape[0]) * DT_S * 10
    for ex in episodes:
        cost = task.cost(t_log, ex.pose, ex.stiffness, ex.bodies)
        assert set(task.cost_ranges) <= set(cost)
        for key, (lo, hi) in task.cost_ranges.items():
            assert np.isfinite(cost[key]) and lo <= cost[key] <= hi, (key, cost[key])


def test_oracle_force_never_exceeds_its_saturation_and_corrects(task_episodes):
    name, (task, (nc, corr)) = task_episodes
    limit = task.config.oracle.max_force_n
    assert np.all(np.linalg.norm(corr.force_n, axis=1) <= limit + 1e-9)
    assert np.all(nc.force_n == 0.0)
    assert np.abs(corr.force_n).max() > 1.0  # the oracle does correct
    assert np.abs(corr.pose - nc.pose)[:, :3].max() > 1e-3


def test_events_are_time_ordered_and_inside_the_episode(task_episodes):
    name, (task, episodes) = task_episodes
    for ex in episodes:
        times = [t for _, t in ex.events]
        assert times == sorted(times) and all(0.0 <= t <= DURATION_S[name] for t in times)


def test_reuse_and_push_start_beside_their_cubes_without_touching():
    for name, _cube in (("push", "cube"), ("reuse", "cube_right")):
        task, (nc, _) = _episodes(name, seed=0)
        start = task.config.start_ee_m
        np.testing.assert_allclose(nc.pose[0, :3], start, atol=2e-3)
        assert not any(e == "contact_start" and t < 0.05 for e, t in nc.events)


def test_commanded_torques_stay_within_the_panda_limits(task_episodes):
    name, (task, episodes) = task_episodes
    for ex in episodes:
        assert np.all(np.abs(ex.torque_nm) <= panda.TORQUE_LIMITS_NM + 1e-9)


def test_push_mass_changes_once_when_the_cube_crosses_the_line():
    task = make_task("push")
    t_demo, demo = task.demonstration()
    policy = Policy.from_demonstration(t_demo, demo, config=PolicyConfig(initial_stiffness_n_per_m=300.0))
    t_ctrl = np.arange(5200) * DT_S
    draws = task.draw(np.random.default_rng(3))
    assert 2.0 <= draws["mass_kg"] <= 3.0 and task.draw(np.random.default_rng(3)) == draws
    ex = execute_task(task, policy.rollout(t_ctrl), policy.stiffness(t_ctrl), draws, None, RUN_CFG)
    changes = [t for e, t in ex.events if e == "mass_change"]
    assert len(changes) == 1
    k = int(round(changes[0] / 0.01))
    y = ex.bodies["cube"][:, 1]
    assert y[k - 1] <= task.config.mass_line_y_m + 1e-3 and y[k + 1] >= task.config.mass_line_y_m - 1e-3
