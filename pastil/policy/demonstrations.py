"""The tasks' initial demonstration: part of a circle around the robot's base (sections 4.3.5, 4.4.5, 4.5.4)."""

from __future__ import annotations

import numpy as np

from pastil.errors import ConfigError


def circle_arc(
    *,
    radius_m: float = 0.5,
    height_m: float = 0.4,
    start_angle_rad: float = -np.pi / 8,
    sweep_rad: float = np.pi / 4,
    duration_s: float = 5.2,
    rate_hz: float = 100.0,
) -> tuple[np.ndarray, np.ndarray]:
    """An arc of a horizontal circle centred on the base's vertical axis, at constant height and orientation.

    The angle follows a minimum-jerk profile (rest to rest), so the demonstration has no velocity step for the
    DMP fit to chase. The default sweep is 1/8 of the circle, symmetric about the x axis (y increases).

    Parameters
    ----------
    radius_m, height_m : float
        Circle radius and constant z, in the base frame.
    start_angle_rad, sweep_rad : float
        Angle about z at the start (from the x axis) and the signed angle swept.
    duration_s, rate_hz : float
        ``round(duration_s * rate_hz) + 1`` samples uniform from ``t = 0`` to ``t = duration_s`` inclusive, so the
        last sample is the arc's end point at rest (``t = k / rate_hz`` when ``duration_s * rate_hz`` is an integer).

    Returns
    -------
    t_s : array, shape (T,)
    xi : array, shape (T, 6)
        x, y, z in metres, then the rotation vector relative to the nominal orientation (zero: kept constant).
    """
    if not (radius_m > 0 and duration_s > 0 and rate_hz > 0
            and np.isfinite([height_m, start_angle_rad, sweep_rad]).all()):
        raise ConfigError(
            f"expected radius_m > 0, duration_s > 0, rate_hz > 0 and finite angles, got radius_m={radius_m!r}, "
            f"duration_s={duration_s!r}, rate_hz={rate_hz!r}"
        )
    n = int(round(duration_s * rate_hz)) + 1
    if n < 3:
        raise ConfigError(f"expected at least 3 samples, got duration_s * rate_hz = {duration_s * rate_hz:g}")
    t = np.linspace(0.0, duration_s, n)
    s = t / duration_s
    angle = start_angle_rad + sweep_rad * s**3 * (10.0 - 15.0 * s + 6.0 * s * s)
    xi = np.zeros((n, 6))
    xi[:, 0] = radius_m * np.cos(angle)
    xi[:, 1] = radius_m * np.sin(angle)
    xi[:, 2] = height_m
    return t, xi
