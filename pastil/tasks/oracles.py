"""The virtual teachers: PD forces on the end effector, saturated at a human level (section 4.3.4, Appendix C, G.4).

An oracle is a pure function of time and the end effector's translational state; it returns the Cartesian force
(N, world frame) that the episode applies to the end effector. Only the three translational DOFs are corrected
(Appendix G.4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pastil.errors import ConfigError

#: A standing person's maximum forward push at shoulder height (Appendix C, after [39]), N.
HUMAN_MAX_FORCE_N = 297.0


@dataclass(frozen=True)
class PDGains:
    """Gains of a PD oracle and its human-level saturation.

    Attributes
    ----------
    stiffness_n_per_m : float
        Proportional gain.
    damping_n_s_per_m : float
        Derivative gain (on the end effector's velocity, so the correction settles without overshoot).
    max_force_n : float
        Saturation of the force's norm: Appendix C puts a standing person's maximum push near 297 N and the safe
        level at half of it.
    axes : tuple of bool
        Which of x, y, z the oracle corrects.
    """

    stiffness_n_per_m: float = 300.0
    damping_n_s_per_m: float = 120.0
    max_force_n: float = HUMAN_MAX_FORCE_N / 2
    axes: tuple[bool, bool, bool] = (True, True, True)

    def __post_init__(self):
        for name in ("stiffness_n_per_m", "damping_n_s_per_m", "max_force_n"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ConfigError(f"oracle {name} must be a finite number >= 0, got {value!r}")
        if self.max_force_n > HUMAN_MAX_FORCE_N:
            raise ConfigError(f"oracle max_force_n must be <= {HUMAN_MAX_FORCE_N} N (a standing person's maximum "
                             f"push, Appendix C), got {self.max_force_n}")
        if len(self.axes) != 3:
            raise ConfigError(f"oracle axes must be three booleans (x, y, z), got {self.axes!r}")


def _floats(vector):
    """An array's elements as Python floats (arithmetic on numpy scalars costs several times more); other
    sequences as they are."""
    return vector.tolist() if isinstance(vector, np.ndarray) else vector


def pd_force(gains: PDGains, target_m, target_vel_m_per_s, pos_m, vel_m_per_s) -> np.ndarray:
    """Saturated PD force toward a (moving) target on the selected axes.

    .. math:: F = \\mathrm{sat}_{F_{max}}\\big(S\\,[K (x^* - x) + D (\\dot x^* - \\dot x)]\\big)

    where S selects the corrected axes and sat scales the vector down to the norm ``max_force_n``. Called every
    1 ms control step on 3-vectors, so it works on Python floats (a tenth of the time of numpy calls at this size).

    Returns
    -------
    force_n : ndarray, shape (3,)
    """
    k, d = gains.stiffness_n_per_m, gains.damping_n_s_per_m
    target_m, target_vel_m_per_s, pos_m, vel_m_per_s = map(_floats, (target_m, target_vel_m_per_s, pos_m, vel_m_per_s))
    f = [k * (target_m[i] - pos_m[i]) + d * (target_vel_m_per_s[i] - vel_m_per_s[i]) if gains.axes[i] else 0.0
         for i in range(3)]
    norm = math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2])
    if norm > gains.max_force_n:
        scale = gains.max_force_n / norm
        f = [fi * scale for fi in f]
    return np.array(f)


@dataclass(frozen=True)
class PointOracle:
    """Keeps correcting toward one point (Push, 4.3.4; Lift, 4.4.4 with only Z selected)."""

    gains: PDGains
    target_m: tuple[float, float, float]

    def __call__(self, t_s: float, pos_m: np.ndarray, vel_m_per_s: np.ndarray) -> np.ndarray:
        return pd_force(self.gains, self.target_m, (0.0, 0.0, 0.0), pos_m, vel_m_per_s)


@dataclass(frozen=True)
class TrajectoryOracle:
    """Corrects toward a desired trajectory and holds its last point afterwards (Policy Reuse Push, 4.5.3).

    Attributes
    ----------
    t_s : ndarray, shape (N,)
        Times of the desired trajectory, increasing.
    positions_m : ndarray, shape (N, 3)
        Desired end-effector positions; after ``t_s[-1]`` the last one is a PD-controlled point attractor.
    """

    gains: PDGains
    t_s: np.ndarray
    positions_m: np.ndarray

    def __call__(self, t_s: float, pos_m: np.ndarray, vel_m_per_s: np.ndarray) -> np.ndarray:
        k = int(np.searchsorted(self.t_s, t_s, side="right")) - 1
        if k >= len(self.t_s) - 1:
            return pd_force(self.gains, self.positions_m[-1], (0.0, 0.0, 0.0), pos_m, vel_m_per_s)
        k = max(k, 0)
        dt = self.t_s[k + 1] - self.t_s[k]
        w = (t_s - self.t_s[k]) / dt
        target = (1.0 - w) * self.positions_m[k] + w * self.positions_m[k + 1]
        target_vel = (self.positions_m[k + 1] - self.positions_m[k]) / dt
        return pd_force(self.gains, target, target_vel, pos_m, vel_m_per_s)
