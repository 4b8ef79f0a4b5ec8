"""Figures of the learning runs (chapter 5, Appendix H), drawn from run files only.

- learned reference and final execution, and the learned stiffness, with the recorded events (Figs. 5.1-5.2,
  5.5-5.6, 5.9-5.10), mean ± one standard deviation over seeds;
- cost breakdowns per round for one learner (Figs. 5.3, 5.7, 5.11-5.12 for HA-PASTIL; H.1-H.6, H.9-H.14 for the
  others), each component weighted as in eqs. 4.1/4.3 so the stack sums to the total;
- learner comparisons per round (Figs. 5.4, 5.8, 5.13-5.14), mean ± one standard deviation over seeds.

A figure whose runs are missing is skipped, with a message naming what it needs.
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from analysis import style
from pastil.dataset import costs_table, open_run

LEARNER_ORDER = ("ha-pastil", "pastil", "position-only", "mean-var")

#: (task, cost prefix) -> component names, in the order of their weights.
COMPONENTS = {
    ("push", ""): ("c_y", "c_t", "c_s"),
    ("lift", ""): ("c_mse", "c_maxz", "c_s"),
    ("reuse", ""): ("c_y", "c_t", "c_s"),
    ("reuse", "initial_"): ("c_y", "c_t", "c_s"),
}

#: Figure numbers: breakdowns by (task, prefix, learner), comparisons by (task, prefix).
BREAKDOWN_FIGS = {
    ("push", "", "ha-pastil"): "fig_5_3", ("push", "", "pastil"): "fig_H_1",
    ("push", "", "mean-var"): "fig_H_2", ("push", "", "position-only"): "fig_H_3",
    ("lift", "", "ha-pastil"): "fig_5_7", ("lift", "", "pastil"): "fig_H_4",
    ("lift", "", "mean-var"): "fig_H_5", ("lift", "", "position-only"): "fig_H_6",
    ("reuse", "initial_", "ha-pastil"): "fig_5_11", ("reuse", "", "ha-pastil"): "fig_5_12",
    ("reuse", "initial_", "pastil"): "fig_H_9", ("reuse", "initial_", "mean-var"): "fig_H_10",
    ("reuse", "initial_", "position-only"): "fig_H_11", ("reuse", "", "pastil"): "fig_H_12",
    ("reuse", "", "mean-var"): "fig_H_13", ("reuse", "", "position-only"): "fig_H_14",
}
COMPARISON_FIGS = {("push", ""): "fig_5_4", ("lift", ""): "fig_5_8", ("reuse", "initial_"): "fig_5_13",
                   ("reuse", ""): "fig_5_14"}
#: (task) -> (trajectory figure, stiffness figure, DOF index plotted).
POLICY_FIGS = {"push": ("fig_5_1", "fig_5_2", 1), "lift": ("fig_5_5", "fig_5_6", 2), "reuse": ("fig_5_9", "fig_5_10", 1)}


def _weights(path: Path, task: str) -> np.ndarray:
    with open_run(path) as f:
        config = json.loads(f.attrs["config"])
    return np.asarray(config["task"].get("cost_weights", (1.0, 1.0, 1.0)), float)


def _default_runs(df: pd.DataFrame) -> pd.DataFrame:
    return df[(df.variant == "default") & (df.label != "evaluations") & ~df.label.str.startswith("evaluations")]


def cost_breakdowns(paths: list[Path], out_dir: Path) -> list[Path]:
    """Stacked weighted cost components per round, mean over seeds, one figure per (task, learner, cost)."""
    style.setup()
    df = _default_runs(costs_table(paths))
    written = []
    for (task, prefix, learner), name in BREAKDOWN_FIGS.items():
        runs = df[(df.task == task) & (df.learner == learner)]
        if runs.empty:
            print(f"skip {name}: needs default {task} runs of {learner}")
            continue
        weights = _weights(Path(runs.file.iloc[0]), task)
        comps = COMPONENTS[(task, prefix)]
        fig, ax = plt.subplots(figsize=(6, 3.5))
        bottom = None
        for comp, w in zip(comps, weights):
            key = comp if comp == "c_s" else prefix + comp
            mean = runs[runs.component == key].groupby("round").value.mean() * w / weights.sum()
            ax.bar(mean.index, mean.values, bottom=None if bottom is None else bottom.values, label=comp)
            bottom = mean if bottom is None else bottom + mean
        penalty = runs[runs.component == prefix + "penalty"].groupby("round").value.mean()
        if not penalty.empty and penalty.any():
            ax.bar(penalty.index, penalty.values, bottom=bottom.values, label="penalty", color="0.3")
        ax.set_xlabel("round (last: final evaluation)")
        ax.set_ylabel("cost")
        which = f" ({'initial' if prefix else 'final'} task)" if task == "reuse" else ""
        ax.set_title(f"{task}{which}: {learner}, {runs.seed.nunique()} seed(s)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        written += style.save(fig, out_dir, name)
    return written


def comparisons(paths: list[Path], out_dir: Path) -> list[Path]:
    """Total cost per round for every learner, mean ± one standard deviation over seeds."""
    style.setup()
    df = _default_runs(costs_table(paths))
    written = []
    for (task, prefix), name in COMPARISON_FIGS.items():
        runs = df[(df.task == task) & (df.component == prefix + "total")]
        if runs.empty:
            print(f"skip {name}: needs default {task} runs")
            continue
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for learner in [l for l in LEARNER_ORDER if l in set(runs.learner)]:
            stats = runs[runs.learner == learner].groupby("round").value.agg(["mean", "std"]).fillna(0.0)
            ax.errorbar(stats.index, stats["mean"], yerr=stats["std"], capsize=2, label=learner)
        ax.set_xlabel("round (last: final evaluation)")
        ax.set_ylabel("total cost (mean ± sd over seeds)")
        ax.set_title(f"{task}{' ' + prefix.rstrip('_') + ' task' if prefix else ''}")
        ax.legend(fontsize=7)
        fig.tight_layout()
        written += style.save(fig, out_dir, name)
    return written


def learned_policies(paths: list[Path], out_dir: Path, learner: str = "ha-pastil") -> list[Path]:
    """Learned reference vs final execution, and learned stiffness, of one DOF, with the events."""
    style.setup()
    written = []
    for task, (traj_name, stiff_name, dof) in POLICY_FIGS.items():
        files = []
        for path in paths:
            with open_run(path) as f:
                wanted = (f.attrs["task"], f.attrs["learner"], f.attrs["variant"]) == (task, learner, "default")
                if wanted and "final/extras/xi_ref" in f:
                    files.append(path)
        if not files:
            print(f"skip {traj_name}, {stiff_name}: need default {task} runs of {learner} with a final evaluation")
            continue
        refs, execs, stiff, events = [], [], [], []
        for path in files:
            with open_run(path) as f:
                t = f["t"][()]
                refs.append(f["final/extras/xi_ref"][()][:, dof])  # the learned reference, as executed
                execs.append(f["final/xi"][()][:, dof])
                stiff.append(f["final/stiffness"][()][:, dof])
                names = [n.decode() if isinstance(n, bytes) else str(n) for n in f["final/events/name"][()]]
                events.append(list(zip(names, f["final/events/time_s"][()])))
        axis = style.DOF_NAMES[dof]
        for name, series, ylabel in ((traj_name, [("learned reference", refs), ("final execution", execs)],
                                      f"{axis} [m]"),
                                     (stiff_name, [("learned stiffness", stiff)], f"K_{axis} [N/m]")):
            fig, ax = plt.subplots(figsize=(6, 3.5))
            for label, arrays in series:
                a = np.asarray(arrays)
                ax.plot(t, a.mean(0), label=label)
                ax.fill_between(t, a.mean(0) - a.std(0), a.mean(0) + a.std(0), alpha=0.25)
            # as in the thesis: when contact is first made, when the mass changes, when contact is finally lost;
            # each the mean over seeds of its time in the final execution
            for ev, pick, colour, label in (("contact_start", 0, "green", "first contact"),
                                            ("mass_change", 0, "red", "mass change"),
                                            ("contact_end", -1, "red", "contact lost")):
                times = [[tt for n, tt in run if n == ev][pick] for run in events if any(n == ev for n, _ in run)]
                if times:
                    ax.axvline(np.mean(times), color=colour, lw=0.8, ls="--" if pick == 0 else ":",
                               label=f"{label} (mean over seeds)")
            ax.set_xlabel("t [s]")
            ax.set_ylabel(ylabel)
            ax.set_title(f"{task}: {learner}, {len(files)} seed(s)")
            ax.legend(fontsize=7)
            fig.tight_layout()
            written += style.save(fig, out_dir, name)
    return written


def all_figures(paths: list[Path], out_dir: Path) -> list[Path]:
    """Every learning figure these run files support."""
    paths = [Path(p) for p in paths]
    return learned_policies(paths, out_dir) + cost_breakdowns(paths, out_dir) + comparisons(paths, out_dir)
