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
