"""Figures of the task set-ups (chapter 4) and of the correction triple (Fig. 3.1), from run files alone.

The geometry comes from the task configuration stored in each run file; the initial trajectories are the
round-0 references (the DMP fitted to the demonstration), and the oracle's trajectories (Figs. 4.8-4.9) are
evaluated from the stored Reuse configuration by the task's own pure function (no simulation).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.patches import Rectangle

from analysis import style
from pastil.dataset import read_round, read_task, read_time, run_identity


def _first_run(paths, task: str):
    for path in paths:
        if run_identity(path)[0] == task:
            return Path(path)
    return None


def _cube(ax, task, x, y, colour, label):
    half = task.cube_half_m
    ax.add_patch(Rectangle((y - half, x - half), 2 * half, 2 * half, color=colour, alpha=0.8, label=label))


def _top_view(ax, title: str):
    ax.plot(0, 0, "o", color="0.4", ms=14, label="Panda base")
    ax.set_aspect("equal")
    ax.set_xlabel("Y [m]")
    ax.set_ylabel("X [m]")
    ax.set_title(title)


def schematics(paths, out_dir: Path) -> list[Path]:
    """Figs. 4.2 (Push) and 4.7 (Policy Reuse Push): top views with the demonstration and the oracle's target."""
    style.setup()
    written = []
    push = _first_run(paths, "push")
    if push is None:
        print("skip fig_4_2: needs a push run")
    else:
        task = read_task(push)
        c = task.config
        fig, ax = plt.subplots(figsize=(5, 5))
        _top_view(ax, "Push task, top view")
        ax.add_patch(Rectangle((c.table_edge_y_m - 0.8, 0.4), 0.8, 0.6, color="tan", alpha=0.5, label="table"))
        _cube(ax, task, c.cube_start_m[0], c.cube_start_m[1], "tab:green", "cube (1 kg)")
        ax.plot([c.mass_line_y_m] * 2, [0.4, 1.0], "r-", label="mass line")
        _, demo = task.demonstration()
        ax.plot(demo[:, 1], demo[:, 0], "k--", label="demonstration")
        ax.plot(c.oracle_target_m[1], c.oracle_target_m[0], "b*", ms=12, label="oracle target")
        ax.legend(fontsize=7, loc="lower left")
        fig.tight_layout()
        written += style.save(fig, out_dir, "fig_4_2")
    reuse = _first_run(paths, "reuse")
    if reuse is None:
        print("skip fig_4_7, fig_4_8, fig_4_9: need a reuse run")
        return written
    task = read_task(reuse)
    c = task.config
    fig, ax = plt.subplots(figsize=(5, 5))
    _top_view(ax, "Policy Reuse Push task, top view")
    ax.add_patch(Rectangle((-c.table_half_width_m, c.table_near_x_m), 2 * c.table_half_width_m, c.table_depth_m,
                           color="tan", alpha=0.5, label="table"))
    _cube(ax, task, c.cube_x_m, c.cube_abs_y_m, "tab:green", "initial task's cube")
    _cube(ax, task, c.cube_x_m, -c.cube_abs_y_m, "tab:red", "final task's cube")
    _, demo = task.demonstration()
    ax.plot(demo[:, 1], demo[:, 0], "k--", label="demonstration")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    written += style.save(fig, out_dir, "fig_4_7")
    for name, round_index, title in (("fig_4_8", 0, "initial"), ("fig_4_9", c.switch_after_rounds, "final")):
        t, positions = task.oracle_trajectory(round_index)
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot(t, positions[:, 1], label="oracle's desired y")
        ax.axvline(t[-1], color="0.5", ls=":", label="then held by the PD")
        ax.set_xlim(0, c.duration_s)
        ax.set_title(f"{title} oracle trajectory (Policy Reuse Push)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("y [m]")
        ax.legend(fontsize=7)
        fig.tight_layout()
        written += style.save(fig, out_dir, name)
    return written


def initial_trajectories(paths, out_dir: Path) -> list[Path]:
    """Figs. 4.3 (Push, Y), 4.5 (Lift, Z), 4.10 (Reuse, Y): the reference of round 0."""
    style.setup()
    written = []
    for name, task, dof in (("fig_4_3", "push", 1), ("fig_4_5", "lift", 2), ("fig_4_10", "reuse", 1)):
        path = _first_run(paths, task)
        if path is None:
            print(f"skip {name}: needs a {task} run")
            continue
        t, ref = read_time(path), read_round(path, 0).nc.reference[:, dof]
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot(t, ref)
        ax.set_title(f"initial {style.DOF_NAMES[dof]} trajectory, {task}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{style.DOF_NAMES[dof]} [m]")
        fig.tight_layout()
        written += style.save(fig, out_dir, name)
    return written


def correction_triple(paths, out_dir: Path) -> list[Path]:
    """Fig. 3.1: ξ_ref, ξ_nc and ξ_corr of one round (the first Lift run's round 0, Z; else any run's Y)."""
    style.setup()
    path = _first_run(paths, "lift") or (Path(paths[0]) if paths else None)
    if path is None:
        print("skip fig_3_1: needs a run")
        return []
    task = run_identity(path)[0]
    dof = 2 if task == "lift" else 1
    t, first = read_time(path), read_round(path, 0)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for xi, label in ((first.nc.reference, "ξ_ref (rollout)"), (first.nc.pose, "ξ_nc (no correction)"),
                      (first.corr.pose, "ξ_corr (corrected)")):
        ax.plot(t, xi[:, dof], label=label)
    ax.set_title(f"{task}, round 0, {style.DOF_NAMES[dof]}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"{style.DOF_NAMES[dof]} [m]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return style.save(fig, out_dir, "fig_3_1")


def all_figures(paths, out_dir: Path) -> list[Path]:
    """Every set-up figure these run files support."""
    paths = [Path(p) for p in paths]
    return correction_triple(paths, out_dir) + schematics(paths, out_dir) + initial_trajectories(paths, out_dir)
