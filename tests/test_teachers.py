"""Teachers: the oracle is one implementation of the interface, and a user's own teacher runs through the same run
loop, sees the round it corrects, has its force applied and logged, and is recorded in the file."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from pastil.config.run_config import resolve_config
from pastil.run import run_experiment
from pastil.tasks import make_task
from pastil.teachers import TEACHERS, OracleTeacher, RoundView, make_teacher

SHORT = ["task.duration_s=1.0"]  # Lift: 1 s of holding, a short run


@dataclass(frozen=True)
class HandsOffConfig:
    """Attributes: ``force_n`` (N, +Z)."""

    force_n: float = 0.0


@dataclass(frozen=True)
class LiftUpConfig(HandsOffConfig):
    force_n: float = 20.0


class PushUp:
    """A constant upward force, recording the rounds it was shown."""

    seen: list[RoundView] = []

    def __init__(self, config: HandsOffConfig) -> None:
        self.config = config

    def correction(self, task, view: RoundView):
        PushUp.seen.append(view)
        force = np.array([0.0, 0.0, self.config.force_n])
        return lambda t_s, pos_m, vel_m_per_s: force


@pytest.fixture(autouse=True)
def teachers(monkeypatch):
    # registered as a user would (TEACHERS[name] = (class, configuration dataclass)), removed after the test
    monkeypatch.setitem(TEACHERS, "hands-off", (PushUp, HandsOffConfig))
    monkeypatch.setitem(TEACHERS, "lift-up", (PushUp, LiftUpConfig))
    PushUp.seen = []


def test_the_oracle_teacher_gives_the_tasks_own_oracle_for_the_round():
    task = make_task("reuse", resolve_config("reuse", "ha-pastil").task)
    view = RoundView(7, np.zeros(3), np.zeros((3, 6)), np.zeros((3, 6)), np.full((3, 3), 50.0))
    assert isinstance(make_teacher("oracle"), OracleTeacher)
    # Reuse's oracle changes at its switch (after round 5): the teacher passes the round on
    force = make_teacher("oracle").correction(task, view)(1.0, np.array([0.7, 0.0, 0.1]), np.zeros(3))
    assert np.array_equal(force, task.oracle(7)(1.0, np.array([0.7, 0.0, 0.1]), np.zeros(3)))
    assert not np.array_equal(force, task.oracle(0)(1.0, np.array([0.7, 0.0, 0.1]), np.zeros(3)))


def test_a_teacher_that_never_pushes_leaves_the_corrected_execution_identical_to_the_uncorrected():
    cfg = resolve_config("lift", "pastil", assignments=SHORT + ["teacher=hands-off"], rounds=1)
    run = run_experiment("lift", "pastil", cfg, seed=0)
    (r,) = run.rounds
    assert np.array_equal(r.corr.pose, r.nc.pose) and not r.corr.teacher_force_n.any()
    assert run.config["teacher"] == "hands-off"
    # what the teacher was shown is the round it then corrected
    (view,) = PushUp.seen
    assert view.index == 0 and np.array_equal(view.xi_nc, r.nc.pose) and np.array_equal(view.xi_ref, r.nc.reference)


def test_a_users_teacher_force_is_applied_and_logged_as_the_oracles_is():
    cfg = resolve_config("lift", "pastil", assignments=SHORT + ["teacher=lift-up"], rounds=1)
    (r,) = run_experiment("lift", "pastil", cfg, seed=0).rounds
    force = r.corr.teacher_force_n
    assert np.array_equal(force, np.tile([0.0, 0.0, 20.0], (len(force), 1)))
    # 20 N up against a K_z of at least 50 N/m moves the hand up, at most 20/50 m
    lift = r.corr.pose[-1, 2] - r.nc.pose[-1, 2]
    assert 0.0 < lift <= 20.0 / 50.0


def test_an_unknown_teacher_is_refused_with_the_registered_names():
    with pytest.raises(ValueError, match="unknown teacher 'nobody'; expected one of: oracle, hands-off, lift-up"):
        resolve_config("push", "pastil", assignments=["teacher=nobody"])
