"""The scorecard: every claim tells a hand-built set of files where it holds from one where it fails, and a claim
whose data is missing is "not computable", naming what it needs, never "supported"."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from analysis.claims import CLAIMS, NOT_COMPUTABLE, NOT_SUPPORTED, SUPPORTED, evaluate, report, write_scorecard
from pastil import config as cfgmod
from pastil.dataset import write_run
from pastil.errors import DataFileError
from pastil.io.provenance import atomic_h5, stamp
from pastil.learning import Update
from pastil.records import ExecutionRecord, RoundRecord, RunRecord
from pastil.run import resolve_config

N = 105  # samples of a synthetic execution (20 Hz over the 5.2 s episodes)
FOUR = ("ha-pastil", "pastil", "position-only", "mean-var")


def run_file(tmp, task, learner, variant="default", seed=0, curve=None, *, stiffness=None, xi=None, xi_ref=None,
             events=(), evaluations=None):
    """Write a run whose ξ_nc costs are ``curve`` (component -> one value per update, the last the final's)."""
    config = cfgmod.to_dict(resolve_config(task, learner, variant))
    duration = config["task"]["duration_s"]
    t = np.linspace(0.0, duration, N)
    curve = {"total": [1.0, 0.5]} | dict(curve or {})
    n_rounds = len(curve["total"]) - 1
    cost = [{k: v[i] for k, v in curve.items()} for i in range(n_rounds + 1)]
    stiffness = np.full((N, 3), 50.0) if stiffness is None else stiffness
    pose = np.zeros((N, 6)) if xi is None else xi
    ref = pose if xi_ref is None else xi_ref
    zeros, w = np.zeros((N, 6)), np.zeros((4, 3))
    update = Update(dK=zeros, dP=zeros, segment=zeros.astype(np.int8), prev_segment=zeros.astype(np.int8), dw_k=w,
                    dw_p=w)
    rounds = tuple(RoundRecord(
        index=i, nc=ExecutionRecord(pose=pose, stiffness=stiffness, reference=ref if i else np.zeros((N, 6)) + ref[:1],
                                    cost=cost[i], events=events),
        corr=ExecutionRecord(pose=pose, stiffness=stiffness, teacher_force_n=np.zeros((N, 3))),
        update=update, w_k=w, w_p=w) for i in range(n_rounds))
    final = ExecutionRecord(pose=pose, stiffness=stiffness, reference=ref, cost=cost[-1], events=events)
    record = RunRecord(task=task, learner=learner, variant=variant, seed=seed, config=config, t_s=t,
                       features=np.ones((N, 4)) / 4, rounds=rounds, final=final, learner_state={},
                       segment_names=("none",), evaluations=evaluations or {})
    return write_run(tmp / f"{task}_{learner}_{variant}_seed{seed:03d}.h5", record)


def finals(tmp, task, values: dict, variant="default", **components):
    """Runs whose final total of each learner and seed is ``values[learner][seed]`` (components per seed too)."""
    return [run_file(tmp, task, lr, variant, s, {"total": [1.0, v]} | {k: [0.0, c[lr][s]] for k, c in
                                                                        components.items()})
            for lr, vs in values.items() for s, v in enumerate(vs)]


def profile(t_peak, width=0.6, base=50.0, height=60.0, axis=1):
    """A stiffness (N, 3) with a bump at ``t_peak`` (s) along ``axis`` over a 5.2 s episode."""
    t = np.linspace(0.0, 5.2, N)
    k = np.full((N, 3), base)
    k[:, axis] += height * np.exp(-0.5 * ((t - t_peak) / width) ** 2)
    return k


def study_file(tmp, name, **arrays):
    path = tmp / f"{name}.h5"
    with atomic_h5(path) as f:
        stamp(f, kind="study", schema_version=1, config={"study": name})
        for key, value in arrays.items():
            f.create_dataset(key, data=value)
    return {name: path}


def decay(start, end, rate, n=11):
    return list(end + (start - end) * np.exp(-rate * np.arange(n)))


# ---------------------------------------------------------------------------------------- the cases, per claim
# Each builds (runs, studies) in a folder: one set where the claim holds and one where it fails.


def lowest_case(task):
    def case(tmp, holds):
        values = {lr: [0.3 + 0.1 * i, 0.31 + 0.1 * i] for i, lr in enumerate(FOUR)}
        if not holds:
            values["pastil"] = [0.1, 0.11]
        return finals(tmp, task, values), None
    return case


def significance_case(task):
    def case(tmp, holds):
        values = {"ha-pastil": [0.20, 0.22, 0.24], "pastil": [0.19, 0.25, 0.27] if holds else [0.40, 0.41, 0.42],
                  "position-only": [0.50, 0.51, 0.52]}
        return finals(tmp, task, values), None
    return case


def push_stiffness_profile(tmp, holds):
    events = (("contact_start", 1.0), ("mass_change", 2.2))
    return [run_file(tmp, "push", "ha-pastil", stiffness=profile(2.2 if holds else 4.5), events=events)], None


def push_costs_settle(tmp, holds):
    rate = 1.0 if holds else 0.05
    return [run_file(tmp, "push", "ha-pastil", curve={"total": decay(1, 0.2, rate), "c_y": decay(0.4, 0.1, rate),
                                                       "c_t": decay(0.5, 0.2, rate)})], None


def push_mean_var_stiffness(tmp, holds):
    return finals(tmp, "push", {"ha-pastil": [0.2], "mean-var": [0.7]},
                  c_s={"ha-pastil": [0.0], "mean-var": [2.0 if holds else 0.2]}), None


def lift_z_reference(tmp, holds):
    ref = np.zeros((N, 6)) + [0.5, 0, 0.45, 0, 0, 0]
    ref[N // 2:, 2] += 0.001 if holds else 0.03
    return [run_file(tmp, "lift", "ha-pastil", xi_ref=ref)], None


def lift_z_stiffness(tmp, holds):
    k = np.full((N, 3), 200.0)
    k[np.linspace(0, 5.2, N) > 1.6, 2] = 400.0 if holds else 100.0
    return [run_file(tmp, "lift", "ha-pastil", stiffness=k, events=(("mass_change", 1.6),))], None


def lift_max_deviation(tmp, holds):
    ref = np.zeros((N, 6)) + [0.5, 0, 0.45, 0, 0, 0]
    xi = ref.copy()
    xi[N // 2, 2] -= 0.05 if holds else 0.1
    return [run_file(tmp, "lift", "ha-pastil", xi=xi, xi_ref=ref)], None


def lift_costs_smooth(tmp, holds):
    c_s = list(np.linspace(0.01, 0.03, 11)) if holds else list(np.linspace(0.03, 0.01, 11))
    return [run_file(tmp, "lift", "ha-pastil", curve={"total": decay(1, 0.2, 0.5), "c_mse": decay(0.2, 0.05, 0.5),
                                                       "c_maxz": decay(0.3, 0.1, 0.5), "c_s": c_s})], None


def lift_position_only_nothing(tmp, holds):
    return [run_file(tmp, "lift", "position-only", curve={"total": [0.5, 0.49 if holds else 0.3]})], None


def lift_mean_var_without_stiffness(tmp, holds):
    # weights (1, 1, 1): a third of c_s is in the total
    runs = [run_file(tmp, "lift", lr, curve={"total": [0.6, v], "c_s": [0.3, 0.6]})
            for lr, v in (("pastil", 0.25), ("ha-pastil", 0.24))]
    return runs + [run_file(tmp, "lift", "mean-var", curve={"total": [0.6, 0.5 if holds else 0.2],
                                                             "c_s": [0.3, 0.6]})], None


def penalty_curve(last_penalised, n=16):
    return {"total": [1.0] * n, "penalty": [0.5 if i <= last_penalised else 0.0 for i in range(n)]}


def reuse_capture(tmp, holds):
    # the switch is after round 5: from update 8 on no penalty may remain
    return [run_file(tmp, "reuse", lr, seed=s, curve=penalty_curve(7 if holds or s == 0 else 10))
            for lr in ("ha-pastil", "pastil") for s in range(2)], None


def reuse_ha_better(tmp, holds):
    values = {"ha-pastil": [0.10, 0.12, 0.11], "pastil": [0.30, 0.31, 0.29] if holds else [0.10, 0.13, 0.12]}
    return finals(tmp, "reuse", values), None


def reuse_stiffness_contact(tmp, holds):
    events = (("contact_start", 1.0), ("contact_end", 3.0))
    k = profile(1.4 if holds else 4.5, width=0.4)
    return [run_file(tmp, "reuse", "ha-pastil", stiffness=k, events=events)], None


def final_penalties(tmp, learner, penalties, variant="default"):
    return [run_file(tmp, "reuse", learner, variant, s, {"total": [1.0, 0.5 + p], "penalty": [0.5, p]})
            for s, p in enumerate(penalties)]


def reuse_position_only_unreliable(tmp, holds):
    return final_penalties(tmp, "position-only", [0.5, 0.0] if holds else [0.0, 0.0]), None


def reuse_mean_var_no_capture(tmp, holds):
    return final_penalties(tmp, "mean-var", [0.5, 0.5] if holds else [0.5, 0.0]), None


def high_init_early_stiffness(tmp, holds):
    k = np.full((N, 3), 1000.0 if holds else 500.0)
    k[N // 2:, 1] = 400.0
    return [run_file(tmp, "reuse", "ha-pastil", "high-initial-stiffness", stiffness=k)], None


def high_init_slower(tmp, holds):
    return [run_file(tmp, "reuse", "ha-pastil", "high-initial-stiffness", curve=penalty_curve(13 if holds else 6)),
            run_file(tmp, "reuse", "ha-pastil", curve=penalty_curve(7))], None


def high_init_cost(tmp, holds):
    # weights (2, 1, 1): a quarter of c_s is in the total; less c_s both end at 0.2 when it holds
    high = {"total": [1.0, 0.45], "c_s": [0.0, 1.0 if holds else 0.2]}
    return [run_file(tmp, "reuse", "ha-pastil", "high-initial-stiffness", curve=high),
            run_file(tmp, "reuse", "ha-pastil", curve={"total": [1.0, 0.25], "c_s": [0.0, 0.2]})], None


def no_stiffness_penalty(tmp, holds):
    return final_penalties(tmp, "ha-pastil", [0.0, 0.5 if holds else 0.0], "no-stiffness-learning"), None


def stiffness_learning_better(tmp, holds):
    return [run_file(tmp, "reuse", "ha-pastil", curve={"total": [1.0, 0.15]}),
            run_file(tmp, "reuse", "ha-pastil", "no-stiffness-learning",
                     curve={"total": [1.0, 0.3 if holds else 0.1]})], None


def table_5_4_order(tmp, holds):
    def ev(total):
        return ExecutionRecord(pose=np.zeros((N, 6)), stiffness=np.full((N, 3), 50.0), cost={"total": total})
    evaluations = {"constant_50": ev(0.16), "constant_1500": ev(0.28 if holds else 0.1)}
    return [run_file(tmp, "reuse", "ha-pastil", "constant-stiffness-eval", curve={"total": [1.0, 0.15]},
                     evaluations=evaluations)], None


def repeatability(tmp, holds):
    reference = np.zeros((50, 6))
    reference[:, 0] = np.linspace(0.4, 0.6, 50)
    variance = np.full((50, 6), (1e-5 if holds else 1e-2) ** 2)
    return [], study_file(tmp, "repeatability", reference=reference, variance=variance)


def impulse_leak(tmp, holds):
    difference = np.zeros((50, 6))
    difference[10] = [0.05, 0.002, 0.003, 0.01, 0.02, 0.005 if holds else 1e-5]
    return [], study_file(tmp, "impulse", difference=difference)


def oracle_follows(tmp, holds):
    t = np.linspace(0, 5, 50)
    nc = np.full(50, 0.2)
    corr = nc - 0.05 * t / 5
    if not holds:
        corr[30] = 0.25
    return [], study_file(tmp, "oracle", t_s=t, distance_nc_m=nc, distance_corr_m=corr)


def interaction(tmp, *, floor_share_297, pose_ratio):
    """Deviations F/K (pose 1) and ratio F/K (pose 2), capped by a floor 0.4 m away; 297 N reaches the given share."""
    rows = []
    for pose, ratio in ((0, 1.0), (1, pose_ratio)):
        for k in (50.0, 500.0, 1500.0):
            for f in (10.0, 100.0, 297.0, 500.0):
                dev = 0.4 * floor_share_297 if f == 297.0 else min(ratio * f / k, 0.4) if f != 500.0 else 0.4
                rows.append((f, k, pose, dev))
    f, k, pose, dev = map(np.array, zip(*rows))
    return [], study_file(tmp, "interaction-forces", force_n=f, stiffness_n_per_m=k, pose=pose.astype(np.int64),
                          max_deviation_m=dev, unstable=np.zeros(len(f), bool))


CASES = {
    "push-lowest": lowest_case("push"),
    "push-significance": significance_case("push"),
    "push-stiffness-profile": push_stiffness_profile,
    "push-costs-settle": push_costs_settle,
    "push-mean-var-stiffness": push_mean_var_stiffness,
    "lift-lowest": lowest_case("lift"),
    "lift-significance": significance_case("lift"),
    "lift-z-reference": lift_z_reference,
    "lift-z-stiffness": lift_z_stiffness,
    "lift-max-deviation": lift_max_deviation,
    "lift-costs-smooth": lift_costs_smooth,
    "lift-position-only-nothing": lift_position_only_nothing,
    "lift-mean-var-without-stiffness": lift_mean_var_without_stiffness,
    "reuse-capture": reuse_capture,
    "reuse-ha-better": reuse_ha_better,
    "reuse-stiffness-contact": reuse_stiffness_contact,
    "reuse-position-only-unreliable": reuse_position_only_unreliable,
    "reuse-mean-var-no-capture": reuse_mean_var_no_capture,
    "high-init-early-stiffness": high_init_early_stiffness,
    "high-init-slower": high_init_slower,
    "high-init-cost": high_init_cost,
    "no-stiffness-penalty": no_stiffness_penalty,
    "stiffness-learning-better": stiffness_learning_better,
    "table-5.4-order": table_5_4_order,
    "repeatability": repeatability,
    "impulse-leak": impulse_leak,
    "oracle-follows": oracle_follows,
    "interaction-floor": lambda tmp, holds: interaction(tmp, floor_share_297=0.95 if holds else 0.5, pose_ratio=1.5),
    "interaction-second-pose": lambda tmp, holds: interaction(tmp, floor_share_297=1.0,
                                                              pose_ratio=1.5 if holds else 1.0),
}


def test_every_registered_claim_has_its_two_cases():
    assert list(CASES) == list(CLAIMS)


@pytest.mark.parametrize("claim_id", list(CASES))
def test_a_claim_tells_the_case_where_it_holds_from_the_one_where_it_fails(claim_id, tmp_path):
    for holds in (True, False):
        folder = tmp_path / str(holds)
        folder.mkdir()
        runs, studies = CASES[claim_id](folder, holds)
        (verdict,) = evaluate(runs, studies, claims=[claim_id])
        assert verdict.status == (SUPPORTED if holds else NOT_SUPPORTED), verdict.line()
        assert verdict.numbers  # the numbers it decided on are reported


def test_a_claim_without_its_data_is_not_computable_and_names_what_is_missing(tmp_path):
    # only the HA-PASTIL runs of the lowest-cost claim's Push cell: the other learners are missing
    runs, _ = lowest_case("push")(tmp_path, True)
    verdicts = {v.claim.id: v for v in evaluate([p for p in runs if "ha-pastil" in p.name])}
    assert verdicts["push-lowest"].status == NOT_COMPUTABLE
    assert verdicts["push-lowest"].reason == "needs default push runs of pastil"
    assert verdicts["repeatability"].reason.startswith("needs the repeatability study's file")
    assert all(v.status != SUPPORTED for v in verdicts.values())


def test_a_seed_missing_from_one_learner_is_left_out_of_the_t_test_not_made_nan(tmp_path):
    # PASTIL's seed 3 unstable (no file): the test compares HA-PASTIL's 4 seeds with PASTIL's 3, as Table 5.3 does
    ha, pastil = [0.10, 0.12, 0.11, 0.13], [0.20, 0.23, 0.21]
    runs = finals(tmp_path, "reuse", {"ha-pastil": ha, "pastil": pastil})
    (verdict,) = evaluate(runs, claims=["reuse-ha-better"])
    # Welch's t and Welch-Satterthwaite's degrees of freedom, written out
    vx, vy = np.var(pastil, ddof=1) / 3, np.var(ha, ddof=1) / 4
    t = (np.mean(pastil) - np.mean(ha)) / np.sqrt(vx + vy)
    dof = (vx + vy) ** 2 / (vx ** 2 / 2 + vy ** 2 / 3)
    assert verdict.numbers["p"] == pytest.approx(2 * stats.t.sf(abs(t), dof), rel=1e-12)
    assert verdict.status == SUPPORTED


def test_two_files_of_one_seed_are_refused_not_averaged(tmp_path):
    runs, _ = lowest_case("push")(tmp_path, True)
    (tmp_path / "copy").mkdir()
    twin = run_file(tmp_path / "copy", "push", "pastil", seed=0, curve={"total": [1.0, 0.9]})
    with pytest.raises(DataFileError, match="both push/pastil/default seed 0"):
        evaluate(runs + [twin], claims=["push-lowest"])


def test_the_report_and_the_scorecard_files_group_every_claim_by_section(tmp_path):
    verdicts = evaluate([])
    text = report(verdicts)
    assert text.index("Push (5.1):") < text.index("Lift (5.2):") < text.index("Appendix C:")
    assert text.endswith(f"0 supported, 0 not supported, {len(CLAIMS)} not computable")
    csv, md = write_scorecard(verdicts, tmp_path)
    assert csv.read_text().count("\n") == len(CLAIMS) + 1 and "| push-lowest |" in md.read_text()
