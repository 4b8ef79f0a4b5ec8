"""``pastil bench``: speed measured as ratios within one run, never as a timed test.

Each entry of :data:`BENCHMARKS` names a module whose ``measure(repeats) -> dict[str, float]`` returns named
figures (``*_us``, ``*_ms``, ``*_s``, ratios, sizes). Medians over interleaved repeats are each module's job. A
group that measures every installed engine (``controller``, ``run``) gives them side by side
(:func:`side_by_side`).
"""

from __future__ import annotations

import importlib
import json

from pastil.errors import ConfigError
from pastil.sim.engines import DEFAULT_ENGINE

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


def side_by_side(by_engine: dict[str, dict[str, float]], compared: tuple[str, ...]) -> dict[str, float]:
    """Each engine's figures in one dict: the reference engine's under their own names (those the bench had before
    it measured a second engine), every other's prefixed with its name (``mujoco_bare_step_us``), and for each
    figure of ``compared`` the reference's over the other's (``bare_step_us_pybullet_over_mujoco``: how many times
    the other is faster, measured in the same run on the same cores)."""
    reference = by_engine[DEFAULT_ENGINE]
    figures = dict(reference)
    for engine, own in by_engine.items():
        if engine != DEFAULT_ENGINE:
            figures |= {f"{engine}_{k}": v for k, v in own.items()}
            figures |= {f"{k}_{DEFAULT_ENGINE}_over_{engine}": reference[k] / own[k] for k in compared}
    return figures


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
