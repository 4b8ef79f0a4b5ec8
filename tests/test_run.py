"""Algorithm 1 end to end on shortened episodes: the run file, determinism, and the command's bad-input paths."""

import subprocess
import sys

import h5py
import numpy as np
import pytest

from pastil.cli import main
from pastil.dataset import read_run
from pastil.run import resolve_config, run_file_name
from test_dataset import assert_identical

SHORT = ["--set", "task.duration_s=1.0", "--rounds", "2"]


def _run(tmp_path, *extra, task="lift", learner="ha-pastil", seed="4"):
    return main(["run", task, "--learner", learner, "--seed", seed, "--out", str(tmp_path), *SHORT, *extra])


@pytest.fixture(scope="module")
def lift_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs")
    assert _run(out) == 0
    return out / run_file_name("lift", "ha-pastil", "default", 4)


def test_run_file_holds_every_round_and_the_learner_update_is_the_weight_change(lift_file):
    rec = read_run(lift_file)
    assert [r.index for r in rec.rounds] == [0, 1] and rec.final is not None
    w_k, w_p = rec.w_k0, rec.w_p0
    for rnd in rec.rounds:
        # Algorithm 1: the stored weights are the previous ones plus the stored increments (clamped for K).
        np.testing.assert_allclose(rnd.w_p, w_p + rnd.update.dw_p, atol=1e-12)
        np.testing.assert_allclose(rnd.w_k, np.clip(w_k + rnd.update.dw_k, 10.0, 1500.0), atol=1e-12)
        assert rnd.nc.reference.shape == rnd.nc.pose.shape == rnd.corr.pose.shape == (100, 6)
        assert 2.0 <= rnd.nc.draws["mass_kg"] <= 3.0  # drawn even though these 1 s episodes end before 1.6 s
        w_k, w_p = rnd.w_k, rnd.w_p
    # the round's stiffness is the one the previous weights gave
    np.testing.assert_allclose(rec.rounds[1].nc.stiffness, np.clip(rec.features @ rec.rounds[0].w_k, 10, 1500),
                               rtol=1e-9)
    with h5py.File(lift_file) as f:
        assert f.attrs["task"] == "lift" and f.attrs["learner"] == "ha-pastil" and f.attrs["seed"] == 4
        assert '"duration_s": 1.0' in f.attrs["config"]


def test_same_seed_gives_bit_identical_files(lift_file, tmp_path):
    assert _run(tmp_path) == 0
    a, b = read_run(lift_file), read_run(tmp_path / lift_file.name)
    assert_identical(a, b)


def test_variants_change_the_configuration_as_section_5_3_3_says():
    assert resolve_config("reuse", "ha-pastil", "high-initial-stiffness").policy.initial_stiffness_n_per_m == 1000
    fixed = resolve_config("reuse", "ha-pastil", "no-stiffness-learning").policy
    assert fixed.initial_stiffness_n_per_m == 100 and fixed.learn_stiffness is False
    assert resolve_config("reuse", "pastil", "constant-stiffness-eval").constant_stiffness_evaluations_n_per_m \
        == (50.0, 1500.0)
    assert resolve_config("reuse", "pastil").rounds == 15 and resolve_config("push", "pastil").rounds == 10


@pytest.mark.parametrize("argv, words", [
    (["run", "push", "--set", "task.duration_s=2.0"], "duration_s must exceed 2.0 s"),
    (["run", "walk"], "unknown task 'walk'"),
    (["run", "push", "--learner", "coach"], "unknown learner 'coach'"),
    (["run", "push", "--variant", "x"], "unknown variant 'x'"),
    (["run", "push", "--seed", "-1"], "seed must be a non-negative integer"),
    (["run", "push", "--set", "task.oracle.max_force_n=nan"], "task.oracle.max_force_n"),
    (["run", "push", "--set", "learner.nosuch=1"], "learner.nosuch"),
    (["run", "push", "--set", "task.oracle.max_force_n=400"], "297"),
])
def test_bad_input_is_one_line_and_a_nonzero_exit_with_nothing_written(tmp_path, capsys, argv, words):
    assert main([*argv, "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pastil: error:") and words in err[0]
    assert not any(tmp_path.iterdir())


def test_existing_output_is_not_overwritten_without_force(lift_file, capsys):
    before = lift_file.read_bytes()
    assert _run(lift_file.parent) == 1
    assert "exists; pass --force" in capsys.readouterr().err
    assert lift_file.read_bytes() == before


def test_unstable_simulation_is_reported_with_its_round_and_no_file_is_written(tmp_path, capsys, monkeypatch):
    # Divergence itself is detected in tests/test_controller_physics.py; here a detector that trips at 1 % of the
    # rated joint speed stands in for it, to check what the run does with the report.
    code = _run(tmp_path, "--set", "task.duration_s=2.5", "--set", "controller.max_joint_speed_ratio=0.01", task="push")
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert code == 1 and "unstable simulation at t = " in err and "round 0, xi_nc" in err
    assert not any(tmp_path.iterdir())


@pytest.mark.slow
def test_command_line_error_prints_no_traceback(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "pastil", "run", "walk", "--out", str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1


@pytest.mark.slow
def test_learning_figures_stack_the_weighted_components_to_the_total(lift_file, tmp_path):
    from analysis.learning import all_figures, cost_weights
    from pastil.dataset import costs_table

    df = costs_table([lift_file])
    weights = cost_weights(lift_file)
    for _, g in df.groupby("label"):
        c = dict(zip(g.component, g.value))
        stacked = sum(w * c[k] for k, w in weights.items()) / sum(weights.values())
        assert stacked == pytest.approx(c["total"], rel=1e-12)
    written = {p.name for p in all_figures([lift_file], tmp_path)}
    assert {"fig_5_5.png", "fig_5_6.pdf", "fig_5_7.png", "fig_5_8.png"} <= written


@pytest.mark.slow
def test_figures_command_draws_setup_and_learning_figures_from_a_folder(lift_file, tmp_path, capsys):
    assert main(["figures", str(lift_file.parent), "--out", str(tmp_path)]) == 0
    written = set(capsys.readouterr().out.split())
    for name in ("fig_3_1.png", "fig_4_5.png", "fig_5_5.png", "fig_5_7.pdf", "table_5_2.md"):
        assert str(tmp_path / name) in written


@pytest.mark.slow
def test_figures_are_byte_stable_and_embed_truetype_fonts(lift_file, tmp_path):
    from analysis.figures import all_figures

    first = all_figures([lift_file], tmp_path / "a")
    second = all_figures([lift_file], tmp_path / "b")
    assert [p.name for p in first] == [p.name for p in second]
    for a, b in zip(first, second):
        assert a.read_bytes() == b.read_bytes(), a.name
    pdf = next(p for p in first if p.suffix == ".pdf").read_bytes()
    assert b"/FontFile2" in pdf and b"CreationDate" not in pdf  # TrueType embedded (fonttype 42), no timestamp


@pytest.mark.slow
def test_a_partial_run_file_is_reported_and_left_out_of_the_figures(lift_file, tmp_path, capsys):
    import shutil

    shutil.copy(lift_file, tmp_path / lift_file.name)
    with h5py.File(tmp_path / "partial.h5", "w") as f:  # what an interrupted writer leaves: complete is False
        f.attrs.update({"format": "pastil", "kind": "run", "schema_version": 1, "complete": False})
    assert main(["figures", str(tmp_path), "--out", str(tmp_path / "figs")]) == 0
    captured = capsys.readouterr()
    assert "partial.h5: partial file" in captured.err
    assert "table_5_2.md" in captured.out
    assert "n_seeds | final_cost" in (tmp_path / "figs" / "table_5_2.md").read_text()
    assert "| ha-pastil | 1 |" in (tmp_path / "figs" / "table_5_2.md").read_text()  # the partial one not counted
