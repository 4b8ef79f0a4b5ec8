"""Appendix A, Figs. A.1-A.5: what a direct increment of the DMP weights does to the rolled-out trajectory."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from pastil.dataset import write_study
from pastil.policy import Policy, PolicyConfig, circle_arc

SCHEMA_VERSION = 1
#: The intended update: a Gaussian bump of 2 cm at mid-motion, 0.4 s wide, on x, y and z.
BUMP_M, BUMP_CENTRE_S, BUMP_WIDTH_S = 0.02, 2.6, 0.4
RATE_HZ = 100.0


def _simple_demo() -> tuple[np.ndarray, np.ndarray]:
    t, arc = circle_arc(rate_hz=RATE_HZ)
    s = t / 5.2
    xi = np.zeros_like(arc)
    xi[:, 0] = 0.2 * s**3 * (10 - 15 * s + 6 * s * s)  # minimum-jerk 20 cm along x
    return t, xi


def increment_case(t_s: np.ndarray, demo: np.ndarray, config: PolicyConfig) -> dict[str, np.ndarray]:
    """Fit, add the weight increment of the bump (Algorithm 1), roll out before and after; arrays per name.

    In pydmps mode the increment is the raw one the thesis applied (the same on every DOF) and each DOF moves in
    proportion to its g - y0 (a DOF with g = y0 by its 1e-4 goal offset).
    """
    policy = Policy.from_demonstration(t_s, demo, config=config)
    dP = np.zeros_like(demo)
    dP[:, :3] = (BUMP_M * np.exp(-0.5 * ((t_s - BUMP_CENTRE_S) / BUMP_WIDTH_S) ** 2))[:, None]
    dw_k, dw_p = policy.increments(t_s, np.zeros_like(dP), dP)
    moved = policy.updated(SimpleNamespace(dw_p=dw_p, dw_k=dw_k))
    before, after = policy.rollout(t_s), moved.rollout(t_s)
    return {
        "t_s": t_s, "demo": demo, "before": before, "after": after, "difference": after - before,
        "intended_dP": dP, "attractor_shift": moved.attractor(t_s) - policy.attractor(t_s),
        "w_p": policy.w_p, "dw_p": dw_p, "gate": policy.gate(t_s),
    }


def compute() -> dict[str, dict[str, np.ndarray]]:
    """The simple and the realistic case, plus the realistic one in pydmps mode (the thesis's) for comparison."""
    config = PolicyConfig()
    t, arc = circle_arc(start_angle_rad=0.0, rate_hz=RATE_HZ)  # x and y both move, z constant
    return {
        "simple": increment_case(*_simple_demo(), config),
        "realistic": increment_case(t, arc, config),
        "realistic_pydmps": increment_case(t, arc, PolicyConfig(forcing="pydmps-0.2")),
    }


def run(out_dir: Path, *, seed: int = 0, gui: bool = False, force: bool = False) -> Path:
    """Write ``<out_dir>/dmp-increments.h5``, one group per case (drawn as Figs. A.1-A.5); return its path (the
    study draws no randomness)."""
    path = Path(out_dir) / "dmp-increments.h5"
    config = {
        "study": "dmp-increments", "seed": seed, "rate_hz": RATE_HZ,
        "bump": {"height_m": BUMP_M, "centre_s": BUMP_CENTRE_S, "width_s": BUMP_WIDTH_S},
        "policy": dataclasses.asdict(PolicyConfig()),
    }
    return write_study(path, config, compute(), schema_version=SCHEMA_VERSION, force=force)
