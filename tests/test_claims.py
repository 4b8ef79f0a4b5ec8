"""Claims are computed from the files: the same check flips when the data does."""

import dataclasses

import pytest
from test_dataset import synthetic_run

from analysis.claims import check
from pastil.dataset import write_run


def _files(tmp_path, costs):
    paths = []
    for learner, total in costs.items():
        for seed in range(3):
            base = synthetic_run(n_rounds=1, n_samples=120, n_features=10, seed=seed)
            final = dataclasses.replace(base.final, cost={"total": total + 0.001 * seed, "c_s": 0.01})
            run = dataclasses.replace(base, task="push", learner=learner, seed=seed, final=final)
            paths.append(write_run(tmp_path / f"{learner}_{seed}.h5", run))
    return paths


@pytest.mark.parametrize("costs, holds", [({"ha-pastil": 0.2, "pastil": 0.3}, True),
                                          ({"ha-pastil": 0.3, "pastil": 0.2}, False)])
def test_lowest_cost_claim_follows_the_data(tmp_path, costs, holds):
    claims = {c.text: c for c in check(_files(tmp_path, costs))}
    lowest = claims["HA-PASTIL has the lowest final cost on every task"]
    assert lowest.holds is holds and "push: lowest" in lowest.evidence
    significance = claims["HA-PASTIL vs PASTIL: not significant on Push and Lift, significant on Reuse"]
    assert significance.holds is False  # 0.1 apart with a spread of 0.001: significant on Push
    assert claims["repeatability (Fig. B.1)"].holds is None  # no study file given: not checked, not invented
