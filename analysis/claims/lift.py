"""The Lift task's claims (section 5.2 and Appendix H.2)."""

from __future__ import annotations

import numpy as np

from analysis.claims.evidence import NotComputable
from analysis.claims.measures import first_events, learned_profile, lowest, mean_curve, significance, without_stiffness
from analysis.claims.registry import register

claim = register("Lift (5.2)")


@claim("lift-lowest", "5.2.2", "HA-PASTIL is able to outperform PASTIL by a small margin, and the baselines",
       "HA-PASTIL's mean final cost is below each of the other three learners'")
def lift_lowest(ev):
    return lowest(ev, "lift")


@claim("lift-significance", "5.2.2",
       "The difference between HA-PASTIL and PASTIL is not statistically significant; against position-only it is",
       "Welch p of the final costs: against PASTIL >= 0.05, against position-only < 0.05")
def lift_significance(ev):
    return significance(ev, "lift", pastil_significant=False)


def _references(ev):
    out = []
    for run, final in ev.finals("lift", "ha-pastil"):
        if final.reference is None:
            raise NotComputable("needs the final reference (final/extras/xi_ref) of the Lift runs")
        out.append((run, final))
    return out


@claim("lift-z-reference", "5.2.1", "The learned trajectory is the same as the initial trajectory",
       "HA-PASTIL's final Z reference within 1 cm of round 0's at every sample of every seed")
def lift_z_reference(ev):
    moved = max(float(np.abs(f.reference[:, 2] - r.rounds[0].nc.reference[:, 2]).max()) for r, f in _references(ev))
    return moved < 0.01, {"largest Z change of the reference (m)": moved}


@claim("lift-z-stiffness", "5.2.1", "The stiffnesses are higher after the weight change, than before",
       "seed-mean learned K_z of HA-PASTIL: mean from 0.4 s after the mass change on > mean before it")
def lift_z_stiffness(ev):
    t, k, finals = learned_profile(ev, "lift", "ha-pastil", axis=2)
    t_mass = first_events(finals, "mass_change")
    before, after = float(k[t < t_mass].mean()), float(k[t > t_mass + 0.4].mean())
    return after > before, {"K_z before (N/m)": before, "K_z after (N/m)": after, "mass change at (s)": t_mass}


@claim("lift-max-deviation", "5.2.1", "The deviance from the planned path, however, never exceeds 8 cm",
       "|executed Z - reference Z| < 0.08 m at every sample of every seed's final execution of HA-PASTIL")
def lift_max_deviation(ev):
    dev = max(float(np.abs(f.pose[:, 2] - f.reference[:, 2]).max()) for _, f in _references(ev))
    return dev < 0.08, {"largest Z deviation (m)": dev}


@claim("lift-costs-smooth", "5.2.1",
       "Both the MSE cost, and the maximum deviation cost reduce in a smooth asymptotic way, while the stiffness "
       "increases slightly",
       "seed-mean curves of HA-PASTIL: c_mse and c_maxz end below round 0 and never rise between updates by more "
       "than 10 % of their fall; c_s ends above round 0, by less than c_mse and c_maxz fall together")
def lift_costs_smooth(ev):
    numbers, holds, falls = {}, True, 0.0
    for component in ("c_mse", "c_maxz"):
        values = mean_curve(ev, "lift", "ha-pastil", component).to_numpy()
        fall, rise = values[0] - values[-1], float(np.diff(values).max(initial=0.0))
        holds &= bool(fall > 0 and rise <= 0.1 * fall)
        falls += fall
        numbers |= {f"{component} fall": fall, f"{component} largest rise": rise}
    c_s = mean_curve(ev, "lift", "ha-pastil", "c_s").to_numpy()
    numbers["c_s rise"] = c_s[-1] - c_s[0]
    return holds and 0 < c_s[-1] - c_s[0] < falls, numbers


@claim("lift-position-only-nothing", "5.2.2",
       "The positional algorithm does not seem to learn anything that affects the performance",
       "position-only's mean final cost within 5 % of its mean round-0 cost")
def lift_position_only_nothing(ev):
    curve = mean_curve(ev, "lift", "position-only", "total")
    first, last = float(curve.iloc[0]), float(curve.iloc[-1])
    return abs(last - first) <= 0.05 * first, {"round 0": first, "final": last}


@claim("lift-mean-var-without-stiffness", "H.2",
       "Without accounting for the stiffnesses, the mean-var algorithm has a decreasing cost, but it still is unable "
       "to compete with PASTIL and HA-PASTIL",
       "final cost less weighted c_s, mean over seeds: mean-var's below its round 0's and above PASTIL's and "
       "HA-PASTIL's")
def lift_mean_var_without_stiffness(ev):
    final = {lr: float(without_stiffness(ev, "lift", lr).mean()) for lr in ("mean-var", "pastil", "ha-pastil")}
    start = float(without_stiffness(ev, "lift", "mean-var", label="round_000").mean())
    holds = final["mean-var"] < start and final["mean-var"] > max(final["pastil"], final["ha-pastil"])
    return holds, {"mean-var round 0": start} | {f"{lr} final": v for lr, v in final.items()}
