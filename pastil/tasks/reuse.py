"""The Policy Reuse Push task (section 4.5): the teacher changes its mind about which cube goes off the table.

A table 1 m wide (edges at Y = +-0.5 m), its near side 0.4 m in front of the robot, carries two 0.2 m cubes at
Y = +-0.15 m. The demonstration pushes the +Y cube off the +Y edge. The oracle holds a desired trajectory — the
demonstration sped up 1.5 times, its last point then held by the PD — and after ``switch_after_rounds``
corrections mirrors it about Y = 0 so the -Y cube must go off the -Y edge (4.5.3). Two Push-type costs, one per
edge, each with a 0.5 penalty when its cube did not leave the table (4.5.2); ``total`` is the final task's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pastil.errors import ConfigError
from pastil.policy import PolicyConfig
from pastil.tasks.base import (
    Q_GRIPPER_DOWN,
    ContactWatcher,
    Scene,
    arc_through,
    check_push_duration,
    place_end_effector,
    push_cost,
)
from pastil.tasks.oracles import PDGains, TrajectoryOracle
from pastil.tasks.push import CUBE_HALF_M, TABLE_TOP_Z_M


@dataclass(frozen=True)
class ReuseConfig:
    """Parameters of the Policy Reuse Push task (m, kg, s). The cubes' X and the table's depth are our choice."""

    duration_s: float = 5.2
    table_near_x_m: float = 0.4
    table_depth_m: float = 0.6
    table_half_width_m: float = 0.5
    cube_x_m: float = 0.7
    cube_abs_y_m: float = 0.15
    cube_mass_kg: float = 1.0
    start_ee_m: tuple[float, float, float] = (0.75, 0.0, 0.5)
    arc_sweep_rad: float = np.pi / 4
    speedup: float = 1.5
    switch_after_rounds: int = 5
    oracle: PDGains = field(default_factory=lambda: PDGains(stiffness_n_per_m=400.0, damping_n_s_per_m=80.0))
    penalty: float = 0.5
    cost_weights: tuple[float, float, float] = (2.0, 1.0, 1.0)
    cube_jitter_m: float = 0.005

    def __post_init__(self):
        check_push_duration(self.duration_s)
        if self.speedup <= 0:
            raise ConfigError(f"speedup must be > 0, got {self.speedup}")
        if self.switch_after_rounds < 0:
            raise ConfigError(f"switch_after_rounds must be >= 0, got {self.switch_after_rounds}")
        if not 0.0 <= self.cube_jitter_m <= 0.04:
            raise ConfigError(f"cube_jitter_m must be in [0, 0.04] m, got {self.cube_jitter_m}")


class ReuseTask:
    """Section 4.5."""

    name = "reuse"
    weight_names = ("c_y", "c_t", "c_s")
    #: Half the side of the cubes, m.
    cube_half_m = CUBE_HALF_M
    cost_ranges = {
        "c_y": (0.0, 2.0), "c_t": (0.0, 1.0), "c_s": (0.0, 1.0), "penalty": (0.0, 0.5), "total": (0.0, 2.5),
        "initial_c_y": (0.0, 2.0), "initial_c_t": (0.0, 1.0), "initial_penalty": (0.0, 0.5),
        "initial_total": (0.0, 2.5),
    }
    nominal_orientation_xyzw = Q_GRIPPER_DOWN
    static_bodies = ("table",)
    #: The camera of replays, ``--gui`` and teaching: (target m, distance m, yaw deg, pitch deg).
    camera_view = ((0.6, 0.0, 0.45), 1.2, 90.0, -40.0)

    def __init__(self, config: ReuseConfig | None = None):
        self.config = config or ReuseConfig()

    def demonstration(self, rate_hz: float = 100.0, speedup: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        c = self.config
        return arc_through(c.start_ee_m, c.arc_sweep_rad, c.duration_s / speedup, rate_hz)

    def draw(self, rng: np.random.Generator) -> dict[str, float]:
        """Where each cube is placed this round: offsets in X and Y, uniform within +- ``cube_jitter_m``.

        The thesis's Reuse task has no random element; its repetitions differed through Gazebo's own
        non-determinism (Appendix B.1.1). Our simulation is deterministic, so without this every seed would give
        the same run; a few millimetres of placement, as a person re-setting the table would leave, makes seeds
        independent repetitions.
        """
        j = self.config.cube_jitter_m
        return {name: float(rng.uniform(-j, j)) for name in ("right_dx_m", "right_dy_m", "left_dx_m", "left_dy_m")}

    def build(self, world, draws: dict[str, float]) -> Scene:
        c = self.config
        table_centre = (c.table_near_x_m + c.table_depth_m / 2, 0.0, TABLE_TOP_Z_M / 2)
        table = world.add_box((c.table_depth_m / 2, c.table_half_width_m, TABLE_TOP_Z_M / 2), table_centre,
                              mass_kg=0.0, rgba=(0.6, 0.45, 0.3, 1.0), fixed=True)
        z = TABLE_TOP_Z_M + CUBE_HALF_M
        right = world.add_box((CUBE_HALF_M,) * 3, (c.cube_x_m + draws.get("right_dx_m", 0.0),
                                                   c.cube_abs_y_m + draws.get("right_dy_m", 0.0), z),
                              mass_kg=c.cube_mass_kg, rgba=(0.2, 0.7, 0.3, 1.0))
        left = world.add_box((CUBE_HALF_M,) * 3, (c.cube_x_m + draws.get("left_dx_m", 0.0),
                                                  -c.cube_abs_y_m + draws.get("left_dy_m", 0.0), z),
                             mass_kg=c.cube_mass_kg, rgba=(0.8, 0.3, 0.2, 1.0))
        place_end_effector(world, c.start_ee_m, self.nominal_orientation_xyzw)
        return Scene(bodies={"cube_right": right, "cube_left": left, "table": table},
                     watchers=[ContactWatcher(right), ContactWatcher(left)])

    def oracle_trajectory(self, round_index: int) -> tuple[np.ndarray, np.ndarray]:
        """The oracle's desired positions (N, 3) and their times: the demonstration sped up, mirrored after the
        switch."""
        c = self.config
        # The demonstration is a minimum-jerk arc, so sped up it is the same arc over a shorter duration.
        t_s, xi = self.demonstration(speedup=c.speedup)
        positions = xi[:, :3]
        if round_index >= c.switch_after_rounds:
            positions = positions * np.array([1.0, -1.0, 1.0])
        return t_s, positions

    def oracle(self, round_index: int) -> TrajectoryOracle:
        t_s, positions = self.oracle_trajectory(round_index)
        return TrajectoryOracle(self.config.oracle, t_s, positions)

    def cost(self, t_s, pose, stiffness, bodies, *, stiffness_max_n_per_m=PolicyConfig.stiffness_max_n_per_m):
        c = self.config
        kw = dict(weights=c.cost_weights, t_max_s=c.duration_s, penalty=c.penalty,
                  stiffness_max_n_per_m=stiffness_max_n_per_m)
        final = push_cost(t_s, bodies["cube_left"], stiffness, edge_y_m=-c.table_half_width_m, **kw)
        initial = push_cost(t_s, bodies["cube_right"], stiffness, edge_y_m=c.table_half_width_m, **kw)
        return final | {f"initial_{k}": v for k, v in initial.items() if k != "c_s"}
