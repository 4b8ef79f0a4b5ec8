"""The tuning procedure: the shared grid of the rule learners, the baselines' own candidates, the seeds, the
profile, and the choice of the best candidate (no simulation: the per-run scorer is replaced by a fake)."""

import importlib.util
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from pastil.experiments import tuning
from pastil.experiments.tuning import CANDIDATES, MIN_TUNING_SEED, SHARED, TUNING_SEEDS, best, tune
from pastil.learning import LEARNERS, learner_config

TASKS = ("push", "lift", "reuse")


def _fake_scorer(relative):
    """A scorer returning ``relative(learner, overrides, task, seed)`` as the relative final cost of a run whose
    round-0 cost is 2 (so a task's final cost is twice it)."""

    def score(job):
        rel = relative(job.learner, job.overrides, job.task, job.seed)
        return job.row() | {"round0_cost": 2.0, "final_cost": 2.0 * rel, "relative_final_cost": rel,
                            "failure": "" if np.isfinite(rel) else "unstable"}
    return score


def _rule_learners_disagree(learner, o, task, seed):
    """PASTIL is best at (1000, 2): 0.30; HA-PASTIL at (4000, 0.5): 0.20; their mean is lowest at (2000, 1)."""
    if "alpha_n_per_m2" not in o:  # baselines: position-only best at beta 1.5, mean-var at 0.003
        target = 1.5 if learner == "position-only" else 0.003
        value = o.get("beta", o.get("stiffness_variance_n_m"))
        return 0.5 + abs(np.log(value / target)) + 0.001 * (seed - 1000)
    a, b = o["alpha_n_per_m2"], o["beta"]
    table = {
        "pastil": {(1000.0, 2.0): 0.30, (2000.0, 1.0): 0.40, (4000.0, 0.5): 0.90},
        "ha-pastil": {(1000.0, 2.0): 0.90, (2000.0, 1.0): 0.35, (4000.0, 0.5): 0.20},
    }[learner]
    return table.get((a, b), 1.0) + 0.001 * (seed - 1000)


@pytest.fixture
def fake(monkeypatch):
    def install(relative):
        monkeypatch.setattr(tuning, "score_run", _fake_scorer(relative))
    return install


def test_candidates_are_fields_of_each_learner_and_the_rule_learners_share_one_grid():
    assert set(CANDIDATES) == set(LEARNERS)
    for name, candidates in CANDIDATES.items():
        for overrides in candidates:
            learner_config(name, overrides)  # every key is a field of that learner's configuration
    assert CANDIDATES["pastil"] == CANDIDATES["ha-pastil"] and set(SHARED) == {"pastil", "ha-pastil"}
    assert len(CANDIDATES["pastil"]) == 15
    assert len(CANDIDATES["position-only"]) == len(CANDIDATES["mean-var"]) == 6


def test_alpha_grid_spans_250_to_4000_times_three_betas():
    alphas = sorted({c["alpha_n_per_m2"] for c in CANDIDATES["pastil"]})
    betas = sorted({c["beta"] for c in CANDIDATES["pastil"]})
    assert alphas[0] == 250.0 and alphas[-1] == 4000.0 and len(alphas) >= 5
    assert betas == [0.5, 1.0, 2.0]
    assert {(c["alpha_n_per_m2"], c["beta"]) for c in CANDIDATES["pastil"]} == {(a, b) for a in alphas for b in betas}


def test_the_none_threshold_is_common_and_the_learners_default():
    thresholds = {c["none_threshold_m"] for name in SHARED for c in CANDIDATES[name]}
    assert thresholds == {tuning.NONE_THRESHOLD_M}
    for name in LEARNERS:
        assert learner_config(name).none_threshold_m == tuning.NONE_THRESHOLD_M


def test_tuning_seeds_are_several_and_disjoint_from_the_reported_seeds():
    assert len(TUNING_SEEDS) >= 3
    assert not set(TUNING_SEEDS) & set(range(100))
    assert min(TUNING_SEEDS) >= MIN_TUNING_SEED >= 100
    with pytest.raises(ValueError, match=">= 1000"):
        tune(["pastil"], ["push"], [5, 1000])


def test_shared_candidate_is_the_argmin_of_the_mean_over_both_learners_and_each_separate_best_is_reported(fake):
    fake(_rule_learners_disagree)
    table = tune(["pastil", "ha-pastil"], TASKS)
    assert len(table) == 2 * 15 * len(TASKS) * len(TUNING_SEEDS)
    chosen = best(table)
    for name in SHARED:
        shared = chosen.loc[(name, "shared")]
        assert (shared["learner.alpha_n_per_m2"], shared["learner.beta"]) == (2000.0, 1.0)
        assert shared["default"]
        assert shared["score"] == pytest.approx((0.40 + 0.35) / 2 + 0.001)  # seeds 1000..1002: +0.001 on average
    assert chosen.loc[("pastil", "shared"), "learner_score"] == pytest.approx(0.401)
    separate = {name: chosen.loc[(name, "separate")] for name in SHARED}
    assert (separate["pastil"]["learner.alpha_n_per_m2"], separate["pastil"]["learner.beta"]) == (1000.0, 2.0)
    assert (separate["ha-pastil"]["learner.alpha_n_per_m2"], separate["ha-pastil"]["learner.beta"]) == (4000.0, 0.5)
    assert not separate["pastil"]["default"] and not separate["ha-pastil"]["default"]
    assert separate["ha-pastil"]["score"] == pytest.approx(0.201)


def test_baselines_pick_their_own_best_from_their_own_candidates(fake):
    fake(_rule_learners_disagree)
    chosen = best(tune(list(CANDIDATES), ["push", "lift"], [1000, 1001]))
    assert chosen.loc[("position-only", "own"), "learner.beta"] == 1.5
    assert chosen.loc[("mean-var", "own"), "learner.stiffness_variance_n_m"] == 0.003
    assert not {("position-only", "shared"), ("mean-var", "shared")} & set(chosen.index)
    assert "learner.alpha_n_per_m2" not in chosen.loc[("position-only", "own")].dropna()


def test_best_picks_the_lowest_mean_relative_cost_over_tasks_and_counts_failures_as_worst():
    rows = []
    for cand, per_task in enumerate([(0.5, 0.9), (0.6, 0.6), (0.1, np.inf)]):
        for task, score in zip(("push", "lift"), per_task):
            rows.append({"learner": "position-only", "candidate": cand, "task": task, "seed": 1000,
                         "learner.beta": [0.5, 1.0, 2.0][cand], "relative_final_cost": score})
    chosen = best(pd.DataFrame(rows)).loc[("position-only", "own")]
    # means: 0.7, 0.6, inf -> candidate 1
    assert chosen["candidate"] == 1 and chosen["learner.beta"] == 1.0
    assert chosen["score"] == pytest.approx(0.6)


def test_tasks_weigh_the_same_whatever_their_number_of_seeds():
    rows = [{"learner": "position-only", "candidate": c, "task": t, "seed": s, "learner.beta": b,
             "relative_final_cost": v}
            for c, b, push, lift in [(0, 0.5, 0.2, 0.9), (1, 1.0, 0.5, 0.5)]
            for t, v, seeds in [("push", push, (1000, 1001, 1002)), ("lift", lift, (1000,))] for s in seeds]
    # a mean over rows would give candidate 0 (0.375 against 0.5); over tasks it is 0.55 against 0.5
    assert best(pd.DataFrame(rows)).loc[("position-only", "own"), "candidate"] == 1


def test_a_failure_of_one_rule_learner_rules_the_shared_candidate_out(fake):
    def relative(learner, o, task, seed):
        if learner == "ha-pastil" and (o["alpha_n_per_m2"], o["beta"]) == (2000.0, 1.0) and task == "reuse":
            return np.inf
        return _rule_learners_disagree(learner, o, task, seed)
    fake(relative)
    chosen = best(tune(["pastil", "ha-pastil"], TASKS, [1000]))
    assert chosen.loc[("pastil", "shared"), "learner.alpha_n_per_m2"] != 2000.0


def test_profile_reaches_resolve_config_and_is_written_in_the_outputs(monkeypatch, tmp_path):
    import pastil.config.run_config
    import pastil.run

    seen = []

    def resolve_config(task, learner, variant="default", *, profile="default", toml_path=None, assignments=(),
                       rounds=None):
        seen.append((profile, rounds, tuple(assignments)))
        return SimpleNamespace(profile=profile)

    def run_experiment(task, learner, cfg, seed, **_):
        cost = lambda total: SimpleNamespace(cost={"total": total})  # noqa: E731
        return SimpleNamespace(rounds=[SimpleNamespace(nc=cost(2.0))], final=cost(0.5))

    monkeypatch.setattr(pastil.config.run_config, "resolve_config", resolve_config)
    monkeypatch.setattr(pastil.run, "run_experiment", run_experiment)
    table = tune(["pastil", "mean-var"], ["push"], [1000], profile="thesis", assignments=["task.duration_s=2.5"],
                 rounds=1, out=tmp_path)
    assert {p for p, _, _ in seen} == {"thesis"} and len(seen) == 15 + 6
    assert all(r == 1 and "task.duration_s=2.5" in a and any(x.startswith("learner.") for x in a) for _, r, a in seen)
    assert table.relative_final_cost.eq(0.25).all() and table.round0_cost.eq(2.0).all()
    written = pd.read_csv(tmp_path / "tuning.csv")
    assert set(written.profile) == {"thesis"} and set(written["task.duration_s"]) == {2.5}
    assert {"learner", "candidate", "task", "seed", "learner.alpha_n_per_m2", "learner.beta",
            "learner.none_threshold_m", "round0_cost", "final_cost", "relative_final_cost",
            "failure"} <= set(written.columns)
    assert set(pd.read_csv(tmp_path / "best.csv").profile) == {"thesis"}


def test_unknown_profile_learner_and_clashing_set_are_refused():
    with pytest.raises(ValueError, match="no tuning candidates"):
        tune(["coach"], ["push"])
    with pytest.raises(ValueError, match="unknown profile"):
        tune(["pastil"], ["push"], profile="nonsense")
    with pytest.raises(ValueError, match="candidate sets that field"):
        tune(["pastil"], ["push"], assignments=["learner.beta=3"])


def test_cli_seeds_take_the_sweep_syntax_and_the_profile(monkeypatch, tmp_path):
    from pastil import cli

    calls = {}

    def fake_tune(learners, tasks, seeds, **kw):
        calls.update(seeds=seeds, **kw)
        table = pd.DataFrame([{"learner": "position-only", "candidate": 0, "task": "push", "seed": 1000,
                               "profile": kw["profile"], "learner.beta": 0.5, "relative_final_cost": 0.5}])
        table.to_csv(kw["out"] / "tuning.csv", index=False)  # as the tuning does; the command draws from it
        return table

    monkeypatch.setattr(tuning, "tune", fake_tune)
    parser = cli.build_parser()
    args = parser.parse_args(["tune", "--seeds", "1000-1002,1005", "--profile", "thesis", "--out", str(tmp_path)])
    assert args.func(args) == 0
    assert calls["seeds"] == [1000, 1001, 1002, 1005] and calls["profile"] == "thesis"


@pytest.mark.slow
def test_sensitivity_figure_is_written_from_the_csv_alone(fake, tmp_path):
    from analysis.sensitivity import sensitivity

    fake(_rule_learners_disagree)
    tune(["pastil", "ha-pastil", "position-only"], ["push", "lift"], [1000, 1001], out=tmp_path)
    drawn = {p.name for p in tmp_path.iterdir()} - {"tuning.csv", "best.csv", tuning.RUNS_FILE, ".tuning.lock"}
    assert drawn == set()  # the tuning draws nothing
    paths = sensitivity(tmp_path / "tuning.csv", tmp_path / "figures")
    assert [p.name for p in paths] == ["tuning_sensitivity.png", "tuning_sensitivity.pdf"]
    assert all(p.stat().st_size > 1000 for p in paths)


@pytest.mark.slow
def test_the_tune_command_draws_the_figure_beside_the_csv(fake, tmp_path):
    from pastil.cli import main

    fake(lambda learner, o, task, seed: np.inf if o["alpha_n_per_m2"] == 250.0 and task == "lift"
         else o["alpha_n_per_m2"] / 4000 + o["beta"])
    assert main(["tune", "--learners", "pastil,ha-pastil", "--tasks", "push,lift", "--seeds", "1000",
                 "--out", str(tmp_path)]) == 0
    assert {p.name for p in tmp_path.iterdir()} >= {"tuning.csv", "best.csv", "tuning_sensitivity.png",
                                                   "tuning_sensitivity.pdf"}


def test_the_sensitivity_figure_skips_a_table_without_rule_learners(tmp_path, capsys):
    from analysis.sensitivity import sensitivity

    pd.DataFrame([{"learner": "mean-var", "candidate": 0, "task": "push", "seed": 1000, "final_cost": 1.0,
                   "relative_final_cost": 0.5}]).to_csv(tmp_path / "tuning.csv", index=False)
    assert sensitivity(tmp_path / "tuning.csv", tmp_path) == []
    assert "skip" in capsys.readouterr().out


def test_the_thesis_profile_tunes_the_same_grid_mapped_to_raw_pydmps_increments():
    from pastil.config.profiles import THESIS_RATES
    from pastil.experiments.tuning import PYDMPS_CANDIDATES, candidates

    assert candidates("default") is CANDIDATES
    grid = PYDMPS_CANDIDATES
    # pydmps 0.2 sums a raw increment over its 100 grid samples, not the hybrid's 520 learning times: every α and β
    # of the hybrid's grid is 5.2 times larger there, and the thesis profile's rates are the mapped tuned ones
    mapped = candidates("thesis")
    assert [c["alpha_n_per_m2"] for c in mapped["pastil"]] == pytest.approx(
        [5.2 * c["alpha_n_per_m2"] for c in grid["pastil"]], rel=1e-12)
    assert [c["beta"] for c in mapped["position-only"]] == pytest.approx(
        [5.2 * c["beta"] for c in grid["position-only"]], rel=1e-12)
    assert mapped["mean-var"] == grid["mean-var"]
    # the thesis profile's rates are candidates of that grid, the ones its tuning chose
    chosen = pd.read_csv(Path(__file__).parents[1] / "docs" / "tuning" / "thesis" / "best.csv")
    for name, rates in THESIS_RATES.items():
        row = chosen[(chosen.learner == name) & chosen.default].iloc[0]
        assert rates == {k: row[f"learner.{k}"] for k in rates} and rates in [
            {k: c[k] for k in rates} for c in mapped[name]], name
    assert grid["pastil"] == grid["ha-pastil"] and len(grid["pastil"]) == 15
    assert len(grid["position-only"]) == 6 and grid["mean-var"] == CANDIDATES["mean-var"]
    # stiffness rates a tenth of ours (raw increments sum ~10 samples per feature), position rates ~70 times
    assert sorted({c["alpha_n_per_m2"] for c in grid["pastil"]}) == [25.0, 50.0, 100.0, 200.0, 400.0]
    assert sorted({c["beta"] for c in grid["pastil"]}) == [25.0, 75.0, 225.0]


@pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="MuJoCo is not installed")
def test_a_tuning_run_takes_the_engine_as_any_set_and_its_row_names_it():
    """``pastil tune --set engine=mujoco``: the engine reaches the run (its round-0 cost is MuJoCo's, not
    PyBullet's) and the row's ``engine`` column names it."""
    smoke = ("task.duration_s=2.5",)
    rows = {engine: tuning.score_run(tuning.Job("pastil", 0, CANDIDATES["pastil"][0], "push", 1000,
                                                assignments=(*smoke, f"engine={engine}"), rounds=1))
            for engine in ("pybullet", "mujoco")}
    assert rows["mujoco"]["engine"] == "mujoco" and not rows["mujoco"]["failure"]
    assert np.isfinite(rows["mujoco"]["relative_final_cost"])
    assert rows["mujoco"]["round0_cost"] != rows["pybullet"]["round0_cost"]


def _counting(relative, calls, stop_after=None):
    """:func:`_fake_scorer` that records each job it runs, and is interrupted (Ctrl-C) at call ``stop_after + 1``."""
    score = _fake_scorer(relative)

    def counted(job):
        if stop_after is not None and len(calls) == stop_after:
            raise KeyboardInterrupt
        calls.append((job.learner, job.candidate, job.task, job.seed))
        return score(job)
    return counted


def test_an_interrupted_tuning_resumes_and_gives_the_table_of_an_uninterrupted_one(monkeypatch, tmp_path):
    learners, seeds = ["pastil", "position-only"], [1000, 1001]
    whole = []
    monkeypatch.setattr(tuning, "score_run", _counting(_rule_learners_disagree, whole))
    tune(learners, TASKS, seeds, out=tmp_path / "whole")
    first, second = [], []
    monkeypatch.setattr(tuning, "score_run", _counting(_rule_learners_disagree, first, stop_after=17))
    with pytest.raises(KeyboardInterrupt):
        tune(learners, TASKS, seeds, out=tmp_path / "resumed")
    assert not (tmp_path / "resumed" / "tuning.csv").exists()
    assert len(json.loads((tmp_path / "resumed" / tuning.RUNS_FILE).read_text())) == 17
    monkeypatch.setattr(tuning, "score_run", _counting(_rule_learners_disagree, second))
    tune(learners, TASKS, seeds, out=tmp_path / "resumed")
    assert len(whole) == (15 + 6) * 3 * 2 and first + second == whole  # each run once, none twice
    for name in ("tuning.csv", "best.csv"):
        assert (tmp_path / "resumed" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes()


def test_a_tuning_with_more_seeds_reuses_the_runs_it_shares_and_a_changed_setting_reruns(monkeypatch, tmp_path):
    calls = []
    monkeypatch.setattr(tuning, "score_run", _counting(_rule_learners_disagree, calls))
    tune(["mean-var"], ["push"], [1000], out=tmp_path)
    tune(["mean-var"], ["push"], [1000, 1001], out=tmp_path)
    assert [seed for *_, seed in calls] == [1000] * 6 + [1001] * 6
    tune(["mean-var"], ["push"], [1000], rounds=2, out=tmp_path)  # another run of each candidate
    assert len(calls) == 18
    assert len(pd.read_csv(tmp_path / "tuning.csv")) == 6


def test_a_tuning_record_that_is_not_one_and_a_busy_folder_are_refused_in_one_line(fake, tmp_path):
    import fcntl

    from pastil.errors import PastilError

    fake(_rule_learners_disagree)
    for foreign in ("{half a file", '{"runs": 3}', '[{"job": {"learner": "mean-var"}}]'):  # broken, other shapes
        (tmp_path / tuning.RUNS_FILE).write_text(foreign)
        with pytest.raises(ValueError, match=f"{tuning.RUNS_FILE} is not a tuning's record of runs"):
            tune(["mean-var"], ["push"], [1000], out=tmp_path)
    busy = tmp_path / "busy"
    busy.mkdir()
    with open(busy / ".tuning.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(PastilError, match=f"^another tuning is running in {busy}; wait for it or use another"):
            tune(["mean-var"], ["push"], [1000], out=busy)
    assert not (busy / tuning.RUNS_FILE).exists()


def test_a_full_disk_stops_a_tuning_with_its_finished_runs_kept_and_a_rerun_resumes(monkeypatch, tmp_path):
    import errno

    from pastil.errors import WriteError
    from test_write_faults import fail_writes

    calls = []
    monkeypatch.setattr(tuning, "score_run", _counting(_rule_learners_disagree, calls))
    with monkeypatch.context() as faults:
        fail_writes(faults, tmp_path / tuning.RUNS_FILE, "write", errno.ENOSPC, nth=4)
        with pytest.raises(WriteError) as caught:
            tune(["mean-var"], ["push"], [1000], out=tmp_path)
    assert str(caught.value).endswith(f"; 3 finished runs are kept in {tmp_path / tuning.RUNS_FILE}; free space and "
                                      "rerun to resume")
    assert len(json.loads((tmp_path / tuning.RUNS_FILE).read_text())) == 3
    tune(["mean-var"], ["push"], [1000], out=tmp_path)
    assert len(calls) == 4 + 6 - 3  # the fourth is run again: its record was never written
