"""The Panda's dynamic parameters: which masses, centres of mass, inertias and joint losses the simulation uses.

Three models, by name (:data:`ROBOT_MODELS`), all with the kinematics, limits, collision and visual meshes of
pybullet_data's ``franka_panda/panda.urdf``:

``"bundled"``
    That URDF as it is: plausible masses but placeholder inertias (0.1 kg·m² about every axis of every link).
``"identified"``
    Links 1-7 carry the parameters identified on a real Panda by Gaz et al. (2019) [1]_, as the thesis's
    simulator (panda_simulator on Gazebo) received them through franka_panda_description [2]_; the hand and
    fingers carry that package's values [3]_ (the identification covers the bare arm only). Link 0 keeps the
    bundled values: the base is fixed, so its inertia never enters the dynamics. ``panda_link8`` and
    ``panda_grasptarget`` stay massless frames.
``"identified-damped"``
    The same dynamics plus franka_panda_description's joint viscous damping and Coulomb friction
    (:data:`JOINT_DAMPING_NMS_PER_RAD`, :data:`JOINT_FRICTION_NM`), which :class:`pastil.sim.world.World` applies
    to the simulated plant only: the controller's model does not know them, as in Gazebo.

The identified URDFs are generated from the bundled one by replacing ``<inertial>`` elements, once per process,
into a content-addressed cache folder (:func:`urdf_path`); nothing is downloaded.

References
----------
.. [1] C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, "Dynamic Identification of the Franka
   Emika Panda Robot With Retrieval of Feasible Parameters Using Penalty-Based Optimization", IEEE Robotics and
   Automation Letters 4(4), 4147-4154, 2019; supplementary material, Tables VIII-IX (the estimates p̂).
.. [2] justagist/franka_panda_description (GitHub), ``robots/panda_arm.urdf`` and ``robots/panda_arm.xacro``:
   the ``<inertial>`` of panda_link1..7 and the ``<dynamics damping friction>`` of panda_joint1..7.
.. [3] justagist/franka_panda_description, ``robots/hand.xacro`` (later revisions; values credited there to
   mkrizmancic/franka_gazebo): ``<inertial>`` of panda_hand, panda_leftfinger, panda_rightfinger.
"""

from __future__ import annotations

import functools
import hashlib
import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from pastil._util.writing import write_file
from pastil.errors import ConfigError

#: The URDF every model starts from, relative to pybullet_data.
BUNDLED_URDF = os.path.join("franka_panda", "panda.urdf")


@dataclass(frozen=True)
class LinkInertial:
    """One link's rigid-body parameters, URDF conventions.

    Attributes
    ----------
    mass_kg : float
    com_m : (x, y, z) centre of mass in the link frame, m.
    inertia_kgm2 : (ixx, ixy, ixz, iyy, iyz, izz) inertia tensor about the centre of mass, axes parallel to the
        link frame, kg·m².
    """

    mass_kg: float
    com_m: tuple[float, float, float]
    inertia_kgm2: tuple[float, float, float, float, float, float]

    def tensor(self) -> np.ndarray:
        """The (3, 3) symmetric inertia tensor."""
        xx, xy, xz, yy, yz, zz = self.inertia_kgm2
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


#: Gaz et al. (2019) [1]_, Tables VIII-IX, as franka_panda_description [2]_ writes them (same numbers as the
#: authors' published MATLAB model). Link 1's c_z (-0.175 m) is not identifiable, since link 1 only turns about
#: the vertical z axis of joint 1; it is the value both sources use.
GAZ_2019_ARM: dict[str, LinkInertial] = {
    "panda_link1": LinkInertial(4.970684, (3.875e-03, 2.081e-03, -0.1750),
                                (7.0337e-01, -1.3900e-04, 6.7720e-03, 7.0661e-01, 1.9169e-02, 9.1170e-03)),
    "panda_link2": LinkInertial(0.646926, (-3.141e-03, -2.872e-02, 3.495e-03),
                                (7.9620e-03, -3.9250e-03, 1.0254e-02, 2.8110e-02, 7.0400e-04, 2.5995e-02)),
    "panda_link3": LinkInertial(3.228604, (2.7518e-02, 3.9252e-02, -6.6502e-02),
                                (3.7242e-02, -4.7610e-03, -1.1396e-02, 3.6155e-02, -1.2805e-02, 1.0830e-02)),
    "panda_link4": LinkInertial(3.587895, (-5.317e-02, 1.04419e-01, 2.7454e-02),
                                (2.5853e-02, 7.7960e-03, -1.3320e-03, 1.9552e-02, 8.6410e-03, 2.8323e-02)),
    "panda_link5": LinkInertial(1.225946, (-1.1953e-02, 4.1065e-02, -3.8437e-02),
                                (3.5549e-02, -2.1170e-03, -4.0370e-03, 2.9474e-02, 2.2900e-04, 8.6270e-03)),
    "panda_link6": LinkInertial(1.666555, (6.0149e-02, -1.4117e-02, -1.0517e-02),
                                (1.9640e-03, 1.0900e-04, -1.1580e-03, 4.3540e-03, 3.4100e-04, 5.4330e-03)),
    "panda_link7": LinkInertial(7.35522e-01, (1.0517e-02, -4.252e-03, 6.1597e-02),
                                (1.2516e-02, -4.2800e-04, -1.1960e-03, 1.0027e-02, -7.4100e-04, 4.8150e-03)),
}

#: The Franka Hand and fingers as franka_panda_description [3]_ gives them (not identified by Gaz et al.). The
#: hand, finger and joint frames are those of the bundled URDF. The source writes the right finger's diagonal
#: tensor with a half turn about z, which leaves it unchanged.
FRANKA_HAND: dict[str, LinkInertial] = {
    "panda_hand": LinkInertial(0.73, (0.0, 0.0015244, 0.0275912),
                               (0.00278560230025, 0.0, 0.0, 0.000400033405336, 0.0, 0.00256378041832)),
    "panda_leftfinger": LinkInertial(0.1, (0.0, 0.0145644, 0.0227941),
                                     (3.01220925051e-05, 0.0, 0.0, 2.95873808038e-05, 0.0, 6.95125211657e-06)),
    "panda_rightfinger": LinkInertial(0.1, (0.0, -0.0145644, 0.0227941),
                                      (3.01220925051e-05, 0.0, 0.0, 2.95873808038e-05, 0.0, 6.95125211657e-06)),
}

#: Viscous damping of panda_joint1..7, N·m·s/rad: the ``<dynamics damping>`` of franka_panda_description [2]_,
#: which Gazebo applied to the simulated joints. These are the simulator's values, not Gaz et al.'s friction
#: model (a velocity sigmoid of at most 0.3-1.3 N·m per joint).
JOINT_DAMPING_NMS_PER_RAD = np.array([10.0, 5.0, 5.0, 1.0, 2.0, 1.0, 1.0])
JOINT_DAMPING_NMS_PER_RAD.flags.writeable = False
#: Coulomb friction of panda_joint1..7, N·m: the ``<dynamics friction>`` of franka_panda_description [2]_.
JOINT_FRICTION_NM = np.array([5.0, 2.0, 2.0, 0.5, 1.0, 0.5, 0.5])
JOINT_FRICTION_NM.flags.writeable = False

_NO_LOSSES = (0.0,) * 7


@dataclass(frozen=True)
class RobotModel:
    """One choice of the robot's dynamic parameters.

    Attributes
    ----------
    name : str
        Its key in :data:`ROBOT_MODELS`.
    inertials : dict link name -> LinkInertial
        ``<inertial>`` elements replaced in the bundled URDF (empty: the bundled file as it is).
    joint_damping_nms_per_rad, joint_friction_nm : (7,) tuple of float
        Viscous damping and Coulomb friction of the arm joints, acting on the simulated plant only.
    """

    name: str
    inertials: dict[str, LinkInertial]
    joint_damping_nms_per_rad: tuple[float, ...] = _NO_LOSSES
    joint_friction_nm: tuple[float, ...] = _NO_LOSSES


_IDENTIFIED = {**GAZ_2019_ARM, **FRANKA_HAND}

#: The robot models by name.
ROBOT_MODELS: dict[str, RobotModel] = {
    "bundled": RobotModel("bundled", {}),
    "identified": RobotModel("identified", _IDENTIFIED),
    "identified-damped": RobotModel("identified-damped", _IDENTIFIED, tuple(JOINT_DAMPING_NMS_PER_RAD.tolist()),
                                    tuple(JOINT_FRICTION_NM.tolist())),
}


def robot_model(name: str) -> RobotModel:
    """The model registered as ``name``; an unknown name raises ConfigError listing the valid ones."""
    try:
        return ROBOT_MODELS[name]
    except KeyError:
        raise ConfigError(f"unknown robot model {name!r}; expected one of: {', '.join(ROBOT_MODELS)}") from None


def urdf_path(name: str, *, visuals: bool = True) -> str:
    """Absolute path of the URDF to load for the model ``name``, with or without its visual meshes.

    ``"bundled"`` with visuals is pybullet_data's file itself. The others are generated from it (see
    :func:`_write_urdf`) into ``<tempdir>/pastil-robot-models/``, under a name carrying a hash of the content, so
    that a changed table or pybullet_data gives a new file and concurrent processes write the same bytes to the same
    name. Without visuals the robot simulates the same (visual shapes take no part in the dynamics or the contacts)
    and loads about five times faster, which headless executions use.
    """
    model = robot_model(name)
    import pybullet_data  # the simulator's data, needed only to build a world: the tables above import without it

    bundled = os.path.join(pybullet_data.getDataPath(), BUNDLED_URDF)
    if not model.inertials and visuals:
        return bundled
    return _write_urdf(bundled, tuple(sorted(model.inertials.items())), visuals)


def urdf_text(name: str, *, visuals: bool = True) -> str:
    """The URDF of the model ``name`` as text, with absolute mesh paths: what :func:`urdf_path` writes to a file
    (the bundled file's content when nothing is replaced), for an engine that reads it from memory
    (:class:`pastil.sim.mujoco_world.MujocoWorld`)."""
    model = robot_model(name)
    import pybullet_data

    return _generated_urdf_text(os.path.join(pybullet_data.getDataPath(), BUNDLED_URDF), model.inertials, visuals)


@functools.cache
def _write_urdf(bundled: str, inertials: tuple[tuple[str, LinkInertial], ...], visuals: bool) -> str:
    """Write (once per process) the bundled URDF with ``inertials`` replaced, its visuals kept or dropped, and mesh
    paths made absolute."""
    text = _generated_urdf_text(bundled, dict(inertials), visuals)
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    path = os.path.join(tempfile.gettempdir(), "pastil-robot-models", f"panda-{digest}.urdf")
    if not os.path.exists(path):
        # atomic: a reader never sees a partial file, and two writers of the same content replace one another
        write_file(path, text)
    return path


def _generated_urdf_text(bundled: str, inertials: dict[str, LinkInertial], visuals: bool = True) -> str:
    """The URDF text: ``bundled`` with each named link's ``<inertial>`` rebuilt from ``inertials`` and, unless
    ``visuals``, every ``<visual>`` removed."""
    root = ET.parse(bundled).getroot()
    mesh_folder = os.path.dirname(bundled)
    for mesh in root.iter("mesh"):
        # The file leaves pybullet_data's folder, where "package://meshes/..." was resolved relative to it.
        relative = mesh.get("filename").removeprefix("package://")
        mesh.set("filename", os.path.join(mesh_folder, relative))
    links = {link.get("name"): link for link in root.iter("link")}
    missing = sorted(set(inertials) - set(links))
    if missing:
        raise ValueError(f"{bundled} has no link named {', '.join(missing)}")
    for name, inertial in inertials.items():
        link = links[name]
        old = link.find("inertial")
        position = list(link).index(old) if old is not None else 0
        if old is not None:
            link.remove(old)
        link.insert(position, _inertial_element(inertial))
    if not visuals:
        for link in links.values():
            for visual in link.findall("visual"):
                link.remove(visual)
    changes = (["inertials of Gaz et al. 2019 (links 1-7) and franka_panda_description (hand)"] if inertials else []) \
        + ([] if visuals else ["no visual shapes"])
    root.insert(0, ET.Comment(f" Generated by pastil.sim.robot_model from pybullet_data's franka_panda/panda.urdf: "
                              f"{'; '.join(changes)}. "))
    ET.indent(root, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _inertial_element(inertial: LinkInertial) -> ET.Element:
    element = ET.Element("inertial")
    ET.SubElement(element, "origin", rpy="0 0 0", xyz=" ".join(repr(float(x)) for x in inertial.com_m))
    ET.SubElement(element, "mass", value=repr(float(inertial.mass_kg)))
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    ET.SubElement(element, "inertia", {k: repr(float(v)) for k, v in zip(keys, inertial.inertia_kgm2)})
    return element
