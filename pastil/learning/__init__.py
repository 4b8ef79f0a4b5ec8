r"""Learning from corrections (sections 3.3-3.6, 4.2).

Notation (arrays (T, 6) per timestep and DOF)

==================  ===============================================================================
``xi_ref``          reference, the policy's rollout
``xi_nc``           execution without correction
``xi_corr``         execution with the teacher's (oracle's) correction
``E_a``             :math:`\xi_{corr} - \xi_{nc}`, the applied correction
``E_r``             :math:`\xi_{corr} - \xi_{ref}`
``offset``          :math:`|E_r - E_a| = |\xi_{nc} - \xi_{ref}|`
``lambda_seg``      :math:`E_r / (\xi_{nc} - \xi_{ref})`, eq. 3.2
``dK, dP``          intended stiffness (N/m) and position (m) updates
``dw_k, dw_p``      weight increments, shapes (n, 3) and (n, 6)
``alpha``           stiffness rate, N/m per metre of error; ``beta``, ``gamma``: position rates (-)
==================  ===============================================================================
"""

from pastil.learning.learners import Learner, Update
from pastil.learning.registry import LEARNERS, learner_config, make_learner
from pastil.learning.segmentation import SEGMENT_NAMES, Segment

__all__ = ["LEARNERS", "Learner", "SEGMENT_NAMES", "Segment", "Update", "learner_config", "make_learner"]
