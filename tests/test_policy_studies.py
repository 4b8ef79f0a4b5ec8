"""The Appendix A and rules studies: files stamped and complete, figures drawn, values right, runs repeatable."""

import json

import h5py
import numpy as np
import pytest

from analysis.figures import study_figures
from pastil import cli
from pastil.learning.ha_pastil import HaPastilConfig
from pastil.studies import dmp_increments, rules

RULE_FIGURES = ["fig_3_3", "fig_3_4", "fig_3_5", "fig_3_6", "fig_3_7", "fig_D_1", "fig_D_2", "fig_D_3"]


#: Runs the DMP-increment and rule studies once for the module: the full tier only (`make test`).
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    out = tmp_path_factory.mktemp("studies")
    files = [study.run(out, seed=0, gui=False, force=False) for study in (dmp_increments, rules)]
    return out, files + [p for path in files for p in study_figures(path, out / "figures")]


@pytest.mark.slow
def test_files_are_stamped_complete_and_figures_written(outputs):
    out, paths = outputs
    for name in ("dmp-increments", "rules"):
        with h5py.File(out / f"{name}.h5") as f:
            assert f.attrs["complete"] and f.attrs["kind"] == "study"
            assert json.loads(f.attrs["config"])["study"] == name
    for fig in [f"fig_A_{i}" for i in range(1, 6)] + RULE_FIGURES:
        for ext in ("png", "pdf"):
            assert out / "figures" / f"{fig}.{ext}" in paths and (out / "figures" / f"{fig}.{ext}").stat().st_size > 0


def test_increment_moves_xyz_alike_and_pydmps_in_proportion_to_g_minus_y0(outputs):
    out, _ = outputs
    with h5py.File(out / "dmp-increments.h5") as f:
        diff = f["realistic/difference"][()]
        diff_pydmps, demo = f["realistic_pydmps/difference"][()], f["realistic_pydmps/demo"][()]
    np.testing.assert_allclose(diff[:, :3], np.repeat(diff[:, :1], 3, axis=1), atol=1e-12)
    assert 0.005 < diff[:, 0].max() < 0.02  # a 2 cm bump, attenuated by the gate and the spring-damper's lag
    span = demo[-1, :3] - demo[0, :3]
    span[2] = 1e-4  # z: start == goal, pydmps's goal offset
    k = np.argmax(np.abs(diff_pydmps[:, 1]))
    np.testing.assert_allclose(diff_pydmps[k, :3] / diff_pydmps[k, 1], span / span[1], rtol=1e-6)
    assert np.abs(diff_pydmps[:, 1]).max() < 0.001  # the raw increment of a 2 cm update moves y by < 1 mm


def test_rules_file_holds_hand_computed_values(outputs):
    out, _ = outputs
    with h5py.File(out / "rules.h5") as f:
        corr, dK, dP = f["corr_m"][()], f["ha_dK"][()], f["ha_dP"][()]
        codes = list(f["previous_codes"][()])
    i = np.argmin(np.abs(corr - 0.01))  # 1 cm beyond the reference, execution 2 cm below it
    towards, away = codes.index(1), codes.index(2)
    cfg = HaPastilConfig()  # the study draws the default rates
    # Towards -> Beyond: alpha (offset - |E_r|); Away -> Beyond: alpha (2 offset - |E_r|), gamma E_r
    assert dK[towards, i] == pytest.approx(cfg.alpha_n_per_m2 * (0.02 - 0.01))
    assert dK[away, i] == pytest.approx(cfg.alpha_n_per_m2 * (2 * 0.02 - 0.01))
    assert dP[away, i] == pytest.approx(cfg.gamma_ratio * cfg.beta * 0.01)


def test_same_inputs_give_bit_identical_data():
    a, b = dmp_increments.compute(), dmp_increments.compute()
    for group in a:
        for name in a[group]:
            np.testing.assert_array_equal(a[group][name], b[group][name])
    x, y = rules.dependency(HaPastilConfig()), rules.dependency(HaPastilConfig())
    for name in x:
        np.testing.assert_array_equal(x[name], y[name])


def test_existing_output_is_one_line_error_on_the_command_line(outputs, capsys):
    out, _ = outputs
    assert cli.main(["study", "rules", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "exists" in err[0]
