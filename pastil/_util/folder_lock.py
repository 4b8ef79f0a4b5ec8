"""One command per output folder: two sweeps (or two tunings) writing one folder would overwrite each other's
results, so each holds an advisory lock on a file of the folder for as long as it runs."""

from __future__ import annotations

import contextlib
import fcntl
from pathlib import Path
from typing import Iterator

from pastil.errors import PastilError

__all__ = ["folder_lock"]


@contextlib.contextmanager
def folder_lock(out: Path, what: str) -> Iterator[None]:
    """Hold ``out/.<what>.lock`` while the block runs (released by the kernel even after kill -9).

    Raises
    ------
    pastil.errors.PastilError
        Another process holds it: one line naming the folder.
    """
    out.mkdir(parents=True, exist_ok=True)
    with open(out / f".{what}.lock", "w") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise PastilError(f"another {what} is running in {out}; wait for it or use another --out") from None
        yield
