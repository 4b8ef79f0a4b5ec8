r"""Policy representation of section 3.1: six DMPs synchronised by one phase, and stiffness on the same features.

Notation (shapes: T samples, n features, 6 DOFs x, y, z, rx, ry, rz; 3 translational DOFs for stiffness)

======================  =================================================================================
``t_s``                 sample times in seconds, shape (T,)
``tau`` / duration_s    duration of the demonstration, the DMP time constant
``s = t / tau``         normalised time; feature centres are uniform in ``s``
``x``                   canonical phase :math:`e^{-\alpha_x t/\tau}`; gated value :math:`\max(x, x_{min})`
``phi``                 normalised RBF features, shape (T, n), rows sum to 1
``y, y0, g``            DOF position, start and goal
``u``                   moving attractor :math:`g + \tilde x\,\phi^\top w_p`, the forcing term as a shift
``alpha_z, beta_z``     spring-damper gains, :math:`\beta_z = \alpha_z/4` (critically damped)
``w_p``                 DMP weights, shape (n, 6), metres (radians) of attractor shift
``w_k``                 stiffness weights, shape (n, 3), N/m
``xi``                  a trajectory, shape (T, 6): metres, then a rotation vector (rad)
======================  =================================================================================
"""

from pastil.policy.demonstrations import circle_arc
from pastil.policy.features import features_at, rbf_features
from pastil.policy.policy import Policy, PolicyConfig

__all__ = ["Policy", "PolicyConfig", "circle_arc", "features_at", "rbf_features"]
