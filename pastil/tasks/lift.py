"""The Lift task (section 4.4): carry a box at a constant height while its mass jumps from 1 kg to U(2, 3) kg.

The box hangs from the end effector by a fixed constraint, so the robot's own dynamics model (which gravity
compensation uses) does not know it: the controller holds it only through its stiffness, and the static sag is
m g / K_z. The reference moves along 1/8 of a circle around the base at Z = 0.45 m (4.4.1); the oracle corrects Z
only, toward 0.45 m (4.4.4).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pastil.errors import ConfigError
from pastil.policy import PolicyConfig
from pastil.policy.demonstrations import circle_arc
from pastil.tasks.base import (
    Q_GRIPPER_DOWN,
    MassChange,
    Scene,
    check_mass_range,
    named_weights,
    place_end_effector,
    stiffness_cost,
    weighted_total,
)
from pastil.tasks.oracles import PDGains, PointOracle


@dataclass(frozen=True)
class LiftConfig:
    """Parameters of the Lift task (m, kg, s). The arc is centred on the X axis, radius and sweep our choice;
    ``demo_z_rise_m`` is how far the demonstration's Z rises over the episode (4.4.5; see
    :meth:`LiftTask.demonstration`); ``cost_weights`` weigh (c_MSE, c_maxz, c_s) in eq. 4.3 (equal there).
    """

    duration_s: float = 5.2
    height_m: float = 0.45
    radius_m: float = 0.55
    arc_sweep_rad: float = np.pi / 4
    box_half_m: float = 0.04
    box_mass_kg: float = 1.0
    heavy_mass_range_kg: tuple[float, float] = (2.0, 3.0)
    mass_change_s: float = 1.6
    oracle: PDGains = field(default_factory=lambda: PDGains(stiffness_n_per_m=600.0, damping_n_s_per_m=150.0,
                                                            axes=(False, False, True)))
    mse_scale_m2: float = 0.1
    max_deviation_scale_m: float = 0.45
    demo_z_rise_m: float = 0.0
    cost_weights: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self):
        check_mass_range(self.heavy_mass_range_kg)
        if not abs(self.demo_z_rise_m) <= 0.05:
            raise ConfigError(f"demo_z_rise_m must be within +-0.05 m, got {self.demo_z_rise_m!r}")


class LiftTask:
    """Section 4.4."""

    name = "lift"
    weight_names = ("c_mse", "c_maxz", "c_s")
    cost_ranges = {"c_mse": (0.0, 10.0), "c_maxz": (0.0, 2.0), "c_s": (0.0, 1.0), "total": (0.0, 5.0)}
    nominal_orientation_xyzw = Q_GRIPPER_DOWN
    static_bodies = ()
    #: The camera of replays, ``--gui`` and teaching: (target m, distance m, yaw deg, pitch deg).
    camera_view = ((0.45, 0.0, 0.4), 1.0, 45.0, -25.0)

    def __init__(self, config: LiftConfig | None = None):
        self.config = config or LiftConfig()

    def demonstration(self, rate_hz: float = 100.0) -> tuple[np.ndarray, np.ndarray]:
        """The arc at ``height_m``, its Z rising linearly by ``demo_z_rise_m`` over the episode (4.4.5: the thesis's
        demonstration "increases very slightly", because pydmps cannot represent a DOF whose end equals its start;
        0 by default, where the Z is the constant the task asks for)."""
        c = self.config
        t, xi = circle_arc(radius_m=c.radius_m, height_m=c.height_m, start_angle_rad=-c.arc_sweep_rad / 2,
                           sweep_rad=c.arc_sweep_rad, duration_s=c.duration_s, rate_hz=rate_hz)
        if c.demo_z_rise_m:
            xi[:, 2] += c.demo_z_rise_m * t / t[-1]
        return t, xi

    def draw(self, rng: np.random.Generator) -> dict[str, float]:
        return {"mass_kg": float(rng.uniform(*self.config.heavy_mass_range_kg))}

    def build(self, world, draws: dict[str, float]) -> Scene:
        c = self.config
        start = self.demonstration()[1][0, :3]
        place_end_effector(world, start, self.nominal_orientation_xyzw)
        # Hung just below the fingertips so it never overlaps the fingers the constraint welds it to.
        below = start - np.array([0.0, 0.0, c.box_half_m + 0.01])
        box = world.add_box((c.box_half_m,) * 3, below, mass_kg=c.box_mass_kg, rgba=(0.2, 0.4, 0.8, 1.0))
        world.attach_to_end_effector(box)
        return Scene(bodies={"box": box},
                     watchers=[MassChange(box, draws["mass_kg"], lambda t_s, w: t_s >= c.mass_change_s)])

    def oracle(self, round_index: int) -> PointOracle:
        return PointOracle(self.config.oracle, (0.0, 0.0, self.config.height_m))

    def cost(self, t_s, pose, stiffness, bodies, *, stiffness_max_n_per_m=PolicyConfig.stiffness_max_n_per_m):
        """Eq. 4.3 (equal weights by default): c_MSE = mean (z - 0.45)^2 / 0.1, c_maxz = max |z - 0.45| / 0.45, c_s."""
        c = self.config
        dz = pose[:, 2] - c.height_m
        parts = {
            "c_mse": float(np.mean(dz**2) / c.mse_scale_m2),
            "c_maxz": float(np.max(np.abs(dz)) / c.max_deviation_scale_m),
            "c_s": stiffness_cost(stiffness, stiffness_max_n_per_m),
        }
        parts["total"] = weighted_total(parts, named_weights(self))
        return parts
