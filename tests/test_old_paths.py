"""The module paths of before the packages by layer still import, for one release: each warns and gives the very
module (and so the very objects) of its new path."""

from __future__ import annotations

import importlib
import sys

import pytest

from pastil._util.moved import MOVED, new_name


def _forget(name: str) -> None:
    """Unimport ``name`` (and what lies below it), so that the next import finds it afresh."""
    for loaded in [m for m in sys.modules if m == name or m.startswith(name + ".")]:
        del sys.modules[loaded]
    parent, _, child = name.rpartition(".")
    if parent in sys.modules:
        vars(sys.modules[parent]).pop(child, None)


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_path_imports_warns_and_is_the_module_at_its_new_path(old):
    _forget(old)
    with pytest.warns(DeprecationWarning, match=rf"{old} moved to {MOVED[old]}; the old path goes in pastil 0\.2"):
        module = importlib.import_module(old)
    assert module is importlib.import_module(MOVED[old])


def test_an_old_package_s_modules_follow_it_and_are_not_loaded_twice():
    _forget("pastil.sweep")
    with pytest.warns(DeprecationWarning) as caught:
        from pastil.sweep.grid import Grid
    assert [str(w.message).split(";")[0] for w in caught] == [
        "pastil.sweep moved to pastil.experiments.sweep", "pastil.sweep.grid moved to pastil.experiments.sweep.grid"]
    from pastil.experiments.sweep.grid import Grid as new_grid
    assert Grid is new_grid


def test_the_imports_the_docs_showed_give_the_same_objects():
    import pastil.experiments.sweep as sweep
    from pastil.config.run_config import check_log_rate as new_check
    from pastil.sim.impedance import ControllerConfig as new_controller

    _forget("pastil.sweep")
    _forget("pastil.run_config")
    with pytest.warns(DeprecationWarning):
        from pastil.run_config import ControllerConfig, check_log_rate
        from pastil.sweep import PRESETS, Block, Grid, resolve_runs, run_sweep
    assert (PRESETS, Block, Grid, resolve_runs, run_sweep) == (sweep.PRESETS, sweep.Block, sweep.Grid,
                                                              sweep.resolve_runs, sweep.run_sweep)
    assert (ControllerConfig, check_log_rate) == (new_controller, new_check)


def test_a_module_that_did_not_move_is_left_to_the_ordinary_import():
    assert new_name("pastil.run") is None and new_name("pastil.sweeps") is None and new_name("analysis.tables") is None
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("pastil.no_such_module")
