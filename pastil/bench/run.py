"""Speed and size of whole learning runs: one 10-round Push run with HA-PASTIL on every installed engine, one
15-round Reuse file, and what building an execution's (PyBullet) world costs (every execution builds its own, for
bit-identical runs)."""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from pastil.bench import side_by_side
from pastil.config.run_config import resolve_config
from pastil.run import run_experiment, run_to_file
from pastil.sim.engines import DEFAULT_ENGINE, installed_engines
from pastil.sim.world import World
from pastil.tasks import make_task


def _build_ms(task, draws, visuals: bool) -> float:
    start = time.perf_counter()
    with World(visuals=visuals) as world:
        task.build(world, draws)
    return (time.perf_counter() - start) * 1e3


def measure(repeats: int) -> dict[str, float]:
    """``push_run_s`` (wall time, one core; the minimum over ``min(repeats, 2)`` runs, since a whole run is long
    and noise only ever adds time) and its real-time factor on every installed engine (the engines interleaved,
    side by side: :func:`pastil.bench.side_by_side`), ``reuse_run_file_mb`` for a 15-round Reuse run, and
    ``world_build_ms``: a Push execution's PyBullet world (the median over interleaved builds), headless as the runs
    build it, against the same world with the robot's visual meshes."""
    engines = installed_engines()
    cfgs = {engine: resolve_config("push", "ha-pastil", rounds=10, assignments=[f"engine={engine}"])
            for engine in engines}
    cfg = cfgs[DEFAULT_ENGINE]
    task, draws = make_task("push", cfg.task), {"mass_kg": 2.5}
    builds = {True: [], False: []}
    for _ in range(max(3, repeats)):
        for visuals in builds:
            builds[visuals].append(_build_ms(task, draws, visuals))
    times = {engine: [] for engine in engines}
    for _ in range(max(1, min(repeats, 2))):
        for engine in engines:
            start = time.perf_counter()
            record = run_experiment("push", "ha-pastil", cfgs[engine], seed=0)
            times[engine].append(time.perf_counter() - start)
    episodes = 2 * len(record.rounds) + 1
    with tempfile.TemporaryDirectory() as tmp:
        path, _ = run_to_file("reuse", "ha-pastil", seed=0, out_dir=Path(tmp), rounds=15)
        size_mb = path.stat().st_size / 1e6
    headless, with_visuals = statistics.median(builds[False]), statistics.median(builds[True])
    runs = side_by_side({engine: {"push_run_s": min(times[engine]),
                                  "push_run_realtime_factor": episodes * cfg.task.duration_s / min(times[engine])}
                         for engine in engines}, ("push_run_s",))
    return {
        "world_build_ms": headless,
        "world_build_with_visuals_ms": with_visuals,
        "world_build_visuals_ratio": with_visuals / headless,
    } | runs | {"reuse_run_file_mb": size_mb}
