"""Tables 5.1-5.3 recomputed here from the raw final costs of synthetic run files."""

import dataclasses

import numpy as np
import pytest
from scipy import stats

from analysis.tables import comparison, final_costs, write_tables
from pastil.dataset import write_run
from test_dataset import synthetic_run


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs")
    rng = np.random.default_rng(5)
    paths, costs = [], {}
    for learner, mean in (("ha-pastil", 0.2), ("pastil", 0.3)):
        for seed in range(4):
            base = synthetic_run(n_rounds=1, n_samples=120, n_features=10, seed=seed)
            total = float(mean + rng.normal(0, 0.02))
            final = dataclasses.replace(base.final, cost={"total": total, "c_y": total / 2})
            run = dataclasses.replace(base, task="push", learner=learner, seed=seed, final=final)
            paths.append(write_run(out / f"{learner}_{seed}.h5", run))
            costs.setdefault(learner, []).append(total)
    return paths, costs


def test_table_numbers_are_the_mean_std_welch_p_and_effect_size_of_the_raw_costs(files):
    paths, costs = files
    table = comparison(final_costs(paths), "push").set_index("learner")
    ha, pa = np.array(costs["ha-pastil"]), np.array(costs["pastil"])
    assert table.loc["pastil", "final_cost"] == pytest.approx(pa.mean())
    assert table.loc["pastil", "std"] == pytest.approx(pa.std(ddof=1))
    assert table.loc["pastil", "percent_of_ha_pastil"] == pytest.approx(100 * pa.mean() / ha.mean())
    assert table.loc["pastil", "p_welch"] == pytest.approx(stats.ttest_ind(pa, ha, equal_var=False).pvalue)
    pooled = np.sqrt((pa.var(ddof=1) + ha.var(ddof=1)) / 2)  # equal group sizes
    assert table.loc["pastil", "cohens_d"] == pytest.approx((pa.mean() - ha.mean()) / pooled)
    assert table.index[0] == "ha-pastil" and np.isnan(table.loc["ha-pastil"].get("p_welch", np.nan))


def test_tables_are_written_as_csv_and_markdown_and_missing_tasks_are_named(files, tmp_path, capsys):
    paths, _ = files
    written = {p.name for p in write_tables(paths, tmp_path)}
    assert written == {"table_5_1.csv", "table_5_1.md", "learning_curves.csv", "learning_curves.md"}
    out = capsys.readouterr().out
    assert "skip table_5_2: needs default lift runs" in out and "skip table_5_4" in out
    assert (tmp_path / "table_5_1.md").read_text().startswith("| learner | n_seeds | final_cost")


def test_groups_without_spread_get_no_p_value():
    import pandas as pd

    final = pd.DataFrame({"task": "reuse", "learner": ["ha-pastil"] * 2 + ["pastil"] * 2, "seed": [0, 1, 0, 1],
                          "total": [0.2, 0.2, 0.3, 0.3]})
    row = comparison(final, "reuse").set_index("learner").loc["pastil"]
    assert np.isnan(row["p_welch"]) and np.isnan(row["cohens_d"]) and row["percent_of_ha_pastil"] == pytest.approx(150)


def test_table_5_4_averages_each_stiffness_evaluation_over_seeds(tmp_path):
    from analysis.tables import stiffness_comparison

    paths, totals = [], {"evaluations/constant_50": [], "final": [], "evaluations/constant_1500": []}
    for seed in range(3):
        base = synthetic_run(n_rounds=1, n_samples=120, n_features=10, seed=seed)
        cost = lambda v: {"total": v, "c_y": v / 2, "c_t": 0.1, "penalty": 0.0, "c_s": v / 4}  # noqa: E731
        low, learned, high = 0.15 + 0.01 * seed, 0.14 + 0.02 * seed, 0.28
        evaluations = {"constant_50": dataclasses.replace(base.final, cost=cost(low)),
                       "constant_1500": dataclasses.replace(base.final, cost=cost(high))}
        run = dataclasses.replace(base, task="reuse", learner="ha-pastil", variant="constant-stiffness-eval",
                                  seed=seed, final=dataclasses.replace(base.final, cost=cost(learned)),
                                  evaluations=evaluations)
        paths.append(write_run(tmp_path / f"run_{seed}.h5", run))
        for label, v in zip(totals, (low, learned, high)):
            totals[label].append(v)
    table = stiffness_comparison(paths).set_index("component")
    assert table.loc["total", "learned mean"] == pytest.approx(np.mean(totals["final"]))
    assert table.loc["total", "learned sd"] == pytest.approx(np.std(totals["final"], ddof=1))
    assert table.loc["c_s", "high (1500 N/m) mean"] == pytest.approx(0.07)
    assert table.loc["total", "low (50 N/m) mean"] == pytest.approx(0.16) and table.n_seeds.max() == 3


def test_learning_curve_summary_shows_a_curve_that_turns_back_up(tmp_path):
    # Two seeds of three rounds and a final execution: (0.5, 0.2, 0.3, 0.4) and (0.6, 0.3, 0.1, 0.2).
    from analysis.tables import learning_curves

    paths = []
    for seed, curve in enumerate(((0.5, 0.2, 0.3, 0.4), (0.6, 0.3, 0.1, 0.2))):
        base = synthetic_run(n_rounds=3, n_samples=60, n_features=10, seed=seed)
        rounds = tuple(dataclasses.replace(r, nc=dataclasses.replace(r.nc, cost={"total": c}))
                       for r, c in zip(base.rounds, curve))
        run = dataclasses.replace(base, task="push", learner="pastil", seed=seed, rounds=rounds,
                                  final=dataclasses.replace(base.final, cost={"total": curve[-1]}))
        paths.append(write_run(tmp_path / f"{seed}.h5", run))
    row = learning_curves(paths).iloc[0]
    assert row.first_cost == pytest.approx(0.55) and row.final_cost == pytest.approx(0.3)
    assert row.best_cost == pytest.approx(0.15) and row.best_round == pytest.approx(1.5)
    assert row.mean_curve_best_round == 2  # the seed-mean curve 0.55, 0.25, 0.2, 0.3
    assert row.mean_over_curve == pytest.approx((1.4 + 1.2) / 8)
    assert row.turn == pytest.approx(0.15)  # the last lies 0.2 and 0.1 above the best
