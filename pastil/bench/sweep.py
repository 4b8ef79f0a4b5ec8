"""Sweep throughput, opt-in (``pastil bench --only sweep``, about 3 minutes on 2 cores).

One small grid of full-length runs (every task, HA-PASTIL and PASTIL, one seed: 6 runs), swept once on one
worker and once on every core, in fresh directories. From the same measurement: the pool's speed-up, the peak
resident memory of a worker and of the driver, and the thesis preset's wall time and data size estimated from the
per-run times and file sizes (scaled by the executions a run makes), without running it.

The pool is judged against the machine: ``parallel_ceiling`` is how much faster every core together does
independent work than one core does, measured by the same Push execution timed inside each of ``cores`` processes,
alone and all at once (no pool, no driver, no files). On a VM whose cores share a physical core or its memory
bandwidth this is below the core count, and no pool can beat it; ``sweep_pool_efficiency`` is the speed-up over it.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import resource
import statistics
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from pastil.experiments.attribution import CONFIGURATIONS, DEFAULT_SEEDS, configuration_grid
from pastil.experiments.sweep import PRESETS, Block, Grid, resolve_runs, run_sweep

GRID = Grid((Block(tasks=("push", "lift", "reuse"), learners=("ha-pastil", "pastil"), seeds=(0,)),))


def _per_execution(out: Path) -> dict[str, tuple[float, float]]:
    """Task -> (seconds, bytes) per execution, from a sweep's manifest (the mean over its runs of that task)."""
    runs = json.loads((out / "manifest.json").read_text())["runs"]
    per: dict[str, list[tuple[float, float]]] = {}
    for r in runs:
        n = 2 * r["rounds"] + 1
        per.setdefault(r["task"], []).append((r["wall_s"] / n, r["size_bytes"] / n))
    return {t: (sum(s for s, _ in v) / len(v), sum(b for _, b in v) / len(v)) for t, v in per.items()}


def _push_execution_s() -> float:
    """Wall time of one Push execution of the demonstration with the oracle, timed inside the process."""
    from pastil.bench.profile import push_demonstration

    _, execute = push_demonstration()
    start = time.perf_counter()
    execute()
    return time.perf_counter() - start


def parallel_ceiling(cores: int, repeats: int = 5) -> float:
    """``cores`` × (one process's time alone) / (its time while every core runs the same): the speed-up that
    independent processes reach on this machine (the median over ``repeats`` interleaved pairs: with two it read
    1.70 to 1.87 in runs minutes apart on this shared host)."""
    alone, together = [], []
    # spawned like the sweep's workers; the first round warms them (imports, first loads) and is not measured
    with ProcessPoolExecutor(cores, mp_context=multiprocessing.get_context("spawn")) as pool:
        for warm in [pool.submit(_push_execution_s) for _ in range(cores)]:
            warm.result()
        for _ in range(max(1, repeats)):
            alone.append(pool.submit(_push_execution_s).result())
            together.append(statistics.mean(f.result() for f in [pool.submit(_push_execution_s)
                                                                 for _ in range(cores)]))
    return cores * statistics.median(alone) / statistics.median(together)


def measure(repeats: int) -> dict[str, float]:
    """``sweep_speedup`` (one worker's wall time over all cores'), the machine's ``parallel_ceiling`` and the
    speed-up's share of it, ``sweep_worker_peak_rss_mb``,
    ``sweep_driver_peak_rss_mb``, the thesis preset's estimated ``thesis_wall_min`` and ``thesis_data_mb``, and the
    attribution's (``pastil attribution`` at its default seeds, every configuration) ``attribution_wall_min``.

    ``repeats`` is not used: each sweep is minutes long and runs once.
    """
    cores = os.cpu_count() or 1
    with tempfile.TemporaryDirectory() as tmp:
        one = run_sweep(GRID, Path(tmp) / "one", workers=1, progress=None)
        every = run_sweep(GRID, Path(tmp) / "all", workers=cores, progress=None)
        per = _per_execution(Path(tmp) / "one")
    if one.failed or every.failed:
        raise RuntimeError(f"benchmark runs failed: {one.failed + every.failed}")
    speedup = one.wall_s / every.wall_s
    ceiling = parallel_ceiling(cores)
    thesis = resolve_runs(PRESETS["thesis"])
    cpu_s = sum(per[r.task][0] * r.executions for r in thesis)
    attribution = [r for name in CONFIGURATIONS for r in resolve_runs(configuration_grid(name, DEFAULT_SEEDS))]
    attribution_cpu_s = sum(per[r.task][0] * r.executions for r in attribution)
    # a constant-stiffness evaluation adds a group of the size of the final one, about one execution's worth
    size_b = sum(per[r.task][1] * r.executions for r in thesis)
    return {
        "sweep_runs": float(len(GRID.blocks[0].tasks) * 2),
        "sweep_one_worker_s": one.wall_s,
        f"sweep_{cores}_workers_s": every.wall_s,
        "sweep_speedup": speedup,
        "parallel_ceiling": ceiling,
        "sweep_pool_efficiency": speedup / ceiling,
        "sweep_worker_peak_rss_mb": max(one.peak_worker_rss_mb, every.peak_worker_rss_mb),
        "sweep_driver_peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "thesis_runs": float(len(thesis)),
        "thesis_cpu_min": cpu_s / 60,
        "thesis_wall_min": cpu_s / speedup / 60,
        "thesis_data_mb": size_b / 1e6,
        "attribution_runs": float(len(attribution)),
        "attribution_wall_min": attribution_cpu_s / speedup / 60,
    }
