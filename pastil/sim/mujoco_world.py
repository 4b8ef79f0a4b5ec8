"""A second engine behind the :class:`pastil.sim.protocol.World` protocol: the same Panda in MuJoCo.

The robot is the same URDF as PyBullet's (pybullet_data's ``franka_panda/panda.urdf``, or a robot model of
:mod:`pastil.sim.robot_model` with its inertias replaced), read from memory by MuJoCo's own URDF importer
(:class:`mujoco.MjSpec`), with a ``<mujoco><compiler>`` element added so that it compiles to what PyBullet
simulates: every link kept as a body (``fusestatic="false"``: the control frame ``panda_grasptarget`` is a body
of its own, as it is PyBullet's link 11), visual shapes dropped, the mesh paths kept absolute. Then, on the spec:

- the finger's mimic joint, which MuJoCo turns into an equality constraint, is removed: PyBullet ignores it and
  holds each finger at its width by position control, a velocity constraint of at most ``panda.FINGER_FORCE_N``;
  here a hard friction loss of that force holds each finger still at its width (``reset_arm`` puts it there) and
  nothing brings it back once a larger force moved it, which free space never does;
- the arm joints get the robot model's damping and Coulomb friction (``frictionloss``, made hard: see
  :func:`_stick_hard`), no armature, nothing else;
- the robot does not collide with itself (PyBullet's default), but does with the floor, a plane at z = 0;
- gravity along z and the time step are the world's; the integrator is MuJoCo's semi-implicit Euler, as Bullet's,
  with the joint damping explicit, as Bullet's (MuJoCo's ``eulerdamp`` off).

The model quantities of the law come from MuJoCo itself: J from ``mj_jacBody`` at the control frame, M from
``mj_fullM`` (all nine DOFs, the arm block sliced, as the PyBullet world does), the bias g + c from ``qfrc_bias``
(passive forces, i.e. the joint losses, are not in it: the controller does not compensate them, as in PyBullet and
the thesis's Gazebo). A step is ``mj_step2`` then ``mj_step1``: the world always holds the position and velocity
stages of its current state, so :meth:`state` reads them without recomputing, and a step costs one ``mj_step``.

Boxes, contacts with them and attachment are not here yet (:meth:`add_box` and the rest raise
NotImplementedError): this world runs the free-space physics (docs/reproduction-notes.md, "A second engine:
MuJoCo", says what differs from PyBullet and why).
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET

import numpy as np

from pastil.errors import MissingDependencyError
from pastil.sim import panda
from pastil.sim.protocol import RobotState
from pastil.sim.robot_model import robot_model as _robot_model
from pastil.sim.robot_model import urdf_text
from pastil.sim.rotations import orientation_error_one

try:
    import mujoco
except ImportError:  # the optional extra: a one-line message where a MuJoCo world is asked for
    mujoco = None

#: The arm's and the fingers' joint names in the URDF: MuJoCo's qpos and qvel follow the body tree, so these are
#: DOFs 0-6 and 7-8, the order of PyBullet's nine movable DOFs (:data:`pastil.sim.panda.MOVABLE_JOINTS`).
ARM_JOINT_NAMES = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINT_NAMES = ("panda_finger_joint1", "panda_finger_joint2")
#: The control frame's body (PyBullet's link :data:`pastil.sim.panda.EE_LINK`).
EE_BODY = "panda_grasptarget"
#: Collision bits: the robot's geoms (contype 2, conaffinity 1) touch the scene's (contype 1, conaffinity 3) but
#: not one another.
_ROBOT_CONTYPE, _ROBOT_CONAFFINITY = 2, 1
_SCENE_CONTYPE, _SCENE_CONAFFINITY = 1, 3
#: Each finger's opening, m: the 0.04 m gripper width the PyBullet world holds.
_FINGER_REST_M = 0.02
#: How near the pose :meth:`MujocoWorld.inverse_kinematics` must place the control frame (PyBullet's solver stops
#: within 1e-5 m; at the tasks' poses it lands within 7e-6 m and 2e-6 rad, the same in both engines' kinematics).
_IK_TOL_M = 1e-4
_IK_TOL_RAD = 1e-4


def _require_mujoco() -> None:
    if mujoco is None:
        raise MissingDependencyError("the MuJoCo engine needs the optional mujoco package "
                                     "(pip install 'pastil[mujoco]', or make test's environment)")


def version() -> str:
    """The MuJoCo library's version, for the record of a run."""
    _require_mujoco()
    return mujoco.mj_versionString()


def _compilable_urdf(model_name: str) -> str:
    """The robot model's URDF without visual shapes, with the ``<mujoco><compiler>`` element MuJoCo's importer
    reads."""
    text = urdf_text(model_name, visuals=False)
    root = ET.fromstring(text.split("\n", 1)[1])  # after the XML declaration, which fromstring refuses with text
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(extension, "compiler", fusestatic="false", discardvisual="true", strippath="false")
    return ET.tostring(root, encoding="unicode")


@functools.lru_cache(maxsize=None)
def _pybullet_solver(robot_model: str):
    """A headless PyBullet world of ``robot_model``, kept for the process, whose inverse kinematics every MuJoCo
    world uses (building one takes about 50 ms, a tenth of a Push execution's simulation on MuJoCo). Its solver
    starts from the rest posture each time and restores the state, so its answer does not depend on earlier calls."""
    from pastil.sim.world import World  # the reference engine, a core dependency

    return World(robot_model=robot_model)


def _stick_hard(joint, dt_s: float) -> None:
    """Make the joint's friction loss a hard constraint: MuJoCo's default (solref 0.02 s, solimp 0.9-0.95) lets a
    joint held 10 % below its Coulomb friction creep 17 mrad in 0.2 s where Bullet's velocity motor creeps 31 µrad;
    the stiffest time constant MuJoCo allows (two steps) and an impedance of 0.999-0.9999 creep 24 µrad, and slide
    above the friction as Bullet's does (0.8-5 mrad in 0.2 s at 110 %)."""
    joint.solref_friction = [2.0 * dt_s, 1.0]
    joint.solimp_friction = [0.999, 0.9999, 0.001, 0.5, 2.0]


def _spec(model_name: str, gravity: float, dt_s: float):
    """The MjSpec of the world: the robot of ``model_name``, the floor, the options."""
    model = _robot_model(model_name)
    spec = mujoco.MjSpec.from_string(_compilable_urdf(model_name))
    for equality in list(spec.equalities):  # the finger's <mimic>, which PyBullet ignores
        spec.delete(equality)
    for name, damping, friction in zip(ARM_JOINT_NAMES, model.joint_damping_nms_per_rad, model.joint_friction_nm):
        joint = spec.joint(name)
        # MuJoCo's damping is a polynomial in q̇ (its linear coefficient first): the viscous term alone
        joint.damping, joint.frictionloss, joint.armature = [float(damping), 0.0, 0.0], float(friction), 0.0
    for name in ARM_JOINT_NAMES + FINGER_JOINT_NAMES:
        _stick_hard(spec.joint(name), dt_s)
    for name in FINGER_JOINT_NAMES:
        # Bullet's position control holds a finger by a velocity constraint of at most FINGER_FORCE_N; a friction
        # loss of that force holds it as still (a position servo instead let the fingers swing with the hand, and the
        # arm's M q̈ = τ − bias missed 0.1 N·m of their coupling)
        spec.joint(name).frictionloss = panda.FINGER_FORCE_N
    for geom in spec.geoms:
        geom.contype, geom.conaffinity = _ROBOT_CONTYPE, _ROBOT_CONAFFINITY
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 1.0],
                            contype=_SCENE_CONTYPE, conaffinity=_SCENE_CONAFFINITY)
    spec.option.timestep = dt_s
    spec.option.gravity = [0.0, 0.0, gravity]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    # Bullet adds joint damping to the torque explicitly; MuJoCo's Euler integrates it implicitly unless told not to
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_EULERDAMP
    return spec


class MujocoWorld:
    """A MuJoCo world with the Panda and a floor, following :class:`pastil.sim.protocol.World`.

    Parameters
    ----------
    gravity : float
        Gravity along world z, m/s².
    dt_s : float
        Physics and control period, s (1 kHz).
    robot_model : str
        The robot's dynamic parameters, a key of :data:`pastil.sim.robot_model.ROBOT_MODELS`; its joint damping and
        friction act on the simulated plant only (not in ``qfrc_bias``), as in :class:`pastil.sim.world.World`.
    box_friction : float
        Friction of the boxes a task adds (kept for the protocol; boxes come with the contacts).
    """

    def __init__(self, gravity: float = -9.81, dt_s: float = 0.001, robot_model: str = "bundled",
                 box_friction: float = 0.5):
        _require_mujoco()
        self.dt_s = float(dt_s)
        self.box_friction = float(box_friction)
        self._robot_model = robot_model
        self.model = _spec(robot_model, float(gravity), self.dt_s).compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        dofs = [int(m.joint(name).dofadr[0]) for name in ARM_JOINT_NAMES + FINGER_JOINT_NAMES]
        if dofs != list(range(9)) or m.nv != 9:  # the order every array of the protocol assumes
            raise RuntimeError(f"expected the arm and the fingers at DOFs 0-8 of 9, got {dofs} of {m.nv}")
        self.robot = int(m.body("panda_link0").id)
        self.floor = int(m.geom("floor").bodyid[0])
        self._ee = int(m.body(EE_BODY).id)
        self._jac = np.zeros((6, m.nv))  # one C-contiguous buffer: mj_jacBody fills its two halves
        self._full_m = np.zeros((m.nv, m.nv))
        self._force = None
        self._no_torque = np.zeros(3)
        self.reset_arm(panda.HOME_Q7)

    # -- lifetime -------------------------------------------------------------------------------------------
    def close(self) -> None:
        """Nothing to release (the model and data are freed with the object); for the protocol."""

    def __enter__(self) -> "MujocoWorld":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- scene (next: boxes, contacts, attachment) ----------------------------------------------------------
    def add_box(self, half_extents_m, position_m, mass_kg: float, rgba=(0.8, 0.5, 0.2, 1.0), fixed: bool = False,
                lateral_friction: float | None = None) -> int:
        raise NotImplementedError("boxes in the MuJoCo world come with its contacts (issue 25, next step)")

    def set_mass(self, body: int, mass_kg: float) -> None:
        raise NotImplementedError("boxes in the MuJoCo world come with its contacts (issue 25, next step)")

    def body_position(self, body: int) -> np.ndarray:
        """Position of a body's frame, (3,) m."""
        return self.data.xpos[body].copy()

    def attach_to_end_effector(self, body: int) -> int:
        raise NotImplementedError("attachment in the MuJoCo world comes with its contacts (issue 25, next step)")

    def in_contact(self, body_a: int, body_b: int) -> bool:
        raise NotImplementedError("contacts in the MuJoCo world are issue 25's next step")

    # -- robot ----------------------------------------------------------------------------------------------
    def _settle(self) -> None:
        """Compute the position and velocity stages of the current state (what :meth:`state` reads)."""
        mujoco.mj_step1(self.model, self.data)

    def reset_arm(self, q7) -> None:
        """Teleport the arm to ``q7`` at rest, the fingers at PyBullet's held width; no physics step is taken."""
        q7 = np.asarray(q7, dtype=float)
        if q7.shape != (7,) or not np.all(np.isfinite(q7)):
            raise ValueError(f"expected 7 finite joint positions, got {q7!r}")
        self.reset_joints(np.r_[q7, _FINGER_REST_M, _FINGER_REST_M])

    def reset_joints(self, q9) -> None:
        """Teleport all nine movable DOFs (the arm's joints in rad, then the fingers in m) to ``q9`` at rest."""
        q9 = np.asarray(q9, dtype=float)
        if q9.shape != (9,):
            raise ValueError(f"expected all 9 movable DOFs (arm + fingers), got shape {q9.shape}")
        self.data.qpos[:] = q9
        self.data.qvel[:] = 0.0
        self._settle()

    def _control_frame(self) -> tuple[np.ndarray, list[float]]:
        """The control frame's Jacobian (6, 9) (the world's buffer) and its orientation (xyzw) now."""
        mujoco.mj_jacBody(self.model, self.data, self._jac[:3], self._jac[3:], self._ee)
        w, x, y, z = self.data.xquat[self._ee].tolist()
        return self._jac, [x, y, z, w]

    def inverse_kinematics(self, pos, quat_xyzw, rest_q7, tol_m: float = _IK_TOL_M,
                           tol_rad: float = _IK_TOL_RAD) -> np.ndarray:
        """Joint positions (7,) placing the control frame at ``pos``/``quat_xyzw``, near ``rest_q7``: PyBullet's.

        The redundant arm has a family of solutions, and the two engines' own solvers picked different ones (up to
        0.6 rad apart in the nullspace at the tasks' poses), so a task would start each engine elsewhere. The
        reference engine's solver (:meth:`pastil.sim.world.World.inverse_kinematics`, in a headless PyBullet world of
        the same robot model, :func:`_pybullet_solver`) gives both the same start, bit for bit; the solution is
        checked in MuJoCo's own kinematics, and ValueError raised when the pose is not reached within
        ``tol_m``/``tol_rad`` (out of reach: PyBullet returns its best effort). The arm's state is left as it was.
        """
        q = _pybullet_solver(self._robot_model).inverse_kinematics(pos, quat_xyzw, rest_q7)
        m, d = self.model, self.data
        saved_q = d.qpos.copy()
        try:
            d.qpos[:7] = q
            mujoco.mj_kinematics(m, d)
            w, x, y, z = d.xquat[self._ee].tolist()
            now = [x, y, z, w]
            missed_m = float(np.linalg.norm(np.subtract([float(x) for x in pos], d.xpos[self._ee])))
            missed_rad = float(np.linalg.norm(orientation_error_one([float(x) for x in quat_xyzw], now)))
        finally:
            d.qpos[:] = saved_q
            self._settle()
        if missed_m > tol_m or missed_rad > tol_rad:
            raise ValueError(f"inverse kinematics: pose {[float(x) for x in pos]} not reached (residual "
                             f"{missed_m:.2g} m, {missed_rad:.2g} rad)")
        return q

    def state(self, mass_matrix: bool = True) -> RobotState:
        """Read the robot's state and model: the position and velocity stages the last step or reset left."""
        m, d = self.model, self.data
        jac, quat = self._control_frame()
        jac7 = jac[:, :7].copy()
        joints = d.qpos.copy()
        dq = d.qvel[:7].copy()
        M = None
        if mass_matrix:
            mujoco.mj_fullM(m, d, self._full_m)
            M = self._full_m[:7, :7].copy()
        return RobotState(joints[:7], dq, d.xpos[self._ee].copy(), np.array(quat), jac7.dot(dq), jac7, M,
                          d.qfrc_bias[:7].copy(), joints)

    def end_effector_position(self) -> np.ndarray:
        """The control frame's position, (3,) m, at the current joint positions."""
        return self.data.xpos[self._ee].copy()

    @property
    def end_effector_force_n(self) -> np.ndarray | None:
        """The force of :meth:`apply_end_effector_force`, (3,) N world frame, or None when there is none."""
        return None if self._force is None else self._force.copy()

    def apply_end_effector_force(self, f_world_n) -> None:
        """Apply ``f_world_n`` (3,) N at the control frame, world frame, at every step until changed (None clears)."""
        self._force = None if f_world_n is None else np.array(f_world_n, dtype=float)

    def step(self, tau7) -> None:
        """Command arm torques ``tau7`` (7,) N·m for one step, apply the end-effector force, advance ``dt_s``.

        Both enter as generalised forces (``qfrc_applied``, rewritten at every step): the torques on the arm's
        DOFs, the force as Jᵀ F at the control frame's current position (``mj_applyFT``).
        """
        m, d = self.model, self.data
        applied = d.qfrc_applied
        applied[:7] = tau7
        applied[7:] = 0.0
        if self._force is not None:
            mujoco.mj_applyFT(m, d, self._force, self._no_torque, d.xpos[self._ee], self._ee, applied)
        mujoco.mj_step2(m, d)
        self._settle()
