r"""The update rules of PASTIL (Table 3.1) and HA-PASTIL (Table 3.2), as data: one row per (previous, current).

Each row holds the thesis's formulas for :math:`\Delta K` (N/m) and :math:`\Delta P` (m) as functions of the
error parameters and the learning rates. Absolute-value bars lost in the thesis text are restored:

- Table 3.1 and the Towards/Away rows of Table 3.2: :math:`\Delta K = \pm\alpha |E_{a,t}|`.
- Beyond rows of Table 3.2: ``offset - E_r`` is read as :math:`\mathrm{offset} - |E_{r,t}|`. ``offset`` is already a
  magnitude; with the signed :math:`E_r` the rule would increase the stiffness with the distance beyond the
  reference when :math:`\xi_{nc} > \xi_{ref}` and decrease it in the mirror case, whereas the text of Figs. 3.6 and
  3.7 says the stiffness rises when the correction lands close to the reference and falls further away. With
  :math:`|E_r|` the rules are mirror symmetric: flipping the sign of a DOF's three trajectories keeps
  :math:`\Delta K` and flips :math:`\Delta P`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from pastil.learning.segmentation import Errors, Segment

B, T, A, N, U = Segment.BEYOND, Segment.TOWARDS, Segment.AWAY, Segment.NONE, Segment.UNINITIALIZED
#: The "Any" of Table 3.2's last row.
ANY = (B, T, A, N, U)


@dataclass(frozen=True)
class Rates:
    """Learning rates and the Away-Beyond rule's constants, as the rules use them.

    Attributes
    ----------
    alpha : float
        Stiffness rate, N/m of stiffness per metre of error.
    beta : float
        Position rate (dimensionless: metres of intended update per metre of error).
    gamma : float
        Secondary position rate, :math:`0.5\\beta` in the thesis (section 3.6).
    slope : float
        Factor of offset in the Away-Beyond rule (thesis: 2).
    saturation_m : float
        Lower bound of the Away-Beyond distance term, metres (thesis: -3).
    """

    alpha: float
    beta: float
    gamma: float = 0.0
    slope: float = 2.0
    saturation_m: float = -3.0


Formula = Callable[[Errors, Rates], np.ndarray]


@dataclass(frozen=True)
class Rule:
    """One row of a rule table: when the previous segment is one of ``previous`` and the current is ``current``."""

    previous: tuple[Segment, ...]
    current: Segment
    expected: str
    dK: Formula
    dP: Formula
    formula: str


def _zero(e: Errors, r: Rates) -> np.ndarray:
    return np.zeros_like(e.E_a)


# Table 3.1 (PASTIL ignores the history: every row holds for any previous segment). The None row is the threshold
# of section 5.3.3: no correction, no change.
PASTIL_TABLE: tuple[Rule, ...] = (
    Rule(ANY, B, "K: up, P: up", lambda e, r: r.alpha * np.abs(e.E_a), lambda e, r: r.beta * e.E_r,
         "dK = a|Ea|, dP = b Er"),
    Rule(ANY, T, "K: up, P: -", lambda e, r: r.alpha * np.abs(e.E_a), _zero, "dK = a|Ea|, dP = 0"),
    Rule(ANY, A, "K: -, P: down", _zero, lambda e, r: r.beta * e.E_a, "dK = 0, dP = b Ea"),
    Rule(ANY, N, "K: -, P: -", _zero, _zero, "dK = 0, dP = 0"),
)

# Table 3.2, row for row in the thesis's order.
HA_PASTIL_TABLE: tuple[Rule, ...] = (
    Rule((B,), B, "K: up/down, P: up", lambda e, r: r.alpha * np.maximum(0.0, e.offset - np.abs(e.E_r)),
         lambda e, r: r.beta * e.E_r, "dK = a max(0, offset - |Er|), dP = b Er"),
    Rule((T,), B, "K: up/down, P: up", lambda e, r: r.alpha * (e.offset - np.abs(e.E_r)),
         lambda e, r: r.beta * e.E_r, "dK = a (offset - |Er|), dP = b Er"),
    Rule((A,), B, "K: down, P: up",
         lambda e, r: r.alpha * np.maximum(r.saturation_m, r.slope * e.offset - np.abs(e.E_r)),
         lambda e, r: r.gamma * e.E_r, "dK = a max(-3, 2 offset - |Er|), dP = g Er"),
    Rule((N,), B, "K: up/down, P: up", lambda e, r: r.alpha * (e.offset - np.abs(e.E_r)),
         lambda e, r: r.gamma * e.E_r, "dK = a (offset - |Er|), dP = g Er"),
    Rule((U,), B, "K: -, P: up", lambda e, r: r.alpha * np.maximum(0.0, e.offset - np.abs(e.E_r)),
         lambda e, r: r.beta * e.E_r, "dK = a max(0, offset - |Er|), dP = b Er"),
    Rule((B,), T, "K: up, P: -", lambda e, r: r.alpha * np.abs(e.E_a), _zero, "dK = a|Ea|, dP = 0"),
    Rule((T,), T, "K: up, P: -", lambda e, r: r.alpha * np.abs(e.E_a), _zero, "dK = a|Ea|, dP = 0"),
    Rule((A,), T, "K: up, P: -", lambda e, r: r.alpha * np.abs(e.E_a), _zero, "dK = a|Ea|, dP = 0"),
    Rule((N,), T, "K: up, P: -", lambda e, r: r.alpha * np.abs(e.E_a), _zero, "dK = a|Ea|, dP = 0"),
    Rule((U,), T, "K: up, P: -", lambda e, r: r.alpha * np.abs(e.E_a), _zero, "dK = a|Ea|, dP = 0"),
    Rule((B,), A, "K: down, P: down", lambda e, r: -r.alpha * np.abs(e.E_a), lambda e, r: r.gamma * e.E_a,
         "dK = -a|Ea|, dP = g Ea"),
    Rule((T,), A, "K: down, P: down", lambda e, r: -r.alpha * np.abs(e.E_a), lambda e, r: r.gamma * e.E_a,
         "dK = -a|Ea|, dP = g Ea"),
    Rule((A,), A, "K: -, P: down", _zero, lambda e, r: r.beta * e.E_a, "dK = 0, dP = b Ea"),
    Rule((N,), A, "K: down, P: up", lambda e, r: -r.alpha * np.abs(e.E_a), lambda e, r: r.gamma * e.E_a,
         "dK = -a|Ea|, dP = g Ea"),
    Rule((U,), A, "K: -, P: down", _zero, lambda e, r: r.beta * e.E_a, "dK = 0, dP = b Ea"),
    Rule(ANY, N, "K: -, P: -", _zero, _zero, "dK = 0, dP = 0"),
)


def apply_table(
    table: tuple[Rule, ...], errors: Errors, current: np.ndarray, previous: np.ndarray, rates: Rates
) -> tuple[np.ndarray, np.ndarray]:
    """Intended updates from a rule table, per timestep and DOF.

    Parameters
    ----------
    table : tuple of Rule
        Rows covering every (previous, current) pair that occurs exactly once.
    errors : Errors
        Arrays of shape (T, D).
    current, previous : array of int8, shape (T, D)
        Segment codes of this round and of the last one.
    rates : Rates

    Returns
    -------
    dK : array, shape (T, D)
        Intended stiffness update, N/m.
    dP : array, shape (T, D)
        Intended position update, metres.
    """
    lookup = np.full((len(Segment), len(Segment)), -1)
    for i, rule in enumerate(table):
        lookup[[int(p) for p in rule.previous], int(rule.current)] = i
    which = lookup[previous, current].ravel()
    if np.any(which < 0):
        raise ValueError("expected a rule for every (previous, current) segment pair, found a pair without one")
    # Group the samples by rule and evaluate each formula on its own samples only.
    order = np.argsort(which, kind="stable")
    bounds = np.searchsorted(which[order], np.arange(len(table) + 1))
    flat = Errors(*(np.ravel(a) for a in (errors.E_a, errors.E_r, errors.offset, errors.lambda_seg)))
    dK = np.zeros(which.size)
    dP = np.zeros(which.size)
    for i, rule in enumerate(table):
        idx = order[bounds[i] : bounds[i + 1]]
        if idx.size:
            sub = Errors(flat.E_a[idx], flat.E_r[idx], flat.offset[idx], flat.lambda_seg[idx])
            dK[idx] = rule.dK(sub, rates)
            dP[idx] = rule.dP(sub, rates)
    return dK.reshape(errors.E_a.shape), dP.reshape(errors.E_a.shape)
