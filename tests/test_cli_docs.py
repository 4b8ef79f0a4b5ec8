"""Documentation that runs as written, outside Sphinx too: the dataset page's h5py cell on a real file name, the
offline-analysis tutorial's first cell without ``$PASTIL_REPRODUCTION``, and the project files a user looks for."""

from __future__ import annotations

import configparser
import re
from pathlib import Path

import pytest

import pastil.experiments.sweep
from pastil.dataset import write_run
from pastil.run import run_file_name
from test_dataset import synthetic_run

ROOT = Path(__file__).resolve().parents[1]


def _cells(page: str) -> list[str]:
    return re.findall(r"```\{code-cell\} ipython3\n(.*?)```", (ROOT / "docs" / page).read_text(), re.S)


def test_the_dataset_page_s_h5py_cell_reads_a_run_file_by_its_real_name(tmp_path, monkeypatch, capsys):
    name = run_file_name("push", "ha-pastil", "default", 1)
    assert name == "push_ha-pastil_default_seed001.h5" and name in _cells("dataset.md")[0]
    write_run(tmp_path / "runs" / name, synthetic_run(n_rounds=3))
    monkeypatch.setenv("PASTIL_REPRODUCTION", str(tmp_path))
    (cell,) = _cells("dataset.md")
    exec(cell, {})
    assert capsys.readouterr().out.startswith("3 rounds of 520 samples; costs ")


def test_the_offline_tutorial_defaults_to_data_and_says_before_it_starts_a_sweep(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("PASTIL_REPRODUCTION", raising=False)
    monkeypatch.chdir(tmp_path)
    started = []
    monkeypatch.setattr(pastil.experiments.sweep, "run_sweep", lambda grid, out: started.append((grid, out)))
    exec(_cells("tutorials/offline_analysis.md")[0], {})
    assert started == [(pastil.experiments.sweep.PRESETS["quick"], Path("data"))]
    assert capsys.readouterr().out.splitlines() == [
        "no sweep in data: running the quick preset's 30 runs there first", "0 run files in data/runs"]


def _setup_cfg() -> configparser.ConfigParser:
    parser = configparser.ConfigParser()
    parser.read(ROOT / "setup.cfg")
    return parser


def test_the_licence_and_the_citation_match_the_package():
    assert _setup_cfg()["metadata"]["license"] == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License\n")
    yaml = pytest.importorskip("yaml")
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["version"] == _setup_cfg()["metadata"]["version"]
    assert {"message", "title", "authors"} <= set(cff) and cff["license"] == "MIT"
    thesis = cff["preferred-citation"]
    assert thesis["type"] == "thesis" and thesis["authors"][0]["family-names"] == "Lander" and thesis["year"] == 2021
    assert thesis["institution"]["name"] == "Delft University of Technology"
    assert "Niels Lander, *Interactive Imitation Learning for Force control*, thesis, Delft" in (
        ROOT / "README.md").read_text()


def test_make_installs_the_exact_versions_that_setup_cfg_allows():
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if line and not line.startswith("#"):
            name, _, version = line.partition("==")
            assert version, f"constraints.txt: {line!r} is not an exact version"
            pins[name.lower().replace("_", "-")] = version
    assert "pastil" not in pins
    options = _setup_cfg()["options"]
    required = options["install_requires"].split() + [
        r for extra in _setup_cfg()["options.extras_require"].values() for r in extra.splitlines()
        if r and not r.lstrip().startswith("#")]
    for requirement in required:
        name = re.match(r"[A-Za-z0-9_.-]+", requirement.strip()).group().lower()
        assert name in pins, f"{name} has no exact version in constraints.txt"
    makefile = (ROOT / "Makefile").read_text()
    assert makefile.count("pip install -q -c constraints.txt -e") == 2  # make reproduce and make test


def _section(markdown: str, title: str) -> str:
    return markdown.split(f"## {title}")[1].split("\n## ")[0]


def _table_rows(markdown: str, title: str) -> list[str]:
    lines = _section(markdown, title).splitlines()
    return [re.sub(r" {2,}", " ", line) for line in lines if line.startswith("| ")][2:]


def test_the_results_page_quotes_the_attribution_s_explanation_and_final_costs_as_written():
    # results.md pastes the tables that `pastil attribution` wrote into docs/attribution/attribution.md; a rerun of
    # the attribution that moved a verdict or a cost, without the page following, fails here
    written = (ROOT / "docs" / "attribution" / "attribution.md").read_text()
    explained = _section(written, "What explains each verdict")
    page = (ROOT / "docs" / "results.md").read_text()
    rows = _table_rows(written, "What explains each verdict")
    costs = _table_rows(written, "Final cost, mean over seeds")
    assert len(rows) == 24 and len(costs) == 16  # the run claims; the configurations
    missing = [row for row in rows + costs if row not in page]
    assert not missing, f"results.md does not quote {len(missing)} rows, e.g. {missing[0]}"
    counts = re.search(r"Of the 24 run claims, (\d+) hold under both profiles, (\d+) fail under both \((\d+) of them "
                       r"unexplained\), (\d+) hold only under the thesis profile and (\d+) only under ours", explained)
    held, failed, unexplained, thesis_only, ours_only = counts.groups()
    assert (f"**{held} hold under both profiles.**" in page and f"**{failed} fail under both.**" in page
            and f"{unexplained} of them no single factor makes hold under ours" in page
            and f"**{thesis_only} fail under ours and hold under the thesis profile.**" in page
            and f"**{ours_only} hold under ours and fail under the thesis profile:**" in page)
