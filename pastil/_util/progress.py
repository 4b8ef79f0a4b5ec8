"""Progress bars of the long commands (a run's rounds, a sweep's runs, the tuning's runs), through tqdm.

One library draws them all, with elapsed time and the time left, on stderr. They are quiet when stderr is not a
terminal (logs, CI, pipes), as tqdm's ``disable=None`` decides, and drawn in a Jupyter kernel, which has no terminal:
as tqdm.auto's widget where ipywidgets is installed, as text in the cell's output otherwise.
"""

from __future__ import annotations

import sys
import warnings


def bar(total: int, description: str, unit: str):
    """A tqdm bar over ``total`` steps of ``unit``; call ``.update(n)``, ``.set_postfix_str(text)``, ``.close()``."""
    with warnings.catch_warnings():
        # tqdm.auto falls back to the text bar (with a warning) in a notebook without ipywidgets
        warnings.simplefilter("ignore")
        from tqdm.auto import tqdm

        notebook = "ipykernel" in sys.modules
        return tqdm(total=total, desc=description, unit=unit, file=sys.stderr, dynamic_ncols=True, leave=True,
                    disable=False if notebook else None)
