"""The link between the controller and the simulated plant: when a computed torque reaches the robot.

The thesis's controller was a Python ROS node publishing effort commands to Gazebo (Appendix F.2): it computed a
torque at its own period, and each command reached the plant after a transport and scheduling delay that varied,
then acted until the next one arrived. The thesis gives neither number. :class:`CommandLink` models that node: a
command every ``period_steps`` physics steps, computed from the state the node sees then, delivered after a delay
drawn uniformly from ``[0, max_delay_s]``, applied in order of arrival and held. Period 1 with no delay is the ideal
loop of every other part of pastil (the torque computed at a step acts during that step), and never calls this.

The delays are drawn from a generator the caller seeds (the run's seed and the execution), so an execution is
bit-identical given its seed, serial or parallel.
"""

from __future__ import annotations

import heapq

import numpy as np


class CommandLink:
    """A periodic, randomly delayed, zero-order-held torque command.

    Parameters
    ----------
    period_steps : int
        The node computes a command every this many physics steps (>= 1).
    max_delay_s : float
        Each command arrives ``U(0, max_delay_s)`` s after it was computed (>= 0).
    dt_s : float
        The physics step.
    rng : numpy.random.Generator
        Draws the delays, one per command in order.

    Notes
    -----
    The first command is taken as already in force at step 0, as if the node had been sending it while the robot
    settled at its start; without that the arm would hang unactuated for up to ``max_delay_s`` at every start.
    A command computed at step ``k`` with delay ``d`` acts from the first step ``j`` with ``j dt >= k dt + d``.
    """

    def __init__(self, period_steps: int, max_delay_s: float, dt_s: float, rng: np.random.Generator):
        if isinstance(period_steps, bool) or int(period_steps) != period_steps or period_steps < 1:
            raise ValueError(f"expected a command period of an integer >= 1 steps, got {period_steps!r}")
        if not max_delay_s >= 0.0:
            raise ValueError(f"expected a command delay >= 0 s, got {max_delay_s!r}")
        self.period_steps, self.max_delay_s, self.dt_s, self._rng = int(period_steps), float(max_delay_s), dt_s, rng
        self._pending: list[tuple[float, int, np.ndarray]] = []
        self._held: np.ndarray | None = None

    def computes_at(self, k: int) -> bool:
        """Whether the node computes a command at physics step ``k``."""
        return k % self.period_steps == 0

    def send(self, k: int, tau: np.ndarray) -> None:
        """The node's command computed at step ``k``."""
        if self._held is None:
            self._held = tau
            return
        arrival_s = k * self.dt_s + self._rng.uniform(0.0, self.max_delay_s)
        heapq.heappush(self._pending, (arrival_s, k, tau))

    def applied(self, k: int) -> np.ndarray:
        """The torque acting during physics step ``k``: the last command to have arrived by then."""
        now = k * self.dt_s + 1e-12 * self.dt_s  # an arrival at the step's instant counts (float-safe)
        while self._pending and self._pending[0][0] <= now:
            self._held = heapq.heappop(self._pending)[2]
        return self._held
