"""What the claims read: one configuration's run files and the studies' files, through :mod:`pastil.dataset` only.

Each accessor raises :class:`NotComputable`, naming what is missing, when the data to decide a claim is not there;
the registry turns that into the verdict "not computable", never into "supported".
"""

from __future__ import annotations

import copy
import functools
import os
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np
import pandas as pd

from pastil import config as cfgmod
from pastil.dataset import StudyData, check_one_configuration, costs_table, read_run, read_study, read_task
from pastil.errors import DataFileError
from pastil.policy import PolicyConfig
from pastil.records import ExecutionRecord, RunRecord
from pastil.tasks.base import named_weights

__all__ = ["NotComputable", "Evidence", "event_times"]


class NotComputable(Exception):
    """The data a claim needs is missing; the message names it (e.g. "needs default lift runs of mean-var")."""


class Evidence:
    """The run files of one configuration and the appendix studies' files, read lazily and once.

    Parameters
    ----------
    runs : iterable of path
        Complete run files, all of one configuration (a profile or an attribution column).
    studies : path or mapping of str to path, optional
        The studies' folder (``<name>.h5`` inside) or the file of each study by name.

    Raises
    ------
    pastil.errors.DataFileError
        The runs mix configurations or repeat a seed (:func:`pastil.dataset.check_one_configuration`).
    """

    def __init__(self, runs: Iterable[str | os.PathLike] = (), studies: str | os.PathLike | Mapping | None = None):
        self.paths = [Path(p) for p in runs]
        # one configuration, one file per seed: what the claims' seed-by-seed tables assume
        configurations = check_one_configuration(self.paths)
        self._identities = [(p, (c.task, c.learner, c.variant)) for p, c in zip(self.paths, configurations)]
        self._seeds = [c.seed for c in configurations]
        self._records: dict[Path, RunRecord] = {}
        if studies is None:
            self._study_paths: dict[str, Path] = {}
        elif isinstance(studies, Mapping):
            self._study_paths = {name: Path(p) for name, p in studies.items()}
        else:
            self._study_paths = {p.stem: p for p in sorted(Path(studies).glob("*.h5"))}

    @property
    def seeds(self) -> list[int]:
        """The seeds of the runs, each once, in increasing order."""
        return sorted(set(self._seeds))

    def without_seed(self, seed: int) -> "Evidence":
        """The same evidence without the runs of ``seed`` (a jackknife subset, :mod:`analysis.attribution_table`).

        It shares the runs already read and filters the cost table already built, so no file is read again.
        """
        kept = [i for i, s in enumerate(self._seeds) if s != seed]
        subset = copy.copy(self)  # shallow: the cache of read runs is shared
        subset.paths = [self.paths[i] for i in kept]
        subset._identities = [self._identities[i] for i in kept]
        subset._seeds = [self._seeds[i] for i in kept]
        subset.__dict__["costs"] = self.costs[self.costs.seed != seed]
        return subset

    # ------------------------------------------------------------------------------------------------- runs

    def files(self, task: str, learner: str, variant: str = "default") -> list[Path]:
        """The run files of one (task, learner, variant) cell, or NotComputable when it has none."""
        found = [p for p, ident in self._identities if ident == (task, learner, variant)]
        if not found:
            raise NotComputable(f"needs {variant} {task} runs of {learner}")
        return found

    @functools.cached_property
    def costs(self) -> pd.DataFrame:
        """:func:`pastil.dataset.costs_table` of every run."""
        return costs_table(self.paths)

    def final(self, task: str, learners: Iterable[str], variant: str = "default", component: str = "total",
              label: str = "final", min_seeds: int = 1) -> pd.DataFrame:
        """``component`` of each seed's ``label`` execution: seeds × learners (all of ``learners`` must be there).

        ``label`` is ``final`` (after the last update) or ``evaluations/<name>``; a learner with fewer than
        ``min_seeds`` seeds makes the claim not computable.
        """
        learners = list(learners)
        for learner in learners:
            self.files(task, learner, variant)
        df = self.costs
        rows = df[(df.task == task) & (df.variant == variant) & (df.label == label) & (df.component == component)
                  & df.learner.isin(learners)]
        table = rows.pivot_table(index="seed", columns="learner", values="value", aggfunc="first")
        short = [lr for lr in learners if lr not in table or table[lr].count() < min_seeds]
        if short:
            raise NotComputable(f"needs {component} of {label} in at least {min_seeds} seeds of {variant} {task} runs "
                                f"of {', '.join(short)}")
        return table[learners]

    def curve(self, task: str, learner: str, component: str = "total", variant: str = "default") -> pd.DataFrame:
        """``component`` of every evaluated execution: seeds × updates (ξ_nc of rounds 0..R-1, then the final)."""
        self.files(task, learner, variant)
        df = self.costs
        rows = df[(df.task == task) & (df.learner == learner) & (df.variant == variant)
                  & (df.component == component) & ~df.label.str.startswith("evaluations")]
        if rows.empty:
            raise NotComputable(f"needs the {component} cost of {variant} {task} runs of {learner}")
        return rows.pivot_table(index="seed", columns="round", values="value", aggfunc="first")

    def records(self, task: str, learner: str, variant: str = "default") -> list[RunRecord]:
        """The whole runs of one cell, in seed order."""
        return sorted((self._record(p) for p in self.files(task, learner, variant)), key=lambda r: r.seed)

    def _record(self, path: Path) -> RunRecord:
        if path not in self._records:
            self._records[path] = read_run(path)
        return self._records[path]

    def finals(self, task: str, learner: str, variant: str = "default") -> list[tuple[RunRecord, ExecutionRecord]]:
        """Each run of a cell with its final execution (the policy after the last update)."""
        out = [(r, r.final) for r in self.records(task, learner, variant) if r.final is not None]
        if not out:
            raise NotComputable(f"needs the final executions of {variant} {task} runs of {learner}")
        return out

    def task(self, task: str, learner: str, variant: str = "default"):
        """The task of a cell's runs, configured as it ran (:func:`pastil.dataset.read_task` of its first file)."""
        return read_task(self.files(task, learner, variant)[0])

    def stiffness_weight(self, task: str, learner: str, variant: str = "default") -> float:
        """Share of c_s in a cell's weighted total (eqs. 4.1/4.3): w_s / sum of the weights."""
        weights = named_weights(self.task(task, learner, variant))
        return weights["c_s"] / sum(weights.values())

    @staticmethod
    def stiffness_max(run: RunRecord) -> float:
        """The run's upper stiffness bound (N/m)."""
        return cfgmod.from_dict(PolicyConfig, run.config.get("policy", {})).stiffness_max_n_per_m

    @staticmethod
    def initial_stiffness(run: RunRecord) -> float:
        """The run's initial stiffness (N/m)."""
        return cfgmod.from_dict(PolicyConfig, run.config.get("policy", {})).initial_stiffness_n_per_m

    # ---------------------------------------------------------------------------------------------- studies

    def study(self, name: str) -> StudyData:
        """The study file of ``name`` (e.g. ``repeatability``), or NotComputable when it is missing or unreadable."""
        path = self._study_paths.get(name)
        if path is None:
            raise NotComputable(f"needs the {name} study's file (pastil study {name})")
        try:
            return read_study(path)
        except DataFileError as exc:
            raise NotComputable(f"the {name} study's file cannot be read: {exc}") from None


def event_times(execution: ExecutionRecord, name: str) -> np.ndarray:
    """Times (s) of the execution's events called ``name`` (``contact_start``, ``contact_end``, ``mass_change``)."""
    return np.array([t for n, t in execution.events if n == name], dtype=float)
