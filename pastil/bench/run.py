"""Speed and size of whole learning runs: one 10-round Push run with HA-PASTIL, one 15-round Reuse file."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from pastil.run import resolve_config, run_experiment, run_to_file


def measure(repeats: int) -> dict[str, float]:
    """``push_run_s`` (wall time, one core; the minimum over ``min(repeats, 2)`` runs, since a whole run is long
    and noise only ever adds time), its real-time factor, and ``reuse_run_file_mb`` for a 15-round Reuse run."""
    cfg = resolve_config("push", "ha-pastil", rounds=10)
    times = []
    for _ in range(max(1, min(repeats, 2))):
        start = time.perf_counter()
        record = run_experiment("push", "ha-pastil", cfg, seed=0)
        times.append(time.perf_counter() - start)
    episodes = 2 * len(record.rounds) + 1
    with tempfile.TemporaryDirectory() as tmp:
        path, _ = run_to_file("reuse", "ha-pastil", seed=0, out_dir=Path(tmp), rounds=15)
        size_mb = path.stat().st_size / 1e6
    return {
        "push_run_s": min(times),
        "push_run_realtime_factor": episodes * cfg.task.duration_s / min(times),
        "reuse_run_file_mb": size_mb,
    }
