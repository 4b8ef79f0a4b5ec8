"""``pastil bench --only profile``: where a Push execution's control steps spend their time.

One execution of the Push demonstration with the oracle (5,200 steps at 1 kHz, the robot pushing the cube off the
table), as a run executes it (:func:`pastil.run.execute_task`), with every PyBullet call the loop makes timed by a
wrapper. The figures are µs per control step, the mean over the execution (the world's build, its ``build``
part, spread over the steps as well); ``profile_rest_us`` is everything else (numpy, the control law, the checks,
logging, the scene's watchers, and the wrappers' own ~0.1 µs a call), so the parts add up to ``profile_step_us``.
The mass change's ``changeDynamics`` counts as ``build``. The physics step is also split by the phase it was
taken in: free, or with the robot touching the cube (from each of the scene's ``contact_start`` events to its
``contact_end``), because contacts, not the controller, are what makes a Push step cost more than the bare step of
``pastil bench --only controller``.
"""

from __future__ import annotations

import contextlib
import statistics
import time

import numpy as np
import pybullet

#: The timed PyBullet calls, by the part of a step they belong to.
PARTS: dict[str, tuple[str, ...]] = {
    "physics": ("stepSimulation",),
    "state": ("getJointStates", "getLinkState", "calculateJacobian", "calculateInverseDynamics"),
    "mass_matrix": ("calculateMassMatrix",),
    "command": ("setJointMotorControlArray", "applyExternalForce"),
    "bodies": ("getBasePositionAndOrientation", "getContactPoints"),
    "build": ("connect", "disconnect", "setAdditionalSearchPath", "setGravity", "setTimeStep", "loadURDF",
              "changeDynamics", "createCollisionShape", "createVisualShape", "createMultiBody", "createConstraint",
              "resetJointState", "resetBasePositionAndOrientation", "getJointInfo", "getNumJoints",
              "calculateInverseKinematics"),
}


@contextlib.contextmanager
def _timed_pybullet(spent: dict[str, list[float]]):
    """Wrap the :data:`PARTS` functions of the pybullet module, appending each call's duration (s) to
    ``spent[name]``; restore them on exit."""
    originals = {name: getattr(pybullet, name) for names in PARTS.values() for name in names}

    def wrap(name, function):
        durations = spent.setdefault(name, [])

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                durations.append(time.perf_counter() - start)
        return timed

    try:
        for name, function in originals.items():
            setattr(pybullet, name, wrap(name, function))
        yield
    finally:
        for name, function in originals.items():
            setattr(pybullet, name, function)


def push_demonstration():
    """A Push execution of the demonstration with the oracle, as a run's round 0 makes it, ready to run:
    ``(cfg, execute)``, ``execute()`` running it in a fresh world and returning its record."""
    from pastil.config.run_config import check_log_rate, resolve_config
    from pastil.policy import Policy
    from pastil.run import execute_task
    from pastil.tasks import make_task

    cfg = resolve_config("push", "ha-pastil")
    task = make_task("push", cfg.task)
    t = np.arange(int(round(task.config.duration_s / cfg.control_dt_s))) * cfg.control_dt_s
    policy = Policy.from_demonstration(*task.demonstration(rate_hz=check_log_rate(cfg)), config=cfg.policy)
    reference, stiffness = policy.rollout(t), policy.stiffness(t)
    return cfg, lambda: execute_task(task, reference, stiffness, {"mass_kg": 2.5}, task.oracle(0), cfg)


def _profile_once() -> dict[str, float]:
    cfg, execute = push_demonstration()
    n_steps = int(round(cfg.task.duration_s / cfg.control_dt_s))
    spent: dict[str, list[float]] = {}
    with _timed_pybullet(spent):
        start = time.perf_counter()
        record = execute()
        total_s = time.perf_counter() - start
    steps = np.asarray(spent["stepSimulation"])
    touching = np.zeros(n_steps, dtype=bool)  # between each contact_start and its contact_end
    for name, t_s in record.events:
        if name in ("contact_start", "contact_end"):
            touching[int(round(t_s / cfg.control_dt_s)):] = name == "contact_start"
    figures = {f"profile_{part}_us": sum(sum(spent.get(name, ())) for name in names) / n_steps * 1e6
               for part, names in PARTS.items()}
    figures = {"profile_step_us": total_s / n_steps * 1e6} | figures
    figures["profile_rest_us"] = figures["profile_step_us"] - sum(figures[f"profile_{part}_us"] for part in PARTS)
    figures["profile_physics_free_us"] = float(steps[~touching].mean() * 1e6)
    figures["profile_physics_in_contact_us"] = float(steps[touching].mean() * 1e6) if touching.any() else np.nan
    figures["profile_contact_share"] = float(touching.mean())
    return figures


def measure(repeats: int) -> dict[str, float]:
    """Medians over ``repeats`` profiled Push executions (each in its own world) of the µs per control step of each
    part of :data:`PARTS`, the rest, the whole step, and the physics step free and in contact."""
    runs = [_profile_once() for _ in range(max(1, repeats))]
    return {key: statistics.median(run[key] for run in runs) for key in runs[0]}
