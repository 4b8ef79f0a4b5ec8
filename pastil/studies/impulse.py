"""Appendix B.1.2, Fig. B.2: one correction of 500 N along X for 0.05 s; ξ_corr − ξ_nc for all six DOFs.

The impulse (25 N·s) drives the arm well beyond the Panda's joint velocity limits (a real arm would stop with a
reflex), so this study checks only for divergence (10x the limits) and records the peak joint speed it reached.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pastil.dataset import write_study
from pastil.sim.impedance import ControllerConfig
from pastil.studies.repeatability import N_STEPS, STIFFNESS_N_PER_M, without_and_with
from pastil.studies.setup import StudySetup

SCHEMA_VERSION = 1
FORCE_N = np.array([500.0, 0.0, 0.0])
START_S = 1.5
DURATION_S = 0.05
#: Divergence only: the impulse itself exceeds the Panda's limits.
LIMITS = ControllerConfig(max_joint_speed_ratio=10.0, max_saturation_s=1.0)


def impulse_force(t_s: float, ee_pos, ee_vel) -> np.ndarray:
    """500 N along world X during [START_S, START_S + DURATION_S), else zero."""
    return FORCE_N if START_S <= t_s < START_S + DURATION_S else np.zeros(3)


def simulate(*, n_steps: int = N_STEPS, gui: bool = False, setup: StudySetup = StudySetup()) -> dict[str, np.ndarray]:
    """The trajectory without and with the impulse, each in a freshly built world of ``setup``."""
    nc, corr = without_and_with(impulse_force, n_steps=n_steps, gui=gui, setup=setup, limits=LIMITS)
    return {
        "t_s": nc.t_s,
        "reference": nc.reference,
        "xi_nc": nc.pose,
        "xi_corr": corr.pose,
        "difference": corr.pose - nc.pose,
        "force_n": corr.teacher_force_n,
        "max_joint_speed_ratio": np.float64(corr.limits[0]),
    }


def run(out_dir: Path, *, seed: int = 0, gui: bool = False, force: bool = False, setup: StudySetup = StudySetup(),
        n_steps: int = N_STEPS) -> Path:
    """Write ``<out_dir>/impulse.h5``, simulated under ``setup`` (drawn as Fig. B.2); return its path."""
    data = simulate(n_steps=n_steps, gui=gui, setup=setup)
    path = Path(out_dir) / "impulse.h5"
    config = {"study": "impulse", "seed": seed, **setup.provenance, "n_steps": n_steps,
              "stiffness_n_per_m": STIFFNESS_N_PER_M,
              "force_n": FORCE_N.tolist(), "start_s": START_S, "duration_s": DURATION_S,
              "joint_speed_ratio_limit": LIMITS.max_joint_speed_ratio}
    return write_study(path, config, data, schema_version=SCHEMA_VERSION, force=force)
