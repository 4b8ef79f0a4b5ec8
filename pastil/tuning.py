"""One tuning procedure for every learner (issue 3, section 4: the thesis gives no alpha, beta or None threshold).

Each learner gets the same effort: six candidate settings of its own learning rates, each run on every task with
the same tuning seeds (disjoint from the seeds the experiments report), scored by the mean over tasks of the
final cost relative to the round-0 cost (the demonstration's), so that tasks with different cost scales weigh the
same. The best candidate becomes the learner's default; the None threshold (5 mm, above run-to-run noise and below
the oracles' centimetre corrections) is not tuned, since it is a property of the teacher, not of a learner.
"""

from __future__ import annotations

import concurrent.futures
from pathlib import Path

import numpy as np
import pandas as pd

from pastil.errors import UnstableSimulationError

#: Learner -> six candidate overrides of its configuration.
CANDIDATES: dict[str, list[dict[str, float]]] = {
    "pastil": [{"alpha_n_per_m2": a, "beta": b} for a in (1000.0, 4000.0) for b in (0.5, 1.0, 2.0)],
    "ha-pastil": [{"alpha_n_per_m2": a, "beta": b} for a in (1000.0, 4000.0) for b in (0.5, 1.0, 2.0)],
    "position-only": [{"beta": b} for b in (0.25, 0.5, 1.0, 1.5, 2.0, 3.0)],
    "mean-var": [{"stiffness_variance_n_m": v} for v in (0.001, 0.003, 0.01, 0.03, 0.1, 0.3)],
}

#: Seeds used for tuning only; reported experiments use seeds from 0.
TUNING_SEEDS = (1000,)


def _score_one(job: tuple[str, int, dict[str, float], str, int]) -> dict:
    from pastil.run import resolve_config, run_experiment

    learner, candidate, overrides, task, seed = job
    row = {"learner": learner, "candidate": candidate, "task": task, "seed": seed,
           **{f"learner.{k}": v for k, v in overrides.items()}}
    cfg = resolve_config(task, learner, assignments=[f"learner.{k}={v!r}" for k, v in overrides.items()])
    try:
        rec = run_experiment(task, learner, cfg, seed)
    except UnstableSimulationError as exc:
        return row | {"relative_final_cost": np.inf, "final_cost": np.inf, "failure": str(exc)}
    first, final = rec.rounds[0].cost["total"], rec.final.cost["total"]
    return row | {"relative_final_cost": final / first, "final_cost": final, "failure": ""}


def tune(learners, tasks, seeds=TUNING_SEEDS, *, workers: int = 1, out: Path | None = None,
         progress=None) -> pd.DataFrame:
    """Run every candidate of every learner on every task and seed; return one row per run.

    With ``out`` the table is written to ``<out>/tuning.csv`` and the best candidate per learner to
    ``<out>/best.csv``.
    """
    unknown = [name for name in learners if name not in CANDIDATES]
    if unknown:
        raise ValueError(f"no tuning candidates for {unknown}; expected some of: {', '.join(CANDIDATES)}")
    jobs = [(l, i, c, t, s) for l in learners for i, c in enumerate(CANDIDATES[l]) for t in tasks for s in seeds]
    rows = []
    with concurrent.futures.ProcessPoolExecutor(max_workers=max(1, workers)) as pool:
        for n, row in enumerate(pool.map(_score_one, jobs), 1):
            rows.append(row)
            if progress:
                progress(n, len(jobs), row)
    table = pd.DataFrame(rows)
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        table.to_csv(out / "tuning.csv", index=False)
        best(table).to_csv(out / "best.csv")
    return table


def best(table: pd.DataFrame) -> pd.DataFrame:
    """Per learner, the candidate with the lowest mean relative final cost over tasks and seeds."""
    scores = table.groupby(["learner", "candidate"]).relative_final_cost.mean().rename("score").reset_index()
    winners = scores.loc[scores.groupby("learner").score.idxmin()]
    settings = table.drop_duplicates(["learner", "candidate"]).set_index(["learner", "candidate"])
    cols = [c for c in table.columns if c.startswith("learner.")]
    return winners.join(settings[cols], on=["learner", "candidate"]).set_index("learner")
