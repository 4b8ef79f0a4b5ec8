"""The Push task (section 4.3): push a cube off a table, fast but landing close to the edge, while its mass jumps.

Geometry (metres, world frame; robot base at the origin facing +X): the table top is at Z = 0.4 with its edge at
Y = 0.25; the 0.2 m cube of 1 kg starts with its centre at (0.7, -0.1, 0.5); the end effector starts on the cube's
-Y side and the demonstration pushes toward +Y along 1/8 of a circle around the base (4.3.5). When the cube's
centre crosses ``mass_line_y_m`` its mass becomes U(2, 3) kg (4.3.2). The oracle keeps pulling the end effector
toward a point at the table edge, at the height of the cube's centre, with an over-damped PD force (4.3.4).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pastil.policy import PolicyConfig
from pastil.tasks.base import (
    Q_GRIPPER_DOWN,
    ContactWatcher,
    MassChange,
    Scene,
    arc_through,
    check_mass_range,
    check_push_duration,
    place_end_effector,
    push_cost,
)
from pastil.tasks.oracles import PDGains, PointOracle

CUBE_HALF_M = 0.1
TABLE_TOP_Z_M = 0.4


@dataclass(frozen=True)
class PushConfig:
    """Parameters of the Push task (lengths in m, masses in kg, times in s).

    ``mass_line_y_m`` is our choice (the thesis's Fig. 4.2 is lost): halfway between the cube's start (-0.1)
    and the last Y at which its centre is still fully supported (0.25 - 0.1 = 0.15), i.e. about when the push is
    half done. The oracle's target is the edge line at the cube-centre height: the point "slightly above the
    table edge" of 4.3.4.
    """

    duration_s: float = 5.2
    cube_start_m: tuple[float, float, float] = (0.7, -0.1, 0.5)
    cube_mass_kg: float = 1.0
    heavy_mass_range_kg: tuple[float, float] = (2.0, 3.0)
    mass_line_y_m: float = 0.025
    table_edge_y_m: float = 0.25
    start_ee_m: tuple[float, float, float] = (0.7, -0.26, 0.5)
    arc_sweep_rad: float = np.pi / 4
    oracle_target_m: tuple[float, float, float] = (0.7, 0.25, 0.5)
    oracle: PDGains = field(default_factory=lambda: PDGains(stiffness_n_per_m=150.0, damping_n_s_per_m=250.0))
    cost_weights: tuple[float, float, float] = (2.0, 1.0, 1.0)

    def __post_init__(self):
        check_mass_range(self.heavy_mass_range_kg)
        check_push_duration(self.duration_s)


class PushTask:
    """Section 4.3."""

    name = "push"
    weight_names = ("c_y", "c_t", "c_s")
    #: Half the side of the cube, m.
    cube_half_m = CUBE_HALF_M
    #: Inclusive ranges of each cost component; the conformance test checks them.
    cost_ranges = {"c_y": (0.0, 2.0), "c_t": (0.0, 1.0), "c_s": (0.0, 1.0), "penalty": (0.0, 0.0), "total": (0.0, 2.0)}
    nominal_orientation_xyzw = Q_GRIPPER_DOWN
    static_bodies = ("table",)
    #: The camera of replays, ``--gui`` and teaching: (target m, distance m, yaw deg, pitch deg).
    camera_view = ((0.6, 0.0, 0.4), 1.1, 60.0, -30.0)

    def __init__(self, config: PushConfig | None = None):
        self.config = config or PushConfig()

    def demonstration(self, rate_hz: float = 100.0, speedup: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        c = self.config
        return arc_through(c.start_ee_m, c.arc_sweep_rad, c.duration_s / speedup, rate_hz)

    def draw(self, rng: np.random.Generator) -> dict[str, float]:
        return {"mass_kg": float(rng.uniform(*self.config.heavy_mass_range_kg))}

    def build(self, world, draws: dict[str, float]) -> Scene:
        c = self.config
        # The table spans Y from -0.55 to its edge and X from 0.4 to 1.0, top at Z = 0.4.
        table = world.add_box((0.3, 0.4, TABLE_TOP_Z_M / 2), (0.7, c.table_edge_y_m - 0.4, TABLE_TOP_Z_M / 2),
                              mass_kg=0.0, rgba=(0.6, 0.45, 0.3, 1.0), fixed=True)
        cube = world.add_box((CUBE_HALF_M,) * 3, c.cube_start_m, mass_kg=c.cube_mass_kg, rgba=(0.2, 0.7, 0.3, 1.0))
        place_end_effector(world, c.start_ee_m, self.nominal_orientation_xyzw)
        crossed = MassChange(cube, draws["mass_kg"], lambda t_s, w: w.body_position(cube)[1] > c.mass_line_y_m)
        return Scene(bodies={"cube": cube, "table": table}, watchers=[ContactWatcher(cube), crossed])

    def oracle(self, round_index: int) -> PointOracle:
        return PointOracle(self.config.oracle, self.config.oracle_target_m)

    def cost(self, t_s, pose, stiffness, bodies, *, stiffness_max_n_per_m=PolicyConfig.stiffness_max_n_per_m):
        c = self.config
        return push_cost(t_s, bodies["cube"], stiffness, edge_y_m=c.table_edge_y_m, weights=c.cost_weights,
                         t_max_s=c.duration_s, stiffness_max_n_per_m=stiffness_max_n_per_m)
