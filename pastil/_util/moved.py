"""The old import paths of the modules that moved into packages by layer (issue 24): each still imports, for one
release, as the very module at its new path, with a DeprecationWarning that names the new path.

One mechanism for every old path, and no shim file left in the tree: a finder at the front of ``sys.meta_path``
answers an old name (and, for an old package, the names below it) with the module at the new name, so that
``pastil.render is pastil.gui.replay`` and ``from pastil.sweep import run_sweep`` gives the one ``run_sweep``.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

#: The release in which the old paths stop working.
UNTIL = "0.2.0"
#: Old module path -> its new one: every path the README, the docs and the API page ever showed.
MOVED = {
    "pastil.sweep": "pastil.experiments.sweep",
    "pastil.tuning": "pastil.experiments.tuning",
    "pastil.attribution": "pastil.experiments.attribution",
    "pastil.reproduce": "pastil.experiments.reproduce",
    "pastil.run_config": "pastil.config.run_config",
    "pastil.profiles": "pastil.config.profiles",
    "pastil.variants": "pastil.config.variants",
    "pastil.datafolder": "pastil.io.datafolder",
    "pastil.provenance": "pastil.io.provenance",
    "pastil.writing": "pastil._util.writing",
    "pastil.render": "pastil.gui.replay",
    "pastil.teach": "pastil.gui.teach",
    "pastil.viewer": "pastil.gui.viewer",
    "analysis.attribution": "analysis.attribution_table",
    "analysis.tuning": "analysis.sensitivity",
}


def new_name(name: str) -> str | None:
    """The new path of module ``name``, or None when it did not move."""
    for old, new in MOVED.items():
        if name == old or name.startswith(old + "."):
            return new + name[len(old):]
    return None


def _callers_level() -> int:
    """The ``stacklevel`` of the frame whose import reached here: the first outside the import machinery."""
    frame, level = sys._getframe(1), 1
    while frame is not None and (frame.f_code.co_filename.startswith("<frozen importlib")
                                 or frame.f_code.co_filename == __file__ or "importlib" in frame.f_code.co_filename):
        frame, level = frame.f_back, level + 1
    return level


class _OldPaths(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, name, path=None, target=None):
        new = new_name(name)
        if new is None:
            return None
        return importlib.util.spec_from_loader(name, self)

    def create_module(self, spec):
        new = new_name(spec.name)
        warnings.warn(f"{spec.name} moved to {new}; the old path goes in pastil {UNTIL}", DeprecationWarning,
                      stacklevel=_callers_level())
        return importlib.import_module(new)  # the module itself: the import system leaves its attributes alone

    def exec_module(self, module):
        pass  # it ran at its new path


def install() -> None:
    """Answer the old paths (once per interpreter, first among the finders, so that an old package's submodule
    is never loaded a second time under its old name)."""
    if not any(isinstance(f, _OldPaths) for f in sys.meta_path):
        sys.meta_path.insert(0, _OldPaths())
