"""Figs. 3.3-3.7 and D.1-D.3: the segmentation of the correction space and the rules' dependency on where the
correction lands, computed with the learners' own rule tables."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from pastil.dataset import write_study
from pastil.learning.ha_pastil import HaPastilConfig
from pastil.learning.rules import HA_PASTIL_TABLE, PASTIL_TABLE, Rates, apply_table
from pastil.learning.segmentation import SEGMENT_NAMES, Segment, errors_from, segment

SCHEMA_VERSION = 1
#: One DOF with the reference at 0 and the execution 2 cm below it; corrections swept from -6 to +6 cm.
OFFSET_M = 0.02
CORR_RANGE_M = 0.06
N_POINTS = 1201


def dependency(config: HaPastilConfig) -> dict[str, np.ndarray]:
    """dK (N/m), dP (m) and the segment against xi_corr, for PASTIL and for HA-PASTIL after each previous segment.

    Returns arrays ``corr_m`` (N,), ``segment`` (N,), ``pastil_dK``/``pastil_dP`` (N,) and ``ha_dK``/``ha_dP``
    (5, N), one row per previous segment code.
    """
    corr = np.linspace(-CORR_RANGE_M, CORR_RANGE_M, N_POINTS)
    ref, nc = np.zeros((N_POINTS, 1)), np.full((N_POINTS, 1), -OFFSET_M)
    errors = errors_from(ref, nc, corr[:, None])
    current = segment(errors, config.none_threshold_m)
    rates = config.rates()
    prev0 = np.full_like(current, Segment.UNINITIALIZED)
    pastil = apply_table(PASTIL_TABLE, errors, current, prev0, Rates(alpha=rates.alpha, beta=rates.beta))
    ha = [apply_table(HA_PASTIL_TABLE, errors, current, np.full_like(current, p), rates) for p in Segment]
    return {
        "corr_m": corr, "ref_m": np.array(0.0), "nc_m": np.array(-OFFSET_M), "segment": current[:, 0],
        "pastil_dK": pastil[0][:, 0], "pastil_dP": pastil[1][:, 0],
        "ha_dK": np.stack([k[:, 0] for k, _ in ha]), "ha_dP": np.stack([p[:, 0] for _, p in ha]),
        "previous_codes": np.array([int(s) for s in Segment], np.int8),
    }


def segmentation_map(config: HaPastilConfig, n: int = 241) -> dict[str, np.ndarray]:
    """Segment of xi_corr - xi_ref (rows) against xi_nc - xi_ref (columns), both over +-5 cm (Fig. 3.3)."""
    axis = np.linspace(-0.05, 0.05, n)
    nc, corr = np.meshgrid(axis, axis)
    return {"axis_m": axis, "segment_map": segment(errors_from(np.zeros_like(nc), nc, corr), config.none_threshold_m)}


def examples(config: HaPastilConfig) -> dict[str, np.ndarray]:
    """Fig. 3.4: a reference, an execution sagging below it, and a correction in each segment over time."""
    t = np.linspace(0.0, 1.0, 201)
    ref = 0.1 * np.sin(np.pi * t)
    nc = ref - 0.03 * np.sin(np.pi * t) ** 2
    lam = np.array([-0.5, 0.5, 1.8])  # Beyond, Towards, Away
    corr = ref[None, :] + lam[:, None] * (nc - ref)[None, :]
    seg = np.stack([segment(errors_from(ref[:, None], nc[:, None], c[:, None]), config.none_threshold_m)[:, 0]
                    for c in corr])
    return {"example_t": t, "example_ref": ref, "example_nc": nc, "example_corr": corr, "example_segment": seg}


def run(out_dir: Path, *, seed: int = 0, gui: bool = False, force: bool = False) -> Path:
    """Write ``<out_dir>/rules.h5`` (drawn as Figs. 3.3-3.7, D.1-D.3); return its path (no randomness
    involved)."""
    config = HaPastilConfig()
    path = Path(out_dir) / "rules.h5"
    meta = {"study": "rules", "seed": seed, "offset_m": OFFSET_M, "learner": dataclasses.asdict(config),
            "segment_names": {str(k): v for k, v in SEGMENT_NAMES.items()}}
    arrays = dependency(config) | segmentation_map(config) | examples(config)
    return write_study(path, meta, arrays, schema_version=SCHEMA_VERSION, force=force)
