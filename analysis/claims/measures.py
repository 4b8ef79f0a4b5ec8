"""Measures several claims share: who is lowest, significance, curves that fall and settle, learned profiles."""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.claims.evidence import Evidence, NotComputable, event_times
from analysis.claims.registry import ALPHA, welch_p

#: The four learners of chapter 5's comparisons.
FOUR = ("ha-pastil", "pastil", "position-only", "mean-var")


def lowest(ev: Evidence, task: str) -> tuple[bool, dict[str, float]]:
    """Whether HA-PASTIL's mean final cost is below each other learner's."""
    means = ev.final(task, FOUR).mean()
    others = means.drop("ha-pastil")
    return bool(means["ha-pastil"] < others.min()), {f"{lr} final": means[lr] for lr in FOUR}


def significance(ev: Evidence, task: str, *, pastil_significant: bool) -> tuple[bool, dict[str, float]]:
    """Welch's p of HA-PASTIL against PASTIL (significant or not as the thesis says) and against position-only
    (significant)."""
    final = ev.final(task, ("ha-pastil", "pastil", "position-only"), min_seeds=2)
    p_pastil = welch_p(final["pastil"], final["ha-pastil"])
    p_position = welch_p(final["position-only"], final["ha-pastil"])
    holds = bool(p_pastil < ALPHA) == pastil_significant and bool(p_position < ALPHA)
    return holds, {"p vs pastil": p_pastil, "p vs position-only": p_position, "seeds": len(final)}


def mean_curve(ev: Evidence, task: str, learner: str, component: str, variant: str = "default") -> pd.Series:
    """Seed mean of a cost component over the updates (ξ_nc of rounds 0..R-1, then the final)."""
    return ev.curve(task, learner, component, variant).mean(axis=0)


def falls_and_settles(curve: pd.Series, settle_from: int, tolerance: float = 0.25) -> tuple[bool, float, float]:
    """Whether the curve ends below its start and stays, from update ``settle_from`` on, within ``tolerance`` of
    its total fall around its end; returns (holds, fall, largest later distance from the end)."""
    if curve.index.max() < settle_from:
        raise NotComputable(f"needs runs of more than {settle_from} rounds")
    values = curve.to_numpy()
    fall = values[0] - values[-1]
    later = float(np.abs(curve[curve.index >= settle_from] - values[-1]).max())
    return bool(fall > 0 and later <= tolerance * fall), float(fall), later


def without_stiffness(ev: Evidence, task: str, learner: str, variant: str = "default",
                      label: str = "final") -> pd.Series:
    """Each seed's ``label`` cost less its weighted c_s: the task's performance alone (Fig. H.7)."""
    total = ev.final(task, [learner], variant, label=label)[learner]
    c_s = ev.final(task, [learner], variant, "c_s", label=label)[learner]
    weight = ev.stiffness_weight(task, learner, variant)
    return total - weight * c_s


def learned_profile(ev: Evidence, task: str, learner: str, axis: int, variant: str = "default"):
    """Time (s) and the seed-mean stiffness (N/m) along ``axis`` of the final executions, with those executions."""
    finals = ev.finals(task, learner, variant)
    t = finals[0][0].t_s
    k = np.mean([f.stiffness[:, axis] for _, f in finals], axis=0)
    return t, k, finals


def first_events(finals, name: str, *, last: bool = False) -> float:
    """Mean over seeds of the first (or last) ``name`` event of each final execution; NotComputable if none."""
    times = [ts[-1 if last else 0] for _, f in finals if (ts := event_times(f, name)).size]
    if not times:
        raise NotComputable(f"needs a {name} event in the final executions")
    return float(np.mean(times))
