"""Qualitative claims of chapter 5 on short runs of our own data (never the thesis's numbers).

Shortened (fewer rounds, fewer seeds) to stay within a minute; `pastil run` with the defaults gives the full runs.
"""

import numpy as np
import pytest

from pastil.run import resolve_config, run_experiment

#: Simulates whole runs or sweeps: the full tier only (`make test`), not `make test-fast`.
pytestmark = pytest.mark.slow


def _run(task, learner="ha-pastil", seed=0, rounds=5, assignments=()):
    return run_experiment(task, learner, resolve_config(task, learner, rounds=rounds, assignments=assignments), seed)


def test_lift_learns_more_z_stiffness_after_the_mass_change_and_keeps_its_reference():
    rec = _run("lift", rounds=5)
    t = rec.t_s
    k_z = rec.final.stiffness[:, 2]
    before = k_z[(t > 0.5) & (t < 1.5)].mean()
    after = k_z[(t > 2.0) & (t < 5.0)].mean()
    assert after > before > rec.config["policy"]["initial_stiffness_n_per_m"]
    # The reference's height moves little compared with the sag the stiffness has to hold (section 5.2.1).
    z_ref = rec.rounds[-1].nc.reference[:, 2]
    z_ref0 = rec.rounds[0].nc.reference[:, 2]
    sag0 = np.abs(rec.rounds[0].nc.pose[:, 2] - 0.45).max()
    assert np.abs(z_ref - z_ref0).max() < 0.5 * sag0
    assert rec.final.cost["total"] < rec.rounds[0].nc.cost["total"]


def test_push_cost_after_the_last_round_is_lower_than_in_round_zero_for_most_seeds():
    improved = [(_r := _run("push", seed=s, rounds=4)).final.cost["total"] < _r.rounds[0].nc.cost["total"]
                for s in range(3)]
    assert sum(improved) >= 2


def test_reuse_final_task_cost_comes_down_after_the_oracle_switches():
    rec = _run("reuse", rounds=7, assignments=["task.switch_after_rounds=2"])
    costs = [r.nc.cost["total"] for r in rec.rounds] + [rec.final.cost["total"]]
    assert min(costs[4:]) < costs[2]
