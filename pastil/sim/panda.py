"""Franka Emika Panda constants: joint indices of pybullet_data's ``franka_panda/panda.urdf`` and the robot's limits.

Limits are Franka's published joint-level limits (FCI documentation, "Robot and interface specifications").
"""

from __future__ import annotations

import numpy as np

#: The seven arm joints, the two finger joints, and all nine movable DOFs in PyBullet's dynamics order.
ARM_JOINTS = (0, 1, 2, 3, 4, 5, 6)
FINGER_JOINTS = (9, 10)
MOVABLE_JOINTS = ARM_JOINTS + FINGER_JOINTS
#: ``panda_grasptarget``: the control frame, 0.105 m below the hand flange, between the fingertips.
EE_LINK = 11

#: Joint torque limits, N·m (87 on joints 1-4, 12 on joints 5-7). PyBullet enforces none.
TORQUE_LIMITS_NM = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
#: Joint velocity limits, rad/s.
VELOCITY_LIMITS_RAD_S = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
#: Finger holding force, N.
FINGER_FORCE_N = 20.0

#: A configuration near the tasks' workspace with the gripper pointing down (EE near [0.48, 0, 0.41] m).
HOME_Q7 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])
#: The gripper pointing straight down, xyzw: its z-axis along world -Z (a half turn about world x). The Appendix-B
#: and C studies hold it; each task turns and tilts it into its own nominal orientation
#: (``nominal_orientation_xyzw`` of :class:`pastil.tasks.base.Task`).
GRIPPER_DOWN_XYZW = np.array([1.0, 0.0, 0.0, 0.0])
