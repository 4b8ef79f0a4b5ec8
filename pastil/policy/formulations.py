r"""The DMP formulations, one class each, chosen once by name from :data:`FORMULATIONS` (``policy.forcing``).

A formulation owns everything that differs between DMP codes: the fit to a demonstration, the features and phase
at a run's times, the rollout, the factor between the forcing weights and the attractor shift, and how a learner's
intended update becomes weight increments (Algorithm 1). :class:`pastil.policy.Policy` delegates to it.

=================  ==============================================================================================
``shift``          ours: the forcing as a shift of the attractor (weights in metres), exact rollout at any rate,
                   increments averaged per feature (:mod:`pastil.policy.dmp`)
``pydmps-0.2``     pydmps 0.2, the release the thesis could install (F.1.1), on its own grid of ``int(1/dt)``
                   samples (:mod:`pastil.policy.pydmps_release`); the thesis profile's
``pydmps-master``  pydmps's later GitHub code, on the same grid
``pydmps-hybrid``  what pastil called ``pydmps`` before 0.2 was matched: master's derivatives and division guard,
                   a goal offset within 1e-4, Euler-integrated at every grid it is asked for; kept so that files
                   written with it (``forcing = "pydmps"``) read as what they are
=================  ==============================================================================================

The pydmps releases map their grid to a run's times ``t`` through normalised time: grid sample ``k`` lies at
``t = k dt tau``; the reference at any ``t`` is the cubic spline through the grid's states (so that the feedforward
sees no kink at every grid sample), the phase and so the features the linear interpolation of the grid's (the
rollout continues past ``k = int(1/dt)`` for times beyond the demonstration's end). The increments live
on the fit's grid too: the learner's intended update, given at the 100 Hz learning times, is interpolated to the
``int(1/dt)`` grid times and summed raw against the features there, :math:`\Delta w = \sum_k \phi_k \Delta X(t_k)`
(Algorithm 1), so their size is set by pydmps's ``dt``, not by the log rate.
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING, Protocol

import numpy as np

from pastil.errors import ConfigError
from pastil.policy import dmp
from pastil.policy import pydmps_release as rel
from pastil.policy.features import check_time_grid, features_at, pydmps_phase_and_features, pydmps_psi

if TYPE_CHECKING:
    from pastil.policy.policy import Policy, PolicyConfig

#: Names accepted for ``policy.forcing`` that files written by older pastil carry, and what they mean now.
ALIASES = {"pydmps": "pydmps-hybrid"}


class Formulation(Protocol):
    """What :class:`pastil.policy.Policy` asks of a DMP formulation."""

    #: Increments are raw sums over samples (Algorithm 1 as written) rather than per-feature averages.
    raw_increments: bool
    #: The basis widths divide by the phase decay :math:`a_x` (pydmps's), so it must be positive.
    widths_divide_by_phase_decay: bool

    def fit(self, t_s: np.ndarray, xi: np.ndarray, config: "PolicyConfig") -> dict[str, np.ndarray | float]:
        """``y0``, ``dy0``, ``goal``, ``w_p`` and ``grid_dt`` of a policy fitted to the demonstration ``xi``."""

    def weights_for(self, policy: "Policy", t_s: np.ndarray, xi: np.ndarray) -> np.ndarray: ...

    def features(self, policy: "Policy", t_s: np.ndarray) -> np.ndarray: ...

    def gate(self, policy: "Policy", t_s: np.ndarray) -> np.ndarray: ...

    def scale(self, policy: "Policy") -> np.ndarray: ...

    def rollout(self, policy: "Policy", t_s: np.ndarray) -> np.ndarray: ...

    def increments(self, policy: "Policy", t_s: np.ndarray, both: np.ndarray) -> np.ndarray:
        """Weight increments (n, m) for the intended updates ``both`` (T, m) at ``t_s``."""


class Shift:
    """Ours: :math:`u = g + \\tilde x\\,\\phi^\\top w` (weights in metres), increments averaged per feature."""

    raw_increments = False
    widths_divide_by_phase_decay = False

    def fit(self, t_s, xi, config):
        duration = float(t_s[-1])
        y0, goal = xi[0].copy(), xi[-1].copy()
        dy0 = np.gradient(xi, t_s, axis=0)[0]
        phi = features_at(t_s, duration, config.n_features, config.feature_width)
        gate = dmp.phase_gate(t_s, duration, config.phase_decay, config.phase_floor)
        w_p = dmp.fit_weights(t_s, xi, phi, gate, goal, np.ones_like(y0), duration, config.alpha_z, config.ridge)
        return {"y0": y0, "dy0": dy0, "goal": goal, "w_p": w_p, "grid_dt": 0.0}

    def weights_for(self, policy, t_s, xi):
        c = policy.config
        return dmp.fit_weights(t_s, xi, self.features(policy, t_s), self.gate(policy, t_s), policy.goal,
                               self.scale(policy), policy.duration_s, c.alpha_z, c.ridge)

    def features(self, policy, t_s):
        c = policy.config
        return features_at(t_s, policy.duration_s, c.n_features, c.feature_width)

    def gate(self, policy, t_s):
        c = policy.config
        return dmp.phase_gate(check_time_grid(t_s), policy.duration_s, c.phase_decay, c.phase_floor)

    def scale(self, policy):
        return np.ones_like(policy.y0)

    def rollout(self, policy, t_s):
        return dmp.rollout(t_s, policy.attractor(t_s), policy.y0, policy.dy0, policy.duration_s,
                           policy.config.alpha_z)

    def increments(self, policy, t_s, both):
        phi = self.features(policy, t_s)
        return (phi.T @ both) / phi.sum(axis=0)[:, None]


def _pydmps_scale(policy: "Policy") -> np.ndarray:
    return (policy.goal - policy.y0) / (policy.config.alpha_z**2 / 4.0)


class PydmpsHybrid:
    """pastil's ``pydmps`` before 0.2 was matched: pydmps's equations Euler-integrated at whatever uniform grid
    is asked for, fitted on the demonstration's own samples (details in :class:`pastil.policy.Policy`'s
    reference: :func:`pastil.policy.dmp.pydmps_goal`, :func:`~pastil.policy.dmp.pydmps_weights`,
    :func:`~pastil.policy.dmp.pydmps_rollout`)."""

    raw_increments = True
    widths_divide_by_phase_decay = True

    def fit(self, t_s, xi, config):
        y0 = xi[0].copy()
        goal = dmp.pydmps_goal(y0, xi[-1].copy())
        return {"y0": y0, "dy0": np.zeros_like(y0), "goal": goal,
                "w_p": self._weights(t_s, xi, y0, goal, float(t_s[-1]), config), "grid_dt": 0.0}

    @staticmethod
    def _weights(t_s, xi, y0, goal, duration_s, config):
        t = check_time_grid(t_s, uniform=True)
        x, _ = pydmps_phase_and_features(t, duration_s, config.n_features, config.phase_decay, config.phase_floor)
        step = float(t[1] - t[0]) / duration_s
        f_target = dmp.pydmps_forcing_target(xi, step, goal, config.alpha_z)
        return dmp.pydmps_weights(x, pydmps_psi(x, config.n_features, config.phase_decay), f_target, y0, goal)

    def weights_for(self, policy, t_s, xi):
        return self._weights(t_s, xi, policy.y0, policy.goal, policy.duration_s, policy.config)

    def _grid(self, policy, t_s):
        c = policy.config
        return pydmps_phase_and_features(t_s, policy.duration_s, c.n_features, c.phase_decay, c.phase_floor)

    def features(self, policy, t_s):
        return self._grid(policy, t_s)[1]

    def gate(self, policy, t_s):
        return self._grid(policy, t_s)[0]

    def scale(self, policy):
        return _pydmps_scale(policy)

    def rollout(self, policy, t_s):
        x, phi = self._grid(policy, t_s)
        t = check_time_grid(t_s)
        forcing = x[:, None] * (phi @ policy.w_p) * (policy.goal - policy.y0)
        step = float(t[1] - t[0]) / policy.duration_s
        return dmp.pydmps_rollout(forcing, policy.y0, policy.duration_s * policy.dy0, policy.goal, step,
                                  policy.config.alpha_z)

    def increments(self, policy, t_s, both):
        return self.features(policy, t_s).T @ both


class TinySpanWarning(UserWarning):
    """pydmps 0.2 divides a DOF's weights by a nonzero :math:`g - y_0` smaller than its own goal offset (1e-4)."""


#: Below this :math:`|g - y_0|` pydmps 0.2's division makes a weight increment move the DOF less than it moves a
#: DOF whose start equals its goal (pydmps's own offset), the case the thesis calls "unable to handle" (4.4.5).
TINY_SPAN = 1e-4

_warned: set[tuple[str, str]] = set()


def _warn_degenerate(release: rel.Release, y0: np.ndarray, goal_given: np.ndarray, goal: np.ndarray) -> None:
    """One warning line per process, per kind and DOF, where the release meets a start equal or close to the goal."""
    moved = goal != goal_given
    tiny = ~moved & (np.abs(goal - y0) < TINY_SPAN) & (np.abs(goal - y0) > release.span_min)
    for kind, mask, text, category in (
        ("offset", moved, "y0 == goal; goal moved by +1e-4 (check_offset)", dmp.GoalOffsetWarning),
        ("tiny", tiny, f"0 < |g - y0| < {TINY_SPAN:g}; weights divided by it", TinySpanWarning),
    ):
        new = [n for n, m in zip(dmp.DOF_NAMES, mask) if m and (kind, n) not in _warned]
        if new:
            _warned.update((kind, n) for n in new)
            warnings.warn(f"pydmps {release.name} on {', '.join(new)}: {text}, so a weight increment moves these "
                          f"DOFs in proportion to |g - y0| (4.4.5)", category, stacklevel=4)


def _spline(index: np.ndarray, y: np.ndarray) -> np.ndarray:
    """pydmps's states ``y`` (M+1, D), one per step, at fractional steps ``index`` (T,): the not-a-knot cubic
    spline through them, which passes through every state and is continuous in acceleration. A straight line
    between states 52 ms apart would put an acceleration spike into the feedforward at every one (3.1 m/s² on
    Push's demonstration, against 0.12 m/s² for the spline and for the hybrid's Euler steps at 1 kHz); a Hermite
    cubic with the DMP's own velocities still jumps (0.44 m/s²)."""
    from scipy.interpolate import CubicSpline  # 0.7 s to import; only this formulation's resampling needs it

    return CubicSpline(np.arange(y.shape[0], dtype=float), y, axis=0)(index)


class PydmpsRelease:
    """A pydmps release (:data:`pastil.policy.pydmps_release.RELEASES`) on its own grid (module docstring)."""

    raw_increments = True
    widths_divide_by_phase_decay = True

    def __init__(self, release: rel.Release):
        self.release = release

    @staticmethod
    def grid_dt(config: "PolicyConfig", n_samples: int) -> float:
        """pydmps's ``dt``: ``policy.pydmps_dt``, or the demonstration's own spacing 1 / (T - 1) if that is None."""
        return 1.0 / (n_samples - 1) if config.pydmps_dt is None else float(config.pydmps_dt)

    def _weights(self, xi, y0, goal, dt, config):
        path = rel.resample(xi, dt)
        x = rel.phase(path.shape[0], dt, config.phase_decay, config.phase_floor)
        f_target = rel.forcing_target(path, goal, dt, config.alpha_z, self.release)
        return rel.weights(x, pydmps_psi(x, config.n_features, config.phase_decay), f_target, y0, goal, self.release)

    def fit(self, t_s, xi, config):
        dt = self.grid_dt(config, xi.shape[0])
        if rel.n_steps(dt) < 2:
            raise ConfigError(f"expected policy.pydmps_dt <= 0.5 (pydmps's grid needs 2 samples), got {dt!r}")
        y0 = xi[0].copy()
        goal = self.release.goal(y0, xi[-1].copy())
        _warn_degenerate(self.release, y0, xi[-1], goal)
        return {"y0": y0, "dy0": np.zeros_like(y0), "goal": goal, "w_p": self._weights(xi, y0, goal, dt, config),
                "grid_dt": dt}

    def weights_for(self, policy, t_s, xi):
        return self._weights(xi, policy.y0, policy.goal, policy.grid_dt, policy.config)

    @staticmethod
    def _index(policy, t_s) -> np.ndarray:
        """Each time's position on pydmps's grid, in steps (sample k at k dt tau)."""
        return check_time_grid(t_s) / policy.duration_s / policy.grid_dt

    @staticmethod
    def _at(index: np.ndarray, grid: np.ndarray) -> np.ndarray:
        """Linear interpolation of grid rows (M+1, ...) at fractional steps ``index`` (T,)."""
        k = np.clip(np.floor(index).astype(int), 0, grid.shape[0] - 2)
        frac = (index - k).reshape((-1,) + (1,) * (grid.ndim - 1))
        return grid[k] * (1.0 - frac) + grid[k + 1] * frac

    def _phase_to(self, policy, index):
        c = policy.config
        n = max(math.ceil(float(index.max())) + 1, rel.n_steps(policy.grid_dt), 2)
        return rel.phase(n, policy.grid_dt, c.phase_decay, c.phase_floor)

    def _features_of(self, policy, x):
        c = policy.config
        return rel.normalised(pydmps_psi(x, c.n_features, c.phase_decay), self.release)

    def gate(self, policy, t_s):
        index = self._index(policy, t_s)
        return self._at(index, self._phase_to(policy, index))

    def features(self, policy, t_s):
        return self._features_of(policy, self.gate(policy, t_s))

    def scale(self, policy):
        return _pydmps_scale(policy)

    def rollout(self, policy, t_s):
        index = self._index(policy, t_s)
        x = self._phase_to(policy, index)
        forcing = x[:, None] * (self._features_of(policy, x) @ policy.w_p) * (policy.goal - policy.y0)
        grid = rel.rollout(forcing, policy.y0, policy.goal, policy.grid_dt, policy.config.alpha_z)
        return _spline(index, grid)

    def increments(self, policy, t_s, both):
        t = check_time_grid(t_s)
        c = policy.config
        n = rel.n_steps(policy.grid_dt)
        x = rel.phase(n, policy.grid_dt, c.phase_decay, c.phase_floor)
        t_grid = np.arange(n) * policy.grid_dt * policy.duration_s
        on_grid = np.stack([np.interp(t_grid, t, both[:, j]) for j in range(both.shape[1])], axis=1)
        return self._features_of(policy, x).T @ on_grid


#: Every formulation by name.
FORMULATIONS: dict[str, Formulation] = {
    "shift": Shift(),
    "pydmps-0.2": PydmpsRelease(rel.RELEASES["0.2"]),
    "pydmps-master": PydmpsRelease(rel.RELEASES["master"]),
    "pydmps-hybrid": PydmpsHybrid(),
}


def canonical_name(name: str) -> str:
    """The formulation's name, an old file's alias resolved; one-line ConfigError for an unknown one."""
    name = ALIASES.get(name, name)
    if name not in FORMULATIONS:
        raise ConfigError(f"unknown forcing mode {name!r}; expected one of: {', '.join(FORMULATIONS)}")
    return name
