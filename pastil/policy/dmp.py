r"""Discrete DMPs for the six Cartesian DOFs, sharing one canonical phase held above a floor (eq. 2.4, section 3.1).

Per DOF, with :math:`\beta_z = \alpha_z / 4` (critical damping) and duration :math:`\tau`,

.. math::
    \tau^2 \ddot y = \alpha_z\left(\beta_z (u(t) - y) - \tau \dot y\right), \qquad
    u(t) = g + c\,\tilde x(t)\,\phi(t)^\top w, \qquad \tilde x(t) = \max(e^{-\alpha_x t/\tau},\ x_{min}),

which is eq. 2.4 with the forcing term written as a shift of the attractor, :math:`f = \alpha_z\beta_z (u - g)`.

- ``forcing="shift"`` (default): :math:`c = 1`, the weights are in metres (radians for rotations) and a weight
  increment :math:`\Delta w` moves the attractor of every DOF by the same :math:`\tilde x(t)\phi(t)^\top\Delta w`,
  which the trajectory follows with the critically damped lag of the spring-damper. A DOF whose start equals its
  goal is represented like any other.
- ``forcing="pydmps"``: :math:`c = (g - y_0) / (\alpha_z\beta_z)`, the scaling of ``pydmps``. A DOF with
  :math:`g = y_0` cannot be fitted (its forcing term vanishes) and an increment moves each DOF in proportion to
  its :math:`g - y_0`; kept only to show why it was not chosen (docs/reproduction-notes.md).

The rollout solves this linear system exactly for an input :math:`u` that is linear between samples (first-order
hold): the free response from the initial state in closed form plus the forced response by ``scipy.signal.lfilter``,
vectorised over DOFs, so any rate gives samples of the same continuous trajectory.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import signal

from pastil.policy.features import check_time_grid

#: Forcing-term formulations accepted by :func:`forcing_scale`.
FORCING_MODES = ("shift", "pydmps")


def check_trajectory(name: str, xi: np.ndarray, n_steps: int | None = None, n_dofs: int = 6) -> np.ndarray:
    """Validate a trajectory of shape (T, n_dofs), finite, with ``n_steps`` rows if given; return it as floats."""
    a = np.asarray(xi, dtype=float)
    if a.ndim != 2 or a.shape[1] != n_dofs or (n_steps is not None and a.shape[0] != n_steps):
        want = f"({n_steps if n_steps is not None else 'T'}, {n_dofs})"
        raise ValueError(f"expected {name} of shape {want}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"expected finite values in {name}, got NaN or inf")
    return a


def phase_gate(t_s: np.ndarray, duration_s: float, phase_decay: float, phase_floor: float) -> np.ndarray:
    """The canonical phase :math:`\\tilde x(t) = \\max(e^{-\\alpha_x t/\\tau}, x_{min})`, shape (T,)."""
    return np.maximum(np.exp(-phase_decay * np.asarray(t_s, dtype=float) / duration_s), phase_floor)


def forcing_scale(y0: np.ndarray, goal: np.ndarray, forcing: str, alpha_z: float) -> np.ndarray:
    """Per-DOF factor ``c`` between :math:`\\tilde x\\phi^\\top w` and the attractor shift, shape (D,)."""
    if forcing == "shift":
        return np.ones_like(np.asarray(y0, dtype=float))
    if forcing == "pydmps":
        return (np.asarray(goal, dtype=float) - y0) / (alpha_z * alpha_z / 4.0)
    raise ValueError(f"unknown forcing mode {forcing!r}; expected one of: {', '.join(FORCING_MODES)}")


def fit_weights(
    t_s: np.ndarray,
    xi: np.ndarray,
    phi: np.ndarray,
    gate: np.ndarray,
    goal: np.ndarray,
    scale: np.ndarray,
    duration_s: float,
    alpha_z: float,
    ridge: float,
) -> np.ndarray:
    r"""Ridge regression of the attractor shift that makes the DMP reproduce ``xi``.

    From the dynamics, :math:`u = y + \tau\dot y/\beta_z + \tau^2\ddot y/(\alpha_z\beta_z)`; the weights solve
    :math:`\min_w \|\tilde x\,\Phi w - (u - g)/c\|^2 + \rho\,\mathrm{tr}(\Phi^\top\Phi)/n\,\|w\|^2` per DOF.
    DOFs with ``c == 0`` (pydmps mode, start equals goal) get zero weights.

    Parameters
    ----------
    t_s : array, shape (T,)
    xi : array, shape (T, D)
    phi : array, shape (T, n)
    gate : array, shape (T,)
    goal, scale : array, shape (D,)

    Returns
    -------
    w : array, shape (n, D)
    """
    beta_z = alpha_z / 4.0
    vel = np.gradient(xi, t_s, axis=0)
    acc = np.gradient(vel, t_s, axis=0)
    shift = xi + duration_s * vel / beta_z + duration_s**2 * acc / (alpha_z * beta_z) - goal
    design = gate[:, None] * phi
    gram = design.T @ design
    gram[np.diag_indices_from(gram)] += ridge * np.trace(gram) / gram.shape[0]
    usable = np.abs(scale) > 0.0
    w = np.zeros((phi.shape[1], xi.shape[1]))
    w[:, usable] = np.linalg.solve(gram, design.T @ (shift[:, usable] / scale[usable]))
    return w


@functools.lru_cache(maxsize=16)
def _foh_filter(omega: float, step_s: float) -> tuple[np.ndarray, np.ndarray]:
    num, den, _ = signal.cont2discrete(([omega**2], [1.0, 2.0 * omega, omega**2]), step_s, method="foh")
    return np.ravel(num), np.ravel(den)


def rollout(
    t_s: np.ndarray,
    attractor: np.ndarray,
    y0: np.ndarray,
    dy0: np.ndarray,
    duration_s: float,
    alpha_z: float,
) -> np.ndarray:
    r"""Exact response of the critically damped DMP spring-damper to an attractor sampled on a uniform grid.

    With :math:`\omega = \alpha_z / (2\tau)` the system is :math:`\ddot y = \omega^2 (u - y) - 2\omega\dot y`.
    Writing :math:`e = y - u_0`, the free response is :math:`(e_0 + (\dot y_0 + \omega e_0) t) e^{-\omega t}` and the
    forced response to :math:`u - u_0` (zero at the first sample) is a first-order-hold ``lfilter``.

    Parameters
    ----------
    t_s : array, shape (T,)
        Uniform grid starting at 0 s.
    attractor : array, shape (T, D)
        :math:`u(t)` at ``t_s``.
    y0, dy0 : array, shape (D,)
        Initial position and velocity.

    Returns
    -------
    y : array, shape (T, D)
    """
    t = check_time_grid(t_s, uniform=True)
    omega = alpha_z / (2.0 * duration_s)
    b, a = _foh_filter(omega, float(t[1] - t[0]))
    u0 = attractor[0]
    e0 = y0 - u0
    free = (e0[None, :] + (dy0 + omega * e0)[None, :] * t[:, None]) * np.exp(-omega * t)[:, None]
    forced = signal.lfilter(b, a, attractor - u0, axis=0)
    return u0 + free + forced
