"""What every learner returns, and the common steps of Algorithm 1 around a learner's own rules."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pastil.learning.segmentation import Errors, Segment, errors_from, segment
from pastil.policy.features import check_time_grid
from pastil.policy.policy import Policy


@dataclass(frozen=True, eq=False)
class Update:
    """The outcome of one learning round (Algorithm 1), everything the run logs.

    Attributes
    ----------
    dK : array, shape (T, 6)
        Intended stiffness update in N/m per timestep and DOF; only x, y, z enter ``dw_k``.
    dP : array, shape (T, 6)
        Intended position update in metres (radians for rotations).
    segment, prev_segment : array of int8, shape (T, 6)
        This round's and the previous round's segment codes (:data:`SEGMENT_NAMES`).
    dw_k : array, shape (n_features, 3)
        Stiffness weight increment, N/m (same layout as ``Policy.w_k``).
    dw_p : array, shape (n_features, 6)
        DMP weight increment (same layout as ``Policy.w_p``).
    """

    dK: np.ndarray
    dP: np.ndarray
    segment: np.ndarray
    prev_segment: np.ndarray
    dw_k: np.ndarray
    dw_p: np.ndarray


class Learner(Protocol):
    """A learner keeps its history in its own state and turns one round's triple into an :class:`Update`."""

    def update(
        self, t_s: np.ndarray, xi_ref: np.ndarray, xi_nc: np.ndarray, xi_corr: np.ndarray, policy: Policy
    ) -> Update: ...

    def state(self) -> dict[str, np.ndarray]: ...

    # Optional: ``load_state(state)`` makes a fresh learner continue from what ``state()`` returned (a run file's
    # ``learner_state``), so that teaching can go on from a saved run. A learner without it cannot be continued.


def round_errors(
    t_s: np.ndarray, xi_ref: np.ndarray, xi_nc: np.ndarray, xi_corr: np.ndarray, none_threshold_m: float
) -> tuple[Errors, np.ndarray]:
    """Validated error parameters (arrays (T, 6)) and this round's segments (int8, (T, 6))."""
    t = check_time_grid(t_s)
    if np.shape(xi_ref) != (t.size, 6):
        raise ValueError(f"expected xi_ref of shape ({t.size}, 6) to match t_s, got shape {np.shape(xi_ref)}")
    errors = errors_from(xi_ref, xi_nc, xi_corr)
    return errors, segment(errors, none_threshold_m)


class SegmentHistory:
    """The previous round's segment at every timestep and DOF, Uninitialized before the first round.

    Updated every round, corrections or not: a timestep left uncorrected becomes None (Table 3.2's "previous None").
    """

    def __init__(self) -> None:
        self._previous: np.ndarray | None = None

    def swap(self, current: np.ndarray) -> np.ndarray:
        """Return the stored segments (shape of ``current``) and store ``current`` for the next round."""
        if self._previous is None:
            self._previous = np.full(current.shape, Segment.UNINITIALIZED, dtype=np.int8)
        if self._previous.shape != current.shape:
            raise ValueError(
                f"expected rounds of shape {self._previous.shape} like the previous ones, got {current.shape}"
            )
        previous, self._previous = self._previous, current.astype(np.int8)
        return previous

    def state(self) -> dict[str, np.ndarray]:
        """``{"prev_segment": int8 (T, 6)}``, empty (0, 6) before the first round."""
        return {"prev_segment": np.empty((0, 6), np.int8) if self._previous is None else self._previous.copy()}

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        """Continue from what :meth:`state` returned."""
        previous = np.asarray(state["prev_segment"])
        self._previous = None if previous.size == 0 else previous.astype(np.int8)


def make_update(
    t_s: np.ndarray, policy: Policy, dK: np.ndarray, dP: np.ndarray, current: np.ndarray, previous: np.ndarray
) -> Update:
    """Bundle intended updates with their weight increments (Algorithm 1's last four lines)."""
    dw_k, dw_p = policy.increments(t_s, dK, dP)
    return Update(dK=dK, dP=dP, segment=current, prev_segment=previous, dw_k=dw_k, dw_p=dw_p)
