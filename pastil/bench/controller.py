"""``pastil bench --only controller``: cost of one control step against the bare physics step.

Scene: the Panda in a task pose over a table with a box resting on it. ``bare_step_us`` is ``World.step`` with zero
torque (the arm falls freely; the window is short enough that it touches nothing); ``controlled_step_us`` is a full
step of :func:`pastil.episode.execute` (state read, dynamics, control law, torque command, an oracle force, step).
Medians over interleaved repeats, each in a freshly built world, on every installed engine side by side.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from pastil.bench import side_by_side
from pastil.episode import execute
from pastil.sim import panda
from pastil.sim.engines import installed_engines
from pastil.studies.repeatability import start_world
from pastil.studies.setup import StudySetup

N_STEPS = 1000
BARE_WINDOW = 100
POSITION_M = np.array([0.5, 0.0, 0.45])


def _scene(engine: str):
    """The bench world of ``engine`` and its table's body id."""
    world = start_world(POSITION_M, setup=StudySetup(engine))
    table = world.add_box([0.3, 0.4, 0.1], [0.6, 0.0, 0.1], 0.0, fixed=True)
    world.add_box([0.03, 0.03, 0.03], [0.6, 0.0, 0.231], 0.5)
    return world, table


def _bare_us(engine: str) -> float:
    # Zero torque lets the arm fall; 0.1 s windows from rest keep it clear of the table (it falls onto it later,
    # and contacts would inflate the bare cost).
    world, table = _scene(engine)
    with world:
        q0 = world.state().q
        zero = np.zeros(7)
        elapsed = 0.0
        for _ in range(N_STEPS // BARE_WINDOW):
            world.reset_arm(q0)
            t0 = time.perf_counter()
            for _ in range(BARE_WINDOW):
                world.step(zero)
            elapsed += time.perf_counter() - t0
        if world.in_contact(world.robot, table):
            raise RuntimeError("bench scene: the falling arm reached the table; shorten BARE_WINDOW")
        return elapsed / (N_STEPS // BARE_WINDOW * BARE_WINDOW) * 1e6


def _controlled_us(engine: str) -> float:
    world, _table = _scene(engine)
    with world:
        x0 = np.r_[world.state().ee_pos, 0.0, 0.0, 0.0]
        ref = np.tile(x0, (N_STEPS, 1)) + np.linspace(0, 0.05, N_STEPS)[:, None] * np.r_[1, 0, -1, 0, 0, 0]
        k = np.full((N_STEPS, 3), 500.0)
        target = x0[:3] + [0.02, 0.02, 0.0]

        def oracle(t_s, pos, vel):
            return 200.0 * (target - pos) - 20.0 * vel

        t0 = time.perf_counter()
        execute(world, ref, k, q_nominal=panda.GRIPPER_DOWN_XYZW, force_fn=oracle)
        return (time.perf_counter() - t0) / N_STEPS * 1e6


def measure(repeats: int = 5) -> dict[str, float]:
    """Median µs per bare and per controlled step, their ratio and the controlled loop's real-time factor, of every
    installed engine (:func:`pastil.bench.side_by_side`), the engines interleaved within each repeat."""
    engines = installed_engines()
    bare = {engine: [] for engine in engines}
    controlled = {engine: [] for engine in engines}
    for _ in range(max(1, repeats)):
        for engine in engines:
            bare[engine].append(_bare_us(engine))
            controlled[engine].append(_controlled_us(engine))
    by_engine = {}
    for engine in engines:
        bare_us, controlled_us = statistics.median(bare[engine]), statistics.median(controlled[engine])
        by_engine[engine] = {
            "bare_step_us": bare_us,
            "controlled_step_us": controlled_us,
            "controller_overhead_ratio": controlled_us / bare_us,
            "realtime_factor": 1e3 / controlled_us,
        }
    return side_by_side(by_engine, ("bare_step_us", "controlled_step_us"))
