"""The tuning procedure: equal effort per learner, and the choice of the best candidate (no simulation)."""

import numpy as np
import pandas as pd
import pytest

from pastil.learning import LEARNERS, learner_config
from pastil.tuning import CANDIDATES, best, tune


def test_every_learner_gets_the_same_number_of_candidates_of_its_own_fields():
    assert set(CANDIDATES) == set(LEARNERS)
    assert len({len(c) for c in CANDIDATES.values()}) == 1
    for name, candidates in CANDIDATES.items():
        for overrides in candidates:
            learner_config(name, overrides)  # every key is a field of that learner's configuration


def test_best_picks_the_lowest_mean_relative_cost_over_tasks_and_counts_failures_as_worst():
    rows = []
    for cand, per_task in enumerate([(0.5, 0.9), (0.6, 0.6), (0.1, np.inf)]):
        for task, score in zip(("push", "lift"), per_task):
            rows.append({"learner": "pastil", "candidate": cand, "task": task, "seed": 1000,
                         "learner.beta": [0.5, 1.0, 2.0][cand], "relative_final_cost": score})
    chosen = best(pd.DataFrame(rows))
    # means: 0.7, 0.6, inf -> candidate 1
    assert chosen.loc["pastil", "candidate"] == 1 and chosen.loc["pastil", "learner.beta"] == 1.0
    assert chosen.loc["pastil", "score"] == pytest.approx(0.6)


def test_unknown_learner_is_refused():
    with pytest.raises(ValueError, match="no tuning candidates"):
        tune(["coach"], ["push"])
