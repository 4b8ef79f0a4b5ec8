"""Conformance of every registered task through the checker (determinism, finite costs in range, the oracle's
saturation, torque limits, events) on both engines, the checker on a task that fails it, and each task's own
behaviour, on MuJoCo too (a whole execution of each task doing what the task means).

Episodes are shortened (the scene, oracle and cost code paths are the same as for 5.2 s) so the whole file stays
within seconds: Lift to 1.5 s, Push and Reuse to 2.5 s (their time cost needs more than its t_min of 2 s).
"""

import dataclasses
import importlib.util

import numpy as np
import pytest

from conftest import ENGINES
from pastil.checks import CheckError, check_task
from pastil.policy import Policy, PolicyConfig
from pastil.run import RunConfig, execute_task
from pastil.tasks import TASKS, make_task
from pastil.tasks.push import PushTask

DURATION_S = {"lift": 1.5, "push": 2.5, "reuse": 2.5}
DT_S = 0.001
#: A run's controller, robot and rates (1 kHz control, 100 Hz log).
RUN_CFG = RunConfig(task=None, learner=None, control_dt_s=DT_S)


def _on_each_engine(names):
    """Each of ``names`` on each engine of conftest's ENGINES (MuJoCo's skipped without the extra)."""
    for engine in ENGINES:
        engine_name, marks = getattr(engine, "values", (engine,))[0], getattr(engine, "marks", ())
        for name in names:
            yield pytest.param((name, engine_name), marks=marks, id=f"{name}-{engine_name}")


@pytest.fixture(scope="module", params=list(_on_each_engine(sorted(TASKS))))
def checked(request):
    """Each task's round as the checker simulated it on each engine (the check itself runs here, once per task and
    engine)."""
    name, engine = request.param
    return check_task(name, seed=7, duration_s=DURATION_S[name], engine=engine)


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


#: Whole executions on MuJoCo: the mujoco extra is needed.
needs_mujoco = pytest.mark.skipif(importlib.util.find_spec("mujoco") is None,
                                  reason="MuJoCo is not installed (pip install 'pastil[mujoco]')")


def _demonstrated(name: str, engine: str, *, rise_m: float = 0.0, stiffness_n_per_m: float | None = None):
    """The task's demonstration executed once, whole (5.2 s), without correction, on ``engine``, under a default
    run's configuration; its Z rising linearly by ``rise_m``, its stiffness constant if given."""
    cfg = dataclasses.replace(RUN_CFG, engine=engine)
    task = make_task(name)
    t_ctrl = np.arange(int(round(task.config.duration_s / DT_S))) * DT_S
    policy = Policy.from_demonstration(*task.demonstration(rate_hz=100.0), config=cfg.policy)
    reference, stiffness = policy.rollout(t_ctrl), policy.stiffness(t_ctrl)
    reference[:, 2] += rise_m * t_ctrl / t_ctrl[-1]
    if stiffness_n_per_m is not None:
        stiffness = np.full_like(stiffness, stiffness_n_per_m)
    return task, execute_task(task, reference, stiffness, task.draw(np.random.default_rng(0)), None, cfg)


@needs_mujoco
def test_on_mujoco_the_push_moves_the_cube_along_the_push_and_off_the_table_edge():
    task, ex = _demonstrated("push", "mujoco")
    cube = ex.bodies["cube"]
    np.testing.assert_allclose(cube[0], task.config.cube_start_m, atol=1e-4)
    # pushed along +Y past the edge (0.25 m) by more than its half side, landing on the floor; on Bullet it travels
    # 0.52 m, drifts 37 mm along X and leaves the table at 4.42 s (on MuJoCo 0.52 m, 55 mm, 4.41 s)
    assert 0.4 < cube[-1, 1] - cube[0, 1] < 0.7
    assert abs(cube[-1, 0] - cube[0, 0]) < 0.08
    assert cube[-1, 2] == pytest.approx(task.cube_half_m, abs=2e-3)
    fell_s = np.flatnonzero(cube[:, 2] < 0.15)[0] * 0.01
    assert 3.5 < fell_s < 5.2
    assert [e for e, _ in ex.events if e == "mass_change"] == ["mass_change"]


@needs_mujoco
def test_on_mujoco_the_lifted_box_rises_with_the_gripper():
    # the reference raised 10 cm over the episode at 1500 N/m: the welded box keeps its place 5 cm below the control
    # frame (within 3 mm, while its mass jumps from 1 to 2-3 kg) and rises as much as the gripper does
    task, ex = _demonstrated("lift", "mujoco", rise_m=0.1, stiffness_n_per_m=1500.0)
    box, ee = ex.bodies["box"], ex.pose[:, :3]
    offset = [0.0, 0.0, -(task.config.box_half_m + 0.01)]
    assert np.abs(box - ee - offset).max() < 3e-3
    rise = ee[-1, 2] - ee[:, 2].min()
    assert rise > 0.08
    assert box[-1, 2] - box[:, 2].min() == pytest.approx(rise, abs=3e-3)


@needs_mujoco
def test_on_mujoco_the_reuse_demonstration_pushes_the_right_cube_off_and_leaves_the_left_one():
    task, ex = _demonstrated("reuse", "mujoco")
    right, left = ex.bodies["cube_right"], ex.bodies["cube_left"]
    edge = task.config.table_half_width_m
    assert right[-1, 1] > edge + task.cube_half_m and right[-1, 2] == pytest.approx(task.cube_half_m, abs=2e-3)
    assert np.abs(left - left[0]).max() < 1e-3
