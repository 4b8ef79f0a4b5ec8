"""The simulated Panda: the World protocol (:mod:`.protocol`) and its engines by name (:mod:`.engines`): the
PyBullet world (:mod:`.world`, the reference) and the MuJoCo one (:mod:`.mujoco_world`); the impedance control law
(:mod:`.impedance`), quaternion helpers (:mod:`.rotations`) and robot constants (:mod:`.panda`).

Notation (thesis eq. 2.1-2.3): q joint positions (7,), J the 6x7 Jacobian of the control frame, M the 7x7
joint-space inertia, Λ = (J M⁻¹ Jᵀ)⁻¹ the 6x6 Cartesian inertia, K the diagonal stiffness, D the damping.
"""
