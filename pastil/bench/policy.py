"""Speed of the policy and the learners: one 5.2 s rollout at 1 kHz, one HA-PASTIL round of the same size."""

from __future__ import annotations

import time

import numpy as np

from pastil.learning import make_learner
from pastil.policy import Policy, PolicyConfig, circle_arc


def measure(repeats: int) -> dict[str, float]:
    """Medians over interleaved repeats of ``dmp_rollout_ms`` and ``learner_update_ms``.

    Both at 6 DOF, 50 features, 5200 samples (5.2 s at 1 kHz); features are cached per grid, as in a run.
    """
    t, demo = circle_arc(rate_hz=1000.0)
    policy = Policy.from_demonstration(t, demo, config=PolicyConfig(n_features=50))
    ref = policy.rollout(t)
    rng = np.random.default_rng(0)
    nc = ref - 0.02
    corr = nc + rng.normal(0.0, 0.02, ref.shape)
    learner = make_learner("ha-pastil")
    learner.update(t, ref, nc, corr, policy)  # warm caches; later rounds use the history
    rollout_s, update_s = [], []
    for _ in range(max(1, repeats)):
        start = time.perf_counter()
        policy.rollout(t)
        rollout_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        learner.update(t, ref, nc, corr, policy)
        update_s.append(time.perf_counter() - start)
    return {
        "dmp_rollout_ms": 1e3 * float(np.median(rollout_s)),
        "learner_update_ms": 1e3 * float(np.median(update_s)),
    }
