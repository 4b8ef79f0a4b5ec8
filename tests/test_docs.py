"""The documentation builds with warnings as errors, and its tutorials execute and show their results."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("myst_nb")

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.fixture(scope="module")
def html(tmp_path_factory):
    out = tmp_path_factory.mktemp("docs") / "html"
    sphinx = Path(sys.executable).with_name("sphinx-build")
    proc = subprocess.run([str(sphinx), "-W", "--keep-going", "-q", "-b", "html", str(DOCS), str(out)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return out


def test_tutorials_plot_their_executed_results(html):
    for page in ("push_rounds", "offline_analysis", "custom_learner"):
        text = (html / "tutorials" / f"{page}.html").read_text()
        assert re.search(r'<img[^>]+src="[^"]+\.png"', text), f"{page}: no figure in the executed output"


def test_printed_costs_are_numbers(html):
    text = (html / "tutorials" / "push_rounds.html").read_text()
    costs = re.findall(r"round (\d): cost (\d+\.\d{4})", text)
    assert [r for r, _ in costs] == ["0", "1"], costs
    assert all(0.0 <= float(c) <= 2.0 for _, c in costs)  # PushTask.cost_ranges["total"]


def test_rule_tables_are_printed_from_the_code(html):
    from pastil.learning.rules import HA_PASTIL_TABLE, PASTIL_TABLE

    text = (html / "concepts.html").read_text()
    assert text.count("<tr") == 2 + len(PASTIL_TABLE) + len(HA_PASTIL_TABLE)  # one header row per table


def test_api_reference_documents_the_modules(html):
    text = (html / "api.html").read_text()
    for name in ("pastil.run.run_experiment", "pastil.dataset.costs_table", "pastil.learning.Update",
                 "pastil.sim.impedance", "pastil.sweep"):
        assert f'id="{name}' in text, name
