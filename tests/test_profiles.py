"""The departures as settings: the thesis profile, the controller section, the stiffness bounds, old files."""

from pathlib import Path

import numpy as np
import pytest

from pastil import config as cfgmod
from pastil.cli import main
from pastil.config.profiles import FACTORS, factor_overrides, profile_overrides
from pastil.dataset import changed_settings, read_run, summary
from pastil.run import RunConfig, resolve_config, run_file_name

SHORT = ["--set", "task.duration_s=1.0", "--rounds", "1"]
SCHEMA_1 = Path(__file__).parent / "data" / "schema1_lift_ha-pastil.h5"


def test_the_thesis_profile_takes_the_thesis_side_of_every_departure_and_default_is_ours():
    ours, thesis = resolve_config("lift", "pastil"), resolve_config("lift", "pastil", profile="thesis")
    assert (ours.controller.inertia, ours.controller.max_spring_force_n, ours.policy.forcing, ours.robot_model,
            ours.task.demo_z_rise_m, ours.profile) == ("robot", 100.0, "shift", "bundled", 0.0, "default")
    assert (thesis.controller.inertia, thesis.controller.max_spring_force_n, thesis.policy.forcing,
            thesis.robot_model, thesis.task.demo_z_rise_m, thesis.profile) == (
        "unit", None, "pydmps-0.2", "identified-damped", 0.005, "thesis")
    # the Lift-only departure stays out of the other tasks, and the thesis learned all six DOFs (chapter 3)
    assert "task.demo_z_rise_m" not in profile_overrides("thesis", "push", "pastil")
    assert thesis.policy.learn_rotations is True


def test_each_factor_switches_one_setting_from_either_profile():
    for name, _factor in FACTORS.items():
        for profile in ("default", "thesis"):
            overrides = factor_overrides(profile, name, "lift", "ha-pastil")
            base = resolve_config("lift", "ha-pastil", profile=profile)
            switched = cfgmod.apply_overrides(base, overrides)
            changed = {k for k in _flat(cfgmod.to_dict(switched))
                       if _flat(cfgmod.to_dict(switched))[k] != _flat(cfgmod.to_dict(base))[k]}
            assert changed and changed <= set(overrides), (name, profile, changed)


def _flat(d, prefix=""):
    out = {}
    for k, v in d.items():
        out |= _flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v}
    return out


def test_controller_settings_and_the_profile_survive_the_file_round_trip(tmp_path):
    code = main(["run", "lift", "--profile", "thesis", "--out", str(tmp_path), *SHORT,
                 "--set", "controller.damping_ratio=0.9", "--set", "controller.dynamics_every=5"])
    assert code == 0
    run = read_run(tmp_path / run_file_name("lift", "ha-pastil", "default", 0))
    back = cfgmod.from_dict(RunConfig(task=resolve_config("lift", "ha-pastil").task,
                                      learner=resolve_config("lift", "ha-pastil").learner),
                            {k: v for k, v in run.config.items() if k not in ("task_name", "learner_name")})
    expected = resolve_config("lift", "ha-pastil", profile="thesis", rounds=1,
                              assignments=["task.duration_s=1.0", "controller.damping_ratio=0.9",
                                           "controller.dynamics_every=5"])
    assert back == expected
    assert changed_settings(run)["controller.inertia"] == "unit"
    assert "profile      thesis" in summary(tmp_path / run_file_name("lift", "ha-pastil", "default", 0))


def test_a_schema_1_file_still_opens_with_our_defaults_for_the_new_settings():
    run = read_run(SCHEMA_1)
    assert "controller" not in run.config and run.final is not None and len(run.rounds) == 1
    # it was made with HA-PASTIL's earlier, separately tuned alpha
    assert changed_settings(run) == {"task.duration_s": 1.0, "learner.alpha_n_per_m2": 4000.0, "learner.beta": 2.0,
                                     "rounds": 1}
    assert "schema 1" in summary(SCHEMA_1)


def test_a_raised_stiffness_bound_is_honoured_by_policy_controller_and_cost(tmp_path):
    code = main(["run", "lift", "--out", str(tmp_path), *SHORT, "--set", "policy.stiffness_max_n_per_m=2000",
                 "--set", "policy.initial_stiffness_n_per_m=2000"])
    assert code == 0
    run = read_run(tmp_path / run_file_name("lift", "ha-pastil", "default", 0))
    k = run.rounds[0].nc.stiffness
    np.testing.assert_allclose(k, 2000.0, rtol=1e-12)  # the controller ran it, beyond the default bound
    assert run.rounds[0].nc.cost["c_s"] == pytest.approx(k.mean() / 2000.0, rel=1e-12)  # c_s is normalised by it


def test_a_bound_the_policy_cannot_have_is_refused_before_any_work(capsys):
    assert main(["run", "lift", *SHORT, "--set", "policy.stiffness_min_n_per_m=0"]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("pastil: error:") and "stiffness bounds" in err and len(err.splitlines()) == 1


def test_unknown_profile_and_controller_values_are_one_line_errors(capsys):
    assert main(["run", "lift", *SHORT, "--profile", "gazebo"]) == 1
    assert "unknown profile 'gazebo'" in capsys.readouterr().err
    assert main(["run", "lift", *SHORT, "--set", "controller.inertia=identity"]) == 1
    assert "unknown inertia 'identity'" in capsys.readouterr().err
    assert main(["run", "lift", *SHORT, "--set", "robot_model=franka"]) == 1
    assert "robot_model" in capsys.readouterr().err
