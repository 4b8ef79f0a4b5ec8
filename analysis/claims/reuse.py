"""The Policy Reuse Push task's claims (section 5.3 and Appendix H.3)."""

from __future__ import annotations

import numpy as np

from analysis.claims.evidence import NotComputable
from analysis.claims.measures import first_events, learned_profile
from analysis.claims.registry import ALPHA, register, welch_p

claim = register("Policy Reuse Push (5.3)")


def switch_round(ev, learner: str, variant: str = "default") -> int:
    """The first round corrected toward the mirrored objective (4.5.3)."""
    return int(ev.task("reuse", learner, variant).config.switch_after_rounds)


def penalised(ev, learner: str, variant: str = "default"):
    """Per seed × update: whether the ξ_nc (or final) execution got the penalty (the box stayed on the table)."""
    return ev.curve("reuse", learner, "penalty", variant) > 0


@claim("reuse-capture", "5.3.1, 5.3.2",
       "Both PASTIL and HA-PASTIL are able to reliably capture the change of the task, within a few correction "
       "rounds (three rounds after the objective was changed, the penalty is no longer present)",
       "PASTIL and HA-PASTIL: no seed has the penalty in any execution from update switch + 3 on, the final included")
def reuse_capture(ev):
    numbers, holds = {}, True
    for learner in ("ha-pastil", "pastil"):
        later = switch_round(ev, learner) + 3
        pen = penalised(ev, learner)
        late = pen.loc[:, pen.columns >= later]
        if late.shape[1] == 0:
            raise NotComputable(f"needs Reuse runs of at least {later} rounds (three after the switch)")
        numbers[f"{learner} penalised executions from switch + 3"] = int(late.to_numpy().sum())
        holds &= not late.to_numpy().any()
    return holds, numbers


@claim("reuse-ha-better", "5.3.2",
       "HA-PASTIL outperforms PASTIL in the last few corrections; the difference is significant",
       "HA-PASTIL's mean final cost below PASTIL's, Welch p < 0.05")
def reuse_ha_better(ev):
    final = ev.final("reuse", ("ha-pastil", "pastil"), min_seeds=2)
    p = welch_p(final["pastil"], final["ha-pastil"])
    means = final.mean()
    return bool(means["ha-pastil"] < means["pastil"] and p < ALPHA), {
        "ha-pastil final": means["ha-pastil"], "pastil final": means["pastil"], "p": p}


@claim("reuse-stiffness-contact", "5.3.1",
       "The stiffness has its highest point just after the initiation of the contact, and goes down after the "
       "contact is lost",
       "seed-mean learned K_y of HA-PASTIL peaks within 1 s after the first contact; its mean after the last loss "
       "of contact is below its mean between the two")
def reuse_stiffness_contact(ev):
    t, k, finals = learned_profile(ev, "reuse", "ha-pastil", axis=1)
    start, end = first_events(finals, "contact_start"), first_events(finals, "contact_end", last=True)
    t_peak = float(t[np.argmax(k)])
    during, after = float(k[(t >= start) & (t < end)].mean()), float(k[t >= end].mean())
    return bool(start <= t_peak <= start + 1.0 and after < during), {
        "first contact (s)": start, "peak at (s)": t_peak, "contact lost (s)": end,
        "K_y in contact (N/m)": during, "K_y after (N/m)": after}


@claim("reuse-position-only-unreliable", "5.3.2, H.3",
       "The position-only algorithm tries to capture the change in objective, but not reliably: there were still "
       "some cases in which the box was not pushed off of the table",
       "position-only's final execution has the penalty in at least one seed but not in all")
def reuse_position_only_unreliable(ev):
    final = penalised(ev, "position-only").iloc[:, -1]
    return bool(0 < final.sum() < len(final)), {"seeds penalised": int(final.sum()), "seeds": len(final)}


@claim("reuse-mean-var-no-capture", "5.3.2, H.3",
       "The mean-var algorithm does not seem to capture the change at all (it does not learn to push the box off)",
       "mean-var's final execution has the penalty in every seed")
def reuse_mean_var_no_capture(ev):
    final = penalised(ev, "mean-var").iloc[:, -1]
    return bool(final.all()), {"seeds penalised": int(final.sum()), "seeds": len(final)}
