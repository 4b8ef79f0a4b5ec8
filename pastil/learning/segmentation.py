r"""Segmentation of the correction space (section 3.4, eqs. 3.2-3.3).

Per timestep and DOF, :math:`E_a = \xi_{corr} - \xi_{nc}`, :math:`E_r = \xi_{corr} - \xi_{ref}` and
:math:`\lambda = (\xi_{corr} - \xi_{ref}) / (\xi_{nc} - \xi_{ref}) = E_r / d` with :math:`d = \xi_{nc} - \xi_{ref}`.

Segments, decided without dividing (so :math:`d = 0` raises no warning):

- None: :math:`|E_a| \le` threshold (no correction, section 5.3.3); this includes :math:`\lambda = 1`.
- Beyond: :math:`\lambda < 0`, i.e. :math:`E_r d < 0`.
- Towards: :math:`0 \le \lambda < 1`; the boundary :math:`\lambda = 0` (the correction lands on the reference)
  reinforces the reference, so it is Towards.
- Away: :math:`\lambda > 1`, and every correction when :math:`\xi_{nc} = \xi_{ref}` (tracking was exact, so any
  correction can only move away from the reference; :math:`\lambda \to \pm\infty`).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from pastil.errors import ConfigError
from pastil.policy.dmp import check_trajectory


class Segment(IntEnum):
    """Segment codes stored as int8 in (T, 6) arrays."""

    BEYOND = 0
    TOWARDS = 1
    AWAY = 2
    NONE = 3
    UNINITIALIZED = 4


#: Segment code -> name, as written in Tables 3.1 and 3.2.
SEGMENT_NAMES: dict[int, str] = {
    int(Segment.BEYOND): "Beyond",
    int(Segment.TOWARDS): "Towards",
    int(Segment.AWAY): "Away",
    int(Segment.NONE): "None",
    int(Segment.UNINITIALIZED): "Uninitialized",
}


@dataclass(frozen=True)
class Errors:
    """Error parameters of one round, each of shape (T, D).

    Attributes
    ----------
    E_a : array
        :math:`\\xi_{corr} - \\xi_{nc}`, the applied correction.
    E_r : array
        :math:`\\xi_{corr} - \\xi_{ref}`.
    offset : array
        :math:`|E_r - E_a| = |\\xi_{nc} - \\xi_{ref}|` (Table 3.2).
    lambda_seg : array
        Eq. 3.2 where :math:`\\xi_{nc} \\ne \\xi_{ref}`; there :math:`+\\infty` (1.0 if also :math:`E_r = 0`).
    """

    E_a: np.ndarray
    E_r: np.ndarray
    offset: np.ndarray
    lambda_seg: np.ndarray


def errors_from(xi_ref: np.ndarray, xi_nc: np.ndarray, xi_corr: np.ndarray) -> Errors:
    """Error parameters of Algorithm 1 from three trajectories of the same shape (T, D)."""
    n_dofs = np.shape(xi_ref)[1] if np.ndim(xi_ref) == 2 else 6
    ref = check_trajectory("xi_ref", xi_ref, n_dofs=n_dofs)
    nc = check_trajectory("xi_nc", xi_nc, ref.shape[0], ref.shape[1])
    corr = check_trajectory("xi_corr", xi_corr, ref.shape[0], ref.shape[1])
    E_a, E_r, d = corr - nc, corr - ref, nc - ref
    lam = np.where(E_r == 0.0, 1.0, np.inf)
    np.divide(E_r, d, out=lam, where=d != 0.0)
    return Errors(E_a=E_a, E_r=E_r, offset=np.abs(d), lambda_seg=lam)


def segment(errors: Errors, none_threshold_m: float) -> np.ndarray:
    """Segment of every timestep and DOF (eq. 3.3 plus None), int8 codes of :class:`Segment`, shape (T, D)."""
    if not none_threshold_m >= 0.0:
        raise ConfigError(f"expected none_threshold_m >= 0, got {none_threshold_m!r}")
    E_a, E_r = errors.E_a, errors.E_r
    d = E_r - E_a
    beyond = E_r * d < 0.0
    towards = ~beyond & (np.abs(E_r) < np.abs(d))
    seg = np.where(beyond, Segment.BEYOND, np.where(towards, Segment.TOWARDS, Segment.AWAY)).astype(np.int8)
    seg[np.abs(E_a) <= none_threshold_m] = Segment.NONE
    return seg
