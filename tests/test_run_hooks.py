"""The run's hooks (pastil.run.RunHooks): what an observer sees of a run, in order, and what it may change (a
correction redone, the record of the rounds so far), without a window."""

from __future__ import annotations

import pytest

from pastil.run import RunHooks, Stage, combine, resolve_config, run_experiment
from test_gui import _assert_identical

SHORT = ["task.duration_s=0.5"]  # Lift holding for 0.5 s: short executions


@pytest.fixture(scope="module")
def cfg():
    return resolve_config("lift", "pastil", rounds=2, assignments=SHORT)


@pytest.fixture(scope="module")
def plain(cfg):
    return run_experiment("lift", "pastil", cfg, seed=0)


class Observer(RunHooks):
    """A fourth observer: what it is shown, and one redo of round ``redo``'s correction."""

    def __init__(self, redo: int | None = None):
        self.seen, self.redo, self.made = [], redo, []

    def on_execution(self, execution):
        self.seen.append(execution.stage.label)
        assert execution.world.dt_s > 0 and execution.reference.shape[1] == 6  # the world is built, not yet run
        return None

    def before_correction(self, round_index):
        self.seen.append(f"before {round_index}")

    def accept_correction(self, round_index):
        redo, self.redo = round_index == self.redo, None
        self.seen.append(f"{'redo' if redo else 'accept'} {round_index}")
        return not redo

    def after_round(self, done, make_record):
        self.seen.append(f"after {done.index}")
        self.made.append(make_record())


def test_an_observer_sees_every_execution_in_order_and_changes_no_number(cfg, plain):
    observer = Observer()
    _assert_identical(run_experiment("lift", "pastil", cfg, seed=0, hooks=observer), plain)
    evaluations = [f"constant {k:g} N/m evaluation" for k in cfg.constant_stiffness_evaluations_n_per_m]
    # the record made after each round evaluates it headless: no execution shown for it
    assert observer.seen == ["round 0, xi_nc", "before 0", "round 0, xi_corr", "accept 0", "after 0",
                             "round 1, xi_nc", "before 1", "round 1, xi_corr", "accept 1", "after 1",
                             "final evaluation", *evaluations]
    # the record of all the rounds, made after the last, is the run's own
    _assert_identical(observer.made[-1], plain)
    assert [len(made.rounds) for made in observer.made] == [1, 2]


def test_a_correction_refused_is_executed_again_under_the_same_draws_before_the_update(cfg, plain):
    observer = Observer(redo=0)
    redone = run_experiment("lift", "pastil", cfg, seed=0, hooks=observer)
    assert observer.seen[:7] == ["round 0, xi_nc", "before 0", "round 0, xi_corr", "redo 0",
                                 "before 0", "round 0, xi_corr", "accept 0"]
    _assert_identical(redone, plain)  # the oracle corrects the same way twice, and the draws were made once


def test_combined_hooks_call_each_in_order_and_accept_only_what_all_accept():
    class Refuses(RunHooks):
        def accept_correction(self, round_index):
            return False

    first, second = Observer(), Observer()
    both = combine(first, None, Refuses(), second)
    assert combine(first) is first and combine(first, None) is first
    assert both.accept_correction(3) is False
    assert first.seen == second.seen == ["accept 3"]  # every one asked, though one refused
    assert both.window is None and both.teacher is None


def test_a_stage_names_its_execution():
    assert [Stage(name, 2, 5).label for name in ("nc", "corr", "final", "constant 50 N/m")] == [
        "round 2, xi_nc", "round 2, xi_corr", "final evaluation", "constant 50 N/m evaluation"]
