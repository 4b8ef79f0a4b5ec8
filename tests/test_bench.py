"""``pastil bench``: the engines side by side in one run, the reference engine's figures under their own names."""

import importlib.util

import pytest

from pastil.bench import controller, side_by_side


def test_side_by_side_keeps_the_reference_names_prefixes_the_others_and_divides_the_compared():
    figures = side_by_side({"pybullet": {"bare_step_us": 30.0, "realtime_factor": 8.0},
                            "mujoco": {"bare_step_us": 10.0, "realtime_factor": 20.0}}, ("bare_step_us",))
    assert figures == {"bare_step_us": 30.0, "realtime_factor": 8.0, "mujoco_bare_step_us": 10.0,
                       "mujoco_realtime_factor": 20.0, "bare_step_us_pybullet_over_mujoco": 3.0}
    assert side_by_side({"pybullet": {"bare_step_us": 30.0}}, ("bare_step_us",)) == {"bare_step_us": 30.0}


@pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="MuJoCo is not installed")
def test_the_controller_bench_measures_both_engines_in_one_run():
    figures = controller.measure(repeats=1)
    for prefix in ("", "mujoco_"):
        assert figures[f"{prefix}controlled_step_us"] > figures[f"{prefix}bare_step_us"] > 0
    assert figures["controlled_step_us_pybullet_over_mujoco"] == pytest.approx(
        figures["controlled_step_us"] / figures["mujoco_controlled_step_us"])


def test_a_replay_repeats_the_recorded_execution_bit_for_bit_without_the_engine(engine):
    # the instrument of Python's share (pastil.bench.profile): the same execution, every world call answered from
    # the recording; a short one (a second of Push)
    from pastil.bench.profile import Recording, Replay, _execute, push_execution

    cfg, task, reference, stiffness, draws, oracle = push_execution(engine)
    execution = (task, reference[:1000], stiffness[:1000], draws, oracle, cfg)
    results: list = []
    recorded, _ = _execute(lambda world: Recording(world, results), *execution)
    replayed, _ = _execute(lambda world: Replay(world, results), *execution)
    assert len(results) > 3 * 1000  # state, step and the force at every step, the scene's watchers' calls
    for name in ("pose", "torque_nm", "teacher_force_n", "q"):
        assert (getattr(recorded, name) == getattr(replayed, name)).all(), name
    assert recorded.bodies.keys() == replayed.bodies.keys()
