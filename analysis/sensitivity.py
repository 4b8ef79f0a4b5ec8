"""The tuning's sensitivity figure: does the ranking of PASTIL against HA-PASTIL depend on the rates?

Drawn from ``tuning.csv`` alone (written by :func:`pastil.experiments.tuning.tune`; ``pastil tune`` then calls
:func:`sensitivity` beside it). One row of heatmaps per rule learner and a last row of their difference; one
column per task (mean final cost over the tuning seeds, one colour scale per task shared by both learners) and a
last column of the score the selection uses (mean over tasks of final / round-0 cost). Solid box: the shared
candidate; dashed: the learner's separate best. A cell any of whose runs failed is marked "fail".
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.patches import Rectangle

from analysis import style
from analysis.style import plt, sns
from pastil.experiments.tuning import SHARED, best

ALPHA, BETA = "learner.alpha_n_per_m2", "learner.beta"
#: Heading of the learners in the figure.
LABELS = {"pastil": "PASTIL", "ha-pastil": "HA-PASTIL"}
SCORE = "score (mean rel.)"


def _grids(table: pd.DataFrame, learners: list[str], tasks: list[str]) -> dict[tuple[str, str], pd.DataFrame]:
    """(learner, column) -> α × β grid of the mean over seeds (inf where a run failed)."""
    grids = {}
    for name in learners:
        runs = table[table.learner == name]
        for task in tasks:
            grids[name, task] = runs[runs.task == task].pivot_table(index=ALPHA, columns=BETA, values="final_cost",
                                                                    aggfunc="mean")
        per_task = runs.pivot_table(index=[ALPHA, BETA], columns="task", values="relative_final_cost", aggfunc="mean")
        grids[name, SCORE] = per_task.mean(axis=1, skipna=False).unstack(BETA)
    return grids


def _panel(ax, grid: pd.DataFrame, *, vmin, vmax, cmap, center=None, boxes=(), cbar_label=""):
    shown = grid.replace([np.inf, -np.inf], np.nan)
    sns.heatmap(shown, ax=ax, vmin=vmin, vmax=vmax, cmap=cmap, center=center, annot=True, fmt=".3g",
                annot_kws={"fontsize": 6}, cbar_kws={"label": cbar_label}, linewidths=0.5, linecolor="white")
    for i, j in zip(*np.nonzero(~np.isfinite(grid.to_numpy(dtype=float)))):
        ax.text(j + 0.5, i + 0.5, "fail", ha="center", va="center", fontsize=6, color="0.2")
    for (alpha, beta), dashed in boxes:
        i, j = list(grid.index).index(alpha), list(grid.columns).index(beta)
        ax.add_patch(Rectangle((j, i), 1, 1, fill=False, edgecolor="black", linewidth=1.5,
                               linestyle="--" if dashed else "-"))
    ax.grid(False)
    ax.set_facecolor("0.9")  # a failed or missing cell
    ax.set_yticklabels([f"{a:g}" for a in grid.index], rotation=0)
    ax.set_xticklabels([f"{b:g}" for b in grid.columns])
    ax.set_ylabel("α [N/m per m]")
    ax.set_xlabel("β")


def _limits(grids) -> tuple[float, float] | tuple[None, None]:
    values = np.concatenate([g.to_numpy(dtype=float).ravel() for g in grids])
    values = values[np.isfinite(values)]
    return (float(values.min()), float(values.max())) if values.size else (None, None)


def sensitivity(csv_path: Path, out_dir: Path, name: str = "tuning_sensitivity") -> list[Path]:
    """Draw the sensitivity of PASTIL's and HA-PASTIL's final cost to α × β from a tuning table; return the
    PNG and PDF written to ``out_dir`` (nothing, with a message, when the table has neither learner)."""
    table = pd.read_csv(csv_path)
    learners = [n for n in SHARED if n in set(table.learner)]
    if not learners:
        print(f"skip {name}: {csv_path} has no runs of {' or '.join(SHARED)}")
        return []
    style.setup()
    table = table[table.learner.isin(learners)]
    tasks = list(dict.fromkeys(table.task))
    columns = tasks + [SCORE]
    grids = _grids(table, learners, tasks)
    chosen = best(table)
    boxes = {n: [((chosen.loc[(n, "shared"), ALPHA], chosen.loc[(n, "shared"), BETA]), False)]
             + [((chosen.loc[(n, "separate"), ALPHA], chosen.loc[(n, "separate"), BETA]), True)]
             for n in learners}
    diff = len(learners) == 2
    rows = learners + (["difference"] if diff else [])
    fig, axes = plt.subplots(len(rows), len(columns), figsize=(2.9 * len(columns), 2.4 * len(rows)), squeeze=False)
    for c, col in enumerate(columns):
        vmin, vmax = _limits([grids[n, col] for n in learners])
        for r, learner in enumerate(learners):
            ax = axes[r, c]
            _panel(ax, grids[learner, col], vmin=vmin, vmax=vmax, cmap="viridis", boxes=boxes[learner],
                   cbar_label="final / round-0 cost" if col == SCORE else "final cost")
            ax.set_title(f"{LABELS[learner]}: {col}", fontsize=8)
        if diff:
            delta = grids[learners[1], col] - grids[learners[0], col]
            finite = delta.to_numpy(dtype=float)
            finite = finite[np.isfinite(finite)]
            span = float(np.abs(finite).max()) if finite.size and np.abs(finite).max() > 0 else 1.0
            _panel(axes[-1, c], delta, vmin=-span, vmax=span, cmap="RdBu_r", center=0.0,
                   boxes=boxes[learners[0]][:1], cbar_label=f"< 0: {LABELS[learners[1]]} better")
            axes[-1, c].set_title(f"{LABELS[learners[1]]} − {LABELS[learners[0]]}: {col}", fontsize=8)
    profile = table.profile.iloc[0] if "profile" in table else "default"
    seeds = sorted(table.seed.unique())
    fig.suptitle(f"Tuning sensitivity, profile {profile}: mean over seeds {', '.join(map(str, seeds))}; "
                 f"solid box: shared candidate, dashed: the learner's separate best", fontsize=9)
    fig.tight_layout()
    return style.save(fig, out_dir, name)
