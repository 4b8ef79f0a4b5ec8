r"""A person as the teacher: ``pastil teach TASK --learner NAME`` runs Algorithm 1 in PyBullet's window with a
person's corrections instead of the oracle's, the user study that Appendix G could not make.

Each round the robot executes ξ_nc; the person says "go" (SPACE); the same reference executes again (ξ_corr) while
the person pushes the end effector; the person accepts the correction (SPACE: the learner updates the policy) or
redoes it (R: ξ_corr again, from the same policy). P pauses (the simulation waits), Q stops.

The force. The person drags with the left mouse button: a handle follows the mouse on the plane through the end
effector that faces the camera (the mouse's pixel unprojected through the window camera's view and projection
matrices, :func:`pixel_ray`), and a spring-damper between the handle and the end effector pushes it, the oracle's
law (:func:`pastil.tasks.oracles.pd_force`) with the handle as its moving target:

.. math:: f = \operatorname{sat}_{f_{max}}\big(K\,(h - x) + D\,P\,(\dot h - \dot x)\big), \qquad P = I - n n^\top

where :math:`n` is the camera's viewing direction: a mouse moves the handle only in the plane of the screen, so the
person neither pushes nor brakes the robot along the line of sight. The norm is capped at the safe human force of
Appendix C, :math:`f_{max}` = 148.5 N. The keyboard is the fallback of Appendix G.1: while the mouse is not dragging,
the arrows push right, left, away and toward as seen on the screen (horizontally), Page Up and Page Down up and
down, with a magnitude that M switches. PyBullet's own mouse picking stays off (:class:`pastil.sim.world.GuiWindow`):
the force it applies is nowhere to be read. This force is what the teacher's force field returns
(:mod:`pastil.teachers`), so it is applied and logged exactly as the oracle's is (the round's ``oracle_force``).

What is kept. After every accepted round the run file is rewritten, atomically, as the complete run of the rounds
accepted so far: its final evaluation is the current policy executed without the teacher (headless, in about a
second) under the draws an ordinary run of that many rounds makes, and its ``rounds`` setting is that many. So a
stop (Q), a pause, Ctrl-C or a closed window never loses an accepted round, and every analysis reads the file as an
oracle run's; a correction not yet accepted is not kept. The file records the teacher as ``human`` and the
teacher's settings as ``teacher_config``.

The person's input comes through an event source (:class:`EventSource`): :class:`GuiEvents` reads the window's mouse,
keys and camera; tests and scripted studies give their own, and the session then runs without a window, in DIRECT
mode, with the same data.
"""

from __future__ import annotations

import collections
import contextlib
import dataclasses
import math
import signal
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping, Protocol, Sequence

import numpy as np

from pastil import config as cfgmod
from pastil.config.run_config import RunConfig, resolve_config
from pastil.dataset import read_run, same_config, write_run
from pastil.errors import PastilError, UnstableSimulationError
from pastil.gui.viewer import DRAW_PERIOD_S, Pacer, Viewer, check_speed
from pastil.gui.views import task_view
from pastil.learning import make_learner
from pastil.records import RunRecord
from pastil.run import check_output, check_seed, run_experiment, run_file_name
from pastil.sim.world import Camera, GuiWindow, SimulatorError, p, require_display
from pastil.tasks.oracles import PDGains, pd_force
from pastil.teachers import HUMAN, RoundView

__all__ = ["TEACHER", "POLL_PERIOD_S", "EventSource", "GuiEvents", "PersonInput", "HumanTeacherConfig",
           "HumanTeacher", "TeachingSession", "Taught", "pixel_ray", "plane_point", "viewing_direction",
           "screen_axes", "as_taught", "check_display", "check_start", "teach"]

#: The name a taught run file records as its teacher.
TEACHER = HUMAN
#: Simulated time between two looks at the person's mouse and keys, s: finer than the window's frames (~60 Hz).
POLL_PERIOD_S = 0.01
#: Wall-clock time between two looks while the session waits for a key, s.
WAIT_PERIOD_S = 0.02

# PyBullet's encoding of input events (getMouseEvents, getKeyboardEvents), which every event source speaks.
MOUSE_MOVE, MOUSE_BUTTON = 1, 2
LEFT_BUTTON = 0
KEY_IS_DOWN, KEY_WAS_TRIGGERED, KEY_WAS_RELEASED = p.KEY_IS_DOWN, p.KEY_WAS_TRIGGERED, p.KEY_WAS_RELEASED

GO_KEY, REDO_KEY, PAUSE_KEY, STOP_KEY, MAGNITUDE_KEY = ord(" "), ord("r"), ord("p"), ord("q"), ord("m")
#: The keyboard's pushes: key -> direction in :func:`screen_axes` (right, away from the viewer, up).
PUSH_KEYS = {
    p.B3G_RIGHT_ARROW: (1.0, 0.0, 0.0), p.B3G_LEFT_ARROW: (-1.0, 0.0, 0.0),
    p.B3G_UP_ARROW: (0.0, 1.0, 0.0), p.B3G_DOWN_ARROW: (0.0, -1.0, 0.0),
    p.B3G_PAGE_UP: (0.0, 0.0, 1.0), p.B3G_PAGE_DOWN: (0.0, 0.0, -1.0),
}

#: The handle (a cross of this half-size, m) and the spring to it, as drawn in the window.
HANDLE_HALF_M = 0.015
HANDLE_RGB, SPRING_RGB = (255, 120, 0), (90, 90, 90)
#: Where the session's two lines of text are written, above the task's camera target, m.
STATUS_ABOVE_TARGET_M, KEYS_ABOVE_TARGET_M = 0.29, 0.24


# -- geometry: the mouse's pixel in the world ----------------------------------------------------------------------

def pixel_ray(camera: Camera, pixel_px) -> tuple[np.ndarray, np.ndarray]:
    """The ray through an image point of ``camera``: its origin on the near plane (3,) m and unit direction (3,).

    ``pixel_px`` is (column, row) from the image's top-left corner, as PyBullet's mouse events and
    :meth:`pastil.sim.world.Camera.pixels` give it; the normalised device coordinates of both ends of the pixel's
    depth range are carried back to the world through the inverse of projection × view.
    """
    column, row = pixel_px
    x_ndc, y_ndc = 2.0 * column / camera.width - 1.0, 1.0 - 2.0 * row / camera.height
    to_world = np.linalg.inv(camera.projection @ camera.view)
    near, far = (to_world @ np.array([x_ndc, y_ndc, z_ndc, 1.0]) for z_ndc in (-1.0, 1.0))
    near, far = near[:3] / near[3], far[:3] / far[3]
    return near, (far - near) / np.linalg.norm(far - near)


def viewing_direction(camera: Camera) -> np.ndarray:
    """The direction the camera looks along, (3,) unit, world frame: the eye's -z axis."""
    return -camera.view[2, :3]


def plane_point(ray: tuple[np.ndarray, np.ndarray], through_m: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Where ``ray`` (origin, direction) meets the plane through ``through_m`` (3,) m with ``normal`` (3,)."""
    origin, direction = ray
    return origin + direction * (normal @ (through_m - origin)) / (normal @ direction)


def screen_axes(camera: Camera) -> np.ndarray:
    """The keyboard's axes as seen through ``camera``, rows (3, 3): right on the screen and away from the viewer,
    both horizontal, and world up. The camera has no roll, so its right axis (the eye's x) is horizontal."""
    right = camera.view[0, :3] * [1.0, 1.0, 0.0]
    right /= np.linalg.norm(right)
    up = np.array([0.0, 0.0, 1.0])
    return np.stack([right, np.cross(up, right), up])


# -- the person's input ----------------------------------------------------------------------------------------

class EventSource(Protocol):
    """Where a person's input comes from, in PyBullet's encoding: :class:`GuiEvents` in the window, a script in
    the tests."""

    def mouse_events(self) -> Sequence[tuple[int, float, float, int, int]]:
        """The mouse events since the last call, as ``p.getMouseEvents``: ``(kind, x_px, y_px, button, state)``
        with kind 1 a move and 2 a button (0 the left one), state bits as the keys'."""

    def key_events(self) -> Mapping[int, int]:
        """The keys down or changed since the last call, as ``p.getKeyboardEvents``: key code -> state bits
        (1 down, 2 pressed now, 4 released now)."""

    def camera(self) -> Camera:
        """The camera the person looks through; the mouse's pixels are its image's."""


class GuiEvents:
    """The person at a :class:`pastil.sim.world.GuiWindow`: its mouse, keys and camera.

    PyBullet's own keyboard shortcuts (w: wireframe, s: shadows, ...) are turned off, so that a key does only what
    the session says.
    """

    def __init__(self, window: GuiWindow):
        self.client = window.client
        p.configureDebugVisualizer(p.COV_ENABLE_KEYBOARD_SHORTCUTS, 0, physicsClientId=self.client)

    def mouse_events(self):
        return p.getMouseEvents(physicsClientId=self.client)

    def key_events(self):
        return p.getKeyboardEvents(physicsClientId=self.client)

    def camera(self) -> Camera:
        width, height, view, projection = p.getDebugVisualizerCamera(physicsClientId=self.client)[:4]
        # column-major OpenGL matrices, as World.camera reads them
        return Camera(np.reshape(view, (4, 4), order="F"), np.reshape(projection, (4, 4), order="F"), int(width),
                      int(height))


class PersonInput:
    """What the person is doing, as of the last :meth:`poll` of an event source.

    Attributes
    ----------
    dragging : bool
        The left mouse button holds the handle.
    ray : (ndarray (3,), ndarray (3,)) or None
        The ray through the mouse's pixel (:func:`pixel_ray`), None before the mouse was seen.
    viewing_direction : ndarray, shape (3,)
        The camera's (:func:`viewing_direction`).
    axes : ndarray, shape (3, 3)
        The keyboard's axes (:func:`screen_axes`).
    held : frozenset of int
        The keys down.
    polls : int
        How many polls were made: a new value is a new look at the person.
    """

    def __init__(self, events: EventSource):
        self.events = events
        self.dragging = False
        self.ray = None
        self.viewing_direction = np.array([1.0, 0.0, 0.0])
        self.axes = np.eye(3)
        self.held: frozenset[int] = frozenset()
        self.polls = 0
        self._cursor_px = None
        self._pressed: set[int] = set()

    def poll(self) -> None:
        """Read the events since the last poll and the camera."""
        for kind, x_px, y_px, button, state in self.events.mouse_events():
            self._cursor_px = (x_px, y_px)
            if kind == MOUSE_BUTTON and button == LEFT_BUTTON:
                if state & KEY_WAS_TRIGGERED:
                    self.dragging = True
                elif state & KEY_WAS_RELEASED:
                    self.dragging = False
        keys = self.events.key_events()
        self.held = frozenset(key for key, state in keys.items() if state & KEY_IS_DOWN)
        self._pressed |= {key for key, state in keys.items() if state & KEY_WAS_TRIGGERED}
        camera = self.events.camera()
        self.viewing_direction, self.axes = viewing_direction(camera), screen_axes(camera)
        if self._cursor_px is not None:
            self.ray = pixel_ray(camera, self._cursor_px)
        self.polls += 1

    def take(self, key: int) -> bool:
        """Whether ``key`` was pressed since it was last taken (or forgotten); it is taken."""
        if key in self._pressed:
            self._pressed.discard(key)
            return True
        return False

    def forget(self) -> None:
        """Forget the keys pressed so far: a key counts in the step of the session it was pressed in (a second
        SPACE to start a correction must not also accept it)."""
        self._pressed.clear()


# -- the teacher -------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class HumanTeacherConfig:
    """How a person's mouse and keys become the force on the end effector.

    Attributes
    ----------
    handle : PDGains
        The spring-damper between the handle and the end effector, and its cap: by default the Push oracle's gains
        (300 N/m, 120 N·s/m), so that a person pulls as hard per centimetre as the oracle, and the safe human
        force of Appendix C, 148.5 N.
    handle_velocity_window_s : float
        The handle's velocity is its displacement over this long, s: the mouse moves in steps of a window's frame
        (~17 ms), whose differences would make the damper jerk.
    key_forces_n : tuple of float
        The keyboard's magnitudes, N, each within the cap; M switches to the next, the first at the start.
    """

    handle: PDGains = PDGains()
    handle_velocity_window_s: float = 0.05
    key_forces_n: tuple[float, ...] = (10.0, 30.0, 100.0)

    def __post_init__(self):
        if not self.handle_velocity_window_s >= POLL_PERIOD_S:
            raise ValueError(f"handle_velocity_window_s must be >= {POLL_PERIOD_S} s (one poll), got "
                             f"{self.handle_velocity_window_s!r}")
        if not self.key_forces_n or not all(0.0 < f <= self.handle.max_force_n for f in self.key_forces_n):
            raise ValueError(f"key_forces_n must be forces in (0, {self.handle.max_force_n:g}] N, got "
                             f"{self.key_forces_n!r}")


class HumanTeacher:
    """A person correcting through :class:`PersonInput`: the mouse's handle, or else the keyboard
    (:class:`pastil.teachers.Teacher`).

    Attributes
    ----------
    handle_m : ndarray (3,) or None
        Where the handle was at the last control step, None when the mouse does not drag it.
    """

    def __init__(self, person: PersonInput, config: HumanTeacherConfig | None = None):
        self.person = person
        self.config = config or HumanTeacherConfig()
        self.handle_m = None
        self._magnitude = 0
        self._seen = -1
        self._samples: collections.deque = collections.deque(
            maxlen=int(round(self.config.handle_velocity_window_s / POLL_PERIOD_S)) + 1)

    @property
    def key_force_n(self) -> float:
        """The keyboard's magnitude now, N."""
        return self.config.key_forces_n[self._magnitude]

    def next_magnitude(self) -> None:
        """Switch the keyboard to its next magnitude (after the last, the first)."""
        self._magnitude = (self._magnitude + 1) % len(self.config.key_forces_n)

    def correction(self, task, view: RoundView):
        """The person's force field for the round (the same for every round: the person sees it in the window)."""
        self.let_go()
        return self.force

    def let_go(self) -> None:
        """No handle until the mouse drags again."""
        self.handle_m = None
        self._samples.clear()

    def force(self, t_s: float, position_m: np.ndarray, velocity_m_per_s: np.ndarray) -> np.ndarray:
        """The force (3,) N on the end effector at ``position_m`` moving at ``velocity_m_per_s``, at ``t_s``."""
        person = self.person
        if not (person.dragging and person.ray is not None):
            self.let_go()
            pushes = [PUSH_KEYS[key] for key in person.held if key in PUSH_KEYS]
            direction = np.sum(pushes, axis=0) @ person.axes if pushes else np.zeros(3)
            norm = np.linalg.norm(direction)
            # keys pushing two ways at once push diagonally at the same magnitude; opposite keys cancel
            return self.key_force_n * direction / norm if norm > 1e-9 else np.zeros(3)
        normal = person.viewing_direction
        handle = plane_point(person.ray, position_m, normal)
        if person.polls != self._seen:  # a new look at the mouse: a point of the handle's path
            self._seen = person.polls
            self._samples.append((t_s, handle))
        (t_then, then), (t_now, now) = self._samples[0], self._samples[-1]
        handle_velocity = (now - then) / (t_now - t_then) if t_now > t_then else np.zeros(3)
        # the damper acts in the plane of the screen only: the target's velocity along the line of sight is the
        # end effector's own
        along = normal @ velocity_m_per_s
        target_velocity = handle_velocity - (normal @ handle_velocity) * normal + along * normal
        self.handle_m = handle
        return pd_force(self.config.handle, handle, target_velocity, position_m, velocity_m_per_s)


# -- the session ------------------------------------------------------------------------------------------------

class _Stopped(Exception):
    """The person stopped the session (Q)."""


@contextlib.contextmanager
def _interrupts_deferred():
    """Hold Ctrl-C until the block is done, then raise it: a run file being made or written is finished first."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous if previous is not None else signal.default_int_handler)
    if caught:
        raise KeyboardInterrupt


def _say(text: str) -> None:
    print(f"pastil: {text}", file=sys.stderr, flush=True)


class TeachingSession:
    """One person's session of :func:`pastil.run.run_experiment`, given to it as both its ``session`` (what it
    asks between executions, and the run file rewritten after every accepted round) and its ``viewer`` (each
    execution shown in the window, paced, and the person looked at every :data:`POLL_PERIOD_S`: keys, pause, stop).

    Parameters
    ----------
    person : PersonInput
        The person's input.
    teacher : HumanTeacher
        The person's force, which corrects every ξ_corr.
    path : Path
        The run file, rewritten after every accepted round (its checks, :func:`pastil.run.check_output`, are the
        caller's).
    rounds : int
        The rounds planned, for the person's information.
    window : GuiWindow, optional
        Show the session in it; without one, it runs headless (a scripted person).
    speed : float
        Simulated seconds per wall-clock second (:func:`pastil.gui.viewer.check_speed`); with a window only.
    sleep, say : callable
        How to wait between two looks at a waiting person (s), and how to tell the person (and the terminal) what
        the session waits for; injectable for tests.

    Attributes
    ----------
    saved : RunRecord or None
        What the run file holds now, None before the first accepted round.
    """

    def __init__(self, person: PersonInput, teacher: HumanTeacher, path: Path, *, rounds: int,
                 window: GuiWindow | None = None, speed: float = 1.0, sleep: Callable[[float], None] = time.sleep,
                 say: Callable[[str], None] = _say):
        self.person, self.teacher, self.path, self.rounds = person, teacher, Path(path), rounds
        self.window = window
        self.saved: RunRecord | None = None
        self._sleep, self._say = sleep, say
        self._shows = None if window is None else Viewer(math.inf, window=window)  # the session keeps the pace
        self._paused_s = 0.0
        self._pacer = Pacer(speed if window is not None else math.inf, clock=self._clock)
        self._correcting = False
        self._status = ""
        self._anchor = np.zeros(3)
        self._texts: dict[str, int] = {}  # what is drawn in the window, by PyBullet's item ids
        self._handle_lines: list[int] = []

    def _clock(self) -> float:
        """The wall clock without the time paused: a resumed execution keeps its pace instead of racing."""
        return time.monotonic() - self._paused_s

    # what run_experiment asks between executions ---------------------------------------------------------------
    def before_correction(self, round_index: int) -> None:
        """Wait for the person's "go" (SPACE) before the round's ξ_corr."""
        self._wait(f"round {round_index} of {self.rounds}: SPACE to correct it", {GO_KEY: True})
        self._correcting = True

    def accept(self, round_index: int) -> bool:
        """Whether the person accepts the correction just made (SPACE) or wants to redo it (R)."""
        return self._wait(f"round {round_index} of {self.rounds}: SPACE to learn from it, R to redo it",
                          {GO_KEY: True, REDO_KEY: False})

    def checkpoint(self, make_record: Callable[[], RunRecord]) -> None:
        """Rewrite the run file as the record of the rounds accepted so far, which ``make_record`` makes."""
        self._show("saving the rounds so far ...")
        self.save(make_record)
        last = self.saved.rounds[-1]
        self._say(f"round {last.index} of {self.rounds} learned (cost of its xi_nc {last.cost['total']:.4f}); "
                  f"{self.path} holds {len(self.saved.rounds)} rounds, final cost "
                  f"{self.saved.final.cost['total']:.4f}")

    def save(self, make_record: Callable[[], RunRecord]) -> None:
        """Write the record that ``make_record`` makes, as taught by a person, to the run file; Ctrl-C waits until
        it is written, so that the file always holds the last record made. A file that cannot be written ends the
        session with :class:`pastil._util.writing.WriteError`, the record kept in the rescue folder it names."""
        with _interrupts_deferred():
            record = as_taught(make_record(), self.teacher.config)
            write_run(self.path, record, force=True)
        self.saved = record

    # the viewer of every execution ---------------------------------------------------------------------------
    def watch(self, world, task_name: str, label: str, reference, stiffness, stiffness_bounds_n_per_m):
        """As :meth:`pastil.gui.viewer.Viewer.watch`: show the execution about to run in the window, if any, and return
        the watcher that paces it, looks at the person every :data:`POLL_PERIOD_S` and draws the handle."""
        shown = None
        if self._shows is not None:
            shown = self._shows.watch(world, task_name, label, reference, stiffness, stiffness_bounds_n_per_m)
            # the viewer cleared the window
            self._texts, self._handle_lines, self._anchor = {}, [], np.asarray(task_view(task_name)[0])
        correcting, self._correcting = self._correcting, False
        self._show("correct it: drag the gripper, or the arrows, Page Up/Down" if correcting else "watch")
        self.person.forget()
        self._pacer.start()
        poll_every = max(1, int(round(POLL_PERIOD_S / world.dt_s)))
        draw_every = max(1, int(round(DRAW_PERIOD_S / world.dt_s)))

        def watcher(k: int, t_s: float, world, events: list) -> None:
            if shown is not None:
                shown(k, t_s, world, events)
            if k % poll_every == 0:
                self._poll()
                self._pacer.wait(t_s)
            if self.window is not None and correcting and k % draw_every == 0:
                self._draw_handle(world.end_effector_position())

        return watcher

    # the person ------------------------------------------------------------------------------------------------
    def _poll(self) -> None:
        """Look at the person: M switches the keyboard's magnitude, Q stops, P pauses."""
        person = self.person
        person.poll()
        if person.take(MAGNITUDE_KEY):
            self.teacher.next_magnitude()
            self._show()
        if person.take(STOP_KEY):
            raise _Stopped
        if person.take(PAUSE_KEY):
            self._pause()

    def _pause(self) -> None:
        """Hold everything (the simulation waits in its watcher) until P again; Q stops."""
        paused_at = time.monotonic()
        kept = f" ({len(self.saved.rounds)} rounds saved)" if self.saved else ""
        status = self._status
        self._show(f"paused{kept}: P to go on, Q to stop")
        while True:
            self._sleep(WAIT_PERIOD_S)
            self.person.poll()
            if self.person.take(STOP_KEY):
                raise _Stopped
            if self.person.take(PAUSE_KEY):
                break
        self._paused_s += time.monotonic() - paused_at
        self._show(status)

    def _wait(self, prompt: str, choices: dict[int, bool]) -> bool:
        """Show ``prompt`` and wait for one of the keys of ``choices``; return its value."""
        self._show(prompt)
        self._say(prompt)
        self.person.forget()
        while True:
            self._poll()
            for key, value in choices.items():
                if self.person.take(key):
                    return value
            self._sleep(WAIT_PERIOD_S)

    # the window -------------------------------------------------------------------------------------------------
    def _show(self, status: str | None = None) -> None:
        """Write what the session does (``status``, or the last one) and the keys in the window, if any."""
        if status is not None:
            self._status = status
        if self.window is None:
            return
        keys = f"P pause   Q stop   M the keys' force: {self.teacher.key_force_n:g} N"
        for name, text, above in (("status", self._status, STATUS_ABOVE_TARGET_M),
                                  ("keys", keys, KEYS_ABOVE_TARGET_M)):
            self._texts[name] = self.window.text(text, self._anchor + [0.0, 0.0, above],
                                                 replace=self._texts.get(name, -1))

    def _draw_handle(self, at_m: np.ndarray) -> None:
        """The handle as a cross and the spring from the end effector to it; both of no size without a handle."""
        handle = at_m if self.teacher.handle_m is None else self.teacher.handle_m
        segments = [(at_m, handle, SPRING_RGB, 2.0)] + [
            (handle - HANDLE_HALF_M * axis, handle + HANDLE_HALF_M * axis, HANDLE_RGB, 4.0) for axis in np.eye(3)]
        replace = self._handle_lines or [-1] * len(segments)
        self._handle_lines = [self.window.line(start, end, rgb, width, item)
                              for (start, end, rgb, width), item in zip(segments, replace)]


def as_taught(record: RunRecord, config: HumanTeacherConfig) -> RunRecord:
    """``record`` as a person taught it: its teacher ``human``, with the teacher's settings."""
    return dataclasses.replace(record, config=record.config | {"teacher": TEACHER,
                                                               "teacher_config": cfgmod.to_dict(config)})


# -- a whole session ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Taught:
    """How a teaching session ended, and what it kept.

    Attributes
    ----------
    path : Path or None
        The run file; None when no round was accepted (nothing is written).
    record : RunRecord or None
        What the file holds.
    ended : str
        ``"done"`` (every round), ``"stopped"`` (Q), ``"interrupted"`` (Ctrl-C), ``"window closed"`` or
        ``"unstable"`` (the simulation diverged, e.g. under too hard a push; the reason was said).
    """

    path: Path | None
    record: RunRecord | None
    ended: str


def check_display() -> None:
    """Raise :class:`pastil.errors.NoDisplayError` (one line, at once) when the window cannot open here."""
    # a person teaches at a screen: without one there is nothing to run, not a headless way to run it
    require_display("pastil teach's window", "on a machine without one: xvfb-run, with nobody to teach")


def check_start(path, task: str, learner: str, variant: str, cfg: RunConfig) -> RunRecord:
    """The run that ``--from`` continues, read and checked: one of ``task`` by ``learner`` in ``variant`` made
    with the settings of ``cfg`` but its rounds and teacher, by a learner that can load its state.

    Raises
    ------
    pastil.errors.PastilError
        In one line: a file that is not a complete run file (:func:`pastil.dataset.read_run`), of another task,
        learner or variant, or with other settings.
    """
    start = read_run(path)
    if (start.task, start.learner, start.variant) != (task, learner, variant):
        raise PastilError(f"{path} is a run of {start.task} by {start.learner} ({start.variant}); this session "
                          f"can continue only one of {task} by {learner} ({variant})")
    if not hasattr(make_learner(learner, cfg.learner), "load_state"):
        raise PastilError(f"the learner {learner!r} cannot continue a run: it has no load_state")
    stored = {key: value for key, value in start.config.items() if key != "teacher_config"}
    wanted = cfgmod.to_dict(cfg) | {"task_name": task, "learner_name": learner, "rounds": stored.get("rounds"),
                                    "teacher": stored.get("teacher", cfg.teacher)}
    if not same_config(stored, wanted, task, learner):
        raise PastilError(f"{path} was made with other settings (pastil inspect {path} lists them); continue it "
                          "with the same --profile, --config and --set")
    return start


def teach(task: str, learner: str, *, seed: int = 0, out_dir: Path = Path("data/teach"), variant: str = "default",
          profile: str = "default", rounds: int | None = None, toml_path=None, assignments=(), start_path=None,
          force: bool = False, speed: float = 1.0, events: EventSource | None = None,
          config: HumanTeacherConfig | None = None, sleep: Callable[[float], None] = time.sleep,
          say: Callable[[str], None] = _say) -> Taught:
    """Teach ``task`` to ``learner`` with a person's corrections (Algorithm 1); the run file is written after every
    accepted round.

    Parameters
    ----------
    seed, out_dir, variant, profile, rounds, toml_path, assignments, force
        As :func:`pastil.run.run_to_file`; the file is ``out_dir`` / :func:`pastil.run.run_file_name`.
    start_path : path, optional
        Continue from this run's policy and learner state (:func:`check_start`).
    speed : float
        Simulated seconds per wall-clock second in the window (1: real time).
    events : EventSource, optional
        The person's input; by default a window opens (:class:`pastil.errors.NoDisplayError` without a display)
        and its mouse and keys are read (:class:`GuiEvents`). Given, the session runs headless.
    config : HumanTeacherConfig, optional
        How the input becomes a force.
    sleep, say : callable
        As :class:`TeachingSession`.
    """
    check_seed(seed)
    check_speed(speed)
    cfg = resolve_config(task, learner, variant, profile=profile, toml_path=toml_path, assignments=assignments,
                         rounds=rounds)
    start = None if start_path is None else check_start(start_path, task, learner, variant, cfg)
    path = Path(out_dir) / run_file_name(task, learner, variant, seed)
    if start_path is not None and path.resolve() == Path(start_path).resolve():
        raise PastilError(f"the session would overwrite {path}, which it continues; give another --seed or --out")
    check_output(path, force=force)
    with contextlib.ExitStack() as stack:
        window = None
        if events is None:
            window = stack.enter_context(GuiWindow())
            events = GuiEvents(window)
        person = PersonInput(events)
        session = TeachingSession(person, HumanTeacher(person, config), path, rounds=cfg.rounds, window=window,
                                  speed=speed, sleep=sleep, say=say)
        try:
            record = run_experiment(task, learner, cfg, seed, variant=variant, viewer=session, start=start,
                                    session=session)
        except _Stopped:
            ended = "stopped"
        except KeyboardInterrupt:
            ended = "interrupted"
        except UnstableSimulationError as exc:  # e.g. the robot pushed to ten times its joints' rated speeds
            say(f"{exc}; the session ends")
            ended = "unstable"
        except SimulatorError:  # PyBullet's, once its window is closed; anything else is a bug to see
            if window is None or not window.was_closed():
                raise
            ended = "window closed"
        else:
            session.save(lambda: record)  # its final evaluation, shown, gives the last checkpoint's data again
            ended = "done"
    saved = session.saved
    return Taught(None if saved is None else path, saved, ended)
