r"""pydmps's discrete DMPs as its releases publish them, on pydmps's own time grid (the thesis used pydmps, F.1.1).

Two releases, read from their source (studywolf/pydmps: ``cs.py``, ``dmp.py``, ``dmp_discrete.py``):

- **0.2**, the one release on PyPI (December 2017): ``imitate_path`` takes backward differences with a zero
  prepended (the first sample's velocity and acceleration are 0), ``check_offset`` moves the goal by 1e-4 only
  where ``y0 == goal`` exactly, ``gen_weights`` always divides by :math:`g - y_0`, and ``step`` always divides
  by :math:`\sum\psi`;
- **master**, the later GitHub code: central differences (``np.gradient``), no ``check_offset`` in
  ``imitate_path``, the division by :math:`g - y_0` only where :math:`|g - y_0| > 10^{-5}`, and by
  :math:`\sum\psi` only where it exceeds :math:`10^{-6}`.

Both resample the demonstration linearly onto ``timesteps = int(run_time / dt)`` samples at ``k * dt``
(run_time 1; ``interp1d`` of the path placed at ``linspace(0, 1, T)``), whatever its own length, fit on that grid
with the phase before each canonical step (``cs.rollout``), and step the canonical system before the transformation
system, so that grid sample ``k`` (``k`` steps from the start, at ``s = k dt``) uses the phase after ``k`` steps.
The thesis's phase floor (section 3.1) is applied to the canonical phase after every step; a floor of 0 is pydmps.

Every function is vectorised over DOFs; :mod:`pastil.policy.formulations` maps the grid to a run's times.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable

import numpy as np

# the Euler step is the hybrid's (and so is gen_psi, features.pydmps_psi): the releases differ in preparation
from pastil.policy.dmp import euler_filter
from pastil.policy.linear_filter import lfilter


def backward_differences(y: np.ndarray, dt: float) -> np.ndarray:
    """pydmps 0.2's derivative along axis 0: ``np.diff / dt`` with a zero row prepended."""
    return np.concatenate([np.zeros_like(y[:1]), np.diff(y, axis=0) / dt], axis=0)


def central_differences(y: np.ndarray, dt: float) -> np.ndarray:
    """pydmps master's derivative along axis 0: ``np.gradient`` over samples, divided by ``dt``."""
    return np.gradient(y, axis=0) / dt


def offset_if_equal(y0: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """pydmps 0.2's ``check_offset``: the goal moved by +1e-4 where it equals the start exactly."""
    return np.where(np.asarray(y0) == goal, goal + 1e-4, goal)


def no_offset(y0: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """pydmps master's ``imitate_path``: the goal as given."""
    return np.array(goal, dtype=float)


@dataclass(frozen=True)
class Release:
    """What distinguishes one pydmps release's equations from another's.

    Attributes
    ----------
    name : str
    derivative : callable
        ``(y, dt) -> dy``, along axis 0, in ``imitate_path``.
    goal : callable
        ``(y0, goal) -> goal`` after ``imitate_path``'s offset rule.
    span_min : float
        ``gen_weights`` divides by :math:`g - y_0` only where its magnitude exceeds this (0: always, 0.2).
    psi_sum_min : float
        ``step`` divides by :math:`\\sum\\psi` only where it exceeds this (0: always, 0.2).
    """

    name: str
    derivative: Callable[[np.ndarray, float], np.ndarray]
    goal: Callable[[np.ndarray, np.ndarray], np.ndarray]
    span_min: float
    psi_sum_min: float


#: The releases by name.
RELEASES: dict[str, Release] = {r.name: r for r in (
    Release("0.2", backward_differences, offset_if_equal, 0.0, 0.0),
    Release("master", central_differences, no_offset, 1e-5, 1e-6),
)}


def n_steps(dt: float) -> int:
    """pydmps's ``timesteps = int(run_time / dt)`` with run_time 1."""
    return int(1.0 / dt)


def resample(xi: np.ndarray, dt: float) -> np.ndarray:
    """``imitate_path``'s path: ``xi`` (T, D) placed at ``linspace(0, 1, T)``, sampled at ``k dt``, k < timesteps."""
    s = np.linspace(0.0, 1.0, xi.shape[0])
    grid = np.arange(n_steps(dt)) * dt
    return np.stack([np.interp(grid, s, xi[:, d]) for d in range(xi.shape[1])], axis=1)


@functools.lru_cache(maxsize=32)
def _phase(n: int, dt: float, phase_decay: float, phase_floor: float) -> np.ndarray:
    x = np.empty(n)
    x[0] = max(1.0, phase_floor)
    for k in range(1, n):  # pydmps's own update, x += -a_x x dt, so that the phase is its to the last bit
        x[k] = max(x[k - 1] + (-phase_decay * x[k - 1]) * dt, phase_floor)
    x.setflags(write=False)
    return x


def phase(n: int, dt: float, phase_decay: float, phase_floor: float) -> np.ndarray:
    """The canonical phase after 0, 1, ..., n - 1 steps (``cs.step_discrete``), held above the floor, shape (n,)."""
    return _phase(int(n), float(dt), float(phase_decay), float(phase_floor))


def normalised(p: np.ndarray, release: Release) -> np.ndarray:
    """``step``'s :math:`\\psi / \\sum\\psi` per row (master: raw where the sum is at most its threshold)."""
    total = p.sum(axis=1, keepdims=True)
    if release.psi_sum_min == 0.0:
        return p / total
    return np.where(total > release.psi_sum_min, p / np.where(total > 0.0, total, 1.0), p)


def forcing_target(path: np.ndarray, goal: np.ndarray, dt: float, alpha_z: float, release: Release) -> np.ndarray:
    r"""``imitate_path``'s :math:`f = \ddot y - a_y (b_y (g - y) - \dot y)` on the grid, shape (N, D)."""
    vel = release.derivative(path, dt)
    acc = release.derivative(vel, dt)
    return acc - alpha_z * (alpha_z / 4.0 * (goal - path) - vel)


def weights(x: np.ndarray, p: np.ndarray, f_target: np.ndarray, y0: np.ndarray, goal: np.ndarray,
            release: Release) -> np.ndarray:
    r"""``gen_weights``, shape (n, D): :math:`\sum_t x\psi_b f / \sum_t x^2\psi_b`, divided by :math:`g - y_0`
    per the release, then ``nan_to_num`` (so a division by 0 is pydmps's too: inf becomes the largest float)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        w = (p.T @ (x[:, None] * f_target)) / (p.T @ (x * x))[:, None]
        span = goal - y0
        divide = np.abs(span) > release.span_min if release.span_min > 0.0 else np.ones(span.shape, bool)
        w = np.where(divide, w / np.where(divide, span, 1.0), w)
    return np.nan_to_num(w)


def rollout(forcing: np.ndarray, y0: np.ndarray, goal: np.ndarray, dt: float, alpha_z: float) -> np.ndarray:
    r"""``step`` repeated from rest at ``y0`` (``reset_state``): the states after 0, 1, ..., M steps, shape (M+1, D).

    Per step :math:`\ddot y = a_y(b_y(g - y) - \dot y) + f_k`, :math:`\dot y \mathrel{+}= \ddot y\,dt`,
    :math:`y \mathrel{+}= \dot y\,dt`; in :math:`e = y - g` the linear recurrence
    :math:`e_k - (2 - a_y dt - a_y b_y dt^2) e_{k-1} + (1 - a_y dt) e_{k-2} = dt^2 f_k` with :math:`e_{-1} = e_0`
    (zero start velocity), run by ``lfilter``. ``forcing`` is (M+1, D); row ``k`` drives the step to sample ``k``
    (row 0 is unused).
    """
    b, a = euler_filter(float(dt), float(alpha_z))  # the hybrid's filter: the same Euler step
    e0 = np.asarray(y0, dtype=float) - goal
    zi = np.stack([-(a[1] + a[2]) * e0, -a[2] * e0])
    e = lfilter(b, a, forcing[1:], zi=zi)[0]
    return np.concatenate([np.asarray(y0, dtype=float)[None, :], goal + e], axis=0)
