r"""Translational stiffness profiles on the DMP features (section 3.1).

:math:`K_d(t) = \mathrm{clip}(\phi(t)^\top w_{k,d},\ K_{min},\ K_{max})` for the three translational DOFs; rotational
stiffness is not learned (the oracles correct only translation, Appendix G.4). Because the features are a partition
of unity, weights kept inside the bounds give a profile inside the bounds, so :func:`clamp_weights` also prevents
wind-up: a stiffness pushed against 1500 N/m for many rounds starts decreasing as soon as the rules say so.
"""

from __future__ import annotations

import numpy as np

from pastil.errors import ConfigError

#: Number of DOFs whose stiffness is learned (x, y, z).
N_TRANSLATIONAL = 3


def check_bounds(k_min_n_per_m: float, k_max_n_per_m: float) -> None:
    """Raise pastil.errors.ConfigError unless 0 < k_min <= k_max, both finite."""
    if not (np.isfinite(k_min_n_per_m) and np.isfinite(k_max_n_per_m) and 0.0 < k_min_n_per_m <= k_max_n_per_m):
        raise ConfigError(
            f"expected stiffness bounds 0 < min <= max (N/m), got min={k_min_n_per_m!r}, max={k_max_n_per_m!r}"
        )


def uniform_weights(n_features: int, stiffness_n_per_m: float) -> np.ndarray:
    """Weights of a constant profile, shape (n_features, 3)."""
    return np.full((int(n_features), N_TRANSLATIONAL), float(stiffness_n_per_m))


def clamp_weights(w_k: np.ndarray, k_min_n_per_m: float, k_max_n_per_m: float) -> np.ndarray:
    """Weights clipped to the bounds, shape (n, 3)."""
    return np.clip(w_k, k_min_n_per_m, k_max_n_per_m)


def stiffness_profile(
    phi: np.ndarray, w_k: np.ndarray, k_min_n_per_m: float, k_max_n_per_m: float
) -> np.ndarray:
    """Stiffness in N/m, shape (T, 3), from features (T, n) and weights (n, 3), clipped to the bounds."""
    return np.clip(phi @ w_k, k_min_n_per_m, k_max_n_per_m)
