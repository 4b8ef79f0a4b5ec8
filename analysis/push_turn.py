"""Why the Push learning curves turn back up: the logged ΔP, segments, oracle forces and cube tracks, round by round.

PASTIL and HA-PASTIL reach their lowest Push cost after a few rounds and then get worse (the time cost c_t rises:
the cube falls later). This module takes each round's Y update apart by the segment that produced it (Table 3.1-3.2)
and by the sign of the oracle's Y force at that instant. The oracle of 4.3.4 is an over-damped PD toward a fixed
point, F = K_o (x_target − x) − D_o ẋ: while the arm pushes toward the edge faster than D_o allows, its damping term
*brakes* the arm (F_y < 0) although the target lies ahead. ξ_corr then lags ξ_nc, the rules read an "Away"
correction and move the reference back (ΔP_y = β E_a < 0). The table and figure show how much of each round's
backward update comes from such braking, so a reader can tell the oracle's part from the rules' and the cost's.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from analysis import style
from pastil._util.writing import write_file
from pastil.dataset import read_run, run_identity

#: The learners whose rules read segments (the baselines have none worth splitting).
LEARNERS = ("ha-pastil", "pastil")
_Y = 1
#: Where the mid-push reference is read: the cube is in contact and has not reached the edge.
MID_PUSH_S = (1.0, 3.0)


def _push_runs(paths) -> list[Path]:
    return [Path(p) for p in paths if run_identity(p)[0] == "push" and run_identity(p)[1] in LEARNERS
            and run_identity(p)[2] == "default"]


def turn_table(paths) -> pd.DataFrame:
    """One row per (run, round): costs, the reference's mid-push and final Y, when the cube fell, and the round's
    ΔP_y summed per segment, with "Away" split by whether the oracle was braking (F_y < 0) or pulling.

    ΔP sums are in metres summed over the 100 Hz samples (the size of the update before the weights' averaging).
    """
    rows = []
    for path in _push_runs(paths):
        run = read_run(path)
        t = run.t_s
        mid = (t >= MID_PUSH_S[0]) & (t <= MID_PUSH_S[1])
        names = run.segment_names
        for rnd in run.rounds:
            seg, dp, fy = rnd.update.segment[:, _Y], rnd.update.dP[:, _Y], rnd.corr.teacher_force_n[:, _Y]
            cube = rnd.nc.bodies.get("cube")
            fell = np.flatnonzero(cube[:, 2] < 0.15) if cube is not None else np.array([])
            # the run's file name, not where it lies: the same runs in another folder give the same table
            row = {"file": Path(path).name, "learner": run.learner, "seed": run.seed, "round": rnd.index,
                   "profile": run.config.get("profile", "default"),
                   **{f"cost_{k}": v for k, v in rnd.nc.cost.items()},
                   "ref_y_mid_m": float(rnd.nc.reference[mid, _Y].mean()),
                   "ref_y_end_m": float(rnd.nc.reference[-1, _Y]),
                   "cube_fall_s": float(t[fell[0]]) if fell.size else np.nan}
            for code, name in enumerate(names):
                where = seg == code
                if name == "Away":
                    row["dP_y Away, oracle braking"] = float(dp[where & (fy < 0)].sum())
                    row["dP_y Away, oracle pulling"] = float(dp[where & (fy >= 0)].sum())
                else:
                    row[f"dP_y {name}"] = float(dp[where].sum())
            rows.append(row)
    return pd.DataFrame(rows)


def fig_push_turn(paths, out_dir: Path) -> list[Path]:
    """Figure ``push_turn``: per learner (columns), the cost per round (top), the ΔP_y of each round by segment and
    oracle sign (middle), and the mid-push reference Y with the cube's fall time (bottom); means over seeds."""
    table = turn_table(paths)
    if table.empty:
        print("skip push_turn: needs default push runs of ha-pastil or pastil")
        return []
    style.setup()
    learners = [lr for lr in LEARNERS if lr in set(table.learner)]
    fig, axes = plt.subplots(3, len(learners), figsize=(5.0 * len(learners), 8.0), sharex=True, squeeze=False)
    parts = [c for c in table.columns if c.startswith("dP_y ")]
    for j, learner in enumerate(learners):
        mean = table[table.learner == learner].groupby("round").mean(numeric_only=True)
        n = table[table.learner == learner].seed.nunique()
        ax = axes[0, j]
        for k in ("cost_total", "cost_c_y", "cost_c_t", "cost_c_s"):
            ax.plot(mean.index, mean[k], marker="o", label=k.removeprefix("cost_"))
        best = int(mean.cost_total.idxmin())
        ax.axvline(best, color="0.5", ls=":", lw=1)
        ax.set_title(f"{learner}, Push: cost of xi_nc per round (mean of {n} seed{'s' * (n > 1)}); best round {best}")
        ax.legend(fontsize=7)
        ax = axes[1, j]
        bottom_pos, bottom_neg = np.zeros(len(mean)), np.zeros(len(mean))
        for part in parts:
            v = mean[part].to_numpy()
            base = np.where(v >= 0, bottom_pos, bottom_neg)
            ax.bar(mean.index, v, bottom=base, label=part.removeprefix("dP_y "), width=0.7)
            bottom_pos, bottom_neg = bottom_pos + np.maximum(v, 0), bottom_neg + np.minimum(v, 0)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_ylabel("sum of ΔP_y over the round (m)")
        ax.set_title("the round's Y update by segment; Away split by the oracle's F_y sign")
        ax.legend(fontsize=7)
        ax = axes[2, j]
        ax.plot(mean.index, mean.ref_y_mid_m, marker="o", label=f"reference Y, mean over {MID_PUSH_S[0]:g}-"
                                                                  f"{MID_PUSH_S[1]:g} s")
        ax.plot(mean.index, mean.ref_y_end_m, marker="s", label="reference Y at the end")
        ax.set_ylabel("Y (m)")
        ax.set_xlabel("round")
        twin = ax.twinx()
        twin.plot(mean.index, mean.cube_fall_s, color="C3", marker="^", label="cube falls (s)")
        twin.set_ylabel("time the cube falls (s)", color="C3")
        twin.grid(False)
        ax.legend(fontsize=7, loc="upper left")
        twin.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return style.save(fig, out_dir, "push_turn")


def write_turn_table(paths, out_dir: Path) -> list[Path]:
    """``push_turn.csv``: :func:`turn_table`, every digit."""
    table = turn_table(paths)
    if table.empty:
        return []
    out = Path(out_dir) / "push_turn.csv"
    write_file(out, table.to_csv(index=False, float_format="%.17g"))
    return [out]
