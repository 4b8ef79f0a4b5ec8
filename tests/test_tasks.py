"""Conformance of every registered task through the checker (determinism, finite costs in range, the oracle's
saturation, torque limits, events), the checker on a task that fails it, and each task's own behaviour.

Episodes are shortened (the scene, oracle and cost code paths are the same as for 5.2 s) so the whole file stays
within seconds: Lift to 1.5 s, Push and Reuse to 2.5 s (their time cost needs more than its t_min of 2 s).
"""

import numpy as np
import pytest

from pastil.checks import CheckError, check_task
from pastil.policy import Policy, PolicyConfig
from pastil.run import RunConfig, execute_task
from pastil.tasks import TASKS, make_task
from pastil.tasks.push import PushTask

DURATION_S = {"lift": 1.5, "push": 2.5, "reuse": 2.5}
DT_S = 0.001
#: A run's controller, robot and rates (1 kHz control, 100 Hz log).
RUN_CFG = RunConfig(task=None, learner=None, control_dt_s=DT_S)


@pytest.fixture(scope="module", params=sorted(TASKS))
def checked(request):
    """Each task's round as the checker simulated it (the check itself runs here, once per task)."""
    return check_task(request.param, seed=7, duration_s=DURATION_S[request.param])


@pytest.mark.slow
def test_every_registered_task_passes_the_checker(checked):
    assert checked.task.config.duration_s == DURATION_S[checked.task.name]
    assert checked.nc.pose.shape == (int(DURATION_S[checked.task.name] * 100), 6)


def test_reuse_and_push_start_beside_their_cubes_without_touching(checked):
    if checked.task.name == "lift":
        pytest.skip("Lift carries its box from the start")
    start = checked.task.config.start_ee_m
    np.testing.assert_allclose(checked.nc.pose[0, :3], start, atol=2e-3)
    assert not any(e == "contact_start" and t < 0.05 for e, t in checked.nc.events)


class _Boastful(PushTask):
    """Push with a cost range that is not one and an orientation that is not a rotation."""

    cost_ranges = {**PushTask.cost_ranges, "c_t": (1.0, 0.0)}
    nominal_orientation_xyzw = (0.0, 0.0, 0.0, 2.0)


class _Stiff(PushTask):
    """Push claiming a stiffness cost no episode keeps."""

    cost_ranges = {**PushTask.cost_ranges, "c_s": (0.0, 1e-6)}


def test_the_task_checker_lists_what_it_finds_before_simulating():
    with pytest.raises(CheckError) as caught:
        check_task(_Boastful())
    assert caught.value.failures == (
        "cost_ranges['c_t'] = (1.0, 0.0) is not a finite (low, high) with low <= high",
        "nominal_orientation_xyzw (0.0, 0.0, 0.0, 2.0) is not a unit quaternion (x, y, z, w)",
    )
    with pytest.raises(CheckError, match="could not be built from its configuration: ConfigError: duration_s"):
        check_task("push", duration_s=1.0)


@pytest.mark.slow
def test_the_task_checker_finds_a_cost_outside_its_range_in_a_simulated_round():
    with pytest.raises(CheckError) as caught:
        check_task(_Stiff())
    assert [line.split(" = ")[0] for line in caught.value.failures] == ["xi_nc: cost c_s", "xi_corr: cost c_s"]
    assert all(line.endswith("is outside [0.0, 1e-06]") for line in caught.value.failures)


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
