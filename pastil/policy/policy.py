"""The policy of Algorithm 1: six DMPs (weights ``w_p``) and three stiffness profiles (weights ``w_k``) on one
set of features (section 3.1)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pastil.errors import ConfigError, DemonstrationError
from pastil.policy import dmp, stiffness
from pastil.policy.features import check_time_grid
from pastil.policy.formulations import FORMULATIONS, Formulation, canonical_name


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
        The DMP formulation (:data:`pastil.policy.formulations.FORMULATIONS`): ``"shift"`` (ours: weights in metres,
        no (g - y0) factor), ``"pydmps-0.2"`` (the release the thesis used), ``"pydmps-master"`` or
        ``"pydmps-hybrid"`` (older pastil's ``"pydmps"``, which old files carry and which reads as it).
    pydmps_dt : float or None
        pydmps's ``dt`` (its grid has ``int(1 / dt)`` samples over the demonstration; 0.01 is pydmps's default, the
        thesis names none); None: the demonstration's own spacing, 1 / (T - 1). The pydmps releases only.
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
    pydmps_dt: float | None = 0.01
    ridge: float = 1e-8
    initial_stiffness_n_per_m: float = 50.0
    stiffness_min_n_per_m: float = 10.0
    stiffness_max_n_per_m: float = 1500.0
    learn_stiffness: bool = True
    learn_rotations: bool = True

    def __post_init__(self) -> None:
        if int(self.n_features) != self.n_features or self.n_features < 2:
            raise ConfigError(f"expected n_features an integer >= 2, got {self.n_features!r}")
        if not 0.0 < self.phase_floor <= 1.0:
            raise ConfigError(f"expected 0 < phase_floor <= 1, got {self.phase_floor!r}")
        if not (self.alpha_z > 0.0 and self.phase_decay >= 0.0 and self.feature_width > 0.0 and self.ridge >= 0.0):
            raise ConfigError(
                "expected alpha_z > 0, phase_decay >= 0, feature_width > 0, ridge >= 0, got "
                f"{self.alpha_z!r}, {self.phase_decay!r}, {self.feature_width!r}, {self.ridge!r}"
            )
        object.__setattr__(self, "forcing", canonical_name(self.forcing))
        if FORMULATIONS[self.forcing].widths_divide_by_phase_decay and not self.phase_decay > 0.0:
            raise ConfigError(f"expected phase_decay > 0 with forcing={self.forcing!r}, got {self.phase_decay!r}")
        if self.pydmps_dt is not None and not 0.0 < self.pydmps_dt <= 0.5:
            raise ConfigError(f"expected 0 < pydmps_dt <= 0.5 or None, got {self.pydmps_dt!r}")
        stiffness.check_bounds(self.stiffness_min_n_per_m, self.stiffness_max_n_per_m)
        if not self.stiffness_min_n_per_m <= self.initial_stiffness_n_per_m <= self.stiffness_max_n_per_m:
            raise ConfigError(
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

    Everything that depends on the DMP code is the formulation's (``config.forcing``,
    :mod:`pastil.policy.formulations`): the fit, the features and phase, the rollout and the increments. The
    choices of the ``pydmps-hybrid`` formulation, where pydmps and the thesis are silent:

    - phase: pydmps's Euler phase with the thesis's floor applied after every canonical step,
      :math:`x \leftarrow \max(x - a_x x h,\ 0.4)`; the same floored phase in the fit, the rollout, the features
      and the increments (one phase, section 3.1);
    - features for positions and stiffness: pydmps's :math:`\psi/\sum\psi` at that phase (one set, section 3.1);
    - sample ``k`` of a grid is pydmps's state after ``k`` steps; sample 0 is the initial state (pydmps's ``rollout``
      records only after stepping, which would start the reference one step late), and the step producing sample
      ``k`` uses the phase after ``k`` canonical steps, as pydmps's ``step`` advances the phase first;
    - y0 = the first demonstration sample, goal = the last (``gen_goal``) after an offset of 1e-4 where they are
      within 1e-4 (warned, once per process per DOF), dy0 = 0 (pydmps's ``reset_state``); a dy0 set by hand is in
      m/s and enters as :math:`\tau_s \dot y_0`;
    - fit: the demonstration on its own uniform grid, all ``T`` samples including the goal sample, central
      differences divided by :math:`h`, ``gen_weights`` with the floored phase and master's 1e-5 guard; no ridge;
    - increments: raw :math:`\Delta w = \sum_t\phi(t)\Delta X_t` (Algorithm 1) over the learning times, so their
      size grows with the log rate.

    Attributes
    ----------
    config : PolicyConfig
    duration_s : float
        :math:`\tau`, the demonstration's duration (last sample time).
    y0, dy0, goal : array, shape (6,)
        Start, start velocity and goal of the demonstration (pydmps formulations: their goal, dy0 = 0).
    w_p : array, shape (n_features, 6)
        DMP weights; in ``"shift"`` mode metres (radians for rotations) of attractor shift, in the pydmps
        formulations pydmps's (multiplied by :math:`x (g - y_0)` in the forcing term).
    w_k : array, shape (n_features, 3)
        Stiffness weights in N/m for x, y, z.
    grid_dt : float
        The pydmps releases' ``dt`` (their grid's step in normalised time); 0 for the other formulations.
    """

    config: PolicyConfig
    duration_s: float
    y0: np.ndarray
    dy0: np.ndarray
    goal: np.ndarray
    w_p: np.ndarray
    w_k: np.ndarray
    grid_dt: float = 0.0

    @property
    def formulation(self) -> Formulation:
        """The DMP formulation of ``config.forcing``."""
        return FORMULATIONS[self.config.forcing]

    @classmethod
    def from_demonstration(cls, t_s: np.ndarray, demo: np.ndarray, *, config: PolicyConfig) -> "Policy":
        """Fit the DMPs to one demonstration and set a uniform initial stiffness (Algorithm 1, lines 1-2).

        Parameters
        ----------
        t_s : array, shape (T,)
            Strictly increasing sample times; ``T >= n_features``.
        demo : array, shape (T, 6)
            Positions in metres, then a rotation vector in radians relative to the nominal orientation.

        Raises
        ------
        pastil.errors.DemonstrationError
            A demonstration of another shape, with times not strictly increasing, fewer than ``n_features``
            samples, or NaN or inf in it.
        """
        try:
            t = check_time_grid(t_s)
            xi = dmp.check_trajectory("demo", demo, t.size)
        except ValueError as exc:  # the checks of any array, said of the demonstration it came from
            raise DemonstrationError(f"the demonstration: {exc}") from None
        if t.size < config.n_features:
            raise DemonstrationError(f"the demonstration: expected at least n_features = {config.n_features} "
                                     f"samples, got {t.size}")
        t = t - t[0]
        fit = FORMULATIONS[config.forcing].fit(t, xi, config)
        w_k = stiffness.uniform_weights(config.n_features, config.initial_stiffness_n_per_m)
        return cls(config, float(t[-1]), fit["y0"], fit["dy0"], fit["goal"], fit["w_p"], w_k, fit["grid_dt"])

    def features(self, t_s: np.ndarray) -> np.ndarray:
        """Features :math:`\\phi(t)`, shape (T, n_features); rows sum to one (pydmps: uniform grid from 0 s)."""
        return self.formulation.features(self, t_s)

    def gate(self, t_s: np.ndarray) -> np.ndarray:
        """Canonical phase held above the floor, shape (T,) (pydmps: its Euler phase on a uniform grid)."""
        return self.formulation.gate(self, t_s)

    def attractor(self, t_s: np.ndarray) -> np.ndarray:
        """Moving attractor :math:`u(t) = g + c\\,\\tilde x\\,\\phi^\\top w_p`, shape (T, 6)."""
        return self.goal + (self.gate(t_s)[:, None] * (self.features(t_s) @ self.w_p)) * self.formulation.scale(self)

    def rollout(self, t_s: np.ndarray) -> np.ndarray:
        """Reference trajectory :math:`\\xi_{ref}` at a uniform grid from 0 s, shape (T, 6), at any rate."""
        return self.formulation.rollout(self, t_s)

    def stiffness(self, t_s: np.ndarray) -> np.ndarray:
        """Translational stiffness in N/m, shape (T, 3), clamped to the configured bounds."""
        c = self.config
        return stiffness.stiffness_profile(self.features(t_s), self.w_k, c.stiffness_min_n_per_m,
                                           c.stiffness_max_n_per_m)

    def increments(self, t_s: np.ndarray, dK: np.ndarray, dP: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r"""Weight increments of Algorithm 1 from intended updates.

        Shift, normalised per feature:

        .. math:: \Delta w_i = \frac{\sum_t \phi_i(t)\,\Delta X_t}{\sum_t \phi_i(t)}

        the gradient step :math:`\sum_t \Delta X_t \phi(t)` (eq. 3.1) with step size :math:`1/\sum_t\phi_i(t)`: a
        locally weighted average of the intended update, so a constant :math:`\Delta K = c` raises the whole profile
        by exactly ``c`` and the learning rates do not depend on the sampling rate.

        pydmps formulations, raw as in Algorithm 1: :math:`\Delta w = \sum_t \phi(t)\,\Delta X_t` for stiffness and
        positions, with no division: the front term :math:`x (g - y_0)` of the forcing does the scaling, so a DOF
        moves in proportion to its :math:`g - y_0`. A constant :math:`\Delta K = c` raises the profile at
        :math:`s` by :math:`c\,\phi(s)^\top\sum_t\phi(t)` (about ``c * T / n`` mid-motion, before clamping), the sum
        over the learning times (hybrid) or over pydmps's grid (the releases).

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
        n_k = stiffness.N_TRANSLATIONAL
        # One product for both (each BLAS call on a busy machine costs thread wake-ups).
        both = self.formulation.increments(self, t_s, np.concatenate([dK[:, :n_k], dP], axis=1))
        return both[:, :n_k], both[:, n_k:]

    def position_weights_for(self, t_s: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """DMP weights (n_features, 6) that make this policy's DMPs (same start and goal) reproduce ``xi`` (T, 6)."""
        t = check_time_grid(t_s)
        return self.formulation.weights_for(self, t, dmp.check_trajectory("xi", xi, t.size))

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

