"""pastil's first-order hold and IIR filter give scipy.signal's bits, tested against scipy.signal itself; and
building a policy no longer imports it."""

import subprocess
import sys

import numpy as np
import pytest
from scipy import signal

from pastil.policy.dmp import euler_filter
from pastil.policy.linear_filter import first_order_hold, lfilter

#: The DMP's spring-damper over the rates and durations the tasks use: omega = alpha_z / (2 tau), alpha_z = 25,
#: tau 0.5..25 s; steps from 1 kHz control to pydmps's 0.01 and a 52 ms demonstration grid.
OMEGAS = [0.5, 2.4, 12.5, 25.0]
STEPS_S = [0.001, 0.01, 0.052, 0.1]


@pytest.mark.parametrize("step_s", STEPS_S)
@pytest.mark.parametrize("omega", OMEGAS)
def test_the_first_order_hold_is_scipy_s_to_the_bit(omega, step_s):
    system = ([omega**2], [1.0, 2.0 * omega, omega**2])
    num, den, dt = signal.cont2discrete(system, step_s, method="foh")
    ours = first_order_hold(*system, step_s)
    assert dt == step_s and ours[0].shape == num.shape and ours[1].shape == den.shape
    assert ours[0].tobytes() == num.tobytes() and ours[1].tobytes() == den.tobytes()


def test_the_first_order_hold_of_a_scaled_and_higher_order_system_is_scipy_s_too():
    for system in (([3.0], [2.0, 5.0, 4.0]), ([1.0, 2.0], [1.0, 3.0, 3.0, 1.0]), ([4.0], [1.0, 0.0, 4.0])):
        num, den, _ = signal.cont2discrete(system, 0.05, method="foh")
        ours = first_order_hold(*system, 0.05)
        assert ours[0].tobytes() == num.tobytes() and ours[1].tobytes() == den.tobytes(), system


def test_the_first_order_hold_refuses_what_it_does_not_compute():
    with pytest.raises(ValueError, match="strictly proper"):
        first_order_hold([1.0, 2.0, 1.0], [1.0, 2.0, 1.0], 0.01)


def _filters():
    for omega in OMEGAS:
        for step_s in STEPS_S:
            num, den, _ = signal.cont2discrete(([omega**2], [1.0, 2.0 * omega, omega**2]), step_s, method="foh")
            yield np.ravel(num), np.ravel(den)
            yield euler_filter(step_s, 25.0)  # pydmps's Euler step: b shorter than a
    yield np.array([0.3, 0.2]), np.array([2.0, -0.5, 0.1])  # a[0] != 1: both divided by it
    yield np.array([0.3, 0.2]), np.array([1.0, -0.7])  # order 1: padded to order 2, its bits kept


def test_the_filter_is_scipy_s_to_the_bit_from_rest_and_from_given_delays():
    rng = np.random.default_rng(7)
    for b, a in _filters():
        x = rng.normal(size=(300, 6))
        assert lfilter(b, a, x).tobytes() == signal.lfilter(b, a, x, axis=0).tobytes(), (b, a)
        if len(a) == 3:  # the delays of a second-order filter, as the pydmps rollouts give them
            zi = rng.normal(size=(2, 6))
            y, zf = lfilter(b, a, x, zi=zi)
            y_ref, zf_ref = signal.lfilter(b, a, x, axis=0, zi=zi)
            assert y.tobytes() == y_ref.tobytes() and zf.tobytes() == zf_ref.tobytes(), (b, a)


def test_the_filter_of_a_hand_computed_case():
    # y_n = x_n + 0.5 y_{n-1}: an impulse decays by halves; y_n = x_n - y_{n-2}: it alternates every other sample
    impulse = np.array([[1.0], [0.0], [0.0], [0.0], [0.0]])
    np.testing.assert_array_equal(lfilter([1.0], [1.0, -0.5], impulse)[:, 0], [1.0, 0.5, 0.25, 0.125, 0.0625])
    np.testing.assert_array_equal(lfilter([1.0], [1.0, 0.0, 1.0], impulse)[:, 0], [1.0, 0.0, -1.0, 0.0, 1.0])
    for b, a in (([1.0], [1.0]), ([1.0], [1.0, 0.1, 0.1, 0.1])):
        with pytest.raises(ValueError, match="order 1 or 2"):
            lfilter(b, a, np.zeros((3, 1)))


def test_building_and_running_a_policy_imports_no_scipy_signal():
    code = ("import sys\nfrom pastil.run import resolve_config\nfrom pastil.tasks import make_task\n"
            "from pastil.policy import Policy\n"
            "cfg = resolve_config('push', 'ha-pastil')\n"
            "policy = Policy.from_demonstration(*make_task('push').demonstration(), config=cfg.policy)\n"
            "t, _ = make_task('push').demonstration()\npolicy.rollout(t)\n"
            "print(sorted(m for m in sys.modules if m.startswith('scipy.signal')))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "[]"
