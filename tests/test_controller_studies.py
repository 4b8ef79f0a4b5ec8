"""Controller studies: determinism on reduced sizes, input validation, the command line's error handling."""

import importlib.metadata
import importlib.util
import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from analysis.controller_figures import setup_note
from analysis.figures import study_figures
from pastil.cli import main
from pastil.dataset import read_study
from pastil.episode import execute
from pastil.errors import ConfigError
from pastil.sim import panda
from pastil.sim.world import World
from pastil.studies import impulse, interaction_forces, repeatability, run_study
from pastil.studies.setup import StudySetup


def arrays(path):
    with h5py.File(path, "r") as f:
        return {name: f[name][()] for name in f}


@pytest.mark.slow
def test_two_runs_of_a_study_give_bit_identical_arrays(tmp_path):
    first = impulse.run(tmp_path / "a", n_steps=1800)
    second = impulse.run(tmp_path / "b", n_steps=1800)
    a, b = arrays(first), arrays(second)
    assert set(a) == set(b) and "difference" in a
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])
    assert np.abs(a["difference"][:, 0]).max() > 0.01  # the impulse did move the arm
    figures = study_figures(first, tmp_path / "figures")
    assert figures and all(p.exists() for p in figures)


def test_interaction_forces_file_holds_one_entry_per_trial(tmp_path):
    path = interaction_forces.run(tmp_path, forces_n=[5.0, 20.0], stiffness_n_per_m=[500.0], hold_s=1.5)
    d = arrays(path)
    assert d["force_n"].shape == d["stiffness_n_per_m"].shape == d["pose"].shape == d["max_deviation_m"].shape == (4,)
    # A slowly rising push on a critically damped spring barely overshoots F/K.
    np.testing.assert_allclose(d["max_deviation_m"], d["force_n"] / d["stiffness_n_per_m"], rtol=0.1)


def test_repeatability_runs_in_a_row_vary_far_less_than_the_motion(tmp_path):
    d = repeatability.simulate(repetitions=3, n_steps=2000)
    assert d["pose"].shape[0] == 3
    np.testing.assert_array_equal(d["rebuilt_max_abs_difference"], 0.0)
    assert np.sqrt(d["variance"][:, :3].max()) < 1e-2 * np.ptp(d["reference"][:, :3], axis=0).max()


@pytest.fixture
def world():
    with World() as w:
        yield w


@pytest.mark.parametrize("value", [5.0, 1600.0, np.nan])
def test_stiffness_outside_the_bounds_is_refused(world, value):
    k = np.full((10, 3), 500.0)
    k[3, 1] = value
    with pytest.raises(ValueError, match=r"stiffness_n_per_m: expected values in \[10, 1500\]"):
        execute(world, np.zeros((10, 6)), k, q_nominal=panda.GRIPPER_DOWN_XYZW)


def test_nan_or_wrong_shape_target_is_refused(world):
    ref = np.zeros((10, 6))
    ref[2, 0] = np.nan
    with pytest.raises(ValueError, match=r"reference_pose: expected finite values of shape \(T, 6\)"):
        execute(world, ref, np.full((10, 3), 500.0), q_nominal=panda.GRIPPER_DOWN_XYZW)
    with pytest.raises(ValueError, match=r"reference_pose: expected an array of shape \(T, 6\), got shape \(10, 3\)"):
        execute(world, np.zeros((10, 3)), np.full((10, 3), 500.0), q_nominal=panda.GRIPPER_DOWN_XYZW)
    with pytest.raises(ValueError, match=r"stiffness_n_per_m: expected shape \(10, 3\)"):
        execute(world, np.zeros((10, 6)), np.full((9, 3), 500.0), q_nominal=panda.GRIPPER_DOWN_XYZW)


def test_unknown_study_is_one_line_and_writes_nothing(tmp_path, capsys):
    assert main(["study", "nosuch", "--out", str(tmp_path / "out")]) != 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown study 'nosuch'" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


needs_mujoco = pytest.mark.skipif(importlib.util.find_spec("mujoco") is None,
                                  reason="MuJoCo is not installed (pip install 'pastil[mujoco]')")


@pytest.mark.slow
@needs_mujoco
def test_on_mujoco_the_twenty_executions_in_a_row_agree_to_a_tenth_of_a_millimetre_and_rebuilt_ones_exactly():
    """The whole study (about 15 s): a shorter trajectory does not end at rest, and its runs in a row part by mm."""
    d = repeatability.simulate(setup=StudySetup("mujoco"))
    assert d["pose"].shape[0] == 20
    np.testing.assert_array_equal(d["rebuilt_max_abs_difference"], 0.0)
    # measured: 2.0e-5 m and 4.7e-5 rad at most, as on PyBullet (2.0e-5 m, 4.7e-5 rad)
    spread = np.abs(d["pose"] - d["pose"][0]).max(axis=(0, 1))
    assert spread.max() < 1e-4 and spread.max() > 0.0  # not one execution copied 20 times


@needs_mujoco
def test_on_mujoco_the_impulse_deflects_the_arm_as_on_pybullet():
    """The peak deflection along X under the 500 N, 0.05 s impulse, within 1e-4 of PyBullet's (measured: 1.2e-7;
    14.3 cm on both), and the whole correction's position within 2 cm (measured: 8 mm along X and 12 mm along Z at
    most, after the joints ran far beyond their limits, where the engines' solvers part)."""
    on = {engine: impulse.simulate(setup=StudySetup(engine)) for engine in ("pybullet", "mujoco")}
    peak = {engine: np.abs(d["difference"][:, 0]).max() for engine, d in on.items()}
    assert peak["pybullet"] > 0.1
    np.testing.assert_allclose(peak["mujoco"], peak["pybullet"], rtol=1e-4)
    np.testing.assert_allclose(on["mujoco"]["difference"][:, :3], on["pybullet"]["difference"][:, :3], atol=0.02)


@needs_mujoco
def test_a_study_file_names_its_engine_and_its_figures_say_so_off_the_reference_engine(tmp_path):
    mujoco = repeatability.run(tmp_path / "mujoco", setup=StudySetup("mujoco"), repetitions=2, n_steps=300)
    pybullet = repeatability.run(tmp_path / "pybullet", repetitions=2, n_steps=300)
    with h5py.File(mujoco) as f:
        assert json.loads(f.attrs["config"])["engine"] == "mujoco"
        assert f.attrs["mujoco_version"] == importlib.metadata.version("mujoco")
    assert read_study(pybullet).engine == "pybullet"
    older = read_study(pybullet)
    older.config.pop("engine")
    assert older.engine == "pybullet"  # a file written before studies took an engine
    assert setup_note(mujoco) == " (engine: mujoco)" and setup_note(pybullet) == ""


def test_another_engine_is_refused_in_one_line_with_the_gui_and_by_a_study_that_simulates_no_arm(tmp_path):
    with pytest.raises(ConfigError, match=r"^--gui shows pybullet's world only; run it with engine=pybullet "
                                          r"\(got engine=mujoco\)$"):
        run_study("repeatability", tmp_path, gui=True, engine="mujoco")
    for name in ("scenes", "rules"):
        with pytest.raises(ConfigError, match=f"^the study {name} takes no engine"):
            run_study(name, tmp_path, engine="mujoco")
    with pytest.raises(ConfigError, match="unknown engine 'bullet'"):
        run_study("impulse", tmp_path, engine="bullet")
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_study_all_runs_every_study_on_pybullet_and_those_that_simulate_the_arm_on_another_engine(
        engine, tmp_path, monkeypatch, capsys):
    import analysis.figures
    import pastil.studies

    ran = []

    def run_study(name, out_dir, **kw):
        ran.append((name, kw["engine"], kw["profile"]))
        return Path(out_dir) / f"{name}.h5"

    monkeypatch.setattr(pastil.studies, "run_study", run_study)
    monkeypatch.setattr(analysis.figures, "study_figures", lambda path, out_dir: [])
    assert main(["study", "all", "--engine", engine, "--out", str(tmp_path)]) == 0
    expected = pastil.studies.STUDIES if engine == "pybullet" else pastil.studies.SIMULATED
    assert ran == [(name, engine, "default") for name in pastil.studies.STUDIES if name in expected]
    assert len(ran) == (7 if engine == "pybullet" else 4)


def test_the_thesis_profile_runs_a_study_under_its_law_and_robot_and_its_file_and_figures_say_so(tmp_path):
    # the thesis's K_M = I law and its identified, damped robot; the study's own limits kept
    setup = StudySetup(profile="thesis")
    law = setup.controller(interaction_forces.LIMITS)
    assert (law.inertia, law.max_spring_force_n, setup.robot_model) == ("unit", None, "identified-damped")
    assert (law.max_joint_speed_ratio, law.max_saturation_s) == (10.0, None)
    assert StudySetup().controller(interaction_forces.LIMITS) == interaction_forces.LIMITS
    thesis = repeatability.run(tmp_path / "thesis", setup=setup, repetitions=2, n_steps=300)
    ours = repeatability.run(tmp_path / "ours", repetitions=2, n_steps=300)
    assert (read_study(thesis).profile, read_study(ours).profile) == ("thesis", "default")
    older = read_study(ours)
    older.config.pop("profile")
    assert older.profile == "default"  # a file written before studies took a profile
    assert setup_note(thesis) == " (profile: thesis)" and setup_note(ours) == ""
    # another law on another robot: the same reference is tracked differently
    assert not np.array_equal(read_study(thesis).arrays["pose"], read_study(ours).arrays["pose"])


def test_under_the_thesis_law_a_static_push_deflects_the_arm_by_lambda_k_inverse_f_not_f_over_k():
    # the second pose of Appendix C, 50 N at 500 N/m: F/K = 10 cm under ours; under the unit inertia the deflection
    # is (Λ K)⁻¹ F, smaller where the arm's Cartesian inertia exceeds 1 kg (tests/test_controller_physics.py);
    # measured: 2.08 cm at both poses (Λ_zz about 4.8 kg along the push)
    position = interaction_forces.POSES_M[1]
    ours = interaction_forces.trial(position, 50.0, 500.0, hold_s=2.0)
    thesis = interaction_forces.trial(position, 50.0, 500.0, hold_s=2.0, setup=StudySetup(profile="thesis"))
    assert ours == pytest.approx(0.1, rel=0.05)
    assert thesis < 0.5 * ours


def test_a_profile_is_refused_in_one_line_by_a_study_that_simulates_no_arm_and_an_unknown_one_by_all(tmp_path):
    for name in ("scenes", "rules", "dmp-increments"):
        with pytest.raises(ConfigError, match=f"^the study {name} takes no profile"):
            run_study(name, tmp_path, profile="thesis")
    with pytest.raises(ConfigError, match="unknown profile 'gazebo'"):
        run_study("impulse", tmp_path, profile="gazebo")
    assert not any(tmp_path.iterdir())
