"""The Push-turn analysis takes each round's Y update apart exactly: by segment, and Away by the oracle's sign."""

import dataclasses
import shutil

import numpy as np
import pytest

from analysis.push_turn import fig_push_turn, turn_table, write_turn_table
from pastil.dataset import write_run
from test_dataset import synthetic_run


def test_the_y_update_is_split_by_segment_and_oracle_sign_and_sums_to_the_whole(tmp_path):
    base = synthetic_run(n_rounds=3, n_samples=300, n_features=10, seed=2)
    rng = np.random.default_rng(0)
    rounds = []
    for r in base.rounds:
        segment = rng.integers(0, 5, r.update.segment.shape).astype(np.int8)
        force = r.corr.teacher_force_n.copy()
        force[:, 1] = rng.normal(0, 10, len(force))
        rounds.append(dataclasses.replace(r, update=dataclasses.replace(r.update, segment=segment),
                                          corr=dataclasses.replace(r.corr, teacher_force_n=force)))
    run = dataclasses.replace(base, task="push", learner="ha-pastil", rounds=tuple(rounds),
                              segment_names=("Beyond", "Towards", "Away", "None", "Uninitialized"))
    path = write_run(tmp_path / "push.h5", run)
    table = turn_table([path])
    assert list(table["round"]) == [0, 1, 2]
    for row, r in zip(table.itertuples(), rounds):
        parts = table.loc[row.Index, [c for c in table.columns if c.startswith("dP_y ")]]
        assert parts.sum() == pytest.approx(r.update.dP[:, 1].sum(), abs=1e-12)
        away = r.update.segment[:, 1] == 2
        braking = r.update.dP[away & (r.corr.teacher_force_n[:, 1] < 0), 1].sum()
        assert table.loc[row.Index, "dP_y Away, oracle braking"] == pytest.approx(braking, abs=1e-12)
        assert table.loc[row.Index, "cost_total"] == r.nc.cost["total"]
    assert [p.suffix for p in fig_push_turn([path], tmp_path)] == [".png", ".pdf"]
    # the table names the run, not the folder it lies in
    (tmp_path / "elsewhere").mkdir()
    moved = shutil.copy2(path, tmp_path / "elsewhere" / "push.h5")
    here, there = write_turn_table([path], tmp_path / "a")[0], write_turn_table([moved], tmp_path / "b")[0]
    assert here.read_bytes() == there.read_bytes()


def test_runs_of_other_tasks_or_learners_are_left_out(tmp_path):
    run = dataclasses.replace(synthetic_run(n_rounds=1, n_samples=100, n_features=5), task="lift", learner="pastil")
    assert turn_table([write_run(tmp_path / "lift.h5", run)]).empty
