"""A second engine behind the :class:`pastil.sim.protocol.World` protocol: the same Panda in MuJoCo.

The robot is the same URDF as PyBullet's (pybullet_data's ``franka_panda/panda.urdf``, or a robot model of
:mod:`pastil.sim.robot_model` with its inertias replaced), read from memory by MuJoCo's own URDF importer
(:class:`mujoco.MjSpec`), with a ``<mujoco><compiler>`` element added so that it compiles to what PyBullet
simulates: every link kept as a body (``fusestatic="false"``: the control frame ``panda_grasptarget`` is a body
of its own, as it is PyBullet's link 11), every collision shape kept (``discardvisual="false"``), the mesh paths
kept absolute. Then, on the spec:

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

The scene follows the PyBullet world's: a box is a free body (a static one if fixed or massless) whose inertia
is a uniform box's, a change of mass scales it (as Bullet recomputes it from the shape), and attachment is a weld to
the control frame at the current relative pose, as stiff as MuJoCo allows. Every contact is an explicit pair with
Bullet's parameters (:func:`contact_pair`): the product of the two lateral frictions, the fingers' compliance from
the URDF, condim 3; the robot touches neither itself nor, at its welded base, the static scene. Boxes and welds are
added to the spec, which is recompiled with the state kept. docs/reproduction-notes.md, "A second engine:
MuJoCo", says what differs from PyBullet and why.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass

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
#: Bullet's lateral friction of a body that names none (every Panda link but the fingers, which name 1.0).
BULLET_DEFAULT_FRICTION = 0.5
#: The floor's lateral friction: pybullet_data's ``plane.urdf``, the floor of the PyBullet world.
FLOOR_FRICTION = 1.0
#: solref of every rigid contact (all but the fingers'), a time constant of 10 ms critically damped, and the solimp
#: of every contact, 0.99-0.999: chosen among eight measured settings (docs/reproduction-notes.md, "A second engine:
#: MuJoCo") as the one nearest Bullet's rigid contacts on all three of: a 2.5 kg cube dropped 0.4 m onto the floor
#: sinks 10 mm and rebounds 0.5 mm (Bullet 1.7 mm, none; MuJoCo's default 20 ms, 0.9-0.95: 20 mm); a 1 kg box
#: sliding on the floor at 1.5 times its friction rocks, 0.45 mm high on average (Bullet: flat; stiffer or
#: over-damped settings rock more, up to 3.7 mm), against the product of the frictions within 0.3 %; at rest it sinks
#: 2.5 µm (Bullet 10 µm).
RIGID_CONTACT_SOLREF = (0.01, 1.0)
CONTACT_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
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


def _compilable_urdf(model_name: str) -> str:
    """The robot model's URDF without visual shapes, with the ``<mujoco><compiler>`` element MuJoCo's importer
    reads."""
    text = urdf_text(model_name, visuals=False)
    root = ET.fromstring(text.split("\n", 1)[1])  # after the XML declaration, which fromstring refuses with text
    extension = ET.SubElement(root, "mujoco")
    # the visual shapes are gone already; discardvisual would also drop every geom with contype = conaffinity = 0
    # that no contact pair names yet, which is every geom here (contacts are explicit pairs, added with the boxes)
    ET.SubElement(extension, "compiler", fusestatic="false", discardvisual="false", strippath="false")
    return ET.tostring(root, encoding="unicode")


@functools.lru_cache(maxsize=None)
def _pybullet_solver(robot_model: str):
    """A headless PyBullet world of ``robot_model``, kept for the process, whose inverse kinematics every MuJoCo
    world uses (building one takes about 50 ms, a tenth of a Push execution's simulation on MuJoCo). Its solver
    starts from the rest posture each time and restores the state, so its answer does not depend on earlier calls."""
    from pastil.sim.world import World  # the reference engine, a core dependency

    return World(robot_model=robot_model)


@dataclass(frozen=True)
class Surface:
    """What a collision shape brings to a contact, as Bullet reads it from a URDF's ``<contact>`` element.

    Attributes
    ----------
    lateral_friction : float
        Coulomb coefficient; Bullet multiplies the two bodies' at a contact.
    stiffness_n_per_m, damping_n_s_per_m : float or None
        A compliant contact (the Panda's fingers: 3e4 N/m and 1e3 N·s/m), or None for Bullet's rigid one.
    """

    lateral_friction: float = BULLET_DEFAULT_FRICTION
    stiffness_n_per_m: float | None = None
    damping_n_s_per_m: float | None = None


def link_surfaces(urdf: str) -> dict[str, Surface]:
    """Each link's :class:`Surface` from the ``<contact>`` elements of a URDF's text (Bullet's defaults where a link
    has none)."""
    root = ET.fromstring(urdf.split("\n", 1)[1] if urdf.startswith("<?xml") else urdf)
    surfaces = {}
    for link in root.iter("link"):
        contact = link.find("contact")

        def value(tag, contact=contact):
            element = None if contact is None else contact.find(tag)
            return None if element is None else float(element.get("value"))

        friction = value("lateral_friction")
        surfaces[link.get("name")] = Surface(BULLET_DEFAULT_FRICTION if friction is None else friction,
                                             value("stiffness"), value("damping"))
    return surfaces


def contact_pair(a: Surface, b: Surface) -> dict:
    """The MuJoCo contact-pair parameters that give two surfaces Bullet's contact between them.

    Friction: Bullet multiplies the two lateral coefficients, MuJoCo takes the larger of two geoms' (or their
    priority's), so every contact is an explicit pair with the product; no spinning or rolling friction (Bullet's
    product of the fingers' 0.1 spinning friction and a box's 0 is 0), so condim 3. A compliant side (Bullet: the
    springs in series, the dampers summed) becomes MuJoCo's direct stiffness and damping, ``solref = (-k, -b)``,
    which MuJoCo applies per unit of the contact's effective mass: Bullet's N/m and N·s/m for a 1 kg body, the
    Push cube's mass before its jump. A rigid contact gets :data:`RIGID_CONTACT_SOLREF`; every contact
    :data:`CONTACT_SOLIMP`, and no margin (a contact acts, and :meth:`MujocoWorld.in_contact` sees it, once the
    shapes touch).
    """
    stiffness = [x.stiffness_n_per_m for x in (a, b) if x.stiffness_n_per_m is not None]
    damping = [x.damping_n_s_per_m for x in (a, b) if x.damping_n_s_per_m is not None]
    friction = a.lateral_friction * b.lateral_friction
    solref = ([-1.0 / sum(1.0 / k for k in stiffness), -sum(damping)] if stiffness
              else list(RIGID_CONTACT_SOLREF))
    return dict(condim=3, friction=[friction, friction, 0.0, 0.0, 0.0], solref=solref, solimp=list(CONTACT_SOLIMP))


def _stick_hard(joint, dt_s: float) -> None:
    """Make the joint's friction loss a hard constraint: MuJoCo's default (solref 0.02 s, solimp 0.9-0.95) lets a
    joint held 10 % below its Coulomb friction creep 17 mrad in 0.2 s where Bullet's velocity motor creeps 31 µrad;
    the stiffest time constant MuJoCo allows (two steps) and an impedance of 0.999-0.9999 creep 24 µrad, and slide
    above the friction as Bullet's does (0.8-5 mrad in 0.2 s at 110 %)."""
    joint.solref_friction = [2.0 * dt_s, 1.0]
    joint.solimp_friction = [0.999, 0.9999, 0.001, 0.5, 2.0]


def _spec(model_name: str, gravity: float, dt_s: float):
    """The MjSpec of the world: the robot of ``model_name``, the floor, the options; no contact yet (every contact
    is an explicit pair, :meth:`MujocoWorld._add_pairs`), and the robot's geoms named after their links."""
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
    for body in spec.bodies:
        for k, geom in enumerate(body.geoms):
            # no contact by contype/conaffinity: MuJoCo would take the larger friction of the two geoms
            geom.name, geom.contype, geom.conaffinity = f"{body.name}/{k}", 0, 0
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 1.0], contype=0,
                            conaffinity=0)
    spec.option.timestep = dt_s
    spec.option.gravity = [0.0, 0.0, gravity]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    # Friction within a circle (MuJoCo's elliptic cone), not its default pyramid, whose four edges bound it by a
    # diamond, mu along the contact's two tangents and mu/sqrt(2) between them (Bullet clamps each of its two
    # friction directions by mu, a square). With the pyramid, Reuse's demonstration dragged the right cube 0.27 m
    # along -X as it pushed it off (Bullet: 2 mm); with the circle 15 mm, and Push's first cost is 0.2816 against
    # Bullet's 0.2809 (pyramid 0.2988).
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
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
        self.spec = _spec(robot_model, float(gravity), self.dt_s)
        links = link_surfaces(urdf_text(robot_model, visuals=False))
        #: geom name -> (its Surface, whether it never moves): what a new body's contact pairs are made from
        # the robot's root link is welded to the world: it touches nothing that is static as well
        self._surfaces = {geom.name: (links[body.name], not body.joints and body.parent.name == "world")
                          for body in self.spec.bodies if body.name in links for geom in body.geoms}
        self._surfaces["floor"] = (Surface(FLOOR_FRICTION), True)
        self._add_pairs([name for name in self._surfaces if name != "floor"], ["floor"])
        self.model = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        dofs = [int(m.joint(name).dofadr[0]) for name in ARM_JOINT_NAMES + FINGER_JOINT_NAMES]
        if dofs != list(range(9)):  # the order every array of the protocol assumes; the boxes' DOFs follow
            raise RuntimeError(f"expected the arm and the fingers at DOFs 0-8, got {dofs}")
        self.robot = int(m.body("panda_link0").id)
        self.floor = int(m.geom("floor").bodyid[0])
        self._ee = int(m.body(EE_BODY).id)
        self._force = None
        self._no_torque = np.zeros(3)
        self._compiled()
        self.reset_arm(panda.HOME_Q7)

    def _compiled(self) -> None:
        """Size the buffers to the model and index its bodies, after each (re)compilation."""
        m = self.model
        self._jac = np.zeros((6, m.nv))  # one C-contiguous buffer: mj_jacBody fills its two halves
        self._full_m = np.zeros((m.nv, m.nv))
        #: body -> the body it belongs to as the protocol names bodies: the robot's links to the robot
        self._owner = m.body_rootid.copy()

    def _recompile(self) -> None:
        """Compile the changed spec, keeping the state (new bodies start where they were added, at rest)."""
        self.model, self.data = self.spec.recompile(self.model, self.data)
        self._compiled()
        self._settle()

    # -- lifetime -------------------------------------------------------------------------------------------
    def close(self) -> None:
        """Nothing to release (the model and data are freed with the object); for the protocol."""

    def __enter__(self) -> "MujocoWorld":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- scene ----------------------------------------------------------------------------------------------
    def _add_pairs(self, geoms, others) -> None:
        """A contact pair (:func:`contact_pair`) between each of ``geoms`` and each of ``others`` that can move."""
        for a in geoms:
            for b in others:
                (surface_a, static_a), (surface_b, static_b) = self._surfaces[a], self._surfaces[b]
                if not (static_a and static_b):
                    self.spec.add_pair(geomname1=a, geomname2=b, **contact_pair(surface_a, surface_b))

    def add_box(self, half_extents_m, position_m, mass_kg: float, rgba=(0.8, 0.5, 0.2, 1.0), fixed: bool = False,
                lateral_friction: float | None = None) -> int:
        """Add a box (a free body, its inertia a uniform box's; static if ``fixed`` or massless) in contact with
        everything else of the scene; its lateral friction is the world's ``box_friction`` unless given. Returns its
        body id."""
        static = fixed or not mass_kg > 0.0
        name = f"box{sum(1 for g in self._surfaces if g.startswith('box'))}"
        body = self.spec.worldbody.add_body(name=name, pos=[float(x) for x in position_m])
        if not static:
            body.add_freejoint()
        body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, size=[float(h) for h in half_extents_m],
                      mass=0.0 if static else float(mass_kg), rgba=list(rgba), contype=0, conaffinity=0)
        friction = self.box_friction if lateral_friction is None else lateral_friction
        others = list(self._surfaces)
        self._surfaces[name] = (Surface(float(friction)), static)
        self._add_pairs([name], others)
        self._recompile()
        return int(self.model.body(name).id)

    def set_mass(self, body: int, mass_kg: float) -> None:
        """Change a body's mass, kg, its inertia scaled with it (as Bullet recomputes a box's from its shape)."""
        m = self.model
        m.body_inertia[body] *= float(mass_kg) / m.body_mass[body]
        m.body_mass[body] = float(mass_kg)
        # the constants derived from the masses (the constraints' scaling); mj_setConst overwrites the data it is
        # given with the model's reference configuration, so it gets a scratch copy
        mujoco.mj_setConst(m, mujoco.MjData(m))

    def body_position(self, body: int) -> np.ndarray:
        """Position of a body's frame (a box's centre), (3,) m."""
        return self.data.xpos[body].copy()

    def attach_to_end_effector(self, body: int) -> int:
        """Weld ``body`` to the control frame at their current relative pose; return the weld's id.

        MuJoCo's weld is a soft equality constraint; it is made as stiff as MuJoCo allows (a time constant of two
        steps, an impedance of 0.999-0.9999), as Bullet's fixed constraint is rigid.
        """
        d = self.data
        ee_rot, box_rot = d.xmat[self._ee].reshape(3, 3), d.xmat[body].reshape(3, 3)
        relpos = ee_rot.T.dot(d.xpos[body] - d.xpos[self._ee])
        relquat = np.zeros(4)
        mujoco.mju_mat2Quat(relquat, (ee_rot.T.dot(box_rot)).ravel())
        weld = self.spec.add_equality(
            type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY, name1=EE_BODY,
            name2=self.model.body(body).name, solref=[2.0 * self.dt_s, 1.0],
            solimp=[0.999, 0.9999, 0.001, 0.5, 2.0])
        weld.data[:] = np.r_[np.zeros(3), relpos, relquat, 1.0, np.zeros(weld.data.size - 11)]
        self._recompile()
        return int(self.model.neq - 1)

    def in_contact(self, body_a: int, body_b: int) -> bool:
        """Whether the two bodies touch in the current state (the contacts the last step's collision found)."""
        d, m = self.data, self.model
        if not d.ncon:
            return False
        owners = self._owner[m.geom_bodyid[d.contact.geom[: d.ncon]]]
        wanted = {self._owner[body_a], self._owner[body_b]}
        return any(set(pair) == wanted for pair in owners.tolist())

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
        self.data.qpos[:9] = q9  # the robot's; the boxes' DOFs follow and stay as they are
        self.data.qvel[:9] = 0.0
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
        joints = d.qpos[:9].copy()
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
