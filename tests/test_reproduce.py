"""The main job end to end on a small sweep: every promised figure and table is written from the run files, the
tables' numbers agree with the raw costs read here with h5py, and a rerun keeps what is complete."""

import contextlib
import io
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest
from scipy import stats

from analysis.catalog import FIGURES, GALLERY, TABLES, expected_files
from analysis.controller_figures import setup_note
from conftest import SMOKE_ROUNDS
from pastil._util.writing import remove_stale_partials
from pastil.cli import main
from pastil.dataset import read_study, study_name
from pastil.experiments.reproduce import reproduce
from pastil.studies import SIMULATED

#: Simulates whole runs or sweeps: the full tier only (`make test`), not `make test-fast`.
pytestmark = pytest.mark.slow


def _span(prefix, first, last):
    return {f"{prefix}.{i}" for i in range(first, last + 1)}


def test_the_catalog_promises_every_figure_the_issue_lists():
    listed = ({"3.1"} | _span("3", 3, 7) | {"4.2", "4.7", "4.1", "4.4", "4.6", "1.1", "4.3", "4.5"}
              | _span("4", 8, 10) | _span("5", 1, 22) | _span("A", 1, 5) | _span("B", 1, 3) | _span("C", 3, 4)
              | _span("D", 1, 3) | _span("H", 1, 15))
    assert len(FIGURES) == len(set(FIGURES)) and set(FIGURES) == listed
    assert TABLES == ("5.1", "5.2", "5.3", "5.4")


def test_every_promised_figure_and_table_is_written_and_nothing_is_skipped(reproduction):
    out, printed = reproduction
    made = {p for folder in ("figures", "studies/figures", "tables") for p in (out / folder).iterdir()
            if re.match(r"(fig|table)_|scorecard\.", p.name)}
    assert made == set(expected_files(out))
    assert all(p.stat().st_size > 0 for p in made)
    assert "skip " not in printed, [line for line in printed.splitlines() if "skip " in line]
    assert {e.source for e in GALLERY} - {"runs"} == {p.stem for p in (out / "studies").glob("*.h5")}


def _final_costs(out):
    """(task, learner) -> final total costs over seeds, read from the default runs' files with h5py alone."""
    costs = {}
    for path in sorted((out / "runs").glob("*.h5")):
        with h5py.File(path, "r") as f:
            assert f.attrs["complete"] and len([k for k in f if k.startswith("round_")]) == SMOKE_ROUNDS
            if f.attrs["variant"] == "default":
                costs.setdefault((f.attrs["task"], f.attrs["learner"]), []).append(f["final"].attrs["cost"])
    return {key: np.array(v) for key, v in costs.items()}


@pytest.mark.parametrize("table, task", [("5.1", "push"), ("5.2", "lift"), ("5.3", "reuse")])
def test_table_numbers_are_recomputed_from_the_raw_final_costs(reproduction, table, task):
    out, _ = reproduction
    costs = _final_costs(out)
    rows = pd.read_csv(out / "tables" / f"table_{table.replace('.', '_')}.csv").set_index("learner")
    ref = costs[(task, "ha-pastil")]
    assert set(rows.index) == {"ha-pastil", "pastil", "position-only", "mean-var"}
    for learner, row in rows.iterrows():
        x = costs[(task, learner)]
        assert row.n_seeds == len(x) == 2
        assert row.final_cost == pytest.approx(x.mean(), rel=1e-12)
        assert row["std"] == pytest.approx(x.std(ddof=1), rel=1e-9)
        assert row.percent_of_ha_pastil == pytest.approx(100 * x.mean() / ref.mean(), rel=1e-9)
        if learner != "ha-pastil":
            assert row.p_welch == pytest.approx(stats.ttest_ind(x, ref, equal_var=False).pvalue, rel=1e-9)
            pooled = np.sqrt((x.var(ddof=1) + ref.var(ddof=1)) / 2)  # two seeds each
            assert row.cohens_d == pytest.approx((x.mean() - ref.mean()) / pooled, rel=1e-9)


def test_table_5_4_is_the_mean_of_the_three_stiffness_evaluations(reproduction):
    out, _ = reproduction
    groups = {"low (50 N/m)": "evaluations/constant_50", "learned": "final",
              "high (1500 N/m)": "evaluations/constant_1500"}
    totals = {label: [] for label in groups}
    for path in sorted((out / "runs").glob("reuse_ha-pastil_constant-stiffness-eval_*.h5")):
        with h5py.File(path, "r") as f:
            for label, group in groups.items():
                totals[label].append(f[group].attrs["cost"])
    table = pd.read_csv(out / "tables" / "table_5_4.csv", index_col="component")
    for label, values in totals.items():
        assert len(values) == 2
        assert table.loc["total", f"{label} mean"] == pytest.approx(np.mean(values), rel=1e-12)
        assert table.loc["total", f"{label} sd"] == pytest.approx(np.std(values, ddof=1), rel=1e-9, abs=1e-15)


def test_the_report_names_the_outputs_and_checks_each_claim(reproduction):
    out, printed = reproduction
    assert f"figures: {out / 'figures'}" in printed and f"tables:  {out / 'tables'}" in printed
    from analysis.claims import CLAIMS

    scorecard = printed.split("the scorecard: the thesis's qualitative claims")[1]
    verdicts = re.findall(r"^  \[(supported|not supported|not computable)\]", scorecard, flags=re.M)
    assert len(verdicts) == len(CLAIMS), scorecard
    # the smoke reproduction has every run and study a claim reads: only the claims about later rounds than its
    # short learning has are left undecided
    undecided = [line for line in scorecard.splitlines() if line.startswith("  [not computable]")]
    assert all(re.search(r"needs \w* ?runs of (more than|at least) \d+ rounds", line) for line in undecided), undecided
    assert (out / "tables" / "scorecard.csv").read_text().count("\n") == len(CLAIMS) + 1


def test_a_rerun_keeps_every_complete_file_and_redraws_the_same_bytes(reproduction, tmp_path):
    # on a copy, times of modification included: other tests read the reproduction meanwhile. The rerun is the thesis
    # profile's (with every study, which always run): its figures, tables and studies are redrawn from kept files;
    # ours are redrawn by the figures command's test below, so the suite draws each profile's figures once more only
    out = Path(shutil.copytree(reproduction[0], tmp_path / "reproduction"))
    thesis = out / "profile-thesis"
    drawn = sorted(p for p in thesis.rglob("*") if p.is_file() and p.suffix in (".png", ".pdf", ".csv", ".md"))
    before = {p: p.read_bytes() for p in drawn}
    assert len(before) > 100 and any(p.parent.name == "figures" and p.parent.parent.name == "studies" for p in before)
    kept = [*thesis.glob("runs/*.h5"), *out.glob("studies/*.h5"), *thesis.glob("studies/*.h5")]
    mtimes = {p: p.stat().st_mtime_ns for p in kept}
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        reproduce(out, rounds=SMOKE_ROUNDS, workers=2, profiles="thesis")
    text = printed.getvalue()
    # every study, and those that simulate the arm once more under the thesis profile
    assert text.count("  kept ") == len({e.source for e in GALLERY} - {"runs"}) + len(SIMULATED) == 11
    assert "0 done, 30 skipped" in text, text
    assert {p: p.stat().st_mtime_ns for p in mtimes} == mtimes
    assert {p: p.read_bytes() for p in before} == before


def test_figures_command_on_the_reproduction_folder_redraws_every_file_byte_for_byte(reproduction, tmp_path,
                                                                                     capsys):
    out, _ = reproduction
    assert main(["figures", str(out), "--out", str(tmp_path)]) == 0
    # run files, study files and the manifest: nothing skipped or missing; the other profile's sweep is named and
    # never averaged in
    assert capsys.readouterr().err.splitlines() == [
        f"pastil: left out {out / 'profile-thesis'}: another sweep (pastil figures {out / 'profile-thesis'} draws it)"]
    promised = expected_files(out)
    beyond = {"push_turn.png", "push_turn.pdf", "push_turn.csv", "learning_curves.csv", "learning_curves.md"}
    assert {p.name for p in tmp_path.iterdir()} == {p.name for p in promised} | beyond
    assert [p.name for p in promised if (tmp_path / p.name).read_bytes() != p.read_bytes()] == []


def test_the_thesis_profile_is_reproduced_beside_ours_with_its_own_tables_and_claims(reproduction):
    out, printed = reproduction
    thesis = out / "profile-thesis"
    runs = sorted((thesis / "runs").glob("*.h5"))
    assert len(runs) == len(list((out / "runs").glob("*.h5"))) == 30
    for path in runs[:3]:
        with h5py.File(path, "r") as f:
            config = json.loads(f.attrs["config"])
            assert config["profile"] == "thesis" and config["controller"]["inertia"] == "unit"
            assert config["policy"]["forcing"] == "pydmps-0.2" and config["robot_model"] == "identified-damped"
    assert {p.name for p in (thesis / "tables").glob("table_*.md")} == {f"table_5_{i}.md" for i in range(1, 5)}
    assert printed.count("the scorecard: the thesis's qualitative claims") == 2
    assert (thesis / "tables" / "scorecard.md").is_file()
    assert "== profile default ==" in printed and "== profile thesis ==" in printed
    # the studies that simulate the arm, under the thesis's law and robot, their figures saying so
    assert sorted(p.stem for p in (thesis / "studies").glob("*.h5")) == sorted(SIMULATED)
    for name in SIMULATED:
        assert read_study(thesis / "studies" / f"{name}.h5").profile == "thesis"
        assert read_study(out / "studies" / f"{name}.h5").profile == "default"
    assert setup_note(thesis / "studies" / "repeatability.h5") == " (profile: thesis)"
    assert sorted(p.name for p in (thesis / "studies" / "figures").iterdir()) == [
        f"fig_{n}.{ext}" for n in ("B_1", "B_2", "B_3", "C_3", "C_4") for ext in ("pdf", "png")]


def test_the_analysis_needs_no_simulator(reproduction, tmp_path):
    # with PyBullet made unimportable, the analysis still draws run and study figures and writes the tables
    out, _ = reproduction
    code = f"""
import sys
sys.modules["pybullet"] = sys.modules["pybullet_data"] = None
from pathlib import Path
from analysis.figures import all_figures, study_figures
from analysis.tables import write_tables

runs = sorted(Path({str(out)!r}).glob("runs/reuse_*.h5"))
drawn = all_figures(runs, Path({str(tmp_path)!r})) + write_tables(runs, Path({str(tmp_path)!r}))
for study in ("scenes", "interaction-forces"):
    drawn += study_figures(Path({str(out)!r}) / "studies" / f"{{study}}.h5", Path({str(tmp_path)!r}))
print(len(drawn))
"""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert int(proc.stdout.split()[-1]) > 30


def test_a_bad_rounds_value_is_refused_in_one_line_before_any_work(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path / "out"), "--rounds", "0"]) != 0
    captured = capsys.readouterr()
    assert captured.err.strip() == "pastil: error: rounds must be an integer >= 1, got 0" and captured.out == ""
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_an_interrupt_during_the_studies_stops_at_once_keeps_complete_files_and_the_rerun_cleans_up(tmp_path, sig):
    from pastil.studies import run_study

    out = tmp_path / "out"
    kept = run_study("dmp-increments", out / "studies")  # a complete file from before, which the rerun keeps
    kept_bytes, kept_mtime = kept.read_bytes(), kept.stat().st_mtime_ns
    # Ctrl-C as on a terminal, even when the test session runs in the background with SIGINT ignored
    proc = subprocess.Popen([sys.executable, "-m", "pastil", "reproduce", "--out", str(out), "--workers", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        # the driver names the first study once every study is on the pool; the workers then start theirs (the
        # interaction forces take about a minute)
        assert proc.stdout.readline().startswith("study interaction-forces:")
        time.sleep(5.0)
        assert proc.poll() is None and not (out / "studies" / "interaction-forces.h5").exists()
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)  # without stopping its workers the driver would wait for them
    finally:
        proc.kill()
    assert proc.returncode == 130 and err.strip().splitlines()[-1].startswith("pastil: interrupted;")
    assert kept.read_bytes() == kept_bytes and kept.stat().st_mtime_ns == kept_mtime
    assert not (out / "studies" / "interaction-forces.h5").exists()
    left = sorted((out / "studies").glob(".*.partial-*"))
    for path in (out / "studies").glob("*.h5"):  # what is there is complete
        assert study_name(path) == path.stem
    # a rerun removes the temporary files of the stopped workers before it starts (then it is stopped again)
    fake = out / "studies" / f".dead.h5.partial-{2 ** 22 + 12345}"
    fake.write_bytes(b"")
    live = out / "studies" / f".live.h5.partial-{os.getpid()}"
    live.write_bytes(b"")
    remove_stale_partials(out / "studies")
    assert not fake.exists() and live.exists() and not any(p.exists() for p in left)


@pytest.mark.parametrize("full", [False, True])
def test_only_the_full_reproduction_runs_the_attribution_after_both_profiles(tmp_path, monkeypatch, full):
    import analysis.attribution_table
    import pastil.experiments.attribution
    import pastil.experiments.reproduce as rep

    calls = []
    monkeypatch.setattr(rep, "_run_studies", lambda out, profiles, **kw: calls.append(("studies", out, profiles)))
    monkeypatch.setattr(rep, "_reproduce_profile", lambda folder, grid, studies, **kw: calls.append(
        ("profile", folder, len(grid.blocks[0].seeds))) or [])
    monkeypatch.setattr(rep, "_replays", lambda folder, **kw: calls.append(("replays", folder)) or [])
    monkeypatch.setattr(pastil.experiments.attribution, "run_attribution", lambda folder, **kw: calls.append(
        ("attribution", folder, kw)))
    monkeypatch.setattr(analysis.attribution_table, "write_attribution", lambda folder: [folder / "attribution.md"])
    written = reproduce(tmp_path, full=full, workers=1, rounds=2)
    seeds = 20 if full else 2  # the thesis grid's Push and Lift block, or the quick one's
    assert calls[:4] == [("studies", tmp_path, ("default", "thesis")), ("profile", tmp_path, seeds),
                         ("profile", tmp_path / "profile-thesis", seeds), ("replays", tmp_path)]
    if full:
        assert calls[4:] == [("attribution", tmp_path / "attribution", {"rounds": 2, "workers": 1, "force": False})]
        assert written == [tmp_path / "attribution" / "attribution.md"]
    else:
        assert calls[4:] == [] and written == []
