"""Normalised radial basis features in normalised time, shared by the DMP forcing term and the stiffness profile.

Section 3.1: one set of 50 basis functions serves both the positions and the stiffnesses. The centres are placed
uniformly in normalised time ``s = t / tau`` (not in the canonical phase), so the phase floor, which makes the
phase constant over the end of the motion, cannot pile features onto one instant.

pydmps mode (``PolicyConfig(forcing="pydmps")``) instead uses pydmps's basis, centred in its Euler-integrated phase
(``pydmps_*`` below), for positions and stiffnesses alike, as the thesis did.
"""

from __future__ import annotations

import functools

import numpy as np

from pastil.errors import ConfigError


def check_time_grid(t_s: np.ndarray, *, uniform: bool = False) -> np.ndarray:
    """Validate sample times and return them as a float array.

    Parameters
    ----------
    t_s : array, shape (T,)
        Sample times in seconds, finite and strictly increasing.
    uniform : bool
        Also require a constant step and ``t_s[0] == 0`` (what a filtered rollout needs).

    Raises
    ------
    ValueError
        Naming what was expected and what came.
    """
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"expected sample times of shape (T,) with T >= 2, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("expected finite sample times, got NaN or inf")
    steps = np.diff(t)
    if np.any(steps <= 0.0):
        raise ValueError("expected strictly increasing sample times, got a non-positive step")
    if uniform:
        if abs(t[0]) > 1e-9 * steps[0]:
            raise ValueError(f"expected sample times starting at 0 s, got t_s[0] = {t[0]:g} s")
        if np.max(np.abs(steps - steps.mean())) > 1e-6 * steps.mean():
            raise ValueError("expected uniformly spaced sample times, got a varying step")
    return t


def rbf_features(s: np.ndarray, n_features: int, width: float = 1.0) -> np.ndarray:
    r"""Normalised Gaussian features at normalised times ``s``.

    .. math:: \phi_i(s) = \frac{\psi_i(s)}{\sum_j \psi_j(s)}, \qquad
              \psi_i(s) = \exp\left(-\frac{(s - c_i)^2}{2 (\mathrm{width}\,\Delta c)^2}\right),
              \qquad c_i = \frac{i}{n-1}

    The features sum to one at every ``s`` (a partition of unity), so a uniform weight vector gives a uniform
    profile and a profile stays inside the convex hull of its weights (used to keep stiffness in bounds).

    Parameters
    ----------
    s : array, shape (T,)
        Normalised time, 0 at the start of the demonstration and 1 at its end.
    n_features : int
        Number of features ``n`` (>= 2).
    width : float
        Standard deviation of each Gaussian in units of the centre spacing ``1 / (n - 1)``.

    Returns
    -------
    phi : array, shape (T, n_features)
    """
    if int(n_features) != n_features or n_features < 2:
        raise ValueError(f"expected n_features an integer >= 2, got {n_features!r}")
    if not width > 0.0:
        raise ValueError(f"expected a positive feature width, got {width!r}")
    spacing = 1.0 / (n_features - 1)
    centres = np.linspace(0.0, 1.0, int(n_features))
    d = (np.asarray(s, dtype=float)[:, None] - centres[None, :]) / (width * spacing)
    # Subtract the row minimum of d**2 before exponentiating so rows far outside [0, 1] do not underflow to 0/0.
    q = 0.5 * d * d
    psi = np.exp(-(q - q.min(axis=1, keepdims=True)))
    return psi / psi.sum(axis=1, keepdims=True)


@functools.lru_cache(maxsize=16)
def _grid_features(n_steps: int, step_s: float, duration_s: float, n_features: int, width: float) -> np.ndarray:
    phi = rbf_features(np.arange(n_steps) * step_s / duration_s, n_features, width)
    phi.setflags(write=False)
    return phi


def features_at(t_s: np.ndarray, duration_s: float, n_features: int, width: float = 1.0) -> np.ndarray:
    """Features at sample times ``t_s`` (shape (T, n_features)); uniform grids from 0 s are computed once and cached.

    The cached array is read-only; the run evaluates the same 1 kHz and 100 Hz grids every round.
    """
    t = check_time_grid(t_s)
    step = float(t[1] - t[0])
    if abs(t[0]) <= 1e-12 and np.allclose(np.diff(t), step, rtol=1e-9, atol=0.0):
        return _grid_features(t.size, step, float(duration_s), int(n_features), float(width))
    return rbf_features(t / duration_s, n_features, width)


# pydmps mode (``PolicyConfig(forcing="pydmps")``): the basis of pydmps's ``DMPs_discrete``, in the phase.

#: pydmps's ``step`` normalises by :math:`\sum_j\psi_j` only above this (else the raw :math:`\psi` is used).
PYDMPS_PSI_SUM_MIN = 1e-6


def pydmps_phase(n_steps: int, step: float, phase_decay: float, phase_floor: float) -> np.ndarray:
    r"""Canonical phase of pydmps's ``CanonicalSystem.step_discrete`` held above the floor of section 3.1, shape (T,).

    pydmps Euler-integrates :math:`x \mathrel{+}= -a_x x\,\tau\,dt` from :math:`x = 1`; the thesis holds the phase
    above 0.4, taken here as :math:`x \leftarrow \max(x, x_{min})` after every step. Because the free decay is
    monotone, that equals :math:`\max(x_k, x_{min})` of the unfloored sequence, so a cumulative product suffices.

    Parameters
    ----------
    n_steps : int
        Number of samples ``T``; sample ``k`` is the phase after ``k`` steps (sample 0 is ``x = 1``).
    step : float
        pydmps's ``tau * dt`` per sample: the sample spacing over the policy's duration (run_time 1).
    phase_decay, phase_floor : float
        :math:`a_x` and :math:`x_{min}`.
    """
    decay = 1.0 - phase_decay * step
    if not 0.0 < decay < 1.0:
        raise ConfigError(f"expected 0 < phase_decay * step < 1 for the Euler phase, got {phase_decay * step:g}")
    x = np.concatenate([[1.0], np.cumprod(np.full(int(n_steps) - 1, decay))])
    return np.maximum(x, phase_floor)


def pydmps_psi(x: np.ndarray, n_features: int, phase_decay: float) -> np.ndarray:
    r"""Unnormalised Gaussians of pydmps's ``gen_psi`` at phases ``x`` (T,), shape (T, n).

    Centres :math:`c_i = e^{-a_x s_i}`, :math:`s_i` uniform in [0, 1] (``gen_centers``, run_time 1); widths
    :math:`h_i = n^{1.5} / c_i / a_x`; :math:`\psi_i = e^{-h_i (x - c_i)^2}`.
    """
    centres = np.exp(-phase_decay * np.linspace(0.0, 1.0, int(n_features)))
    widths = n_features**1.5 / centres / phase_decay
    return np.exp(-widths * (np.asarray(x, dtype=float)[:, None] - centres) ** 2)


def pydmps_normalise(psi: np.ndarray) -> np.ndarray:
    """Features :math:`\\psi/\\sum\\psi` per row as pydmps's forcing term uses them (raw where the sum is tiny)."""
    total = psi.sum(axis=1, keepdims=True)
    return np.where(total > PYDMPS_PSI_SUM_MIN, psi / np.where(total > 0.0, total, 1.0), psi)


@functools.lru_cache(maxsize=16)
def _pydmps_grid(
    n_steps: int, step: float, phase_decay: float, phase_floor: float, n_features: int
) -> tuple[np.ndarray, np.ndarray]:
    x = pydmps_phase(n_steps, step, phase_decay, phase_floor)
    phi = pydmps_normalise(pydmps_psi(x, n_features, phase_decay))
    x.setflags(write=False)
    phi.setflags(write=False)
    return x, phi


def pydmps_phase_and_features(
    t_s: np.ndarray, duration_s: float, n_features: int, phase_decay: float, phase_floor: float
) -> tuple[np.ndarray, np.ndarray]:
    """Floored phase (T,) and normalised features (T, n) on a uniform grid from 0 s, cached and read-only.

    The one set of features of section 3.1 in pydmps mode: positions and stiffnesses both use it. The phase is the
    Euler phase at this grid's step ``dt / duration_s`` (pydmps's ``tau * dt`` with run_time 1), so it differs from
    :math:`e^{-a_x t/\\tau}` by the Euler error, as pydmps's does.
    """
    t = check_time_grid(t_s, uniform=True)
    step = float(t[1] - t[0]) / float(duration_s)
    return _pydmps_grid(t.size, step, float(phase_decay), float(phase_floor), int(n_features))
