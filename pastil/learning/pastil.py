"""PASTIL (section 3.5): segment-wise rules of Table 3.1, no memory of earlier corrections."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pastil.learning.learners import SegmentHistory, Update, make_update, round_errors
from pastil.learning.rules import PASTIL_TABLE, Rates, apply_table
from pastil.policy.policy import Policy


@dataclass(frozen=True)
class PastilConfig:
    """Learning rates of Table 3.1 (defaults and their rationale: docs/reproduction-notes.md).

    Attributes
    ----------
    alpha_n_per_m2 : float
        alpha, N/m of stiffness per metre of correction: a 1 cm Towards correction held over a region raises the
        stiffness there by alpha * 0.01 N/m in one round (10 N/m at the default).
    beta : float
        beta, dimensionless: the attractor moves by this fraction of the error (before the phase gate).
    none_threshold_m : float
        Corrections with |E_a| at or below this are None (no update).
    """

    # shared with HA-PASTIL: the candidate with the lowest mean score of both (docs/reproduction-notes.md,
    # 'Hyperparameters: one tuning procedure')
    alpha_n_per_m2: float = 250.0
    beta: float = 1.0
    none_threshold_m: float = 0.005


class Pastil:
    """PASTIL learner; its state records only the last segments (logged, not used by the rules)."""

    def __init__(self, config: PastilConfig | None = None) -> None:
        self.config = config or PastilConfig()
        self._history = SegmentHistory()

    def update(self, t_s, xi_ref, xi_nc, xi_corr, policy: Policy) -> Update:
        """One round of Table 3.1; arrays (T, 6) at sample times ``t_s`` (T,)."""
        c = self.config
        errors, current = round_errors(t_s, xi_ref, xi_nc, xi_corr, c.none_threshold_m)
        previous = self._history.swap(current)
        dK, dP = apply_table(PASTIL_TABLE, errors, current, previous, Rates(alpha=c.alpha_n_per_m2, beta=c.beta))
        return make_update(t_s, policy, dK, dP, current, previous)

    def state(self) -> dict[str, np.ndarray]:
        return self._history.state()

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        self._history.load_state(state)
