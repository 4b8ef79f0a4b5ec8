"""Who corrects the robot: the teacher of each round's corrected execution (Algorithm 1), a registry by name.

Algorithm 1 executes every round twice with the same reference: once untouched (ξ_nc) and once while a teacher
pushes the end effector (ξ_corr). The thesis's teachers are oracles (4.3.4, 4.4.4, 4.5.3), because its keyboard
interface in Gazebo could not correct fast or accurately enough (Appendix G); a teacher here is anything that, once
per round, looks at the round and returns a force field, the force it applies at each control step. The task's own
oracle is the teacher ``oracle``, the default; a user's teacher is registered by name like a learner (in
:data:`TEACHERS`, or as an entry point of the group ``pastil.teachers``) and chosen with ``--set teacher=NAME``, so
``run``, ``sweep`` and ``tune`` use it unchanged and the run file records it.

A teacher sees the round before it corrects it: the reference and the uncorrected execution (:class:`RoundView`).
The force field is called at the control rate (1 kHz) with the time and the end effector's position and velocity,
and must return a finite force (3,) in N, in the world frame; it is applied at the end effector and logged as the
round's ``oracle_force`` whoever the teacher is.

A person is the teacher of ``pastil teach`` (:mod:`pastil.gui.teach`), whose files record it as :data:`HUMAN`. It is no
registered name: a run, sweep or tune has nobody to ask, so the setting ``teacher=human`` is refused there, at once,
in one line saying so.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from pastil.errors import ConfigError
from pastil.plugins import Registry

__all__ = ["ForceField", "RoundView", "Teacher", "OracleConfig", "OracleTeacher", "TEACHERS", "HUMAN", "make_teacher"]

#: ``(t_s, position_m (3,), velocity_m_per_s (3,)) -> force_n (3,)``, called at every control step.
ForceField = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class RoundView:
    """What a teacher sees of a round before it corrects it, at the log rate.

    Attributes
    ----------
    index : int
        The round, from 0.
    t_s : ndarray, shape (T,)
        Sample times, s.
    xi_ref : ndarray, shape (T, 6)
        The round's reference (the DMP rollout), m and rad.
    xi_nc : ndarray, shape (T, 6)
        The round's execution without correction, m and rad.
    stiffness_n_per_m : ndarray, shape (T, 3)
        The round's translational stiffness schedule, N/m.
    """

    index: int
    t_s: np.ndarray
    xi_ref: np.ndarray
    xi_nc: np.ndarray
    stiffness_n_per_m: np.ndarray


class Teacher(Protocol):
    """The protocol of every registered teacher: built from its configuration dataclass, asked once per round."""

    def correction(self, task, view: RoundView) -> ForceField:
        """The force field of the round that ``view`` shows, for ``task`` (a :class:`pastil.tasks.base.Task`)."""


@dataclass(frozen=True)
class OracleConfig:
    """The oracle has no settings of its own: its target and PD gains are the task's (``task.config.oracle``)."""


class OracleTeacher:
    """The thesis's oracle: the task's own PD correction toward its target (:meth:`pastil.tasks.base.Task.oracle`),
    which depends on the round only through its index (Reuse's switch)."""

    def __init__(self, config: OracleConfig | None = None) -> None:
        self.config = config or OracleConfig()

    def correction(self, task, view: RoundView) -> ForceField:
        return task.oracle(view.index)


#: The teacher a ``pastil teach`` file records: a person at the window, no registered name.
HUMAN = "human"

#: Teacher name -> ``(class, configuration dataclass)``; plugins: the entry-point group ``pastil.teachers``.
TEACHERS = Registry("teacher", "pastil.teachers", {"oracle": (OracleTeacher, OracleConfig)})


def make_teacher(name: str) -> Teacher:
    """The teacher registered as ``name``, built with its configuration's defaults.

    Raises
    ------
    pastil.errors.ConfigError
        No teacher of that name (the message lists the registered ones).
    """
    if name not in TEACHERS:
        raise ConfigError(f"unknown teacher {name!r}; expected one of: {', '.join(TEACHERS)}")
    cls, config = TEACHERS[name]
    return cls(config())
