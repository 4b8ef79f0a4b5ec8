"""Appendix B.1.1, Fig. B.1: the same trajectory executed 20 times in a row without corrections.

Also home of what the Appendix-B studies share: the reference trajectory (a closed loop in a task-like pose that
starts and ends at rest), the stiffness, and a world with the arm at the trajectory's start.
"""

from __future__ import annotations

import atexit
from pathlib import Path

import numpy as np

from pastil.dataset import write_study
from pastil.episode import execute
from pastil.sim import panda
from pastil.sim.impedance import ControllerConfig
from pastil.sim.protocol import World
from pastil.sim.world import GuiWindow
from pastil.studies.setup import StudySetup

SCHEMA_VERSION = 1
#: Control-rate length of the Appendix-B trajectory (5.2 s at 1 kHz, as the tasks).
N_STEPS = 5200
#: Translational stiffness of the Appendix-B studies, N/m (mid-range; the thesis does not state it).
STIFFNESS_N_PER_M = 500.0
START_M = np.array([0.5, 0.0, 0.4])
REPETITIONS = 20


def reference_trajectory(n_steps: int = N_STEPS, dt_s: float = 0.001) -> np.ndarray:
    """The Appendix-B reference ξ, shape (n_steps, 6): a closed 3-D loop through [0.6, 0, 0.45] m.

    Holds 0.2 s at ``START_M``, travels x = 0.5 + 0.1 sin²(πφ), y = 0.1 sin(2πφ), z = 0.4 + 0.05 sin²(πφ) with a
    minimum-jerk phase φ over 4.8 s (so it starts and ends at rest), holds 0.2 s; orientation fixed (gripper down).
    """
    t = np.arange(n_steps) * dt_s
    duration = n_steps * dt_s
    tau = np.clip((t - 0.2) / (duration - 0.4), 0.0, 1.0)
    phi = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ref = np.zeros((n_steps, 6))
    ref[:, 0] = START_M[0] + 0.1 * np.sin(np.pi * phi) ** 2
    ref[:, 1] = START_M[1] + 0.1 * np.sin(2 * np.pi * phi)
    ref[:, 2] = START_M[2] + 0.05 * np.sin(np.pi * phi) ** 2
    return ref


#: The one window the study worlds of this process are built in when watched (``pastil study NAME --gui``): a study
#: builds a world per trial (140 for the interaction forces), and each would otherwise open a window of its own.
_window: GuiWindow | None = None


def _study_window() -> GuiWindow:
    """The process's study window, opened at the first watched world (closed at exit)."""
    global _window
    if _window is None or _window.client is None:
        _window = GuiWindow()
        atexit.register(_window.close)
    return _window


def study_window_closed() -> bool:
    """Whether a person closed the process's study window (PyBullet then raises at every call of its worlds)."""
    return _window is not None and _window.was_closed()


def start_world(position_m, gui: bool = False, setup: StudySetup = StudySetup()) -> World:
    """A fresh world of ``setup``'s engine and robot with the arm at rest, gripper down, its control frame at
    ``position_m``; with ``gui``, built in the process's one study window (the same simulation as a headless world's;
    PyBullet's only, which :func:`pastil.studies.run_study` checks)."""
    world = setup.world(window=_study_window()) if gui else setup.world()
    world.reset_arm(world.inverse_kinematics(position_m, panda.GRIPPER_DOWN_XYZW, panda.HOME_Q7))
    return world


def stiffness(n_steps: int = N_STEPS) -> np.ndarray:
    """Constant translational stiffness schedule (n_steps, 3), N/m."""
    return np.full((n_steps, 3), STIFFNESS_N_PER_M)


def without_and_with(force_fn, *, n_steps: int = N_STEPS, gui: bool = False, setup: StudySetup = StudySetup(),
                     limits: ControllerConfig = ControllerConfig()):
    """The study loop executed without and with the external force ``force_fn``, each in a freshly built world of
    ``setup`` (so that their difference is the force's effect alone, Appendix B.1.2), the controller ``limits`` under
    the setup's law; returns (ξ_nc, ξ_corr) records."""
    ref = reference_trajectory(n_steps)
    records = []
    for fn in (None, force_fn):
        with start_world(ref[0, :3], gui, setup) as world:
            records.append(execute(world, ref, stiffness(n_steps), q_nominal=panda.GRIPPER_DOWN_XYZW, force_fn=fn,
                                   controller=setup.controller(limits)))
    return tuple(records)


def simulate(*, repetitions: int = REPETITIONS, n_steps: int = N_STEPS, gui: bool = False,
             setup: StudySetup = StudySetup()) -> dict[str, np.ndarray]:
    """Run the loop ``repetitions`` times in a row in one world of ``setup`` (each run starts where the last one
    ended, as on the thesis's robot) and twice in freshly built worlds (the determinism floor)."""
    ref = reference_trajectory(n_steps)
    k = stiffness(n_steps)
    controller = setup.controller()
    with start_world(ref[0, :3], gui, setup) as world:
        runs = [execute(world, ref, k, q_nominal=panda.GRIPPER_DOWN_XYZW, controller=controller)
                for _ in range(repetitions)]
    rebuilt = []
    for _ in range(2):
        with start_world(ref[0, :3], gui, setup) as world:
            rebuilt.append(execute(world, ref, k, q_nominal=panda.GRIPPER_DOWN_XYZW, controller=controller).pose)
    pose = np.stack([r.pose for r in runs])
    return {
        "t_s": runs[0].t_s,
        "reference": runs[0].reference,
        "pose": pose,
        "variance": pose.var(axis=0),
        "rebuilt_max_abs_difference": np.abs(rebuilt[0] - rebuilt[1]).max(axis=0),
    }


def run(out_dir: Path, *, seed: int = 0, gui: bool = False, force: bool = False, setup: StudySetup = StudySetup(),
        repetitions: int = REPETITIONS, n_steps: int = N_STEPS) -> Path:
    """Write ``<out_dir>/repeatability.h5`` (datasets t_s, reference, pose (R, N, 6), variance (N, 6),
    rebuilt_max_abs_difference (6,)), simulated under ``setup``, drawn as Fig. B.1; return its path."""
    data = simulate(repetitions=repetitions, n_steps=n_steps, gui=gui, setup=setup)
    path = Path(out_dir) / "repeatability.h5"
    config = {"study": "repeatability", "seed": seed, **setup.provenance, "repetitions": repetitions,
              "n_steps": n_steps,
              "stiffness_n_per_m": STIFFNESS_N_PER_M, "start_m": START_M.tolist()}
    return write_study(path, config, data, schema_version=SCHEMA_VERSION, force=force)
