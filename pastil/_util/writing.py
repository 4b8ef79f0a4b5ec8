"""The one way pastil writes a file, and what a failing write means to its user.

Every file (run and study files, manifests, figures, tables, the teaching session's checkpoints, animations) is
made in memory first and handed here as bytes: they are written under a temporary name beside the target
(``.<name>.partial-<pid>``), fsynced and renamed over it. So a reader never sees a partial file under the target's
name, and a failing write (a full disk, a read-only folder, a quota, an I/O error) is one ordinary ``OSError`` at
one place, which becomes a :class:`pastil.errors.WriteError`: one line naming the file, the cause and what is
kept. A result (a run, a study) that cannot be written is written instead to a new ``pastil-rescued-*`` folder of
the first rescue folder with room (:func:`rescue_folders`), from the bytes still in memory.

This module imports nothing of pastil but its errors: every layer writes through it. ``WriteError`` is defined in
:mod:`pastil.errors` with pastil's other public errors, and still importable from here.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from pastil.errors import OutputExistsError, WriteError

__all__ = ["RESCUE_DIR_VARIABLE", "RESCUE_PREFIX", "WriteError", "write_file", "rescue_folders",
           "remove_stale_partials"]

#: The environment variable naming the first folder to rescue a result into.
RESCUE_DIR_VARIABLE = "PASTIL_RESCUE_DIR"
#: The name prefix of the folders a rescued result is written into.
RESCUE_PREFIX = "pastil-rescued-"


def write_file(path: str | os.PathLike, data: bytes | str, *, force: bool = True, result: str | None = None) -> Path:
    """Write ``data`` (a ``str`` as UTF-8) to ``path`` atomically: temporary name, fsync, rename; its folder is
    created.

    Parameters
    ----------
    force : bool
        Replace a file at ``path``. Without it a file there (maybe one another process wrote meanwhile) is
        refused and left untouched, and a ``result`` rescued.
    result : str, optional
        What the bytes are, if they are a result that must not be lost (``"the run"``): a failed write then
        writes them to a rescue folder, and the error says where, or that nowhere had room.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    pastil.errors.OutputExistsError
        ``path`` exists and ``force`` is False.
    pastil.errors.WriteError
        Any ``OSError`` of the write; ``path`` holds what it held before, and no temporary file is left unless the
        file system refuses even its removal (:func:`remove_stale_partials` removes it later).
    """
    path = Path(path)
    data = data.encode() if isinstance(data, str) else data
    if not force and path.exists():
        raise OutputExistsError(f"{path} exists; pass --force to overwrite it; {_kept(path.name, data, result)}")
    try:
        _replace(path, data)
    except OSError as exc:
        raise WriteError(path, _cause(exc), _kept(path.name, data, result)) from None
    return path


def _replace(path: Path, data: bytes) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _partial_name(path, os.getpid())
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())  # the bytes on the disk before the name: a crash leaves no empty complete file
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(OSError):  # a read-only or failing file system may refuse this too
            tmp.unlink(missing_ok=True)
    return path


def _cause(exc: OSError) -> str:
    text = os.strerror(exc.errno) if exc.errno else str(exc)
    return text[:1].lower() + text[1:]


def _kept(name: str, data: bytes, result: str | None) -> str:
    if result is None:
        return "the file there is unchanged"
    for parent in rescue_folders():
        try:
            parent.mkdir(parents=True, exist_ok=True)
            folder = Path(tempfile.mkdtemp(prefix=RESCUE_PREFIX, dir=parent))
        except OSError:
            continue
        try:
            return f"{result} is kept in {_replace(folder / name, data)}"
        except OSError:
            with contextlib.suppress(OSError):
                folder.rmdir()  # no empty rescue folder left behind
    return f"nothing could be written anywhere: {result} is lost"


def rescue_folders() -> list[Path]:
    """Where a result that cannot be written is tried next, in order: ``$PASTIL_RESCUE_DIR`` if set, then the
    system's temporary folder (usually another file system than the data's)."""
    named = os.environ.get(RESCUE_DIR_VARIABLE)
    return ([Path(named)] if named else []) + [Path(tempfile.gettempdir())]


def _partial_name(path: Path, pid: int) -> Path:
    return path.with_name(f".{path.name}.partial-{pid}")


def remove_stale_partials(folder: str | os.PathLike) -> None:
    """Remove the temporary files in ``folder`` of writers that no longer run (a process stopped by Ctrl-C,
    SIGTERM or kill leaves its ``.<name>.partial-<pid>``); files of running writers are kept."""
    for tmp in Path(folder).glob(".*.partial-*"):  # the names _partial_name makes
        pid = tmp.name.rpartition("-")[2]
        if pid.isdigit() and not _alive(int(pid)):
            tmp.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True
