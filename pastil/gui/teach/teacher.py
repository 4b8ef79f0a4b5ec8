"""The person as a teacher: their mouse's handle and keys become the force on the end effector, through the
oracle's spring-damper law capped at the safe human force."""

from __future__ import annotations

import collections
from dataclasses import dataclass

import numpy as np

from pastil.errors import ConfigError
from pastil.gui.teach.input import POLL_PERIOD_S, PUSH_KEYS, PersonInput, plane_point
from pastil.tasks.oracles import PDGains, pd_force
from pastil.teachers import RoundView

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
            raise ConfigError(f"handle_velocity_window_s must be >= {POLL_PERIOD_S} s (one poll), got "
                             f"{self.handle_velocity_window_s!r}")
        if not self.key_forces_n or not all(0.0 < f <= self.handle.max_force_n for f in self.key_forces_n):
            raise ConfigError(f"key_forces_n must be forces in (0, {self.handle.max_force_n:g}] N, got "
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
