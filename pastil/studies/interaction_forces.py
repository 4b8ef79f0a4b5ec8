"""Appendix C, Figs. C.3-C.4: maximum deviation of the end effector under a force along Z held for 3 s.

Two poses like the tasks', forces 1..500 N and stiffness 50..2000 N/m (above the policy's 1500 N/m bound, as the
thesis did). A push rises over 0.25 s (a human push is not a step) and is held; the arm may be pushed into the floor,
which stops it. One entry per trial in 1-D datasets ``force_n``, ``stiffness_n_per_m``, ``pose`` (pose index),
``max_deviation_m`` and ``unstable``, readable without pastil. The simulation is deterministic, so the thesis's five
repetitions would be identical; each trial runs once.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pastil.dataset import write_study
from pastil.episode import execute
from pastil.errors import UnstableSimulationError
from pastil.sim import panda
from pastil.sim.impedance import ControllerConfig
from pastil.studies.repeatability import start_world
from pastil.studies.setup import StudySetup

SCHEMA_VERSION = 1
#: Control-frame positions of the two poses, m: over the push task's table area, and further out and lower.
POSES_M = np.array([[0.5, 0.0, 0.4], [0.65, 0.2, 0.3]])
FORCES_N = np.array([1.0, 10.0, 25.0, 50.0, 100.0, 150.0, 200.0, 297.0, 400.0, 500.0])
STIFFNESS_N_PER_M = np.array([50.0, 100.0, 250.0, 500.0, 1000.0, 1500.0, 2000.0])
DENSE_FORCES_N = np.unique(np.r_[np.geomspace(1.0, 500.0, 25), 150.0, 297.0])
DENSE_STIFFNESS_N_PER_M = np.unique(np.r_[np.linspace(50.0, 2000.0, 40), 1500.0])
HOLD_S = 3.0
RISE_S = 0.25
#: The push drives the arm into the floor at full speed; only divergence counts as unstable here.
LIMITS = ControllerConfig(max_joint_speed_ratio=10.0, max_saturation_s=None)


def trial(position_m, force_n: float, stiffness_n_per_m: float, *, hold_s: float = HOLD_S, gui: bool = False,
          setup: StudySetup = StudySetup()) -> float:
    """Maximum distance (m) of the control frame from its start while ``force_n`` pushes down along −Z, under
    ``setup``."""
    n_steps = int(round(hold_s * 1000))
    with start_world(position_m, gui, setup) as world:
        x0 = world.state().ee_pos
        ref = np.tile(np.r_[x0, 0.0, 0.0, 0.0], (n_steps, 1))
        push = np.array([0.0, 0.0, -force_n])
        rec = execute(world, ref, np.full((n_steps, 3), stiffness_n_per_m), q_nominal=panda.GRIPPER_DOWN_XYZW,
                      force_fn=lambda t, p, v: push * min(t / RISE_S, 1.0), log_every=1,
                      controller=setup.controller(LIMITS),
                      stiffness_range_n_per_m=(STIFFNESS_N_PER_M.min(), STIFFNESS_N_PER_M.max()))
    return float(np.linalg.norm(rec.pose[:, :3] - x0, axis=1).max())


def simulate(forces_n=FORCES_N, stiffness_n_per_m=STIFFNESS_N_PER_M, poses_m=POSES_M, *, hold_s: float = HOLD_S,
             gui: bool = False, setup: StudySetup = StudySetup()) -> dict[str, np.ndarray]:
    """Every (pose, stiffness, force) trial under ``setup``; an unstable trial is recorded as such with a NaN
    deviation."""
    rows = []
    for i, position in enumerate(np.asarray(poses_m)):
        for k in stiffness_n_per_m:
            for f in forces_n:
                try:
                    rows.append((f, k, i, trial(position, f, k, hold_s=hold_s, gui=gui, setup=setup), False))
                except UnstableSimulationError:
                    rows.append((f, k, i, np.nan, True))
    force, stiff, pose, dev, unstable = map(np.array, zip(*rows))
    return {"force_n": force, "stiffness_n_per_m": stiff, "pose": pose.astype(np.int64), "max_deviation_m": dev,
            "unstable": unstable.astype(bool), "pose_position_m": np.asarray(poses_m, dtype=float)}


def run(out_dir: Path, *, seed: int = 0, gui: bool = False, force: bool = False, setup: StudySetup = StudySetup(),
        dense: bool = False, hold_s: float = HOLD_S, forces_n=None, stiffness_n_per_m=None) -> Path:
    """Write ``<out_dir>/interaction-forces.h5``, simulated under ``setup`` (drawn as Figs. C.3-C.4); return its path
    (``dense``: a finer grid)."""
    if forces_n is None:
        forces_n = DENSE_FORCES_N if dense else FORCES_N
    if stiffness_n_per_m is None:
        stiffness_n_per_m = DENSE_STIFFNESS_N_PER_M if dense else STIFFNESS_N_PER_M
    data = simulate(forces_n, stiffness_n_per_m, hold_s=hold_s, gui=gui, setup=setup)
    path = Path(out_dir) / "interaction-forces.h5"
    config = {"study": "interaction-forces", "seed": seed, **setup.provenance, "hold_s": hold_s, "rise_s": RISE_S,
              "forces_n": list(map(float, forces_n)), "stiffness_n_per_m": list(map(float, stiffness_n_per_m)),
              "poses_m": POSES_M.tolist(), "push_direction": [0, 0, -1]}
    return write_study(path, config, data, schema_version=SCHEMA_VERSION, force=force)
