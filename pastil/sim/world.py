"""The simulated world: the only module that calls PyBullet for the robot and the scene.

One PyBullet client per ``World`` (DIRECT unless ``gui``), or a world rebuilt in the client of a
:class:`GuiWindow` that outlives it; a floor at z = 0 and the Panda with a fixed base at the origin:
pybullet_data's ``franka_panda/panda.urdf`` or the same robot with other dynamic parameters
(:mod:`pastil.sim.robot_model`). Everything leaves this module as plain numpy arrays in the conventions of
:mod:`pastil.sim.rotations` (xyzw quaternions, 7-DOF arm vectors).

PyBullet's model is made to match what it simulates: link damping zeroed, the arm's default velocity motors
disabled (or limited to the robot model's joint friction), the fingers held by position control, and all nine
movable DOFs passed to the model calls, whose arm block is then sliced (``calculateMassMatrix`` silently accepts
7 positions and returns a wrong matrix).
"""

from __future__ import annotations

import contextlib
import os
from typing import NamedTuple

import numpy as np
import pybullet_data


def _import_pybullet_quietly():
    """Import PyBullet without the build-time banner its C code prints, so that a user sees only our one-line
    messages. The banner goes through C stdio, hence the fd-level redirect and the C-level flush."""
    import ctypes
    import importlib
    import sys

    libc = ctypes.CDLL(None)
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        os.dup2(null, 2)
        module = importlib.import_module("pybullet")
        libc.fflush(None)
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, null):
            os.close(fd)
    return module


p = _import_pybullet_quietly()
#: What PyBullet raises, e.g. at every call once its window was closed (:meth:`GuiWindow.was_closed`).
SimulatorError = p.error

from pastil.errors import NoDisplayError
from pastil.sim import panda
from pastil.sim.protocol import RobotState
from pastil.sim.robot_model import robot_model as _robot_model
from pastil.sim.robot_model import urdf_path

_ARM = list(panda.ARM_JOINTS)
_DOFS = list(panda.MOVABLE_JOINTS)
_N_DOFS = len(_DOFS)
_ZEROS9 = [0.0] * _N_DOFS
_ORIGIN = [0.0, 0.0, 0.0]


def _checked_dofs(q) -> list[float]:
    """All nine movable DOFs as a list, refusing anything else (a 7-vector gives PyBullet a wrong mass matrix)."""
    q = list(q)
    if len(q) != _N_DOFS:
        raise ValueError(f"PyBullet's model calls need all {_N_DOFS} movable DOFs (arm + fingers), got {len(q)}")
    return q


@contextlib.contextmanager
def _display_held():
    """The reason PyBullet's GUI cannot open here (None when it can), with the display held open meanwhile.

    On Linux its window needs an X display: without one, PyBullet prints "cannot connect to X server" and hangs, so
    the display is opened through Xlib first, which fails at once. It stays open until the block ends: an X server
    resets when its last client leaves (Xvfb and xvfb-run do), and a PyBullet window opened during that reset is
    refused, and PyBullet's window thread then calls ``exit()``, which deadlocks the process (seen here about one
    window in ten under a resetting Xvfb). macOS and Windows need no X server.
    """
    import sys

    if sys.platform in ("darwin", "win32"):
        yield None
        return
    name = os.environ.get("DISPLAY")
    if not name:
        yield "DISPLAY is not set"
        return
    import ctypes
    import ctypes.util

    try:
        xlib = ctypes.CDLL(ctypes.util.find_library("X11") or "libX11.so.6")
    except OSError:
        yield "libX11 is not installed"
        return
    xlib.XOpenDisplay.argtypes, xlib.XOpenDisplay.restype = [ctypes.c_char_p], ctypes.c_void_p
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    display = xlib.XOpenDisplay(name.encode())
    if not display:
        yield f"cannot open DISPLAY={name}"
        return
    try:
        yield None
    finally:
        xlib.XCloseDisplay(display)


def display_problem() -> str | None:
    """Why PyBullet's GUI cannot open here, or None when it can (:func:`_display_held`)."""
    with _display_held() as problem:
        return problem


_GUI_ADVICE = "run it under xvfb-run, or without --gui"


@contextlib.contextmanager
def displayed(needed_by: str = "--gui", advice: str = _GUI_ADVICE):
    """Raise :class:`pastil.errors.NoDisplayError` (one line, at once) when the GUI cannot open here, naming what
    ``needed_by`` it and the ``advice``; else hold the display open for the block (:func:`_display_held`)."""
    with _display_held() as problem:
        if problem:
            raise NoDisplayError(f"no display for {needed_by}: {problem} ({advice})")
        yield


def require_display(needed_by: str = "--gui", advice: str = _GUI_ADVICE) -> None:
    """:func:`displayed`'s check alone, before any work."""
    with displayed(needed_by, advice):
        pass


class Camera(NamedTuple):
    """A camera of :meth:`World.camera`: what PyBullet's renderer is given, and the projection of points onto its
    images.

    Attributes
    ----------
    view : (4, 4) world to eye coordinates (OpenGL convention, acting on column vectors).
    projection : (4, 4) eye to clip coordinates.
    width, height : image size, pixels.
    """

    view: np.ndarray
    projection: np.ndarray
    width: int
    height: int

    def pixels(self, points_m) -> np.ndarray:
        """Image coordinates (N, 2) (column, row; the top-left pixel's centre at (0.5, 0.5)) of world points (N, 3)
        m, as :meth:`World.image` draws them: normalised device coordinates scaled to the image, rows downward."""
        points = np.asarray(points_m, dtype=float).reshape(-1, 3)
        clip = np.column_stack([points, np.ones(len(points))]) @ (self.projection @ self.view).T
        ndc = clip[:, :2] / clip[:, 3:]
        return np.column_stack([(ndc[:, 0] + 1.0) / 2.0 * self.width, (1.0 - ndc[:, 1]) / 2.0 * self.height])


class GuiWindow:
    """One PyBullet GUI window, whose client outlives the worlds built in it (``World(window=...)``), and what is
    drawn in it: the camera, debug lines and text.

    PyBullet's side panels are hidden, and its own mouse picking is off: the force it applies to a dragged body is
    nowhere to be read, so it would move the robot without a trace in the data. :class:`pastil.errors.NoDisplayError`
    at once when there is no display to open the window on (:func:`display_problem`).
    """

    def __init__(self):
        with displayed():  # held until PyBullet's own connection is made
            self.client = p.connect(p.GUI)
        for flag in (p.COV_ENABLE_GUI, p.COV_ENABLE_MOUSE_PICKING):
            p.configureDebugVisualizer(flag, 0, physicsClientId=self.client)

    def close(self) -> None:
        """Close the window (idempotent; nothing to do once a person closed it)."""
        if self.client is not None and not self.was_closed():
            p.disconnect(physicsClientId=self.client)
        self.client = None

    def was_closed(self) -> bool:
        """Whether a person closed the window (PyBullet then raises :data:`SimulatorError` at every call)."""
        return self.client is not None and not p.isConnected(physicsClientId=self.client)

    def __enter__(self) -> "GuiWindow":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @contextlib.contextmanager
    def drawing_paused(self):
        """Stop drawing the scene for the duration: loading the robot's meshes while the window draws them takes
        ten times longer."""
        p.configureDebugVisualizer(p.COV_ENABLE_RENDERING, 0, physicsClientId=self.client)
        try:
            yield
        finally:
            p.configureDebugVisualizer(p.COV_ENABLE_RENDERING, 1, physicsClientId=self.client)

    def aim(self, target_m, distance_m: float, yaw_deg: float, pitch_deg: float) -> None:
        """Point the window's camera at ``target_m`` from ``distance_m`` (yaw and pitch as :meth:`World.camera`)."""
        p.resetDebugVisualizerCamera(float(distance_m), float(yaw_deg), float(pitch_deg),
                                     [float(x) for x in target_m], physicsClientId=self.client)

    def view(self) -> np.ndarray:
        """The window camera's view matrix (4, 4), world to eye coordinates, as :attr:`Camera.view`."""
        view = p.getDebugVisualizerCamera(physicsClientId=self.client)[2]
        return np.reshape(view, (4, 4), order="F")

    def clear(self) -> None:
        """Remove every line and text drawn."""
        p.removeAllUserDebugItems(physicsClientId=self.client)

    def line(self, start_m, end_m, rgb, width: float = 2.0, replace: int = -1) -> int:
        """Draw a segment from ``start_m`` to ``end_m`` (3,) m in ``rgb`` (3,) 0-255, ``width`` pixels; return its
        id. With ``replace``, an id this returned, that segment is moved instead of another one added."""
        return p.addUserDebugLine([float(x) for x in start_m], [float(x) for x in end_m],
                                  [float(c) / 255.0 for c in rgb], float(width), replaceItemUniqueId=int(replace),
                                  physicsClientId=self.client)

    def text(self, text: str, position_m, rgb=(0, 0, 0), size: float = 1.2, replace: int = -1) -> int:
        """Write ``text`` at ``position_m`` (3,) m, facing the camera; return its id (``replace`` as :meth:`line`)."""
        return p.addUserDebugText(text, [float(x) for x in position_m], [float(c) / 255.0 for c in rgb], float(size),
                                  replaceItemUniqueId=int(replace), physicsClientId=self.client)


class World:
    """A PyBullet world with the Panda, a floor and the boxes a task adds: the reference engine of the
    :class:`pastil.sim.protocol.World` protocol, and the GUI's, the replays' and the camera's.

    Parameters
    ----------
    gui : bool
        Open a PyBullet GUI window of its own (:class:`GuiWindow`) instead of the headless DIRECT client;
        :class:`pastil.errors.NoDisplayError` at once when there is no display to open it on.
    gravity : float
        Gravity along world z, m/s² (PyBullet's default is zero).
    dt_s : float
        Physics and control period, s (1 kHz, as libfranka).
    robot_model : str
        The robot's dynamic parameters, a key of :data:`pastil.sim.robot_model.ROBOT_MODELS`. A model's joint
        damping and friction act on the simulated plant only: the model calls (mass matrix, inverse dynamics)
        ignore them, so the controller does not compensate them, as in the thesis's Gazebo simulator.
    visuals : bool, optional
        Load the robot's visual meshes (default: with the GUI only). They take no part in the physics, so a world
        without them simulates bit for bit the same, and builds in a fifth of the time; :meth:`image` needs them.
    window : GuiWindow, optional
        Build the world in this window's client instead, after emptying it (``resetSimulation``), exactly as in a
        client of its own, so that it simulates bit for bit the same; the window stays open when the world closes.
    box_friction : float
        Lateral friction of every box added without one of its own (the tasks' bodies and tables).
    """

    def __init__(self, gui: bool = False, gravity: float = -9.81, dt_s: float = 0.001, robot_model: str = "bundled",
                 visuals: bool | None = None, window: GuiWindow | None = None, box_friction: float = 0.5):
        model = _robot_model(robot_model)
        if gui and window is not None:
            raise ValueError("a world opens a GUI window of its own (gui=True) or is built in one (window=...), "
                             "not both")
        self._owned_window = GuiWindow() if gui else None
        self.window = self._owned_window or window
        self.dt_s = float(dt_s)
        self.box_friction = float(box_friction)
        self.visuals = self.window is not None if visuals is None else bool(visuals)
        self._force = None
        self._ee_pos = None
        if self.window is None:
            self._c = p.connect(p.DIRECT)
            self._build(model, float(gravity))
        else:
            self._c = self.window.client
            with self.window.drawing_paused():
                p.resetSimulation(physicsClientId=self._c)
                self._build(model, float(gravity))

    def _build(self, model, gravity: float) -> None:
        """Set up the engine and load the floor and the robot into the (empty) client, the same in every world."""
        c = self._c
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        p.setGravity(0.0, 0.0, gravity, physicsClientId=c)
        p.setTimeStep(self.dt_s, physicsClientId=c)
        self.floor = p.loadURDF("plane.urdf", physicsClientId=c)
        # The flag makes PyBullet use the file's inertias instead of estimating them from the collision meshes.
        self.robot = p.loadURDF(urdf_path(model.name, visuals=self.visuals), [0, 0, 0], useFixedBase=True,
                                flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c)
        for link in range(-1, p.getNumJoints(self.robot, physicsClientId=c)):
            p.changeDynamics(self.robot, link, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
        # Joint damping -d q̇ joins the commanded torque inside the step (measured: exactly as if added to τ); the
        # arm's velocity motors, which would otherwise brake it, are held at zero velocity with the Coulomb
        # friction as their force limit: a constraint that sticks below it and opposes sliding with it, without
        # the chattering of a -f sign(q̇) torque at 1 kHz. Both coexist with the TORQUE_CONTROL of ``step``.
        for j, damping in zip(_ARM, model.joint_damping_nms_per_rad):
            p.changeDynamics(self.robot, j, jointDamping=damping, physicsClientId=c)
        p.setJointMotorControlArray(self.robot, _ARM, p.VELOCITY_CONTROL, forces=list(model.joint_friction_nm),
                                    physicsClientId=c)
        self.set_gripper(0.04)
        self.reset_arm(panda.HOME_Q7)

    # -- lifetime -------------------------------------------------------------------------------------------
    def close(self) -> None:
        """Disconnect the client, unless it is a window's the world was built in (idempotent)."""
        if self._owned_window is not None:
            self._owned_window.close()
        elif self._c is not None and self.window is None:
            p.disconnect(physicsClientId=self._c)
        self._c = None

    def __enter__(self) -> "World":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- scene ----------------------------------------------------------------------------------------------
    def add_box(self, half_extents_m, position_m, mass_kg: float, rgba=(0.8, 0.5, 0.2, 1.0), fixed: bool = False,
                lateral_friction: float | None = None) -> int:
        """Add a box; ``fixed`` (or zero mass) makes it static; its lateral friction is the world's
        ``box_friction`` unless given. Returns its body id."""
        c = self._c
        half = [float(h) for h in half_extents_m]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=list(rgba), physicsClientId=c)
        body = p.createMultiBody(0.0 if fixed else float(mass_kg), col, vis, [float(x) for x in position_m],
                                 physicsClientId=c)
        friction = self.box_friction if lateral_friction is None else lateral_friction
        p.changeDynamics(body, -1, lateralFriction=float(friction), physicsClientId=c)
        return body

    def set_mass(self, body: int, mass_kg: float) -> None:
        """Change a body's mass, kg."""
        p.changeDynamics(body, -1, mass=float(mass_kg), physicsClientId=self._c)

    def body_position(self, body: int) -> np.ndarray:
        """Base position of a body, (3,) m."""
        return np.array(p.getBasePositionAndOrientation(body, physicsClientId=self._c)[0])

    def body_velocity(self, body: int) -> np.ndarray:
        """Linear velocity of a body's base, (3,) m/s."""
        return np.array(p.getBaseVelocity(body, physicsClientId=self._c)[0])

    def attach_to_end_effector(self, body: int) -> int:
        """Weld ``body`` to the control frame at their current relative pose (fixed constraint); returns its id."""
        c = self._c
        ee = p.getLinkState(self.robot, panda.EE_LINK, computeForwardKinematics=1, physicsClientId=c)
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=c)
        inv_pos, inv_orn = p.invertTransform(ee[4], ee[5])
        rel_pos, rel_orn = p.multiplyTransforms(inv_pos, inv_orn, pos, orn)
        return p.createConstraint(self.robot, panda.EE_LINK, body, -1, p.JOINT_FIXED, [0, 0, 0], rel_pos,
                                  [0, 0, 0], rel_orn, physicsClientId=c)

    def in_contact(self, body_a: int, body_b: int) -> bool:
        """Whether the two bodies touch after the last step."""
        return len(p.getContactPoints(body_a, body_b, physicsClientId=self._c)) > 0

    def camera(self, target_m, distance_m: float, yaw_deg: float, pitch_deg: float, width: int = 640,
               height: int = 480) -> Camera:
        """The camera orbiting ``target_m`` at ``distance_m`` (z up, no roll), vertical field of view 50°, for
        :meth:`image`, and for projecting points onto its images (:meth:`Camera.pixels`)."""
        c = self._c
        view = p.computeViewMatrixFromYawPitchRoll([float(x) for x in target_m], float(distance_m), float(yaw_deg),
                                                   float(pitch_deg), 0.0, 2, physicsClientId=c)
        projection = p.computeProjectionMatrixFOV(50.0, width / height, 0.05, 10.0, physicsClientId=c)
        # PyBullet's matrices are OpenGL's, column-major: read in Fortran order they act on column vectors.
        return Camera(np.reshape(view, (4, 4), order="F"), np.reshape(projection, (4, 4), order="F"), int(width),
                      int(height))

    def image(self, camera: Camera) -> np.ndarray:
        """An RGB image (height, width, 3) uint8 of the scene through ``camera``.

        PyBullet's TinyRenderer (CPU, works in DIRECT mode); it draws the visual meshes, so the world needs them.
        """
        if not self.visuals:
            raise ValueError("this world was built without the robot's visual meshes; build it with visuals=True "
                             "to render")
        w, h = camera.width, camera.height
        image = p.getCameraImage(w, h, camera.view.ravel(order="F").tolist(),
                                 camera.projection.ravel(order="F").tolist(), renderer=p.ER_TINY_RENDERER,
                                 physicsClientId=self._c)
        return np.reshape(np.asarray(image[2], dtype=np.uint8), (h, w, 4))[:, :, :3]

    def render(self, target_m, distance_m: float, yaw_deg: float, pitch_deg: float, width: int = 640,
               height: int = 480) -> np.ndarray:
        """An RGB image (height, width, 3) uint8 of the scene from a camera orbiting ``target_m``
        (:meth:`camera`, :meth:`image`)."""
        return self.image(self.camera(target_m, distance_m, yaw_deg, pitch_deg, width, height))

    def place_body(self, body: int, position_m) -> None:
        """Teleport a body's base to ``position_m`` (3,) m, keeping its orientation; no physics step is taken."""
        orientation = p.getBasePositionAndOrientation(body, physicsClientId=self._c)[1]
        p.resetBasePositionAndOrientation(body, [float(x) for x in position_m], orientation, physicsClientId=self._c)

    # -- robot ----------------------------------------------------------------------------------------------
    def set_gripper(self, width_m: float) -> None:
        """Hold each finger at ``width_m / 2`` by position control (width in [0, 0.08] m)."""
        half = float(np.clip(width_m, 0.0, 0.08)) / 2.0
        p.setJointMotorControlArray(self.robot, list(panda.FINGER_JOINTS), p.POSITION_CONTROL,
                                    targetPositions=[half, half], forces=[panda.FINGER_FORCE_N] * 2,
                                    physicsClientId=self._c)

    def reset_arm(self, q7) -> None:
        """Teleport the arm to ``q7`` at rest (fingers at their held width); no physics step is taken."""
        q7 = np.asarray(q7, dtype=float)
        if q7.shape != (7,) or not np.all(np.isfinite(q7)):
            raise ValueError(f"expected 7 finite joint positions, got {q7!r}")
        for j, qj in zip(_ARM, q7):
            p.resetJointState(self.robot, j, float(qj), 0.0, physicsClientId=self._c)
        for j in panda.FINGER_JOINTS:
            p.resetJointState(self.robot, j, 0.02, 0.0, physicsClientId=self._c)
        self._ee_pos = None

    def reset_joints(self, q9) -> None:
        """Teleport all nine movable DOFs (the arm's joints in rad, then the fingers in m) to ``q9`` at rest, e.g. a
        logged configuration to replay; no physics step is taken."""
        for j, qj in zip(_DOFS, _checked_dofs(np.asarray(q9, dtype=float).tolist())):
            p.resetJointState(self.robot, j, qj, 0.0, physicsClientId=self._c)
        self._ee_pos = None

    def inverse_kinematics(self, pos, quat_xyzw, rest_q7, iterations: int = 20, tol_m: float = 1e-5) -> np.ndarray:
        """Joint positions (7,) placing the control frame at ``pos``/``quat_xyzw``, near ``rest_q7``.

        PyBullet's damped least squares is seeded from ``rest_q7`` and refined; the arm's state is restored.
        """
        c, r = self._c, self.robot
        saved = p.getJointStates(r, _DOFS, physicsClientId=c)
        lower = [p.getJointInfo(r, j, physicsClientId=c)[8] for j in _DOFS]
        upper = [p.getJointInfo(r, j, physicsClientId=c)[9] for j in _DOFS]
        rest = list(np.asarray(rest_q7, dtype=float)) + [0.02, 0.02]
        ranges = [u - lo for lo, u in zip(lower, upper)]
        pos = [float(x) for x in pos]
        quat = [float(x) for x in quat_xyzw]
        q = rest
        for i in range(iterations):
            for j, qj in zip(_DOFS, q):
                p.resetJointState(r, j, qj, 0.0, physicsClientId=c)
            # The first solve pulls toward the rest posture; later ones refine from there without that pull,
            # which otherwise leaves a sub-millimetre residual.
            nullspace = dict(lowerLimits=lower, upperLimits=upper, jointRanges=ranges, restPoses=rest) if not i else {}
            q = list(p.calculateInverseKinematics(
                r, panda.EE_LINK, pos, quat, maxNumIterations=200, residualThreshold=1e-8, physicsClientId=c,
                **nullspace,
            ))
            for j, qj in zip(_DOFS, q):
                p.resetJointState(r, j, qj, 0.0, physicsClientId=c)
            got = np.array(p.getLinkState(r, panda.EE_LINK, computeForwardKinematics=1, physicsClientId=c)[4])
            if np.linalg.norm(got - pos) < tol_m:
                break
        for j, (qj, dqj, *_rest) in zip(_DOFS, saved):
            p.resetJointState(r, j, qj, dqj, physicsClientId=c)
        return np.array(q[:7])

    def state(self, mass_matrix: bool = True) -> RobotState:
        """Read the robot's state and model (one call per quantity; the model calls get all 9 DOFs)."""
        c, r = self._c, self.robot
        js = p.getJointStates(r, _DOFS, physicsClientId=c)
        q9 = [s[0] for s in js]
        dq9 = [s[1] for s in js]
        link = p.getLinkState(r, panda.EE_LINK, computeForwardKinematics=1, physicsClientId=c)
        lin, ang = p.calculateJacobian(r, panda.EE_LINK, _ORIGIN, q9, _ZEROS9, _ZEROS9, physicsClientId=c)
        # This runs at every control step, where each numpy call costs more than its arithmetic: the Jacobian is
        # read flat (np.array of the nested tuples costs ~0.6 us more) and ``.dot`` has half the overhead of ``@``.
        jac = np.fromiter(sum(lin + ang, ()), float, 6 * _N_DOFS).reshape(6, _N_DOFS)[:, :7]
        dq = np.array(dq9[:7])
        M = np.array(self.mass_matrix_of(q9))[:7, :7] if mass_matrix else None
        bias = np.array(p.calculateInverseDynamics(r, q9, dq9, _ZEROS9, physicsClientId=c)[:7])
        self._ee_pos = link[4]
        # The arm's q is a view of all nine, so that logging the fingers as well costs no array.
        joints = np.array(q9)
        return RobotState(joints[:7], dq, np.array(link[4]), np.array(link[5]), jac.dot(dq), jac, M, bias, joints)

    def mass_matrix_of(self, q9) -> list:
        """PyBullet's joint-space mass matrix (9, 9) at the nine movable DOFs ``q9``; other lengths are refused."""
        return p.calculateMassMatrix(self.robot, _checked_dofs(q9), physicsClientId=self._c)

    def end_effector_position(self) -> np.ndarray:
        """The control frame's position, (3,) m, at the current joint positions."""
        link = p.getLinkState(self.robot, panda.EE_LINK, computeForwardKinematics=1, physicsClientId=self._c)
        return np.array(link[4])

    @property
    def end_effector_force_n(self) -> np.ndarray | None:
        """The force of :meth:`apply_end_effector_force`, (3,) N world frame, or None when there is none."""
        return None if self._force is None else np.array(self._force)

    def apply_end_effector_force(self, f_world_n) -> None:
        """Apply ``f_world_n`` (3,) N at the control frame, world frame, at every step until changed (None clears)."""
        self._force = None if f_world_n is None else [float(x) for x in f_world_n]

    def step(self, tau7) -> None:
        """Command arm torques ``tau7`` (7,) N·m once, apply the end-effector force, advance one ``dt_s``."""
        c, r = self._c, self.robot
        p.setJointMotorControlArray(r, _ARM, p.TORQUE_CONTROL, forces=np.asarray(tau7, dtype=float).tolist(),
                                    physicsClientId=c)
        if self._force is not None:
            at = self._ee_pos
            if at is None:
                at = p.getLinkState(r, panda.EE_LINK, computeForwardKinematics=1, physicsClientId=c)[4]
            p.applyExternalForce(r, panda.EE_LINK, self._force, at, p.WORLD_FRAME, physicsClientId=c)
        p.stepSimulation(physicsClientId=c)
        self._ee_pos = None
