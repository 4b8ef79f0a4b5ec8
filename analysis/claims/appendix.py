"""The claims of the controller and oracle studies (Appendix B) and of the interaction forces (Appendix C)."""

from __future__ import annotations

import numpy as np

from analysis.claims.evidence import NotComputable
from analysis.claims.registry import register

appendix_b = register("Appendix B")
appendix_c = register("Appendix C")

#: Appendix C's safety reference: the largest forward force of a free-standing person [39], N.
HUMAN_MAX_FORCE_N = 297.0
#: Below this share of a pose's largest deviation, a trial did not reach the floor.
FLOOR_SHARE = 0.9


@appendix_b("repeatability", "B.1.1",
            "The variances in the trajectory are multiple orders of magnitude smaller than the trajectory",
            "largest standard deviation over the translational DOFs of the repeated executions < 1 % of the "
            "reference's largest range")
def repeatability(ev):
    a = ev.study("repeatability").arrays
    sd = float(np.sqrt(a["variance"][:, :3].max()))
    motion = float(np.ptp(a["reference"][:, :3], axis=0).max())
    return sd < 1e-2 * motion, {"largest SD (m)": sd, "motion (m)": motion}


@appendix_b("impulse-leak", "B.1.2", "A simple correction on the X-axis seems to have a lasting effect on all axes",
            "every DOF of xi_corr - xi_nc after a 500 N X impulse peaks above 1 mm (translations) or 1 mrad "
            "(rotations)")
def impulse_leak(ev):
    peak = np.abs(ev.study("impulse").arrays["difference"]).max(axis=0)
    names = ("x (m)", "y (m)", "z (m)", "rx (rad)", "ry (rad)", "rz (rad)")
    return bool((peak > 1e-3).all()), {f"peak {n}": float(p) for n, p in zip(names, peak)}


@appendix_b("oracle-follows", "B.2",
            "The corrected trajectories are all consistently closer to the target point than the uncorrected "
            "trajectories are",
            "distance to the target with the PD oracle <= without it + 1 mm at every sample after 0.1 s, and lower "
            "on average")
def oracle_follows(ev):
    a = ev.study("oracle").arrays
    late = a["t_s"] >= 0.1
    nc, corr = a["distance_nc_m"][late], a["distance_corr_m"][late]
    worst = float((corr - nc).max())
    return bool(worst <= 1e-3 and corr.mean() < nc.mean()), {
        "mean distance without (m)": float(nc.mean()), "mean distance with (m)": float(corr.mean()),
        "largest excess with (m)": worst}


def _trials(ev):
    """The interaction-force trials: force (N), stiffness (N/m), pose index, deviation (m), whether stable, and
    each pose's largest stable deviation (the floor, m)."""
    a = ev.study("interaction-forces").arrays
    stable = ~a["unstable"].astype(bool)
    pose, dev = a["pose"], a["max_deviation_m"]
    floor = {p: float(np.nanmax(dev[stable & (pose == p)])) for p in np.unique(pose)}
    return a["force_n"], a["stiffness_n_per_m"], pose, dev, stable, floor


@appendix_c("interaction-floor", "C.2",
            "At 297 N the robot hits the floor, for all stiffness values in [50, 1500]",
            "at 297 N, every stable trial with K in [50, 1500] N/m at both poses deviates >= 90 % of its pose's "
            "largest deviation (the floor)")
def interaction_floor(ev):
    f, k, pose, dev, stable, floor = _trials(ev)
    trials = stable & np.isclose(f, HUMAN_MAX_FORCE_N) & (k >= 50.0) & (k <= 1500.0)
    if not trials.any():
        raise NotComputable("needs trials at 297 N with stiffness in [50, 1500] N/m")
    share = dev[trials] / np.array([floor[p] for p in pose[trials]])
    return bool(share.min() >= FLOOR_SHARE), {"lowest share of the floor deviation": float(share.min()),
                                              "trials": int(trials.sum()), "unstable trials": int((~stable).sum())}


@appendix_c("interaction-second-pose", "C.2",
            "The second configuration is less stiff than the first: with the same stiffness, a larger displacement",
            "median over the (force, stiffness) trials off the floor at both poses of deviation(pose 2) / "
            "deviation(pose 1) > 1.1")
def interaction_second_pose(ev):
    f, k, pose, dev, stable, floor = _trials(ev)
    free = {p: {(fi, ki): d for fi, ki, d, s in zip(f[pose == p], k[pose == p], dev[pose == p], stable[pose == p])
                if s and d < FLOOR_SHARE * floor[p]} for p in (0, 1)}
    pairs = sorted(set(free[0]) & set(free[1]))
    if not pairs:
        raise NotComputable("needs trials off the floor at both poses")
    ratio = float(np.median([free[1][q] / free[0][q] for q in pairs]))
    return ratio > 1.1, {"median deviation ratio": ratio, "trials": len(pairs)}
