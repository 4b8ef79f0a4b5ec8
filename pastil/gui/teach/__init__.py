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

The modules: :mod:`~pastil.gui.teach.input` (the person's mouse and keys, and the pixel in the world),
:mod:`~pastil.gui.teach.teacher` (their force) and :mod:`~pastil.gui.teach.session` (the session, ``teach``).
"""

from pastil.gui.teach.input import (
    GO_KEY,
    KEY_IS_DOWN,
    KEY_WAS_RELEASED,
    KEY_WAS_TRIGGERED,
    LEFT_BUTTON,
    MAGNITUDE_KEY,
    MOUSE_BUTTON,
    MOUSE_MOVE,
    PAUSE_KEY,
    POLL_PERIOD_S,
    PUSH_KEYS,
    REDO_KEY,
    STOP_KEY,
    EventSource,
    GuiEvents,
    PersonInput,
    pixel_ray,
    plane_point,
    screen_axes,
    viewing_direction,
)
from pastil.gui.teach.session import (
    TEACHER,
    Ended,
    Taught,
    TeachingSession,
    as_taught,
    check_display,
    check_start,
    teach,
)
from pastil.gui.teach.teacher import HumanTeacher, HumanTeacherConfig

__all__ = ["TEACHER", "POLL_PERIOD_S", "EventSource", "GuiEvents", "PersonInput", "HumanTeacherConfig",
           "HumanTeacher", "TeachingSession", "Taught", "Ended", "pixel_ray", "plane_point", "viewing_direction",
           "screen_axes", "as_taught", "check_display", "check_start", "teach",
           # the events an event source speaks (PyBullet's encoding)
           "MOUSE_MOVE", "MOUSE_BUTTON", "LEFT_BUTTON", "KEY_IS_DOWN", "KEY_WAS_TRIGGERED", "KEY_WAS_RELEASED",
           "GO_KEY", "REDO_KEY", "PAUSE_KEY", "STOP_KEY", "MAGNITUDE_KEY", "PUSH_KEYS"]
