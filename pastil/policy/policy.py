"""The policy of Algorithm 1: six DMPs (weights ``w_p``) and three stiffness profiles (weights ``w_k``) on one
set of features (section 3.1)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pastil.policy import dmp, stiffness
from pastil.policy.features import check_time_grid, features_at, pydmps_phase_and_features, pydmps_psi


@dataclass(frozen=True)
class PolicyConfig:
    """Representation of a policy.

    Attributes
    ----------
    n_features : int
        RBF features shared by positions and stiffnesses (section 3.1: 50).
    phase_floor : float
        Lower bound of the canonical phase gating the forcing term (section 3.1: 0.4); 1.0 disables gating.
    phase_decay : float
        :math:`\\alpha_x`; the phase is :math:`e^{-\\alpha_x t/\\tau}` (1.0, the pydmps default the thesis used);
        pydmps mode needs it > 0 (its widths divide by it).
    alpha_z : float
        Spring-damper gain; :math:`\\beta_z = \\alpha_z/4` (critical damping, section 2.2.2); pydmps's ``ay``.
    forcing : str
        ``"shift"`` (weights in metres, no (g - y0) factor) or ``"pydmps"`` (see :mod:`pastil.policy.dmp` and
        :class:`Policy`).
    feature_width, ridge : float
        Gaussian width in centre spacings and ridge regularisation relative to the mean Gram diagonal; shift mode
        only (pydmps fixes its widths and its regression has no ridge).
    initial_stiffness_n_per_m : float
        Uniform initial translational stiffness (Algorithm 1: "uniform low value"; the thesis uses 50).
    stiffness_min_n_per_m, stiffness_max_n_per_m : float
        Bounds of the impedance controller (section 4.1: 10 and 1500).
    learn_stiffness : bool
        If False, :meth:`Policy.updated` keeps ``w_k`` (the ablation of section 5.3.3).
    learn_rotations : bool
        If False, :meth:`Policy.updated` keeps the position weights of rx, ry, rz (translations only learn
        positions; the oracles correct only translation, Appendix G.4).
    """

    n_features: int = 50
    feature_width: float = 1.0
    phase_floor: float = 0.4
    phase_decay: float = 1.0
    alpha_z: float = 25.0
    forcing: str = "shift"
    ridge: float = 1e-8
    initial_stiffness_n_per_m: float = 50.0
    stiffness_min_n_per_m: float = 10.0
    stiffness_max_n_per_m: float = 1500.0
    learn_stiffness: bool = True
    learn_rotations: bool = True

    def __post_init__(self) -> None:
        if int(self.n_features) != self.n_features or self.n_features < 2:
            raise ValueError(f"expected n_features an integer >= 2, got {self.n_features!r}")
        if not 0.0 < self.phase_floor <= 1.0:
            raise ValueError(f"expected 0 < phase_floor <= 1, got {self.phase_floor!r}")
        if not (self.alpha_z > 0.0 and self.phase_decay >= 0.0 and self.feature_width > 0.0 and self.ridge >= 0.0):
            raise ValueError(
                "expected alpha_z > 0, phase_decay >= 0, feature_width > 0, ridge >= 0, got "
                f"{self.alpha_z!r}, {self.phase_decay!r}, {self.feature_width!r}, {self.ridge!r}"
            )
        if self.forcing not in dmp.FORCING_MODES:
            raise ValueError(f"unknown forcing mode {self.forcing!r}; expected one of: {', '.join(dmp.FORCING_MODES)}")
        if self.forcing == "pydmps" and not self.phase_decay > 0.0:
            raise ValueError(f"expected phase_decay > 0 with forcing='pydmps', got {self.phase_decay!r}")
        stiffness.check_bounds(self.stiffness_min_n_per_m, self.stiffness_max_n_per_m)
        if not self.stiffness_min_n_per_m <= self.initial_stiffness_n_per_m <= self.stiffness_max_n_per_m:
            raise ValueError(
                f"expected initial stiffness within [{self.stiffness_min_n_per_m}, {self.stiffness_max_n_per_m}] "
                f"N/m, got {self.initial_stiffness_n_per_m!r}"
            )


class WeightIncrements(Protocol):
    """What :meth:`Policy.updated` reads from a learner's update."""

    dw_p: np.ndarray
    dw_k: np.ndarray


@dataclass(frozen=True, eq=False)
class Policy:
    r"""Positions and stiffnesses as functions of time; immutable (updates return a new policy).

    In pydmps mode (``PolicyConfig(forcing="pydmps")``) a policy of duration :math:`\tau_s` is pydmps's
    ``DMPs_discrete`` with run_time 1 and ``tau * dt`` = :math:`h = \Delta t/\tau_s` per sample of whatever
    uniform grid it is asked for (1 kHz for control, 100 Hz for the log), with these choices where pydmps and the
    thesis are silent:

    - phase: pydmps's Euler phase with the thesis's floor applied after every canonical step,
      :math:`x \leftarrow \max(x - a_x x h,\ 0.4)`; the same floored phase in the fit, the rollout, the features
      and the increments (one phase, section 3.1);
    - features for positions and stiffness: pydmps's :math:`\psi/\sum\psi` at that phase (one set, section 3.1);
    - sample ``k`` of a grid is pydmps's state after ``k`` steps; sample 0 is the initial state (pydmps's ``rollout``
      records only after stepping, which would start the reference one step late), and the step producing sample
      ``k`` uses the phase after ``k`` canonical steps, as pydmps's ``step`` advances the phase first;
    - y0 = the first demonstration sample, goal = the last (``gen_goal``) after ``check_offset`` (warned, once per
      process per DOF), dy0 = 0 (pydmps's ``reset_state``); a dy0 set by hand is in m/s and enters as
      :math:`\tau_s \dot y_0`;
    - fit: the demonstration on its own uniform grid is pydmps's path (its ``interp1d`` onto
      ``t * dt`` is then the identity), all ``T`` samples including the goal sample (pydmps's ``int(run_time/dt)``
      grid would drop it), central differences divided by :math:`h`, ``gen_weights`` with the floored phase; no ridge;
    - increments: raw :math:`\Delta w = \sum_t\phi(t)\Delta X_t` (Algorithm 1), so their size grows with the log
      rate, as the thesis's did.

    Attributes
    ----------
    config : PolicyConfig
    duration_s : float
        :math:`\tau`, the demonstration's duration (last sample time).
    y0, dy0, goal : array, shape (6,)
        Start, start velocity and goal of the demonstration (pydmps mode: offset goal, dy0 = 0).
    w_p : array, shape (n_features, 6)
        DMP weights; in ``"shift"`` mode metres (radians for rotations) of attractor shift, in ``"pydmps"`` mode
        pydmps's (multiplied by :math:`x (g - y_0)` in the forcing term).
    w_k : array, shape (n_features, 3)
        Stiffness weights in N/m for x, y, z.
    """

    config: PolicyConfig
    duration_s: float
    y0: np.ndarray
    dy0: np.ndarray
    goal: np.ndarray
    w_p: np.ndarray
    w_k: np.ndarray

    @classmethod
    def from_demonstration(cls, t_s: np.ndarray, demo: np.ndarray, *, config: PolicyConfig) -> "Policy":
        """Fit the DMPs to one demonstration and set a uniform initial stiffness (Algorithm 1, lines 1-2).

        Parameters
        ----------
        t_s : array, shape (T,)
            Strictly increasing sample times; ``T >= n_features``.
        demo : array, shape (T, 6)
            Positions in metres, then a rotation vector in radians relative to the nominal orientation.
        """
        t = check_time_grid(t_s)
        xi = dmp.check_trajectory("demo", demo, t.size)
        if t.size < config.n_features:
            raise ValueError(f"expected at least n_features = {config.n_features} samples, got {t.size}")
        t = t - t[0]
        duration = float(t[-1])
        y0, goal = xi[0].copy(), xi[-1].copy()
        w_k = stiffness.uniform_weights(config.n_features, config.initial_stiffness_n_per_m)
        if config.forcing == "pydmps":
            goal = dmp.pydmps_goal(y0, goal)
            w_p = _pydmps_fit(t, xi, y0, goal, duration, config)
            return cls(config, duration, y0, np.zeros_like(y0), goal, w_p, w_k)
        dy0 = np.gradient(xi, t, axis=0)[0]
        phi = features_at(t, duration, config.n_features, config.feature_width)
        gate = dmp.phase_gate(t, duration, config.phase_decay, config.phase_floor)
        scale = dmp.forcing_scale(y0, goal, config.forcing, config.alpha_z)
        w_p = dmp.fit_weights(t, xi, phi, gate, goal, scale, duration, config.alpha_z, config.ridge)
        return cls(config, duration, y0, dy0, goal, w_p, w_k)

    def _pydmps_grid(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c = self.config
        return pydmps_phase_and_features(t_s, self.duration_s, c.n_features, c.phase_decay, c.phase_floor)

    def features(self, t_s: np.ndarray) -> np.ndarray:
        """Features :math:`\\phi(t)`, shape (T, n_features); rows sum to one (pydmps mode: uniform grid from 0 s)."""
        if self.config.forcing == "pydmps":
            return self._pydmps_grid(t_s)[1]
        return features_at(t_s, self.duration_s, self.config.n_features, self.config.feature_width)

    def gate(self, t_s: np.ndarray) -> np.ndarray:
        """Canonical phase held above the floor, shape (T,) (pydmps mode: its Euler phase on a uniform grid)."""
        c = self.config
        if c.forcing == "pydmps":
            return self._pydmps_grid(t_s)[0]
        return dmp.phase_gate(check_time_grid(t_s), self.duration_s, c.phase_decay, c.phase_floor)

    def attractor(self, t_s: np.ndarray) -> np.ndarray:
        """Moving attractor :math:`u(t) = g + c\\,\\tilde x\\,\\phi^\\top w_p`, shape (T, 6)."""
        scale = dmp.forcing_scale(self.y0, self.goal, self.config.forcing, self.config.alpha_z)
        return self.goal + (self.gate(t_s)[:, None] * (self.features(t_s) @ self.w_p)) * scale

    def rollout(self, t_s: np.ndarray) -> np.ndarray:
        """Reference trajectory :math:`\\xi_{ref}` at a uniform grid from 0 s, shape (T, 6), at any rate.

        pydmps mode: pydmps's Euler integration at this grid's step (so rates differ by its discretisation error).
        """
        c = self.config
        if c.forcing == "pydmps":
            x, phi = self._pydmps_grid(t_s)
            t = check_time_grid(t_s)
            forcing = x[:, None] * (phi @ self.w_p) * (self.goal - self.y0)
            step = float(t[1] - t[0]) / self.duration_s
            return dmp.pydmps_rollout(forcing, self.y0, self.duration_s * self.dy0, self.goal, step, c.alpha_z)
        return dmp.rollout(t_s, self.attractor(t_s), self.y0, self.dy0, self.duration_s, c.alpha_z)

    def stiffness(self, t_s: np.ndarray) -> np.ndarray:
        """Translational stiffness in N/m, shape (T, 3), clamped to the configured bounds."""
        c = self.config
        return stiffness.stiffness_profile(self.features(t_s), self.w_k, c.stiffness_min_n_per_m,
                                           c.stiffness_max_n_per_m)

    def increments(self, t_s: np.ndarray, dK: np.ndarray, dP: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r"""Weight increments of Algorithm 1 from intended updates.

        Shift mode, normalised per feature:

        .. math:: \Delta w_i = \frac{\sum_t \phi_i(t)\,\Delta X_t}{\sum_t \phi_i(t)}

        the gradient step :math:`\sum_t \Delta X_t \phi(t)` (eq. 3.1) with step size :math:`1/\sum_t\phi_i(t)`: a
        locally weighted average of the intended update, so a constant :math:`\Delta K = c` raises the whole profile
        by exactly ``c`` and the learning rates do not depend on the sampling rate.

        pydmps mode, raw as in Algorithm 1: :math:`\Delta w = \sum_t \phi(t)\,\Delta X_t` for stiffness and
        positions, with no division: the front term :math:`x (g - y_0)` of the forcing does the scaling, so a DOF
        moves in proportion to its :math:`g - y_0`. A constant :math:`\Delta K = c` raises the profile at
        :math:`s` by :math:`c\,\phi(s)^\top\sum_t\phi(t)` (about ``c * T / n`` mid-motion, before clamping).

        Parameters
        ----------
        t_s : array, shape (T,)
        dK : array, shape (T, 6)
            Intended stiffness update in N/m; only x, y, z are used.
        dP : array, shape (T, 6)
            Intended position update in metres (radians for rotations).

        Returns
        -------
        dw_k : array, shape (n_features, 3)
        dw_p : array, shape (n_features, 6)
        """
        phi = self.features(t_s)
        n_k = stiffness.N_TRANSLATIONAL
        # One product for both (each BLAS call on a busy machine costs thread wake-ups).
        both = phi.T @ np.concatenate([dK[:, :n_k], dP], axis=1)
        if self.config.forcing == "shift":
            both /= phi.sum(axis=0)[:, None]
        return both[:, :n_k], both[:, n_k:]

    def position_weights_for(self, t_s: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """DMP weights (n_features, 6) that make this policy's DMPs (same start and goal) reproduce ``xi`` (T, 6)."""
        t = check_time_grid(t_s)
        xi = dmp.check_trajectory("xi", xi, t.size)
        c = self.config
        if c.forcing == "pydmps":
            return _pydmps_fit(t, xi, self.y0, self.goal, self.duration_s, c)
        scale = dmp.forcing_scale(self.y0, self.goal, c.forcing, c.alpha_z)
        return dmp.fit_weights(
            t, xi, self.features(t), self.gate(t), self.goal, scale, self.duration_s, c.alpha_z, c.ridge
        )

    def updated(self, update: WeightIncrements) -> "Policy":
        """A new policy with ``w_p + dw_p`` (rotations' columns kept unless ``learn_rotations``) and, if stiffness is
        learned, ``w_k + dw_k`` clamped to the bounds."""
        dw_p, dw_k = np.asarray(update.dw_p, dtype=float), np.asarray(update.dw_k, dtype=float)
        if dw_p.shape != self.w_p.shape or dw_k.shape != self.w_k.shape:
            raise ValueError(
                f"expected dw_p of shape {self.w_p.shape} and dw_k of shape {self.w_k.shape}, "
                f"got {dw_p.shape} and {dw_k.shape}"
            )
        if not (np.all(np.isfinite(dw_p)) and np.all(np.isfinite(dw_k))):
            raise ValueError("expected finite weight increments, got NaN or inf")
        c = self.config
        w_k = (
            stiffness.clamp_weights(self.w_k + dw_k, c.stiffness_min_n_per_m, c.stiffness_max_n_per_m)
            if c.learn_stiffness
            else self.w_k
        )
        w_p = self.w_p + dw_p
        if not c.learn_rotations:
            w_p[:, stiffness.N_TRANSLATIONAL :] = self.w_p[:, stiffness.N_TRANSLATIONAL :]
        return dataclasses.replace(self, w_p=w_p, w_k=w_k)


def _pydmps_fit(
    t_s: np.ndarray, xi: np.ndarray, y0: np.ndarray, goal: np.ndarray, duration_s: float, config: PolicyConfig
) -> np.ndarray:
    """pydmps's ``imitate_path`` weights for ``xi`` on its uniform grid from 0 s (choices in :class:`Policy`)."""
    t = check_time_grid(t_s, uniform=True)
    x, _ = pydmps_phase_and_features(t, duration_s, config.n_features, config.phase_decay, config.phase_floor)
    step = float(t[1] - t[0]) / duration_s
    f_target = dmp.pydmps_forcing_target(xi, step, goal, config.alpha_z)
    return dmp.pydmps_weights(x, pydmps_psi(x, config.n_features, config.phase_decay), f_target, y0, goal)
