"""Watching a run in PyBullet's GUI: one window for all of its executions, paced to the wall clock, aimed at the task,
with the reference, the stiffness and the teacher's force drawn.

The viewer is one of the run's hooks (:class:`pastil.run.RunHooks`): it gives the run its window, and each execution,
as it starts (:meth:`Viewer.on_execution`), the watcher that draws it.
Every execution is built afresh in the same window (``World(window=...)``), exactly as a headless one would be, so
a watched run gives bit for bit the data of an unwatched one. What is shown is drawn by a watcher that the execution's
scene calls after each control step (:attr:`pastil.tasks.base.Scene.watchers`): the episode loop is the same loop
with or without a window, and an unwatched execution does no work for it at all.

- at the start of each execution: the camera on the task (:func:`pastil.gui.views.task_view`), the reference as a blue
  polyline (a segment per :data:`DRAW_PERIOD_S` of it), and a label of what is executing (round, ξ_nc or ξ_corr, the
  final evaluation);
- every :data:`DRAW_PERIOD_S` of simulated time: the stiffness as three axes through the end effector
  (:func:`pastil.gui.views.stiffness_axes`, as the replays of :mod:`pastil.gui.replay` draw them) and the teacher's
  force as a magenta line (:func:`pastil.gui.views.force_tips`), each moved in place rather than drawn again;
- every :data:`PACE_PERIOD_S` of simulated time: a sleep, so that simulated time keeps to wall-clock time × speed
  (:class:`Pacer`).
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from pastil.errors import ConfigError
from pastil.gui.views import FORCE_RGB, REFERENCE_RGB, force_tips, stiffness_axes, task_view
from pastil.run import Execution, RunHooks
from pastil.sim.world import GuiWindow, World

__all__ = ["DRAW_PERIOD_S", "PACE_PERIOD_S", "Pacer", "Viewer", "check_speed"]

#: Simulated time between two redraws of the stiffness and the force, and the reference's length per segment, s.
DRAW_PERIOD_S = 0.05
#: Simulated time between two checks of the pace, s: fine enough to look smooth, coarse enough to cost nothing.
PACE_PERIOD_S = 0.02
#: Where the label is written, above the camera's target, m.
LABEL_ABOVE_TARGET_M = 0.35


def check_speed(speed: float) -> float:
    """The pace of a watched run, simulated seconds per wall-clock second: a number > 0, or ``inf`` (or 0) for as
    fast as the simulation goes; returns it, with 0 as ``inf``."""
    speed = float(speed)
    if math.isnan(speed) or speed < 0:
        raise ConfigError(f"speed must be a number >= 0 (simulated s per wall-clock s; 0 or inf: as fast as it "
                         f"goes), got {speed!r}")
    return math.inf if speed == 0 else speed


class Pacer:
    """Sleeps so that simulated time tracks wall-clock time × ``speed`` from :meth:`start`.

    An execution that falls behind (a slow machine, a software renderer) is not made to catch up in a burst: it
    goes as fast as it can until it is ahead again.

    Parameters
    ----------
    speed : float
        Simulated seconds per wall-clock second (:func:`check_speed`); ``inf`` never sleeps.
    clock, sleep : callable, optional
        The wall clock (s) and the sleep (s), injectable for tests.
    """

    def __init__(self, speed: float = 1.0, *, clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep):
        self.speed = check_speed(speed)
        self._clock, self._sleep = clock, sleep
        self._start = clock()

    def start(self) -> None:
        """Simulated time 0 is now."""
        self._start = self._clock()

    def wait(self, t_s: float) -> None:
        """Sleep until the wall clock reaches simulated time ``t_s`` (s) at the pace; at once if it has."""
        if self.speed == math.inf:
            return
        ahead = t_s / self.speed - (self._clock() - self._start)
        if ahead > 0:
            self._sleep(ahead)


class Viewer(RunHooks):
    """One PyBullet GUI window that shows every execution of a run: the hooks (:class:`pastil.run.RunHooks`) of
    :func:`pastil.run.run_experiment` that watch it.

    Parameters
    ----------
    speed : float
        Simulated seconds per wall-clock second, 1 (real time) by default; 0 or ``inf``: as fast as it goes.
    window : GuiWindow, optional
        The window to show it in; by default a new one, opened when the run first asks for it (its first
        execution, once everything before it has been checked; :class:`pastil.errors.NoDisplayError` without a
        display).
    """

    shows_window = True

    def __init__(self, speed: float = 1.0, *, window: GuiWindow | None = None):
        self.pacer = Pacer(speed)
        self._window = window

    @property
    def window(self) -> GuiWindow:
        """The window, opened when first asked for."""
        if self._window is None:
            self._window = GuiWindow()
        return self._window

    def close(self) -> None:
        """Close the window, if it was opened."""
        if self._window is not None:
            self._window.close()

    def __enter__(self) -> "Viewer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def on_execution(self, execution: Execution) -> "Watcher":
        """Aim the camera at the task, draw the reference and the label in the execution's world (built in the
        window) in place of what the last execution drew, start the pace; return the watcher to call after each
        control step."""
        window, world, reference = self.window, execution.world, np.asarray(execution.reference)
        window.clear()
        target, distance, yaw, pitch = task_view(execution.task_name)
        window.aim(target, distance, yaw, pitch)
        every = max(1, int(round(DRAW_PERIOD_S / world.dt_s)))
        corners = reference[np.unique(np.r_[0:len(reference):every, len(reference) - 1]), :3]
        for start, end in zip(corners[:-1], corners[1:]):
            window.line(start, end, REFERENCE_RGB)
        window.text(f"{execution.task_name}: {execution.stage.label}", np.add(target, [0.0, 0.0, LABEL_ABOVE_TARGET_M]))
        self.pacer.start()
        return Watcher(self, world, np.asarray(execution.stiffness), execution.stiffness_bounds_n_per_m, every,
                       max(1, int(round(PACE_PERIOD_S / world.dt_s))))


class Watcher:
    """What :meth:`Viewer.on_execution` returns: a scene watcher (:attr:`pastil.tasks.base.Scene.watchers`) that
    redraws the stiffness and the force every ``draw_every`` control steps and paces every ``pace_every``."""

    def __init__(self, viewer: Viewer, world: World, stiffness: np.ndarray, bounds: tuple[float, float],
                 draw_every: int, pace_every: int):
        self.viewer, self.stiffness, self.bounds = viewer, stiffness, bounds
        self.draw_every, self.pace_every = draw_every, pace_every
        self.items: list[int] | None = None  # the three axes and the force line, once drawn
        self._draw(0, world)

    def __call__(self, k: int, t_s: float, world: World, events: list) -> None:
        if k % self.pace_every == 0:
            self.viewer.pacer.wait(t_s)
        if k % self.draw_every == 0:
            self._draw(k, world)

    def _draw(self, k: int, world: World) -> None:
        window = self.viewer.window
        at = world.end_effector_position()
        ends, colours = stiffness_axes(at[None], self.stiffness[k][None], self.bounds)
        force = world.end_effector_force_n
        tip = at if force is None else force_tips(at[None], force[None])[0]  # no force: a line of no length
        segments = [(*ends[0, axis], colours[0, axis], 4.0) for axis in range(3)] + [(at, tip, FORCE_RGB, 3.0)]
        replace = self.items or [-1] * len(segments)
        self.items = [window.line(start, end, rgb, width, item)
                      for (start, end, rgb, width), item in zip(segments, replace)]
