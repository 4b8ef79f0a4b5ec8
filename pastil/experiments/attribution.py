"""The attribution: which departure from the thesis changes which of its claims, one factor at a time.

Every factor of :data:`pastil.config.profiles.FACTORS` is switched alone, from both profiles: ``default+<factor>``
is our profile with that one factor on the thesis's side, ``thesis-<factor>`` the thesis profile with that one
factor back on ours. An alternative (a factor that is not a departure, e.g. ``translations-only``) is switched on
from either profile: ``default+<factor>`` and ``thesis+<factor>``. With the two profiles themselves that makes
2 + 2 × (number of factors) configurations.

Each configuration is one sweep folder ``OUT/<configuration>/`` (:func:`pastil.experiments.sweep.run_sweep`: resumable,
bit-identical, complete files kept), run in sequence, the profiles first. A (task, learner) cell that a factor
does not touch (``lift-z-rise`` outside Lift; a factor with learner-specific overrides for the other learners)
resolves to exactly its base profile's configuration, so it is not run again: its runs are read from the base's
folder (:mod:`analysis.attribution_table`), and every configuration still covers every task and learner.

The claims × configurations table is drawn by :func:`analysis.attribution_table.write_attribution` from the folders.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

from pastil.config.profiles import FACTORS, factor_overrides
from pastil.config.variants import VARIANTS
from pastil.errors import ConfigError
from pastil.experiments.sweep import Block, Grid, parse_seeds, run_sweep
from pastil.experiments.sweep.driver import Progress, Summary
from pastil.experiments.sweep.grid import parse_names
from pastil.learning import LEARNERS
from pastil.tasks import TASKS

__all__ = ["Configuration", "CONFIGURATIONS", "DEFAULT_SEEDS", "assignments", "parse_configurations",
           "with_bases", "configuration_grid", "run_attribution"]

#: Seeds of every configuration (the issue asks for at least 10).
DEFAULT_SEEDS = "0-9"
#: The ablations of 5.3.3 (HA-PASTIL on Reuse under each variant), which the scorecard's ablation claims read.
ABLATION_TASK, ABLATION_LEARNER = "reuse", "ha-pastil"
ABLATION_VARIANTS = tuple(v for v in VARIANTS if v != "default")


@dataclass(frozen=True)
class Configuration:
    """One column of the attribution: a profile, possibly with one factor switched.

    Attributes
    ----------
    name : str
        ``default``, ``thesis``, ``default+<factor>``, ``thesis-<factor>`` (a departure switched back to ours) or
        ``thesis+<factor>`` (an alternative switched on).
    profile : str
        The profile it starts from (:data:`pastil.config.profiles.PROFILES`), which its runs are resolved under.
    factor : str or None
        The factor switched away from the profile's side; None for a profile itself.
    """

    name: str
    profile: str
    factor: str | None = None

    @property
    def base(self) -> str | None:
        """The configuration its verdicts are compared with (its profile), None for a profile itself."""
        return self.profile if self.factor is not None else None

    @property
    def what(self) -> str:
        """One line for the tables' legend."""
        if self.factor is None:
            return f"the {self.profile} profile"
        f = FACTORS[self.factor]
        side = ("switched on" if not f.departure else
                "on the thesis's side" if self.profile == "default" else "back on our side")
        return f"the {self.profile} profile with {self.factor} {side} ({f.what})"

    def overrides(self, task: str, learner: str) -> dict[str, Any]:
        """The typed overrides this configuration adds to its profile for a run of ``task`` with ``learner``."""
        if self.factor is None:
            return {}
        return factor_overrides(self.profile, self.factor, task, learner)


def _configurations() -> dict[str, Configuration]:
    # each profile is followed by its one-factor configurations, so a base is always run before what borrows from it
    out = [Configuration("default", "default")]
    out += [Configuration(f"default+{name}", "default", name) for name, f in FACTORS.items() if "default" in f.profiles]
    out.append(Configuration("thesis", "thesis"))
    out += [Configuration(f"thesis{'-' if f.departure else '+'}{name}", "thesis", name) for name, f in FACTORS.items()
            if "thesis" in f.profiles]
    return {c.name: c for c in out}


#: Every configuration of the attribution, by name, in the order they run and are tabulated.
CONFIGURATIONS: dict[str, Configuration] = _configurations()


def _text(value: Any) -> str:
    """A typed configuration value as the ``--set`` text :mod:`pastil.config` parses back to it."""
    if value is None:
        return "none"
    if isinstance(value, bool):  # before int: bool is an int subclass
        return "true" if value else "false"
    if isinstance(value, (tuple, list)):
        return ",".join(_text(v) for v in value)
    if isinstance(value, float):
        return repr(value)  # the shortest text that parses back to the same double
    return str(value)


def assignments(overrides: Mapping[str, Any]) -> tuple[str, ...]:
    """Typed overrides as ``key=value`` strings (``--set``), in key order so equal overrides give equal blocks.

    Examples
    --------
    >>> assignments({"controller.max_spring_force_n": None, "policy.learn_rotations": False})
    ('controller.max_spring_force_n=none', 'policy.learn_rotations=false')
    """
    return tuple(f"{key}={_text(value)}" for key, value in sorted(overrides.items()))


def parse_configurations(text: str | Iterable[str] | None) -> tuple[str, ...]:
    """Configuration names from ``"default,default+inertia"``, a list, ``"all"`` or None (all), in table order.

    Raises
    ------
    pastil.errors.ConfigError
        An unknown name, in one line with the known ones.
    """
    if text is None:
        return tuple(CONFIGURATIONS)
    items = [p.strip() for p in text.split(",")] if isinstance(text, str) else [str(p) for p in text]
    if items == ["all"]:
        return tuple(CONFIGURATIONS)
    unknown = [name for name in items if name not in CONFIGURATIONS]
    if unknown or not items:
        raise ConfigError(f"unknown configuration(s) {unknown or items}; expected some of: "
                         f"{', '.join(CONFIGURATIONS)}, or all")
    return tuple(name for name in CONFIGURATIONS if name in items)


def with_bases(names: Iterable[str]) -> tuple[str, ...]:
    """``names`` and the profiles they start from (a one-factor configuration is read against its base, and
    borrows the cells the factor does not touch from it), in table order."""
    wanted = set(names)
    wanted |= {CONFIGURATIONS[n].base for n in wanted if CONFIGURATIONS[n].base is not None}
    return tuple(name for name in CONFIGURATIONS if name in wanted)


def configuration_grid(name: str, seeds: str | Iterable[int] = DEFAULT_SEEDS, *, rounds: int | None = None,
                       tasks: str | Iterable[str] = TASKS.builtin, learners: str | Iterable[str] = LEARNERS.builtin,
                       extra: Iterable[str] = (), ablations: bool = True) -> Grid:
    """The sweep grid of one configuration.

    Parameters
    ----------
    name : str
        A configuration of :data:`CONFIGURATIONS`.
    seeds, rounds
        As :class:`pastil.experiments.sweep.Block` (rounds None: each task's default).
    tasks, learners : str or iterable of str
        The cells of the attribution (default: every task and learner).
    extra : iterable of str
        ``key=value`` assignments added to every run after the configuration's own (e.g. ``task.duration_s=2.5``
        for a smoke run), as ``--set`` wins over the profile.
    ablations : bool
        Also run HA-PASTIL on Reuse under each ablation variant of 5.3.3 (:data:`ABLATION_VARIANTS`), when the
        cells include it.

    Returns
    -------
    Grid
        For a profile, one block over every cell. For a one-factor configuration, one block per task and group of
        learners sharing the factor's overrides; cells the factor leaves unchanged are left out (their runs would
        be the base's, bit for bit), so the grid may be empty.
    """
    config = CONFIGURATIONS[parse_configurations([name])[0]]
    tasks, learners = parse_names(tasks, TASKS, "task"), parse_names(learners, LEARNERS, "learner")
    seeds, extra = parse_seeds(seeds), tuple(extra)
    ablated = ablations and ABLATION_TASK in tasks and ABLATION_LEARNER in learners

    def ablation(own: tuple[str, ...]) -> list[Block]:
        return [Block(tasks=(ABLATION_TASK,), learners=(ABLATION_LEARNER,), variants=ABLATION_VARIANTS, seeds=seeds,
                      rounds=rounds, assignments=own + extra, profile=config.profile)] if ablated else []

    if config.factor is None:
        return Grid((Block(tasks=tasks, learners=learners, seeds=seeds, rounds=rounds, assignments=extra,
                           profile=config.profile), *ablation(())))
    blocks = []
    for task in tasks:
        groups: dict[tuple[str, ...], list[str]] = {}
        for learner in learners:
            groups.setdefault(assignments(config.overrides(task, learner)), []).append(learner)
        blocks += [Block(tasks=(task,), learners=tuple(group), seeds=seeds, rounds=rounds,
                         assignments=own + extra, profile=config.profile)
                   for own, group in groups.items() if own]
    own = assignments(config.overrides(ABLATION_TASK, ABLATION_LEARNER))
    return Grid(tuple(blocks) + (tuple(ablation(own)) if own else ()))


def _clock(seconds: float) -> str:
    seconds = max(0, int(round(seconds)))
    return f"{seconds // 3600}h{seconds // 60 % 60:02d}m{seconds % 60:02d}s"


def run_attribution(out: str | os.PathLike, seeds: str | Iterable[int] = DEFAULT_SEEDS, rounds: int | None = None,
                    configurations: str | Iterable[str] | None = None, workers: int | None = None, *,
                    tasks: str | Iterable[str] = TASKS.builtin, learners: str | Iterable[str] = LEARNERS.builtin,
                    extra: Iterable[str] = (), ablations: bool = True, force: bool = False,
                    progress=Progress) -> dict[str, Summary]:
    """Run the sweep of every configuration not yet complete, in sequence, into ``OUT/<configuration>/``.

    Prints one line per configuration with its measured wall time, and the total.

    Parameters
    ----------
    out : path
        The attribution folder.
    seeds, rounds, tasks, learners, extra, ablations
        See :func:`configuration_grid`; the same for every configuration, so borrowed cells match.
    configurations : str or iterable of str, optional
        Names (see :func:`parse_configurations`; default all); their bases are added (:func:`with_bases`).
    workers : int, optional
        Local worker processes of each sweep (default: one per core).
    force : bool
        As :func:`pastil.experiments.sweep.run_sweep`: replace a folder's manifest of another grid (other seeds,
        rounds).
    progress : callable, optional
        The sweeps' per-run progress (see :func:`pastil.experiments.sweep.run_sweep`); None for silence.

    Returns
    -------
    dict of str to pastil.experiments.sweep.Summary
        Each configuration's sweep summary, in run order.

    Raises
    ------
    KeyboardInterrupt
        Ctrl-C or SIGTERM during a sweep: its finished runs are written, the later configurations not started; a
        rerun of the same call resumes.
    pastil.errors.PastilError
        An unknown configuration, a bad option, or a folder holding another sweep (without ``force``); the grids
        are all built before anything runs.
    """
    out = Path(out)
    names = with_bases(parse_configurations(configurations))
    grids = {name: configuration_grid(name, seeds, rounds=rounds, tasks=tasks, learners=learners, extra=extra,
                                      ablations=ablations) for name in names}
    summaries: dict[str, Summary] = {}
    start = time.perf_counter()
    for name, grid in grids.items():
        summary = run_sweep(grid, out / name, workers=workers, force=force, progress=progress)
        summaries[name] = summary
        print(f"configuration {name}: {summary.total} runs ({summary.done} done, {summary.skipped} already "
              f"complete, {len(summary.failed)} failed{f', {summary.pending} not run' if summary.pending else ''}) "
              f"in {_clock(summary.wall_s)} ({summary.wall_s:.1f} s)", flush=True)
        if summary.interrupted:
            raise KeyboardInterrupt
    total = time.perf_counter() - start
    print(f"attribution: {len(summaries)} configurations in {_clock(total)} ({total:.1f} s) in {out}", flush=True)
    return summaries
