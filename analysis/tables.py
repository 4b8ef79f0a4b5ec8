"""Tables 5.1-5.4 from run files alone, as CSV and Markdown: final cost per learner against HA-PASTIL (5.1-5.3)
and the cost breakdown of one learned trajectory at low, learned and high stiffness (5.4).

Columns: final cost (mean over seeds), its standard deviation (ddof = 1), percentage of HA-PASTIL's mean, the
p-value of Welch's t-test against HA-PASTIL (unequal variances: the learners' spreads differ by an order of
magnitude) and Cohen's d with the pooled standard deviation as effect size. "Final" is the evaluation after the
last update (the ``final`` group of each run file).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from pastil._util.writing import write_file
from pastil.dataset import check_one_configuration, costs_table

REFERENCE = "ha-pastil"
#: (task, cost component) -> table name: Table 5.3 is the Reuse task's final objective.
TABLES = {("push", "total"): "table_5_1", ("lift", "total"): "table_5_2", ("reuse", "total"): "table_5_3"}


def final_costs(paths) -> pd.DataFrame:
    """One row per default run: task, learner, seed and the final evaluation's cost components."""
    df = costs_table(paths)
    df = df[(df.label == "final") & (df.variant == "default")]
    return df.pivot_table(index=["task", "learner", "seed"], columns="component", values="value").reset_index()


def comparison(final: pd.DataFrame, task: str, component: str = "total") -> pd.DataFrame:
    """Table 5.1-5.3 for one task: a row per learner, HA-PASTIL first."""
    rows = final[final.task == task]
    ref = rows[rows.learner == REFERENCE][component].to_numpy()
    out = []
    for learner, g in rows.groupby("learner", sort=False):
        x = g[component].to_numpy()
        row = {"learner": learner, "n_seeds": len(x), "final_cost": x.mean(),
               "std": x.std(ddof=1) if len(x) > 1 else np.nan}
        if ref.size:
            row["percent_of_ha_pastil"] = 100.0 * x.mean() / ref.mean()
            if learner != REFERENCE and len(x) > 1 and len(ref) > 1:
                pooled = np.sqrt(((len(x) - 1) * x.var(ddof=1) + (len(ref) - 1) * ref.var(ddof=1))
                                 / (len(x) + len(ref) - 2))
                # without spread in either group (a deterministic task) the test and the effect size are undefined
                spread = x.std() > 0 or ref.std() > 0
                row["p_welch"] = float(stats.ttest_ind(x, ref, equal_var=False).pvalue) if spread else np.nan
                row["cohens_d"] = (x.mean() - ref.mean()) / pooled if pooled > 0 else np.nan
        out.append(row)
    table = pd.DataFrame(out)
    order = {name: i for i, name in enumerate((REFERENCE, "pastil", "mean-var", "position-only"))}
    return table.sort_values("learner", key=lambda s: s.map(order).fillna(len(order))).reset_index(drop=True)


#: Table 5.4's columns: the learned Reuse trajectory executed with constant low, the learned and constant high
#: stiffness (the ``constant-stiffness-eval`` variant's evaluations).
STIFFNESS_COLUMNS = {"low (50 N/m)": "evaluations/constant_50", "learned": "final",
                     "high (1500 N/m)": "evaluations/constant_1500"}
STIFFNESS_ROWS = ("total", "c_y", "c_t", "penalty", "c_s")


def stiffness_comparison(paths, task: str = "reuse", learner: str = REFERENCE) -> pd.DataFrame:
    """Table 5.4: mean and standard deviation over seeds of each cost component, per stiffness column."""
    df = costs_table(paths)
    df = df[(df.task == task) & (df.learner == learner) & (df.variant == "constant-stiffness-eval")]
    rows = []
    for component in STIFFNESS_ROWS:
        row = {"component": component}
        for column, label in STIFFNESS_COLUMNS.items():
            x = df[(df.label == label) & (df.component == component)].value.to_numpy()
            row[f"{column} mean"] = x.mean() if x.size else np.nan
            row[f"{column} sd"] = x.std(ddof=1) if x.size > 1 else np.nan
        row["n_seeds"] = int(df[(df.label == "final") & (df.component == component)].seed.nunique())
        rows.append(row)
    return pd.DataFrame(rows)


def learning_curves(paths) -> pd.DataFrame:
    """The learning curve summarised beside its end, per task and learner (default runs; non-monotone learning shows).

    Per seed, the cost of every evaluated execution in order (ξ_nc of rounds 0..R-1, then the final one after the
    last update): its first, its best (lowest) and at which update, its mean over the curve, its last, and how far
    the last lies above the best ("turn"). The table gives the mean over seeds of each, and ``mean_curve_best_round``,
    the update count at which the seed-mean curve is lowest.
    """
    df = costs_table(paths)
    df = df[(df.variant == "default") & (df.component == "total") & ~df.label.str.startswith("evaluations")]
    rows = []
    for (task, learner), g in df.groupby(["task", "learner"], sort=True):
        curves = g.pivot_table(index="seed", columns="round", values="value")
        best_round = curves.to_numpy().argmin(axis=1)
        mean_curve = curves.mean(axis=0)
        rows.append({
            "task": task, "learner": learner, "n_seeds": len(curves),
            "first_cost": curves.iloc[:, 0].mean(), "best_cost": curves.min(axis=1).mean(),
            "best_round": float(np.mean(curves.columns.to_numpy()[best_round])),
            "mean_curve_best_round": int(mean_curve.idxmin()),
            "mean_over_curve": curves.mean(axis=1).mean(), "final_cost": curves.iloc[:, -1].mean(),
            "turn": (curves.iloc[:, -1] - curves.min(axis=1)).mean(),
        })
    return pd.DataFrame(rows)


def markdown(table: pd.DataFrame) -> str:
    """A pipe table with four significant digits, "–" where a value is undefined (HA-PASTIL against itself, a
    group without spread); pandas' own needs the optional tabulate package."""
    def cell(v):
        if isinstance(v, (float, np.floating)):
            return "–" if np.isnan(v) else f"{v:.4g}"
        return str(v)

    lines = ["| " + " | ".join(table.columns) + " |", "|" + " --- |" * len(table.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in table.itertuples(index=False)]
    return "\n".join(lines) + "\n"


def _write(table: pd.DataFrame, out_dir: Path, name: str) -> list[Path]:
    # the CSV keeps every digit (17 significant round-trip a float64) for further analysis; the Markdown is for reading
    write_file(out_dir / f"{name}.csv", table.to_csv(index=False, float_format="%.17g"))
    write_file(out_dir / f"{name}.md", markdown(table))
    return [out_dir / f"{name}.csv", out_dir / f"{name}.md"]


def write_tables(paths, out_dir: Path) -> list[Path]:
    """Write every table the runs support as ``<name>.csv`` and ``<name>.md``; return the paths.

    Raises
    ------
    pastil.errors.DataFileError
        The files mix configurations or repeat a seed (:func:`pastil.dataset.check_one_configuration`).
    """
    paths = list(paths)
    check_one_configuration(paths)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    final = final_costs(paths)
    written = []
    for (task, component), name in TABLES.items():
        if not (final.task == task).any():
            print(f"skip {name}: needs default {task} runs")
            continue
        written += _write(comparison(final, task, component), out_dir, name)
    written += _write(learning_curves(paths), out_dir, "learning_curves")
    table = stiffness_comparison(paths)
    if table.n_seeds.max() == 0:
        print("skip table_5_4: needs constant-stiffness-eval reuse runs of ha-pastil")
        return written
    return written + _write(table, out_dir, "table_5_4")
