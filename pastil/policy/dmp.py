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
- ``forcing="pydmps-hybrid"`` (older pastil's ``"pydmps"``): pydmps's equations with
  the phase floor of section 3.1: :math:`f = x\,(g - y_0)\,\psi^\top w/\sum\psi` in pydmps's Euler-integrated
  phase, the semi-implicit Euler step, ``check_offset`` and ``gen_weights`` (:func:`pydmps_goal`,
  :func:`pydmps_weights`, :func:`pydmps_rollout`; the time mapping is in :class:`pastil.policy.Policy`). An
  increment moves each DOF in proportion to its :math:`g - y_0` (:math:`c` above, for the equivalent attractor).

In shift mode the rollout solves this linear system exactly for an input :math:`u` that is linear between samples
(first-order hold): the free response from the initial state in closed form plus the forced response by
a first-order-hold filter (:mod:`pastil.policy.linear_filter`, scipy.signal's ``cont2discrete`` and ``lfilter``
to the bit), vectorised over DOFs, so any rate gives samples of the same continuous trajectory.
"""

from __future__ import annotations

import functools
import warnings

import numpy as np

from pastil.policy.features import check_time_grid
from pastil.policy.linear_filter import first_order_hold, lfilter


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
    Used by the shift formulation (``c = 1``); the pydmps ones fit by pydmps's ``gen_weights``.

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
    return np.linalg.solve(gram, design.T @ (shift / scale))


@functools.lru_cache(maxsize=16)
def _foh_filter(omega: float, step_s: float) -> tuple[np.ndarray, np.ndarray]:
    num, den = first_order_hold([omega**2], [1.0, 2.0 * omega, omega**2], step_s)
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
    forced = lfilter(b, a, attractor - u0)
    return u0 + free + forced


# The pydmps-hybrid formulation: studywolf/pydmps ``DMPs_discrete`` with master's derivatives and guard, an offset
# within 1e-4, on the demonstration's own grid (pastil.policy.formulations.PydmpsHybrid); the releases themselves
# are pastil.policy.pydmps_release.

#: pydmps's ``check_offset``: where :math:`|y_0 - g|` is below this, the goal is moved up by it.
PYDMPS_GOAL_OFFSET = 1e-4
#: pydmps's ``gen_weights`` divides by :math:`g - y_0` only where its magnitude exceeds this.
PYDMPS_SCALE_MIN = 1e-5
#: Names of the six DOFs, in the order of a trajectory's columns.
DOF_NAMES = ("x", "y", "z", "rx", "ry", "rz")

_warned_dofs: set[str] = set()


class GoalOffsetWarning(UserWarning):
    """A DOF's start equals its goal within 1e-4 and pydmps's goal offset was applied (section 4.4.5)."""


def pydmps_goal(y0: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """The goal after pydmps's ``check_offset``, shape (D,); warns once per process per DOF it moves.

    With the offset the front term :math:`x (g - y_0)` of such a DOF is about 1e-4, so its fit needs large weights
    and a raw weight increment barely moves it: the thesis's constant Lift height (4.4.5, H.2). Warning, not
    silence, because it changes what the DOF can learn.
    """
    goal = np.array(goal, dtype=float)
    degenerate = np.abs(np.asarray(y0, dtype=float) - goal) < PYDMPS_GOAL_OFFSET
    goal[degenerate] += PYDMPS_GOAL_OFFSET
    new = [name for name, d in zip(DOF_NAMES, degenerate) if d and name not in _warned_dofs]
    if new:
        _warned_dofs.update(new)
        warnings.warn(
            f"pydmps goal offset: |g - y0| < {PYDMPS_GOAL_OFFSET:g} on {', '.join(new)}; goal moved by "
            f"+{PYDMPS_GOAL_OFFSET:g} (check_offset), so a weight increment moves these DOFs ~1e-4 as much",
            GoalOffsetWarning,
            stacklevel=4,
        )
    return goal


def pydmps_forcing_target(xi: np.ndarray, step: float, goal: np.ndarray, alpha_z: float) -> np.ndarray:
    r"""pydmps's ``imitate_path`` target :math:`f = \ddot y - a_y (b_y (g - y) - \dot y)`, shape (T, D).

    Derivatives are pydmps's central differences (``np.gradient`` over samples, divided by ``dt``) in its time
    (run_time 1), so ``step`` is the sample spacing over the duration.
    """
    beta_z = alpha_z / 4.0
    vel = np.gradient(xi, axis=0) / step
    acc = np.gradient(vel, axis=0) / step
    return acc - alpha_z * (beta_z * (goal - xi) - vel)


def pydmps_weights(x: np.ndarray, psi: np.ndarray, f_target: np.ndarray, y0: np.ndarray,
                   goal: np.ndarray) -> np.ndarray:
    r"""pydmps's ``gen_weights``: locally weighted regression per basis function, shape (n, D).

    .. math:: w_{b,d} = \frac{\sum_t x_t\,\psi_b(x_t)\,f_{t,d}}{\sum_t x_t^2\,\psi_b(x_t)} \Big/ (g_d - y_{0,d})

    the division only where :math:`|g_d - y_{0,d}| >` 1e-5, then NaN (a basis never active, 0/0) set to 0.

    Parameters
    ----------
    x : array, shape (T,)
        Floored phase at the fit's samples.
    psi : array, shape (T, n)
        Unnormalised basis (:func:`pastil.policy.features.pydmps_psi`).
    f_target : array, shape (T, D)
    y0, goal : array, shape (D,)
        Start and (offset) goal.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        w = (psi.T @ (x[:, None] * f_target)) / (psi.T @ (x * x))[:, None]
        k = goal - y0
        w = np.where(np.abs(k) > PYDMPS_SCALE_MIN, w / np.where(k == 0.0, 1.0, k), w)
    return np.nan_to_num(w)


@functools.lru_cache(maxsize=16)
def euler_filter(step: float, alpha_z: float) -> tuple[np.ndarray, np.ndarray]:
    """``lfilter`` coefficients of pydmps's semi-implicit Euler step in e = y - g (:func:`pydmps_rollout`)."""
    ah, abh2 = alpha_z * step, alpha_z * alpha_z / 4.0 * step * step
    return np.array([step * step]), np.array([1.0, -(2.0 - ah - abh2), 1.0 - ah])


def pydmps_rollout(
    forcing: np.ndarray, y0: np.ndarray, dy0: np.ndarray, goal: np.ndarray, step: float, alpha_z: float
) -> np.ndarray:
    r"""pydmps's ``step`` repeated: semi-implicit Euler of eq. 2.4, vectorised over DOFs, shape (T, D).

    Per step :math:`\ddot y = a_y(b_y(g - y) - \dot y) + f_k`, :math:`\dot y \mathrel{+}= \ddot y\,h`,
    :math:`y \mathrel{+}= \dot y\,h` (:math:`h` = ``tau * dt``). In :math:`e = y - g` this is the linear recurrence

    .. math:: e_k - (2 - a_y h - a_y b_y h^2)\,e_{k-1} + (1 - a_y h)\,e_{k-2} = h^2 f_k

    with the virtual :math:`e_{-1} = e_0 - h\dot y_0`, which ``lfilter`` runs from those initial conditions.

    Parameters
    ----------
    forcing : array, shape (T, D)
        :math:`f_k` used by the step that produces sample ``k`` (row 0 is unused: sample 0 is the initial state).
    y0, dy0 : array, shape (D,)
        Initial position and velocity, the velocity in pydmps's time (per unit of run_time).
    goal : array, shape (D,)
        The (offset) goal.
    step : float
        :math:`h`, the sample spacing over the duration.
    """
    b, a = euler_filter(float(step), float(alpha_z))
    e0 = np.asarray(y0, dtype=float) - goal
    e_prev = e0 - step * np.asarray(dy0, dtype=float)
    # lfilter's state for past outputs e_0, e_{-1} and no past inputs (b has no delays); as lfiltic, over DOFs.
    zi = np.stack([-a[1] * e0 - a[2] * e_prev, -a[2] * e0])
    e = lfilter(b, a, forcing[1:], zi=zi)[0]
    return np.concatenate([np.asarray(y0, dtype=float)[None, :], goal + e], axis=0)
