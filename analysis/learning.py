"""Figures of the learning runs (chapter 5, Appendix H), drawn from run files only.

- learned reference and final execution, and the learned stiffness, with the recorded events (Figs. 5.1-5.2,
  5.5-5.6, 5.9-5.10, 5.15-5.16, 5.19, H.8), mean ± one standard deviation over seeds;
- cost breakdowns per round for one learner (Figs. 5.3, 5.7, 5.11-5.12, 5.17, 5.20; H.1-H.6, H.9-H.14; H.15
  of mean-var's corrected executions on the Reuse final task, the scores of the oracle's actual corrections),
  each component weighted as in eqs. 4.1/4.3 so the stack sums to the total;
- comparisons per round, mean ± one standard deviation over seeds, of learners (Figs. 5.4, 5.8, 5.13-5.14, H.7
  without the stiffness part) or of variants (Figs. 5.18, 5.21);
- the learned trajectory executed with constant low, learned and constant high stiffness (Fig. 5.22).

A figure whose runs are missing is skipped, with a message naming what it needs.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from analysis import style
from pastil.dataset import costs_table, read_evaluations, read_final, read_run, read_task, read_time, run_identity
from pastil.policy import PolicyConfig
from pastil.tasks.base import named_weights

LEARNER_ORDER = ("ha-pastil", "pastil", "position-only", "mean-var")


@dataclass(frozen=True)
class Breakdown:
    name: str
    task: str
    prefix: str  # of the cost components: "initial_" for the Reuse initial task's (c_s is shared by both tasks)
    learner: str
    variant: str = "default"
    corrected: bool = False  # score the rounds' ξ_corr executions (the oracle's actual corrections) instead of ξ_nc


@dataclass(frozen=True)
class Comparison:
    """Total cost per round of several series: learners (one variant) or variants (one learner)."""

    name: str
    task: str
    prefix: str = ""
    variants: tuple[str, ...] = ("default",)
    learner: str | None = None  # None: every learner present
    without_stiffness: bool = False


@dataclass(frozen=True)
class PolicyFigure:
    trajectory: str
    stiffness: str | None
    task: str
    dof: int
    learner: str = "ha-pastil"
    variant: str = "default"


BREAKDOWNS = [
    Breakdown("fig_5_3", "push", "", "ha-pastil"), Breakdown("fig_H_1", "push", "", "pastil"),
    Breakdown("fig_H_2", "push", "", "mean-var"), Breakdown("fig_H_3", "push", "", "position-only"),
    Breakdown("fig_5_7", "lift", "", "ha-pastil"), Breakdown("fig_H_4", "lift", "", "pastil"),
    Breakdown("fig_H_5", "lift", "", "mean-var"), Breakdown("fig_H_6", "lift", "", "position-only"),
    Breakdown("fig_5_11", "reuse", "initial_", "ha-pastil"), Breakdown("fig_5_12", "reuse", "", "ha-pastil"),
    Breakdown("fig_H_9", "reuse", "initial_", "pastil"), Breakdown("fig_H_10", "reuse", "initial_", "mean-var"),
    Breakdown("fig_H_11", "reuse", "initial_", "position-only"), Breakdown("fig_H_12", "reuse", "", "pastil"),
    Breakdown("fig_H_13", "reuse", "", "mean-var"), Breakdown("fig_H_14", "reuse", "", "position-only"),
    Breakdown("fig_5_17", "reuse", "", "ha-pastil", "high-initial-stiffness"),
    Breakdown("fig_5_20", "reuse", "", "ha-pastil", "no-stiffness-learning"),
    Breakdown("fig_H_15", "reuse", "", "mean-var", corrected=True),
]
COMPARISONS = [
    Comparison("fig_5_4", "push"), Comparison("fig_5_8", "lift"),
    Comparison("fig_5_13", "reuse", "initial_"), Comparison("fig_5_14", "reuse"),
    Comparison("fig_H_7", "lift", without_stiffness=True),
    Comparison("fig_5_18", "reuse", variants=("default", "high-initial-stiffness"), learner="ha-pastil"),
    Comparison("fig_5_21", "reuse", variants=("default", "no-stiffness-learning"), learner="ha-pastil"),
]
POLICIES = [
    PolicyFigure("fig_5_1", "fig_5_2", "push", 1), PolicyFigure("fig_5_5", "fig_5_6", "lift", 2),
    PolicyFigure("fig_5_9", "fig_5_10", "reuse", 1),
    PolicyFigure("fig_5_15", "fig_5_16", "reuse", 1, variant="high-initial-stiffness"),
    PolicyFigure("fig_5_19", None, "reuse", 1, variant="no-stiffness-learning"),
    PolicyFigure("fig_H_8", None, "lift", 2, learner="position-only"),
]


def cost_weights(path: Path) -> dict[str, float]:
    """The weight of each cost component of the run's task (eqs. 4.1/4.3), by name in the task's order, from the
    configuration stored in ``path``."""
    return named_weights(read_task(path))


def _rounds_only(df: pd.DataFrame) -> pd.DataFrame:
    return df[~df.label.str.startswith("evaluations")]


def _corrected_costs(paths: list[Path]) -> pd.DataFrame:
    """Cost of each round's ξ_corr execution, scored by the task's own cost function on the stored arrays."""
    rows = []
    for path in paths:
        run, task = read_run(path), read_task(path)
        k_max = run.config.get("policy", {}).get("stiffness_max_n_per_m", PolicyConfig.stiffness_max_n_per_m)
        for rnd in run.rounds:
            corr = rnd.corr
            cost = task.cost(run.t_s, corr.pose, corr.stiffness, corr.bodies, stiffness_max_n_per_m=k_max)
            rows += [dict(file=str(path), task=run.task, learner=run.learner, variant=run.variant, seed=run.seed,
                          round=rnd.index, component=k, value=v) for k, v in cost.items()]
    return pd.DataFrame(rows)


def _seeds(n: int) -> str:
    return f"{n} seed{'s' if n != 1 else ''}"


def _axes(title: str):
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.set_title(title)
    return fig, ax


def _finish(fig, ax, out_dir: Path, name: str, xlabel: str, ylabel: str) -> list[Path]:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return style.save(fig, out_dir, name)


def cost_breakdowns(paths: list[Path], out_dir: Path) -> list[Path]:
    """Stacked weighted cost components per round, mean over seeds, one figure per (task, learner, cost)."""
    style.setup()
    df = _rounds_only(costs_table(paths))
    written = []
    for spec in BREAKDOWNS:
        if spec.corrected:
            runs = _corrected_costs([p for p in paths if run_identity(p) == (spec.task, spec.learner, spec.variant)])
        else:
            runs = df[(df.task == spec.task) & (df.learner == spec.learner) & (df.variant == spec.variant)]
        if runs.empty:
            print(f"skip {spec.name}: needs {spec.variant} {spec.task} runs of {spec.learner}")
            continue
        weights = cost_weights(Path(runs.file.iloc[0]))
        which = f" ({'initial' if spec.prefix else 'final'} task)" if spec.task == "reuse" else ""
        variant = "" if spec.variant == "default" else f" [{spec.variant}]"
        what = ", corrected executions" if spec.corrected else ""
        fig, ax = _axes(f"{spec.task}{which}: {spec.learner}{variant}{what}, mean over {_seeds(runs.seed.nunique())}")
        bottom = None
        for comp, w in weights.items():
            key = comp if comp == "c_s" else spec.prefix + comp
            mean = runs[runs.component == key].groupby("round").value.mean() * w / sum(weights.values())
            ax.bar(mean.index, mean.values, bottom=None if bottom is None else bottom.values, label=comp)
            bottom = mean if bottom is None else bottom + mean
        penalty = runs[runs.component == spec.prefix + "penalty"].groupby("round").value.mean()
        if not penalty.empty and penalty.any():
            ax.bar(penalty.index, penalty.values, bottom=bottom.values, label="penalty", color="0.3")
        xlabel = "round" if spec.corrected else "round (last: final evaluation)"
        written += _finish(fig, ax, out_dir, spec.name, xlabel, "cost")
    return written


def comparisons(paths: list[Path], out_dir: Path) -> list[Path]:
    """Total cost per round of learners or variants, mean ± one standard deviation over seeds."""
    style.setup()
    df = _rounds_only(costs_table(paths))
    written = []
    for spec in COMPARISONS:
        runs = df[(df.task == spec.task) & df.variant.isin(spec.variants)]
        if spec.learner is not None:
            runs = runs[runs.learner == spec.learner]
        if runs.empty or (len(spec.variants) > 1 and runs.variant.nunique() < 2):
            print(f"skip {spec.name}: needs {'/'.join(spec.variants)} {spec.task} runs"
                  + (f" of {spec.learner}" if spec.learner else ""))
            continue
        total = runs[runs.component == spec.prefix + "total"].set_index(["file", "label"]).value
        if spec.without_stiffness:
            weights = cost_weights(Path(runs.file.iloc[0]))
            w_sum, w_s = sum(weights.values()), weights["c_s"]
            s = runs[runs.component == "c_s"].set_index(["file", "label"]).value
            total = (total * w_sum - w_s * s) / (w_sum - w_s)
        table = runs.drop_duplicates(["file", "label"]).set_index(["file", "label"])[["learner", "variant", "round"]]
        table = table.assign(value=total).reset_index()
        series = "variant" if len(spec.variants) > 1 else "learner"
        order = spec.variants if series == "variant" else [lr for lr in LEARNER_ORDER if lr in set(table.learner)]
        what = " without the stiffness cost" if spec.without_stiffness else ""
        task_part = f"{spec.task} {'initial' if spec.prefix else 'final'} task" if spec.task == "reuse" else spec.task
        fig, ax = _axes(f"{task_part}{what}")
        for key in order:
            stats = table[table[series] == key].groupby("round").value.agg(["mean", "std"]).fillna(0.0)
            ax.errorbar(stats.index, stats["mean"], yerr=stats["std"], capsize=2, label=key)
        written += _finish(fig, ax, out_dir, spec.name, "round (last: final evaluation)",
                           "cost (mean ± sd over seeds)")
    return written


def _event_lines(ax, events: list[list[tuple[str, float]]]) -> None:
    # as in the thesis: when contact is first made, when the mass changes, when contact is finally lost; each the
    # mean over seeds of its time in the final execution
    for ev, pick, colour, label in (("contact_start", 0, "green", "first contact"),
                                    ("mass_change", 0, "red", "mass change"),
                                    ("contact_end", -1, "red", "contact lost")):
        times = [[tt for n, tt in run if n == ev][pick] for run in events if any(n == ev for n, _ in run)]
        if times:
            ax.axvline(np.mean(times), color=colour, lw=0.8, ls="--" if pick == 0 else ":",
                       label=f"{label} (mean over seeds)")


def _band(ax, t, arrays, label):
    a = np.asarray(arrays)
    ax.plot(t, a.mean(0), label=label)
    ax.fill_between(t, a.mean(0) - a.std(0), a.mean(0) + a.std(0), alpha=0.25)


def learned_policies(paths: list[Path], out_dir: Path) -> list[Path]:
    """Learned reference vs final execution, and learned stiffness, of one DOF, with the events."""
    style.setup()
    written = []
    for spec in POLICIES:
        files = [p for p in paths if run_identity(p) == (spec.task, spec.learner, spec.variant)]
        if not files:
            print(f"skip {spec.trajectory}: needs {spec.variant} {spec.task} runs of {spec.learner}")
            continue
        refs, execs, stiff, events = [], [], [], []
        for path in files:
            t, final = read_time(path), read_final(path)
            refs.append(final.reference[:, spec.dof])  # the learned reference, as executed
            execs.append(final.pose[:, spec.dof])
            stiff.append(final.stiffness[:, spec.dof])
            events.append(list(final.events))
        axis = style.DOF_NAMES[spec.dof]
        variant = "" if spec.variant == "default" else f" [{spec.variant}]"
        title = f"{spec.task}: {spec.learner}{variant}, mean ± sd over {_seeds(len(files))}"
        figures = [(spec.trajectory, [("learned reference", refs), ("final execution", execs)], f"{axis} [m]")]
        if spec.stiffness:
            figures.append((spec.stiffness, [("learned stiffness", stiff)], f"K_{axis} [N/m]"))
        for name, series, ylabel in figures:
            fig, ax = _axes(title)
            for label, arrays in series:
                _band(ax, t, arrays, label)
            _event_lines(ax, events)
            written += _finish(fig, ax, out_dir, name, "t [s]", ylabel)
    return written


def constant_stiffness_executions(paths: list[Path], out_dir: Path) -> list[Path]:
    """Fig. 5.22: the learned Reuse trajectory executed with constant 50 N/m, the learned profile and 1500 N/m."""
    style.setup()
    files = [p for p in paths if run_identity(p) == ("reuse", "ha-pastil", "constant-stiffness-eval")]
    if not files:
        print("skip fig_5_22: needs constant-stiffness-eval reuse runs of ha-pastil")
        return []
    series: dict[str, list[np.ndarray]] = {}
    for path in files:
        t, evaluations = read_time(path), read_evaluations(path)
        for label, execution in (("constant 50 N/m", evaluations.get("constant_50")), ("learned", read_final(path)),
                                 ("constant 1500 N/m", evaluations.get("constant_1500"))):
            if execution is not None:
                series.setdefault(label, []).append(execution.pose[:, 1])
    fig, ax = _axes(f"reuse: learned trajectory at three stiffnesses, mean ± sd over {_seeds(len(files))}")
    for label, arrays in series.items():
        _band(ax, t, arrays, label)
    return _finish(fig, ax, out_dir, "fig_5_22", "t [s]", "executed y [m]")


def all_figures(paths: list[Path], out_dir: Path) -> list[Path]:
    """Every learning figure these run files support."""
    paths = [Path(p) for p in paths]
    return (learned_policies(paths, out_dir) + cost_breakdowns(paths, out_dir) + comparisons(paths, out_dir)
            + constant_stiffness_executions(paths, out_dir))
