"""What a folder of pastil data holds: its complete run files, its study files, and what was left out and why.

``pastil figures DIR`` draws every figure and table from a folder found here, and a notebook can do the same. The
folder is searched recursively, so a reproduction (runs in ``runs/``, studies in ``studies/``) and a sweep read
alike, with two exceptions that keep one configuration per drawing (:func:`pastil.dataset.check_one_configuration`
refuses the rest): a sweep nested below the folder (a reproduction's other profile, ``profile-thesis/``) is another
configuration and is left out whole; and the runs a sweep's manifest asks for but that have no complete file are
named, so that a table over fewer seeds is never mistaken for the whole grid.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from pastil.errors import PastilError
from pastil.io import manifest as sweep_manifest
from pastil.io.readers import open_run
from pastil.io.studies import study_name

__all__ = ["DataFolder", "find_data"]


@dataclass(frozen=True)
class DataFolder:
    """The files of a data folder, sorted (:func:`find_data`).

    Attributes
    ----------
    runs : tuple of Path
        Complete run files, in path order.
    studies : tuple of Path
        Complete study files, in path order.
    skipped : tuple of str
        Why each other ``.h5`` file was skipped (partial, corrupt, foreign), one line each.
    nested_sweeps : tuple of Path
        Sweep folders below the folder, left out whole.
    missing : tuple of str
        Run files the folder's own sweep manifest lists without a complete file (failed, not run, deleted).
    sweep_runs : int
        How many runs the folder's manifest lists (0 outside a sweep folder).
    """

    runs: tuple[Path, ...]
    studies: tuple[Path, ...]
    skipped: tuple[str, ...] = ()
    nested_sweeps: tuple[Path, ...] = ()
    missing: tuple[str, ...] = ()
    sweep_runs: int = 0


def find_data(folder: str | os.PathLike) -> DataFolder:
    """Sort the ``.h5`` files under ``folder`` into complete runs and studies (each file is opened and checked, no
    array is read), leaving out nested sweeps; compare with the folder's manifest, if it is a sweep's."""
    folder = Path(folder)
    nested = tuple(sorted(m.parent for m in folder.rglob(sweep_manifest.MANIFEST) if m.parent != folder))
    runs, studies, skipped = [], [], []
    for path in sorted(folder.rglob("*.h5")):
        if any(sweep in path.parents for sweep in nested):
            continue
        try:
            open_run(path).close()
            runs.append(path)
        except PastilError as not_a_run:
            try:
                study_name(path)
                studies.append(path)
            except PastilError:
                skipped.append(str(not_a_run))
    manifest = sweep_manifest.load(folder)  # None outside a sweep folder
    listed = manifest["runs"] if manifest else []
    found = {p.resolve() for p in runs}
    missing = tuple(r["file"] for r in listed if (folder / r["file"]).resolve() not in found)
    return DataFolder(tuple(runs), tuple(studies), tuple(skipped), nested, missing, len(listed))
