"""The Push task's claims (section 5.1)."""

from __future__ import annotations

import numpy as np

from analysis.claims.measures import falls_and_settles, first_events, learned_profile, lowest, mean_curve, significance
from analysis.claims.registry import register

claim = register("Push (5.1)")


@claim("push-lowest", "5.1.2", "From these algorithms HA-PASTIL obtains the lowest cost",
       "HA-PASTIL's mean final cost is below each of the other three learners'")
def push_lowest(ev):
    return lowest(ev, "push")


@claim("push-significance", "5.1.2",
       "The difference between HA-PASTIL and PASTIL is not statistically significant; against position-only it is",
       "Welch p of the final costs: against PASTIL >= 0.05, against position-only < 0.05")
def push_significance(ev):
    return significance(ev, "push", pastil_significant=False)


@claim("push-stiffness-profile", "5.1.1",
       "The stiffness increases after the initial contact is made, peaks at around the time that the mass changes, "
       "and drops after that; the maximum stiffness is still quite low",
       "seed-mean learned K_y of HA-PASTIL: peak after the first contact >= 1.1 x K_y at contact, within 0.5 s of "
       "the mass change; last second's mean <= 0.9 x peak; peak <= 25 % of the upper stiffness bound")
def push_stiffness_profile(ev):
    t, k, finals = learned_profile(ev, "push", "ha-pastil", axis=1)
    t_contact, t_mass = first_events(finals, "contact_start"), first_events(finals, "mass_change")
    after = t >= t_contact
    i_peak = int(np.flatnonzero(after)[np.argmax(k[after])])
    at_contact = float(np.interp(t_contact, t, k))
    last_second = float(k[t >= t[-1] - 1.0].mean())
    k_max = ev.stiffness_max(finals[0][0])
    holds = (k[i_peak] >= 1.1 * at_contact and abs(t[i_peak] - t_mass) <= 0.5 and last_second <= 0.9 * k[i_peak]
             and k[i_peak] <= 0.25 * k_max)
    return holds, {"K_y at contact (N/m)": at_contact, "peak K_y (N/m)": k[i_peak], "peak at (s)": t[i_peak],
                   "mass change at (s)": t_mass, "last-second K_y (N/m)": last_second, "upper bound (N/m)": k_max}


@claim("push-costs-settle", "5.1.1",
       "Both the cost for the time and the cost for the Y-location of the box go down, and seem to converge after "
       "4-5 correction rounds",
       "seed-mean c_y and c_t of HA-PASTIL: final < round 0, and every value from update 5 on within 25 % of the "
       "fall from the final")
def push_costs_settle(ev):
    numbers, holds = {}, True
    for component in ("c_y", "c_t"):
        curve = mean_curve(ev, "push", "ha-pastil", component)
        ok, fall, later = falls_and_settles(curve, settle_from=5)
        holds &= ok
        numbers |= {f"{component} round 0": curve.iloc[0], f"{component} final": curve.iloc[-1],
                    f"{component} largest from update 5 (from final)": later}
    return holds, numbers


@claim("push-mean-var-stiffness", "5.1.2",
       "The high cost for the mean-var algorithm is mostly due to the high stiffness that it learns",
       "mean-var's mean final cost exceeds HA-PASTIL's, and its weighted c_s makes more than half of the excess")
def push_mean_var_stiffness(ev):
    total = ev.final("push", ("ha-pastil", "mean-var")).mean()
    c_s = ev.final("push", ("ha-pastil", "mean-var"), component="c_s").mean()
    weight = ev.stiffness_weight("push", "mean-var")
    excess = total["mean-var"] - total["ha-pastil"]
    stiffness_part = weight * (c_s["mean-var"] - c_s["ha-pastil"])
    return bool(excess > 0 and stiffness_part > 0.5 * excess), {
        "excess over HA-PASTIL": excess, "of which weighted c_s": stiffness_part}
