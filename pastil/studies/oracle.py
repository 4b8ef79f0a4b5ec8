"""Appendix B.2, Fig. B.3: a PD oracle that keeps correcting toward [0.6, 0, 0.45] m; ξ_ref, ξ_nc and ξ_corr."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pastil.dataset import write_study
from pastil.studies.repeatability import N_STEPS, STIFFNESS_N_PER_M, without_and_with
from pastil.studies.setup import StudySetup
from pastil.tasks.oracles import PDGains, PointOracle

SCHEMA_VERSION = 1


#: The Appendix B.2 teacher: a PD pull toward [0.6, 0, 0.45] m, the same oracle the tasks use.
ORACLE = PointOracle(PDGains(stiffness_n_per_m=300.0, damping_n_s_per_m=30.0, max_force_n=100.0),
                     (0.6, 0.0, 0.45))


def simulate(*, n_steps: int = N_STEPS, gui: bool = False, oracle: PointOracle = ORACLE,
             setup: StudySetup = StudySetup()) -> dict:
    """The trajectory without and with the oracle, each in a freshly built world of ``setup``."""
    nc, corr = without_and_with(oracle, n_steps=n_steps, gui=gui, setup=setup)
    target = np.asarray(oracle.target_m)
    return {
        "t_s": nc.t_s,
        "xi_ref": nc.reference,
        "xi_nc": nc.pose,
        "xi_corr": corr.pose,
        "force_n": corr.teacher_force_n,
        "target_m": target,
        "distance_nc_m": np.linalg.norm(nc.pose[:, :3] - target, axis=1),
        "distance_corr_m": np.linalg.norm(corr.pose[:, :3] - target, axis=1),
    }


def run(out_dir: Path, *, seed: int = 0, gui: bool = False, force: bool = False, setup: StudySetup = StudySetup(),
        n_steps: int = N_STEPS) -> Path:
    """Write ``<out_dir>/oracle.h5``, simulated under ``setup`` (drawn as Fig. B.3); return its path."""
    oracle = ORACLE
    data = simulate(n_steps=n_steps, gui=gui, oracle=oracle, setup=setup)
    path = Path(out_dir) / "oracle.h5"
    config = {"study": "oracle", "seed": seed, **setup.provenance, "n_steps": n_steps,
              "stiffness_n_per_m": STIFFNESS_N_PER_M,
              "oracle": {"target_m": list(oracle.target_m), "kp_n_per_m": oracle.gains.stiffness_n_per_m,
                         "kd_ns_per_m": oracle.gains.damping_n_s_per_m, "max_force_n": oracle.gains.max_force_n}}
    return write_study(path, config, data, schema_version=SCHEMA_VERSION, force=force)
