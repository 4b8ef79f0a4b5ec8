"""The baselines of section 4.2: a position-only learner after COACH, and the mean-var imitation learner."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pastil.learning.learners import SegmentHistory, Update, make_update, round_errors
from pastil.learning.segmentation import Segment
from pastil.policy.policy import Policy
from pastil.policy.stiffness import N_TRANSLATIONAL


@dataclass(frozen=True)
class PositionOnlyConfig:
    """Position-only learner (after COACH [25]): positions only, rate adapted to the corrections' consistency.

    Attributes
    ----------
    beta : float
        Full position rate (dimensionless), reached when successive corrections agree in sign.
    none_threshold_m : float
        Corrections with |E_a| at or below this are None.
    consistency_decay : float
        rho in m <- rho m + (1 - rho) sign(E_a): weight of the history in the consistency ``m`` in [-1, 1].
    min_rate_fraction : float
        Rate fraction when the history is inconsistent (|m| = 0).
    """

    # chosen by `pastil tune` (docs/reproduction-notes.md, 'Hyperparameters: one tuning procedure')
    beta: float = 0.5
    none_threshold_m: float = 0.005
    consistency_decay: float = 0.5
    min_rate_fraction: float = 0.5


class PositionOnly:
    """Moves the reference by ``beta * (c + (1 - c)|m|) * E_a``; stiffness stays at its initial value.

    The consistency ``m`` (T, 6) is updated every round, an uncorrected timestep contributing 0, so agreement
    must be recent to keep the rate high.
    """

    def __init__(self, config: PositionOnlyConfig | None = None) -> None:
        self.config = config or PositionOnlyConfig()
        self._history = SegmentHistory()
        self._consistency: np.ndarray | None = None

    def update(self, t_s, xi_ref, xi_nc, xi_corr, policy: Policy) -> Update:
        c = self.config
        errors, current = round_errors(t_s, xi_ref, xi_nc, xi_corr, c.none_threshold_m)
        previous = self._history.swap(current)
        corrected = current != Segment.NONE
        if self._consistency is None:
            self._consistency = np.zeros(current.shape)
        self._consistency = c.consistency_decay * self._consistency + (1.0 - c.consistency_decay) * np.where(
            corrected, np.sign(errors.E_a), 0.0
        )
        rate = c.beta * (c.min_rate_fraction + (1.0 - c.min_rate_fraction) * np.abs(self._consistency))
        dP = np.where(corrected, rate * errors.E_a, 0.0)
        return make_update(t_s, policy, np.zeros_like(dP), dP, current, previous)

    def state(self) -> dict[str, np.ndarray]:
        m = np.empty((0, 6)) if self._consistency is None else self._consistency.copy()
        return {**self._history.state(), "consistency": m}

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        self._history.load_state(state)
        m = np.asarray(state["consistency"], dtype=float)
        self._consistency = None if m.size == 0 else m.copy()


@dataclass(frozen=True)
class MeanVarConfig:
    """Mean-var learner: reference from the database mean, stiffness from its variance.

    Attributes
    ----------
    stiffness_variance_n_m : float
        K * sigma^2 in N m: K = this / (sigma^2 + floor^2), so sigma = 1 cm gives 300 N/m at the default
        (clamped to the bounds).
    variance_floor_m : float
        sigma_0, metres; keeps K finite where all entries agree.
    none_threshold_m : float
        Only for the logged segments; the database takes every round.
    """

    # chosen by `pastil tune` (docs/reproduction-notes.md, 'Hyperparameters: one tuning procedure')
    stiffness_variance_n_m: float = 0.03
    variance_floor_m: float = 0.001
    none_threshold_m: float = 0.005


class MeanVar:
    """Keeps every trajectory in a database (the first round's xi_ref stands for the fitted demonstration).

    The reference is refitted to the database mean (the DMP weights that reproduce it), and the stiffness follows
    the precision, K proportional to 1 / variance: where demonstrations and corrections agree the teacher cares
    about the position, as in variance-based stiffness learning (refs. [37], [38]).
    """

    def __init__(self, config: MeanVarConfig | None = None) -> None:
        self.config = config or MeanVarConfig()
        self._history = SegmentHistory()
        self._database: list[np.ndarray] = []

    def update(self, t_s, xi_ref, xi_nc, xi_corr, policy: Policy) -> Update:
        c = self.config
        errors, current = round_errors(t_s, xi_ref, xi_nc, xi_corr, c.none_threshold_m)
        previous = self._history.swap(current)
        if not self._database:
            self._database.append(np.array(xi_ref, dtype=float))
        self._database.append(np.array(xi_corr, dtype=float))
        data = np.stack(self._database)
        mean = data.mean(axis=0)
        var = data[:, :, :N_TRANSLATIONAL].var(axis=0)
        pc = policy.config
        k_target = np.clip(
            c.stiffness_variance_n_m / (var + c.variance_floor_m**2), pc.stiffness_min_n_per_m, pc.stiffness_max_n_per_m
        )
        dK = np.zeros_like(mean)
        dK[:, :N_TRANSLATIONAL] = k_target - policy.stiffness(t_s)
        dP = mean - np.asarray(xi_ref, dtype=float)
        base = make_update(t_s, policy, dK, dP, current, previous)
        dw_p = policy.position_weights_for(t_s, mean) - policy.w_p
        return Update(base.dK, base.dP, base.segment, base.prev_segment, base.dw_k, dw_p)

    def state(self) -> dict[str, np.ndarray]:
        data = np.stack(self._database) if self._database else np.empty((0, 0, 6))
        return {**self._history.state(), "database": data}

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        self._history.load_state(state)
        self._database = [np.array(entry, dtype=float) for entry in np.asarray(state["database"])]
