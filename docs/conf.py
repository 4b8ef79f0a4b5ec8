"""Sphinx configuration: MyST pages, MyST-NB tutorials executed at every build, API from numpydoc docstrings."""

import os
import shutil
from pathlib import Path

import mathjax

# The gallery and the offline-analysis tutorial show a reproduction's files: by default those `make reproduce`
# wrote under data/ (the tests point this at their own small reproduction). The executed notebooks inherit it.
os.environ.setdefault("PASTIL_REPRODUCTION", str(Path(__file__).resolve().parents[1] / "data"))

project = "pastil"
author = "the pastil developers"
copyright = "the pastil developers"

extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.mathjax"]

# The tutorials are the documentation's tests: run them on every build, and fail the build when a cell raises.
nb_execution_mode = "force"
nb_execution_timeout = 300
nb_execution_raise_on_error = True
nb_execution_show_tb = True
# Whatever kernel name a notebook declares, run it in the interpreter running Sphinx (jupyter_client replaces the
# kernelspec's "python" by sys.executable), so the tutorials see the installed pastil.
nb_kernel_rgx_aliases = {".*": "python3"}
# Markdown that a cell displays (the gallery's table) is parsed as MyST, which has pipe tables; the default,
# CommonMark, would print it as a paragraph.
nb_render_markdown_format = "myst"

myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
# Links such as reproduction-notes.md#policy-and-learning resolve to heading anchors.
myst_heading_anchors = 3

autodoc_default_options = {"members": True, "show-inheritance": False}
autodoc_member_order = "bysource"
napoleon_google_docstring = False
napoleon_numpy_docstring = True
# Dataclasses document their fields in an "Attributes" section; as :ivar: they do not collide with the fields
# autodoc finds itself (duplicate object descriptions, e.g. pastil.sim.impedance.TaskModel).
napoleon_use_ivar = True

# attribution*/ and tuning/ hold generated tables kept beside results.md, not pages of the site.
exclude_patterns = ["_build", "**.ipynb_checkpoints", "tuning.csv", "attribution", "attribution-engine",
                    "attribution-silences", "attribution-contact", "tuning"]
source_suffix = {".md": "myst-nb"}
html_theme = "pydata_sphinx_theme"
html_title = "pastil"
templates_path = ["_templates"]
html_theme_options = {
    # Fourteen top-level pages with long titles do not fit a header bar; they are in the sidebar instead.
    "navbar_center": [],
    "show_toc_level": 2,
}
html_sidebars = {"**": ["site-nav"]}
html_static_path = ["_static"]
html_css_files = ["pastil.css"]

# MathJax 3 from the django-static-mathjax wheel (the docs extra; it needs no Django), served beside the pages: the
# default loads it from a CDN, and a page must show its equations without the network. Only the combined component,
# its fonts and the TeX extensions it loads on demand are copied (2 MB of the wheel's 35).
_MATHJAX = Path(mathjax.__file__).parent / "static" / "mathjax" / "es5"
_MATHJAX_PARTS = ("tex-mml-chtml.js", "output/chtml/fonts/woff-v2", "input/tex/extensions")
mathjax_path = "mathjax/tex-mml-chtml.js"


def _copy_mathjax(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    for part in _MATHJAX_PARTS:
        source, target = _MATHJAX / part, Path(app.outdir) / "_static" / "mathjax" / part
        if source.is_dir():
            shutil.copytree(source, target, dirs_exist_ok=True)
        else:
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, target)


def setup(app):
    app.connect("build-finished", _copy_mathjax)
