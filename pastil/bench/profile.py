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

Python's own share of a step (``profile_python_us``, and ``mujoco_profile_python_us`` beside it on MuJoCo) is measured
on every installed engine by replay: the execution runs once on the engine with every call to its world recorded,
then again against a world that returns the recorded results in turn (:class:`Replay`). The second run is the same
execution, bit for bit, without the engine and without the world's own wrapping of it: the episode loop, the
control law, the safety checks, the teacher, the scene's watchers and the log. A step in the real loop costs more
than the engine's calls plus this share, since the engine's work evicts the loop's code and data from the caches.
"""

from __future__ import annotations

import contextlib
import statistics
import time

import numpy as np
import pybullet

from pastil.bench import side_by_side
from pastil.sim.engines import DEFAULT_ENGINE, installed_engines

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


def push_execution(engine: str = DEFAULT_ENGINE):
    """The Push execution of the demonstration with the oracle, as a run's round 0 makes it on ``engine``:
    ``(cfg, task, reference, stiffness, draws, oracle)``."""
    from pastil.config.run_config import check_log_rate, resolve_config
    from pastil.policy import Policy
    from pastil.tasks import make_task

    cfg = resolve_config("push", "ha-pastil", assignments=[f"engine={engine}"])
    task = make_task("push", cfg.task)
    t = np.arange(int(round(task.config.duration_s / cfg.control_dt_s))) * cfg.control_dt_s
    policy = Policy.from_demonstration(*task.demonstration(rate_hz=check_log_rate(cfg)), config=cfg.policy)
    return cfg, task, policy.rollout(t), policy.stiffness(t), {"mass_kg": 2.5}, task.oracle(0)


def push_demonstration():
    """:func:`push_execution` on PyBullet, ready to run: ``(cfg, execute)``, ``execute()`` running it in a fresh
    world and returning its record."""
    from pastil.run import execute_task

    cfg, task, reference, stiffness, draws, oracle = push_execution()
    return cfg, lambda: execute_task(task, reference, stiffness, draws, oracle, cfg)


#: Replays per measurement of Python's share (each about a fifth of a second of CPU).
REPLAYS = 5


class Recording:
    """A world passing every call on to ``world`` and appending each result to ``results``, in order."""

    def __init__(self, world, results: list):
        self._world, self._results = world, results

    def __getattr__(self, name):
        attribute = getattr(self._world, name)
        if not callable(attribute):
            return attribute

        def recorded(*args, **kwargs):
            result = attribute(*args, **kwargs)
            self._results.append(result)
            return result
        return recorded


class Replay:
    """A world without an engine: each call to one of ``world``'s methods returns the next of ``results`` (a
    :class:`Recording`'s), whatever its arguments; ``world``'s other attributes (``dt_s``, ``robot``) are copied.
    Set as instance attributes, so that a call costs what a call to a world's bound method does."""

    def __init__(self, world, results: list):
        next_result = iter(results).__next__

        def call(*args, **kwargs):
            return next_result()
        for name in dir(world):
            if not name.startswith("_"):
                is_method = callable(getattr(type(world), name, None))
                setattr(self, name, call if is_method else getattr(world, name))


def _execute(wrap, task, reference, stiffness, draws, oracle, cfg):
    """Execute in ``wrap(world)`` the scene ``task`` builds in a fresh world of ``cfg``
    (:func:`pastil.run.task_world`), as a run does (:func:`pastil.run.execute_scene`); return the record and the
    seconds of CPU the execution took."""
    from pastil.run import execute_scene, task_world

    with task_world(cfg) as world:
        scene = task.build(world, draws)
        wrapped = wrap(world)
        start = time.process_time()
        record = execute_scene(wrapped, task, scene, reference, stiffness, oracle, cfg)
        return record, time.process_time() - start


def python_share(engine: str) -> dict[str, float]:
    """``profile_cpu_step_us`` and ``profile_python_us`` of the Push execution on ``engine``: the µs of CPU per
    control step of the execution on the engine, and of its replay against a :class:`Replay` of its world's results,
    the fastest of :data:`REPLAYS` (a replay is short and noise only ever adds time; each checked to give the
    recorded poses)."""
    cfg, *execution = push_execution(engine)
    n_steps = execution[1].shape[0]
    results: list = []
    recorded, step_s = _execute(lambda world: Recording(world, results), *execution, cfg)
    python_s = np.inf
    for _ in range(REPLAYS):
        replayed, replay_s = _execute(lambda world: Replay(world, results), *execution, cfg)
        if not np.array_equal(recorded.pose, replayed.pose):
            raise RuntimeError("the replayed execution differs from the recorded one: the loop is not deterministic")
        python_s = min(python_s, replay_s)
    return {"profile_cpu_step_us": step_s / n_steps * 1e6, "profile_python_us": python_s / n_steps * 1e6}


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
    """Medians over ``repeats`` profiled Push executions on PyBullet (each in its own world) of the µs per control step
    of each part of :data:`PARTS`, the rest, the whole step, and the physics step free and in contact; and on every
    installed engine (interleaved within each repeat, side by side: :func:`pastil.bench.side_by_side`) the CPU µs of
    a step and Python's share of it (:func:`python_share`)."""
    engines = installed_engines()
    runs, shares = [], {engine: [] for engine in engines}
    for _ in range(max(1, repeats)):
        runs.append(_profile_once())
        for engine in engines:
            shares[engine].append(python_share(engine))
    by_engine = {engine: {key: statistics.median(share[key] for share in shares[engine]) for key in shares[engine][0]}
                 for engine in engines}
    by_engine[DEFAULT_ENGINE] = {key: statistics.median(run[key] for run in runs) for key in runs[0]} \
        | by_engine[DEFAULT_ENGINE]
    return side_by_side(by_engine, ("profile_cpu_step_us", "profile_python_us"))
