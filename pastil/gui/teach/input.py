"""The person's input: PyBullet's mouse and key events (from the window, or from a test's own source), and the
geometry that puts the mouse's pixel in the world."""

from __future__ import annotations

from typing import Mapping, Protocol, Sequence

import numpy as np

from pastil.sim.world import Camera, GuiWindow, p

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
