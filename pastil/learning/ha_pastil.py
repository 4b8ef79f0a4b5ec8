"""HA-PASTIL (section 3.6): the rules of Table 3.2, chosen by this and the previous round's segment."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pastil.learning.learners import SegmentHistory, Update, make_update, round_errors
from pastil.learning.rules import HA_PASTIL_TABLE, Rates, apply_table
from pastil.policy.policy import Policy


@dataclass(frozen=True)
class HaPastilConfig:
    """Learning rates and constants of Table 3.2.

    Attributes
    ----------
    alpha_n_per_m2, beta, none_threshold_m : float
        As in :class:`pastil.learning.pastil.PastilConfig`.
    gamma_ratio : float
        gamma / beta (section 3.6: 0.5).
    away_beyond_slope : float
        Factor of offset in the Away-Beyond rule (thesis: 2; section 6.1 calls it avoidable).
    away_beyond_saturation_m : float
        Floor of that rule's distance term, metres (thesis: -3, which does not bind for corrections under 3 m).
    """

    # shared with PASTIL (a comparison of the rule sets must not also compare rates): the candidate with the lowest
    # mean score of both (docs/reproduction-notes.md, 'Hyperparameters: one tuning procedure')
    alpha_n_per_m2: float = 250.0
    beta: float = 1.0
    none_threshold_m: float = 0.005
    gamma_ratio: float = 0.5
    away_beyond_slope: float = 2.0
    away_beyond_saturation_m: float = -3.0

    def rates(self) -> Rates:
        """The rates as the rule table uses them."""
        return Rates(
            alpha=self.alpha_n_per_m2,
            beta=self.beta,
            gamma=self.gamma_ratio * self.beta,
            slope=self.away_beyond_slope,
            saturation_m=self.away_beyond_saturation_m,
        )


class HaPastil:
    """HA-PASTIL learner; its state is the previous round's segment of every timestep and DOF."""

    def __init__(self, config: HaPastilConfig | None = None) -> None:
        self.config = config or HaPastilConfig()
        self._history = SegmentHistory()

    def update(self, t_s, xi_ref, xi_nc, xi_corr, policy: Policy) -> Update:
        """One round of Table 3.2; arrays (T, 6) at sample times ``t_s`` (T,)."""
        errors, current = round_errors(t_s, xi_ref, xi_nc, xi_corr, self.config.none_threshold_m)
        previous = self._history.swap(current)
        dK, dP = apply_table(HA_PASTIL_TABLE, errors, current, previous, self.config.rates())
        return make_update(t_s, policy, dK, dP, current, previous)

    def state(self) -> dict[str, np.ndarray]:
        return self._history.state()

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        self._history.load_state(state)
