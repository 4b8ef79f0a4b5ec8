"""Provenance stamped on every HDF5 file pastil writes, and the atomic write that guarantees ``complete``."""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import os
import subprocess
import tempfile
from pathlib import Path
from typing import Any, Iterator

import h5py
import numpy as np

from pastil import __version__
from pastil._util.writing import write_file
from pastil.errors import DataFileError, PastilError
from pastil.sim.engines import DEFAULT_ENGINE, engine_version

#: Identifies a file as written by pastil; readers refuse files without it.
FORMAT_NAME = "pastil"


def git_commit() -> str:
    """The commit of the source tree pastil runs from, or ``"unknown"`` outside a git checkout."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5, check=True
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() or "unknown"


def versions(engine: str = DEFAULT_ENGINE) -> dict[str, str]:
    """Versions of pastil and the libraries whose behaviour the data depends on: PyBullet's always (the reference
    engine, which also solves every engine's inverse kinematics), and ``engine``'s when it is another."""
    from importlib.metadata import version

    return {
        "pastil_version": __version__,
        "pybullet_version": version("pybullet"),
        "numpy_version": np.__version__,
        "h5py_version": h5py.__version__,
    } | {f"{engine}_version": engine_version(engine)}


def stamp(f: h5py.File, *, kind: str, schema_version: int, config: dict[str, Any]) -> None:
    """Write the provenance attributes of a pastil file (``complete`` is written by :func:`atomic_h5`), the versions
    those of the ``engine`` its configuration names (the default engine's when it names none)."""
    f.attrs["format"] = FORMAT_NAME
    f.attrs["kind"] = kind
    f.attrs["schema_version"] = int(schema_version)
    f.attrs["config"] = json.dumps(config, sort_keys=True)
    for key, value in versions(config.get("engine", DEFAULT_ENGINE)).items():
        f.attrs[key] = value
    f.attrs["git_commit"] = git_commit()
    f.attrs["created_utc"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def ensure_writable(folder: str | os.PathLike) -> Path:
    """Prove ``folder`` writable by creating it and a file in it, then removing both: called before any work whose
    result would be written there, so that no simulation is lost to an output that cannot be written. The file
    system is left as it was (a command refused later for another reason leaves no empty folder); the writers
    create the folder when they write.

    Raises
    ------
    pastil.errors.PastilError
        The folder cannot be created or written (the message names it and says why).
    """
    folder = Path(folder)
    missing = [d for d in (folder, *folder.parents) if not d.exists()]  # deepest first
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".pastil-probe-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise PastilError(f"cannot write to {folder}: {exc.strerror or exc}") from None
    finally:
        for d in missing:
            with contextlib.suppress(OSError):
                d.rmdir()
    return folder


@contextlib.contextmanager
def atomic_h5(path: str | os.PathLike, *, force: bool = False, result: str | None = None) -> Iterator[h5py.File]:
    """Build an HDF5 file in memory; mark it complete and write it to ``path`` on success
    (:func:`pastil._util.writing.write_file`).

    HDF5 never writes to a disk: the file is made by its in-memory ("core") driver and its bytes are written by
    plain Python I/O, so a failing write is one :class:`pastil.errors.WriteError` and never leaves the HDF5
    library half-way through a write (it crashed the process on a full disk). An exception inside the block writes
    nothing, so no file at ``path`` ever looks complete without being so. An existing ``path`` is refused unless
    ``force``. ``result`` is what the file holds (``"the run"``), rescued elsewhere if it cannot be written (or
    is refused).
    """
    path = Path(path)
    # HDF5 >= 1.10 file-format bounds: smaller chunk indices (a 15-round run file 2.55 -> 1.90 MB).
    with h5py.File(path, "w", libver=("v110", "latest"), driver="core", backing_store=False) as f:
        f.attrs["complete"] = False  # first, where it always was: the same bytes as files whose writer stopped
        yield f
        f.attrs["complete"] = True
        image = _closed_image(f)
    write_file(path, image, force=force, result=result)


def _closed_image(f: h5py.File) -> bytes:
    """The bytes of the in-memory file ``f``, byte for byte what HDF5 would leave on a disk at its close.

    A flush releases the space aggregators' unused blocks, then flushes the metadata cache, which may place entries
    from a fresh block and so leave up to a few kB unused at the end of the file (with the end-of-file address in
    the superblock after them); a close releases those too. So flush until a flush changes nothing: then no
    reserved space is left, and the image is the closed file's (measured: docs/reproduction-notes.md).
    """
    image = b""
    while True:
        f.flush()
        flushed = f.id.get_file_image()
        if flushed == image:
            return image
        image = flushed


def open_checked(path: str | os.PathLike, *, kind: str, max_schema_version: int) -> h5py.File:
    """Open a pastil file for reading, refusing foreign, partial, corrupt or too-new files with one message."""
    path = Path(path)
    if not path.is_file():
        raise DataFileError(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        if "already open for write" in str(exc):
            # HDF5 >= 1.10 files keep a consistency flag set until their writer closes them
            raise DataFileError(f"{path}: partial file (its writer was interrupted before closing it)") from None
        raise DataFileError(f"{path}: not a readable HDF5 file ({exc.__class__.__name__})") from None
    try:
        if f.attrs.get("format") != FORMAT_NAME:
            raise DataFileError(f"{path}: not a pastil file (no format='{FORMAT_NAME}' attribute)")
        if f.attrs.get("kind") != kind:
            raise DataFileError(f"{path}: a pastil '{f.attrs.get('kind')}' file, expected a '{kind}' file")
        version = int(f.attrs.get("schema_version", -1))
        if version > max_schema_version or version < 1:
            raise DataFileError(
                f"{path}: schema version {version}, this pastil reads versions 1..{max_schema_version}"
            )
        if not bool(f.attrs.get("complete", False)):
            raise DataFileError(f"{path}: partial file (the run that wrote it did not finish)")
    except BaseException:
        f.close()
        raise
    return f
