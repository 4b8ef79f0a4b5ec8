"""Sweeps: a grid of learning runs on all local cores or a Dask cluster, resumable, bit-identical either way.

``grid`` (what to run, presets), ``executor`` (where: process pool or Dask, the worker function), ``driver``
(submit, write results as they arrive, resume, Ctrl-C); the sweep directory's index, a file like any other, is
:mod:`pastil.io.manifest`.

Examples
--------
>>> from pastil.experiments.sweep import PRESETS, run_sweep                      # doctest: +SKIP
>>> summary = run_sweep(PRESETS["quick"], "data/quick", workers=2)   # doctest: +SKIP
"""

from pastil.experiments.sweep.driver import RUNS, Summary, run_sweep
from pastil.experiments.sweep.grid import (
           PRESETS,
           Block,
           Grid,
           RunSpec,
           choose_grid,
           load_grid,
           parse_seeds,
           resolve_runs,
)

__all__ = ["PRESETS", "RUNS", "Block", "Grid", "RunSpec", "Summary", "choose_grid", "load_grid", "parse_seeds",
           "resolve_runs", "run_sweep"]
