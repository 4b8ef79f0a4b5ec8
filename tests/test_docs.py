"""The documentation builds with warnings as errors, and its tutorials execute and show their results."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

#: Builds the docs from a whole reproduction: the full tier only (`make test`), not `make test-fast`.
pytestmark = pytest.mark.docs


pytest.importorskip("myst_nb")

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.fixture(scope="module")
def html(tmp_path_factory, reproduction):
    out = tmp_path_factory.mktemp("docs") / "html"
    sphinx = Path(sys.executable).with_name("sphinx-build")
    env = dict(os.environ, PASTIL_REPRODUCTION=str(reproduction[0]))  # the gallery and offline analysis show it
    # the build is a user's program: its notebook kernels plot inline, whatever backend the test process chose
    env.pop("MPLBACKEND", None)
    # -j auto: the tutorials' notebooks execute in parallel, one per core (measured 138 s -> 77 s on 2 cores)
    proc = subprocess.run([str(sphinx), "-j", "auto", "-W", "--keep-going", "-q", "-b", "html", str(DOCS), str(out)],
                          capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return out


def test_tutorials_plot_their_executed_results(html):
    for page in ("push_rounds", "offline_analysis", "custom_learner"):
        text = (html / "tutorials" / f"{page}.html").read_text()
        assert re.search(r'<img[^>]+src="[^"]+\.png"', text), f"{page}: no figure in the executed output"


def test_printed_costs_are_numbers(html):
    text = (html / "tutorials" / "push_rounds.html").read_text()
    costs = re.findall(r"round (\d+): cost (\d+\.\d{4})", text)
    assert [int(r) for r, _ in costs] == list(range(10)), costs  # the Push task's default rounds
    assert all(0.0 <= float(c) <= 2.0 for _, c in costs)  # PushTask.cost_ranges["total"]


def test_rule_tables_are_printed_from_the_code(html):
    from pastil.learning.rules import HA_PASTIL_TABLE, PASTIL_TABLE

    text = (html / "concepts.html").read_text()
    assert text.count("<tr") == 2 + len(PASTIL_TABLE) + len(HA_PASTIL_TABLE)  # one header row per table


def test_api_reference_documents_the_modules(html):
    text = (html / "api.html").read_text()
    for name in ("pastil.run.run_experiment", "pastil.dataset.costs_table", "pastil.learning.Update",
                 "pastil.sim.impedance", "pastil.experiments.sweep", "pastil.experiments.reproduce.reproduce",
                 "analysis.catalog.expected_files", "analysis.figures.study_figures", "analysis.tables.write_tables"):
        assert f'id="{name}' in text, name


def test_gallery_shows_every_promised_figure_of_the_reproduction(html):
    from analysis.catalog import FIGURES, GALLERY, REPLAYS

    text = (html / "gallery.html").read_text()
    assert text.count("<table") == 1 and text.count("<tr") == 1 + len(GALLERY)  # the catalog, as a table
    assert len(re.findall(r'<img[^>]+src="[^"]+\.png"', text)) == len(FIGURES)
    assert [n for n in re.findall(r"<strong>Fig\. ([0-9A-Z]+\.\d+)</strong>", text)] == list(FIGURES)
    assert "Not found under" not in text
    assert len(re.findall(r'<img[^>]+src="[^"]+\.gif"', text)) == len(REPLAYS) and "No replay under" not in text


def test_offline_analysis_reads_the_whole_reproduction_sweep(html, reproduction):
    text = (html / "tutorials" / "offline_analysis.html").read_text()
    n_runs = len(list((reproduction[0] / "runs").glob("*.h5")))
    assert f"{n_runs} run files in" in text and n_runs == 30  # the quick preset's grid


def test_the_dask_tutorial_finds_its_runs_identical_to_the_pool_s(html):
    text = (html / "tutorials" / "dask_cluster.html").read_text()
    assert "a Dask LocalCluster of 2 worker processes: 2 done" in text
    found = re.findall(r"_seed000\.h5: (\d+) datasets, identical: (\w+)", text)
    assert len(found) == 2 and all(int(n) > 20 and same == "True" for n, same in found), found


def _scrolls_sideways(css, selector):
    """Whether a rule for `selector` (one of a rule's comma-separated selectors) lets it scroll horizontally."""
    for selectors, body in re.findall(r"([^{}]+)\{([^{}]*)\}", css):
        if selector in (s.strip() for s in selectors.split(",")) and re.search(r"overflow(-x)?:\s*(auto|scroll)", body):
            return True
    return False


def test_code_outputs_and_wide_tables_scroll_instead_of_being_cut(html):
    # issue 24: at 1280 px the Push tutorial's first cell was cut at about 80 characters, with no scrollbar
    page = html / "tutorials" / "push_rounds.html"
    text = page.read_text()
    links = [tag for tag in re.findall(r"<link[^>]*>", text) if 'rel="stylesheet"' in tag]
    css = "".join((page.parent / re.search(r'href="([^"?]+)', tag)[1]).read_text() for tag in links)
    assert _scrolls_sideways(css, "pre") and _scrolls_sideways(css, "div.cell_output .output")
    assert 'class="cell_output' in text
    results = (html / "results.html").read_text()  # its tables have up to ten columns
    assert results.count("<table") == results.count('<div class="pst-scrollable-table-container">') > 10
    assert _scrolls_sideways(css, ".pst-scrollable-table-container")


def test_pages_load_nothing_from_the_network(html):
    # MathJax came from a CDN: offline, the API page showed raw TeX
    for page in html.rglob("*.html"):
        tags = re.findall(r"<(?:script|link|img)[^>]*>", page.read_text())
        assert not [t for t in tags if re.search(r'(?:src|href)="(?:https?:)?//', t)], page
    for css in (html / "_static").rglob("*.css"):  # fonts and imports
        assert not re.search(r"(?:url\(|@import)\s*['\"]?(?:https?:)?//", css.read_text()), css
    assert '<script defer="defer" src="_static/mathjax/tex-mml-chtml.js">' in (html / "api.html").read_text()
    assert (html / "_static" / "mathjax" / "output" / "chtml" / "fonts" / "woff-v2").is_dir()
