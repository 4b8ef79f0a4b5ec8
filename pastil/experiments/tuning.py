"""The one tuning procedure of the learners' rates (issue 3, section 4; issue 10, section 3: the thesis gives no
alpha, beta or None threshold, and a comparison needs rates chosen so that they do not decide it).

Procedure
---------
Every candidate of every learner is run on every task with every tuning seed, under one profile (``default`` or
``thesis``: the rates are tuned for the physics they are used with). A run scores its final cost relative to its
round-0 cost (the demonstration's), so that tasks with different cost scales weigh the same; a run that fails
scores infinity (the worst). A candidate's score for a learner is the mean over tasks of the mean over seeds.

- **PASTIL and HA-PASTIL share one setting.** They get one grid, α ∈ {250, 500, 1000, 2000, 4000} N/m per m ×
  β ∈ {0.5, 1, 2} for our DMPs (the same grid mapped to pydmps's raw increments for the thesis profile:
  :data:`PYDMPS_CANDIDATES`), with the same None threshold, and the shared candidate is the one with the lowest mean
  of the two learners' scores. The thesis compares their rule sets (Table 3.1 against 3.2); with rates tuned per learner
  the comparison would also compare rates (the earlier procedure chose α = 1000 for PASTIL and 4000 for
  HA-PASTIL), so a difference could not be attributed to the rules. Each learner's *separate* best on the same
  grid is reported too (``selection = "separate"``), for the attribution's "separate rates" factor and so that a
  reader can see how much each learner gives up by sharing.
- **The baselines keep their own rates.** Position-only and mean-var have no counterpart of α or of each other's
  rate; each gets six candidates of its own and its own best (``selection = "own"``). They get less tuning effort
  (6 candidates against 15); their role is a reference, not the comparison under test.
- **The None threshold is not tuned** (5 mm for every learner): it is a property of the teacher (above the
  run-to-run noise of an uncorrected execution, below the oracles' centimetre corrections), not of a learner. It is
  written into every shared candidate so that the tables show it is common.
- **Several seeds, none reported.** The tuning seeds are 1000, 1001, 1002: three draws of each task's randomness,
  so that a candidate is not chosen by one lucky draw, and all >= :data:`MIN_TUNING_SEED`, disjoint from the seeds
  every reported run uses (0 upwards), so the chosen rates are never scored on the runs that chose them.

Outputs (``tune(..., out=DIR)``): ``DIR/tuning.csv``, one row per run (learner, candidate, task, seed, profile,
every overridden setting, round-0, final and relative cost, failure); ``DIR/best.csv``, one row per (learner,
selection); ``DIR/tuning-runs.json``, every finished run, rewritten as each finishes, so that a tuning stopped
part-way (Ctrl-C, a full disk, a stopped machine) resumes where it stopped when run again on the same folder, and one
with more seeds or tasks reuses the runs it shares with an earlier one. One tuning at a time holds a folder. The
sensitivity figure (:func:`analysis.sensitivity.sensitivity`) is drawn from ``tuning.csv`` alone, by ``pastil
tune``: the tuning simulates and the analysis draws, so this module never imports the analysis.
"""

from __future__ import annotations

import concurrent.futures
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np
import pandas as pd

from pastil._util.folder_lock import folder_lock
from pastil._util.writing import write_file
from pastil.config.profiles import check_profile
from pastil.config.run_config import check_rounds
from pastil.errors import ConfigError, UnstableSimulationError, WriteError
from pastil.experiments.sweep.executor import check_workers

__all__ = ["ALPHAS", "BETAS", "NONE_THRESHOLD_M", "SHARED", "CANDIDATES", "PYDMPS_CANDIDATES",
           "candidates", "TUNING_SEEDS",
           "MIN_TUNING_SEED", "RUNS_FILE", "Job", "score_run", "tune", "scores", "best"]

#: The stiffness rates α (N/m per m of error) and position rates β of the grid PASTIL and HA-PASTIL share.
ALPHAS = (250.0, 500.0, 1000.0, 2000.0, 4000.0)
BETAS = (0.5, 1.0, 2.0)
#: The None threshold of every learner (not tuned: see the module docstring).
NONE_THRESHOLD_M = 0.005

#: The learners that share one candidate: the two rule sets the thesis compares.
SHARED = ("pastil", "ha-pastil")

MEAN_VAR_VARIANCES = (0.001, 0.003, 0.01, 0.03, 0.1, 0.3)


def _grids(alphas, betas, position_only_betas) -> dict[str, list[dict[str, float]]]:
    """Learner -> candidate overrides (``learner.*`` fields): one shared α × β grid for :data:`SHARED` (candidate
    ``i`` is the same setting for each), six candidates of their own for the baselines."""
    shared = [{"alpha_n_per_m2": a, "beta": b, "none_threshold_m": NONE_THRESHOLD_M} for a in alphas for b in betas]
    return {"pastil": shared, "ha-pastil": list(shared),
            "position-only": [{"beta": b} for b in position_only_betas],
            "mean-var": [{"stiffness_variance_n_m": v} for v in MEAN_VAR_VARIANCES]}


#: The grids for our DMPs (``policy.forcing = "shift"``: averaged increments, so α is N/m of stiffness and β metres
#: of attractor shift per metre of error).
CANDIDATES = _grids(ALPHAS, BETAS, (0.25, 0.5, 1.0, 1.5, 2.0, 3.0))

#: The same grids for pydmps's raw increments (the thesis profile), where the rates mean something else. A raw
#: stiffness increment is Σ_t φ(t) ΔK_t, about T/n = 10.4 times the averaged one at 100 Hz with 50 features, so α
#: is divided by 10; a raw position increment moves a DOF by x (g − y0) φᵀΣ_tφ ΔP/(α_z β_z), about 0.014 times the
#: averaged one for the tasks' Y (x ≈ 0.6, g − y0 ≈ 0.3-0.4 m, α_zβ_z = 156), so β spans 25-225 (0.35-3 of ours).
#: Mean-var fits its weights directly (no increments): its grid is the same.
PYDMPS_CANDIDATES = _grids((25.0, 50.0, 100.0, 200.0, 400.0), (25.0, 75.0, 225.0),
                           (12.5, 25.0, 50.0, 100.0, 150.0, 225.0))


def candidates(profile: str = "default") -> dict[str, list[dict[str, float]]]:
    """The candidate grids for the DMP forcing of ``profile``: :data:`CANDIDATES` for averaged increments,
    :data:`PYDMPS_CANDIDATES` for the hybrid's raw ones, and those mapped to pydmps 0.2's grid
    (:data:`pastil.config.profiles.RAW_SAMPLES_RATIO`) for the releases."""
    from pastil.config.profiles import RAW_SAMPLES_RATIO, mapped_rates, profile_overrides
    from pastil.policy import PolicyConfig
    from pastil.policy.formulations import FORMULATIONS, canonical_name

    forcing = canonical_name(profile_overrides(profile, "push", "pastil").get("policy.forcing", PolicyConfig.forcing))
    if not FORMULATIONS[forcing].raw_increments:
        return CANDIDATES
    if forcing == "pydmps-hybrid":
        return PYDMPS_CANDIDATES
    return {n: list(mapped_rates(dict(enumerate(grid)), RAW_SAMPLES_RATIO).values())
            for n, grid in PYDMPS_CANDIDATES.items()}

#: Reported experiments use seeds from 0; tuning seeds are at least this, so the two never meet.
MIN_TUNING_SEED = 1000
#: The default tuning seeds.
TUNING_SEEDS = (1000, 1001, 1002)


@dataclass(frozen=True)
class Job:
    """One tuning run: a candidate of a learner on a task with a seed, under a profile."""

    learner: str
    candidate: int
    overrides: dict
    task: str
    seed: int
    profile: str = "default"
    assignments: tuple[str, ...] = ()  # further ``--set KEY=VALUE`` of every run (e.g. a short smoke test)
    rounds: int | None = None

    def row(self) -> dict:
        """The run's identity and every overridden setting, as the first columns of its row."""
        sets = {k.strip(): v.strip() for k, _, v in (a.partition("=") for a in self.assignments)}
        rounds = {} if self.rounds is None else {"rounds": self.rounds}  # the task's own number otherwise
        return ({"learner": self.learner, "candidate": self.candidate, "task": self.task, "seed": self.seed,
                 "profile": self.profile} | rounds | {f"learner.{k}": v for k, v in self.overrides.items()} | sets)


def score_run(job: Job) -> dict:
    """Run ``job`` and return its row: identity, settings, round-0, final and relative cost, failure."""
    from pastil.config.run_config import resolve_config
    from pastil.run import run_experiment

    row = job.row()
    cfg = resolve_config(job.task, job.learner, profile=job.profile, rounds=job.rounds,
                         assignments=[*job.assignments, *(f"learner.{k}={v!r}" for k, v in job.overrides.items())])
    try:
        rec = run_experiment(job.task, job.learner, cfg, job.seed)
    except UnstableSimulationError as exc:
        return row | {"round0_cost": np.nan, "final_cost": np.inf, "relative_final_cost": np.inf,
                      "failure": str(exc)}
    first, final = rec.rounds[0].nc.cost["total"], rec.final.cost["total"]
    return row | {"round0_cost": first, "final_cost": final, "relative_final_cost": final / first, "failure": ""}


def _score(job: Job) -> dict:
    return score_run(job)  # looked up at call time, so a test can replace score_run


def _check_seeds(seeds: Sequence[int]) -> None:
    if not seeds:
        raise ConfigError("no tuning seeds")
    low = [s for s in seeds if s < MIN_TUNING_SEED]
    if low:
        raise ConfigError(f"tuning seeds must be >= {MIN_TUNING_SEED} (reported runs use seeds from 0), got {low}")


def tune(learners: Iterable[str], tasks: Iterable[str], seeds: Iterable[int] = TUNING_SEEDS, *,
         profile: str = "default", assignments: Sequence[str] = (), rounds: int | None = None, workers: int = 1,
         out: Path | None = None,
         progress: Callable[[int, int, dict], None] | None = None) -> pd.DataFrame:
    """Run every candidate of every learner on every task and seed under ``profile``; return one row per run.

    ``assignments`` (``KEY=VALUE``) and ``rounds`` change every run alike, e.g. for a smoke test; they may not
    set a field a candidate sets. With ``out`` the table is written to ``<out>/tuning.csv`` and the selections
    (:func:`best`) to ``<out>/best.csv``.
    ``workers`` > 1 runs in that many processes, 0 one per core; 1 runs in this one.
    """
    learners, tasks, seeds = list(learners), list(tasks), list(seeds)
    unknown = [name for name in learners if name not in CANDIDATES]
    if unknown:
        raise ConfigError(f"no tuning candidates for {unknown}; expected some of: {', '.join(CANDIDATES)}")
    check_profile(profile)
    _check_seeds(seeds)
    check_rounds(rounds)
    workers = check_workers(workers)
    grid = candidates(profile)
    tuned = {f"learner.{k}" for name in learners for c in grid[name] for k in c}
    clash = [a for a in assignments if a.split("=", 1)[0].strip() in tuned]
    if clash:
        raise ConfigError(f"--set {', '.join(clash)}: a tuning candidate sets that field")
    jobs = [Job(name, i, c, t, s, profile, tuple(assignments), rounds)
            for name in learners for i, c in enumerate(grid[name]) for t in tasks for s in seeds]
    if out is None:
        return pd.DataFrame(_run_jobs(jobs, {}, workers, progress, lambda: None))
    out = Path(out)
    with folder_lock(out, "tuning"):
        done = _done_runs(out / RUNS_FILE)

        def save() -> None:
            try:
                write_file(out / RUNS_FILE, json.dumps(list(done.values())))
            except WriteError as exc:
                raise exc.keeping(f"{len(done) - 1} finished runs are kept in {out / RUNS_FILE}; free space and "
                                  "rerun to resume") from None

        table = pd.DataFrame(_run_jobs(jobs, done, workers, progress, save))
        write_file(out / "tuning.csv", table.to_csv(index=False))
        write_file(out / "best.csv", best(table).to_csv())
    return table


#: The finished runs of a tuning folder, one JSON object per run, rewritten after each: an interrupted tuning
#: (Ctrl-C, a full disk, a stopped machine) resumes from them, and a wider one (more seeds) reuses them.
RUNS_FILE = "tuning-runs.json"


def _key(job: Job) -> str:
    return json.dumps(job.row(), sort_keys=True)


def _done_runs(path: Path) -> dict[str, dict]:
    """Key (:func:`_key` of its job) -> ``{"job", "row"}``, of every run recorded at ``path`` (none if it does not
    exist)."""
    try:
        entries = json.loads(path.read_text())
        return {json.dumps(e["job"], sort_keys=True): {"job": e["job"], "row": e["row"]} for e in entries}
    except FileNotFoundError:
        return {}
    except (OSError, ValueError, TypeError, KeyError) as exc:  # unreadable, not JSON, or JSON of another shape
        raise ConfigError(f"{path} is not a tuning's record of runs ({exc!r}); move it away to start afresh") from None


def _run_jobs(jobs: list[Job], done: dict[str, dict], workers: int,
              progress: Callable[[int, int, dict], None] | None, save: Callable[[], None]) -> list[dict]:
    """Every job's row, in the order of ``jobs``: a recorded one from ``done``, the others run (``workers``
    processes, or this one), each added to ``done`` and ``save`` called as it finishes. A row is the same whether
    run now or read back, so a resumed table is the table of an uninterrupted tuning."""
    todo = [job for job in jobs if _key(job) not in done]
    finished = len(jobs) - len(todo)

    def record(job: Job, row: dict) -> None:
        nonlocal finished
        done[_key(job)] = {"job": job.row(), "row": row}
        save()
        finished += 1
        if progress:
            progress(finished, len(jobs), row)

    if workers > 1 and todo:
        pool = concurrent.futures.ProcessPoolExecutor(max_workers=workers)
        try:
            futures = {pool.submit(score_run, job): job for job in todo}
            for future in concurrent.futures.as_completed(futures):
                record(futures[future], future.result())
        finally:  # on Ctrl-C or a failed write, the runs not started are dropped, not waited for
            pool.shutdown(cancel_futures=True)
    else:
        for job in todo:
            record(job, _score(job))
    return [done[_key(job)]["row"] for job in jobs]


def scores(table: pd.DataFrame) -> pd.DataFrame:
    """Per (learner, candidate): the mean over tasks of the mean over seeds of the relative final cost
    (``score``), and that mean per task (``relative.<task>``); a failed run makes its candidate's score inf."""
    per_task = (table.groupby(["learner", "candidate", "task"]).relative_final_cost.mean()
                .unstack("task"))
    out = per_task.mean(axis=1, skipna=False).rename("score").to_frame()
    return out.join(per_task.add_prefix("relative."))


def _profile(table: pd.DataFrame) -> str:
    if "profile" not in table:
        return "default"
    profiles = table.profile.unique()
    if len(profiles) != 1:
        raise ConfigError(f"a tuning table is of one profile, this one has {sorted(profiles)}")
    return str(profiles[0])


def best(table: pd.DataFrame) -> pd.DataFrame:
    """The chosen candidates, indexed by (learner, selection).

    ``selection`` is ``shared`` for PASTIL and HA-PASTIL's common candidate (the lowest mean of their scores:
    the default of both; ``score`` is that mean, ``learner_score`` the learner's own), ``separate`` for each of
    them alone (the lowest of its own score; reported, not used by default), ``own`` for a baseline's best. The
    column ``default`` says which row a learner's defaults come from.
    """
    per = scores(table)
    settings = (table.drop_duplicates(["learner", "candidate"]).set_index(["learner", "candidate"])
                [[c for c in table.columns if c.startswith("learner.")]])
    profile = _profile(table)

    def pick(learner: str, selection: str, candidate, score: float) -> dict:
        own = per.loc[(learner, candidate)]
        return ({"learner": learner, "selection": selection, "default": selection != "separate",
                 "profile": profile, "candidate": int(candidate), "score": score,
                 "learner_score": own["score"]}
                | settings.loc[(learner, candidate)].dropna().to_dict()
                | {k: v for k, v in own.items() if k.startswith("relative.")})

    rows = []
    learners = list(dict.fromkeys(table.learner))
    shared = [name for name in learners if name in SHARED]
    if shared:
        # candidate i is the same setting for every shared learner, so their scores are averaged per candidate
        both = per.loc[shared].score.unstack("learner")[shared].mean(axis=1, skipna=False)
        winner = both.idxmin()
        rows += [pick(name, "shared", winner, both[winner]) for name in shared]
    for name in learners:
        own = per.loc[name].score
        rows.append(pick(name, "separate" if name in SHARED else "own", own.idxmin(), own.min()))
    return pd.DataFrame(rows).set_index(["learner", "selection"])
