"""Figures and tables regenerated from pastil's HDF5 files alone; nothing here runs a simulation.

A top-level package installed beside ``pastil`` (docs/reproduction-notes.md, "Package layout: analysis"); importing
it selects no matplotlib backend.
"""

from pastil._util.moved import install as _install_old_paths

_install_old_paths()  # analysis.attribution and analysis.tuning, renamed, import until pastil 0.2
