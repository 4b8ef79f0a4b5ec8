"""The claims of the ablations on the Policy Reuse Push task (section 5.3.3, Table 5.4)."""

from __future__ import annotations

import numpy as np

from analysis.claims.measures import learned_profile, without_stiffness
from analysis.claims.registry import register
from analysis.claims.reuse import penalised

claim = register("Ablations (5.3.3)")
HIGH, NONE = "high-initial-stiffness", "no-stiffness-learning"


@claim("high-init-early-stiffness", "5.3.3",
       "With high initial stiffness, the stiffness remains at the initial value during the first part of the task; "
       "the algorithm did manage to lower it in the second half",
       "seed-mean learned K_y of HA-PASTIL (high-initial-stiffness): first third's mean within 20 % of the initial "
       "stiffness, second half's mean below 80 % of it")
def high_init_early_stiffness(ev):
    t, k, finals = learned_profile(ev, "reuse", "ha-pastil", axis=1, variant=HIGH)
    k0 = ev.initial_stiffness(finals[0][0])
    first, second = float(k[t < t[-1] / 3].mean()), float(k[t >= t[-1] / 2].mean())
    return bool(abs(first - k0) <= 0.2 * k0 and second < 0.8 * k0), {
        "initial (N/m)": k0, "first third (N/m)": first, "second half (N/m)": second}


def _last_penalised(ev, variant: str) -> float:
    # the last update whose execution got the penalty, -1 when none did; mean over seeds
    pen = penalised(ev, "ha-pastil", variant)
    last = [cols[-1] if (cols := pen.columns[row]).size else -1 for row in pen.to_numpy()]
    return float(np.mean(last))


@claim("high-init-slower", "5.3.3",
       "The high-stiffness initialised algorithm learns slower, and also retains some of the penalty until almost "
       "the last trial",
       "HA-PASTIL's last penalised update (mean over seeds, -1 if none) comes later with high initial stiffness "
       "than by default")
def high_init_slower(ev):
    high, default = _last_penalised(ev, HIGH), _last_penalised(ev, "default")
    return high > default, {"last penalised update, high": high, "last penalised update, default": default}


@claim("high-init-cost", "5.3.3",
       "Due to the higher stiffnesses, the total cost is higher, even at the end; if the stiffness-cost is removed, "
       "the final performance is comparable",
       "HA-PASTIL's mean final cost higher with high initial stiffness than by default; less weighted c_s, within "
       "25 % of default's")
def high_init_cost(ev):
    total = {v: float(ev.final("reuse", ["ha-pastil"], v)["ha-pastil"].mean()) for v in (HIGH, "default")}
    bare = {v: float(without_stiffness(ev, "reuse", "ha-pastil", v).mean()) for v in (HIGH, "default")}
    holds = total[HIGH] > total["default"] and abs(bare[HIGH] - bare["default"]) <= 0.25 * bare["default"]
    return holds, {"final, high": total[HIGH], "final, default": total["default"],
                   "less c_s, high": bare[HIGH], "less c_s, default": bare["default"]}


@claim("no-stiffness-penalty", "5.3.3",
       "Without stiffness learning, the algorithm is not able to learn to consistently push the box off of the "
       "table within the 15 trials (a penalty in the last trial)",
       "no-stiffness-learning HA-PASTIL: the final execution has the penalty in at least one seed")
def no_stiffness_penalty(ev):
    final = penalised(ev, "ha-pastil", NONE).iloc[:, -1]
    return bool(final.any()), {"seeds penalised": int(final.sum()), "seeds": len(final)}


@claim("stiffness-learning-better", "5.3.3", "The algorithm performs better with stiffness learning, than without",
       "default HA-PASTIL's mean final cost below no-stiffness-learning's")
def stiffness_learning_better(ev):
    means = {v: float(ev.final("reuse", ["ha-pastil"], v)["ha-pastil"].mean()) for v in ("default", NONE)}
    return means["default"] < means[NONE], {"with": means["default"], "without": means[NONE]}


@claim("table-5.4-order", "5.3.3, 5.4",
       "The learned stiffness obtains the lowest cost, an improvement over a static-low and a static-high stiffness "
       "(Table 5.4: learned < low < high)",
       "the learned Reuse trajectory of HA-PASTIL, mean final cost: learned < constant 50 N/m < constant 1500 N/m")
def table_5_4_order(ev):
    variant = "constant-stiffness-eval"
    cost = {name: float(ev.final("reuse", ["ha-pastil"], variant, label=label)["ha-pastil"].mean())
            for name, label in (("learned", "final"), ("low", "evaluations/constant_50"),
                                ("high", "evaluations/constant_1500"))}
    return cost["learned"] < cost["low"] < cost["high"], cost
