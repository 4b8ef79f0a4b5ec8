"""``pastil bench``: speed measured as ratios within one run, never as a timed test.

Each entry of :data:`BENCHMARKS` names a module whose ``measure(repeats) -> dict[str, float]`` returns named
figures (``*_us``, ``*_ms``, ``*_s``, ratios, sizes). Medians over interleaved repeats are each module's job.
"""

from __future__ import annotations

import importlib
import json

from pastil.errors import ConfigError

#: Benchmark group -> module providing ``measure(repeats: int) -> dict[str, float]``.
BENCHMARKS: dict[str, str] = {
    "controller": "pastil.bench.controller",
    "profile": "pastil.bench.profile",
    "policy": "pastil.bench.policy",
    "run": "pastil.bench.run",
    "sweep": "pastil.bench.sweep",
}
#: Groups that take minutes: measured only when named (``pastil bench --only sweep``).
OPT_IN = {"sweep"}


def measure(groups: list[str] | None = None, repeats: int = 5) -> dict[str, float]:
    """Run the named benchmark groups (all but :data:`OPT_IN` by default) and merge their figures into one dict."""
    if isinstance(repeats, bool) or int(repeats) != repeats or repeats < 1:
        raise ConfigError(f"repeats must be an integer >= 1, got {repeats!r}")
    names = [g for g in BENCHMARKS if g not in OPT_IN] if not groups else groups
    unknown = [g for g in names if g not in BENCHMARKS]
    if unknown:
        raise ConfigError(f"unknown benchmark group(s) {unknown}; expected some of: {', '.join(BENCHMARKS)}")
    figures: dict[str, float] = {}
    for name in names:
        figures.update(importlib.import_module(BENCHMARKS[name]).measure(repeats))
    return figures


def format_table(figures: dict[str, float]) -> str:
    """The figures as an aligned two-column table."""
    width = max(map(len, figures), default=0)
    return "\n".join(f"{k:<{width}}  {v:12.4g}" for k, v in figures.items())


def format_json(figures: dict[str, float]) -> str:
    """The figures as one JSON object."""
    return json.dumps(figures, sort_keys=False)
