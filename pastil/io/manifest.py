"""The manifest of a sweep directory (``DIR/manifest.json``) and its failures file (``DIR/failures.csv``).

The manifest holds the grid, one entry per resolved run (file, identity, config hash, status and what it cost),
the pastil version, and the creation and update times. It is rewritten atomically
(:func:`pastil._util.writing.write_file`) each time a run finishes, so it is always a whole JSON document; the run
files stay the truth about completeness (a rerun re-checks them), the manifest is their index.
"""

from __future__ import annotations

import collections
import csv
import datetime as _dt
import hashlib
import io
import json
import os
from pathlib import Path
from typing import Any, Iterable

from pastil import __version__
from pastil._util.writing import write_file
from pastil.errors import PastilError

__all__ = ["MANIFEST", "FAILURES", "KIND", "SCHEMA_VERSION", "grid_hash", "new", "load", "save",
           "write_failures", "summary", "summary_data"]

MANIFEST = "manifest.json"
FAILURES = "failures.csv"
KIND = "pastil-sweep"
SCHEMA_VERSION = 1
#: Statuses of a run in the manifest.
PENDING, DONE, FAILED = "pending", "done", "failed"


def now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def grid_hash(keys: Iterable[str]) -> str:
    """Identity of a sweep: the SHA-256 (16 hex digits) of its sorted run keys (config hashes included)."""
    return hashlib.sha256("\n".join(sorted(keys)).encode()).hexdigest()[:16]


def new(grid: dict[str, Any], runs: list[dict[str, Any]]) -> dict[str, Any]:
    """A fresh manifest for ``grid`` whose ``runs`` entries have at least ``key`` and ``file``."""
    stamp = now()
    return {"kind": KIND, "schema_version": SCHEMA_VERSION, "pastil_version": __version__,
            "created_utc": stamp, "updated_utc": stamp, "grid": grid,
            "grid_hash": grid_hash(r["key"] for r in runs), "runs": runs}


def load(folder: str | os.PathLike) -> dict[str, Any] | None:
    """The manifest of ``folder``, or None if it has none.

    Raises
    ------
    pastil.errors.PastilError
        The file is not a sweep manifest or is of a newer version.
    """
    path = Path(folder) / MANIFEST
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise PastilError(f"{path}: not a readable sweep manifest ({type(exc).__name__})") from None
    if not isinstance(data, dict) or data.get("kind") != KIND:
        raise PastilError(f"{path}: not a pastil sweep manifest (no kind={KIND!r})")
    if int(data.get("schema_version", 0)) > SCHEMA_VERSION:
        raise PastilError(f"{path}: manifest version {data['schema_version']}, this pastil reads 1..{SCHEMA_VERSION}")
    return data


def save(folder: str | os.PathLike, manifest: dict[str, Any]) -> Path:
    """Write the manifest atomically (:func:`pastil._util.writing.write_file`) with ``updated_utc`` set to now."""
    path = Path(folder) / MANIFEST
    manifest["updated_utc"] = now()
    return write_file(path, json.dumps(manifest, indent=1))


def write_failures(folder: str | os.PathLike, manifest: dict[str, Any]) -> Path | None:
    """``failures.csv`` (file, task, learner, variant, seed, reason) of the failed runs; removed when none."""
    path = Path(folder) / FAILURES
    failed = [r for r in manifest["runs"] if r["status"] == FAILED]
    if not failed:
        path.unlink(missing_ok=True)
        return None
    text = io.StringIO(newline="")
    writer = csv.writer(text)
    writer.writerow(["file", "task", "learner", "variant", "seed", "reason"])
    for r in failed:
        writer.writerow([r["file"], r["task"], r["learner"], r["variant"], r["seed"], r["reason"]])
    return write_file(path, text.getvalue())


def summary(folder: str | os.PathLike) -> str:
    """A few lines for ``pastil inspect DIR``: the sweep, counts by status, per task and learner, failures."""
    manifest = load(folder)
    if manifest is None:
        raise PastilError(f"{folder}: no {MANIFEST}; not a sweep directory (pass run files to inspect them)")
    runs = manifest["runs"]
    counts = collections.Counter(r["status"] for r in runs)
    lines = [
        str(folder),
        f"  sweep        {len(runs)} runs in {len(manifest['grid']['block'])} block(s), grid {manifest['grid_hash']}, "
        f"pastil {manifest['pastil_version']}",
        f"  written      created {manifest['created_utc']}, updated {manifest['updated_utc']}",
        "  status       " + ", ".join(f"{counts.get(s, 0)} {s}" for s in (DONE, FAILED, PENDING)),
    ]
    table = collections.defaultdict(collections.Counter)
    for r in runs:
        variant = "" if r["variant"] == "default" else f" [{r['variant']}]"
        table[(r["task"], r["learner"] + variant)][r["status"]] += 1
    width = max(len(f"{t} / {lr}") for t, lr in table)
    lines.append("  per task / learner [variant] (done/failed/pending):")
    lines += [f"    {f'{t} / {lr}':<{width}}  {c[DONE]}/{c[FAILED]}/{c[PENDING]}" for (t, lr), c in table.items()]
    done = [r for r in runs if r["status"] == DONE and r.get("size_bytes")]
    if done:
        lines.append(f"  data         {sum(r['size_bytes'] for r in done) / 1e6:.1f} MB in {len(done)} files under "
                     f"{Path(folder) / 'runs'}")
    failed = [r for r in runs if r["status"] == FAILED]
    if failed:
        lines.append(f"  failures     (also in {Path(folder) / FAILURES})")
        lines += [f"    {r['file']}: {r['reason']}" for r in failed]
    return "\n".join(lines)


def summary_data(folder: str | os.PathLike) -> dict[str, Any]:
    """The facts of :func:`summary` as a JSON-able dict (``pastil inspect DIR --json``): counts by status, and
    each run's file, identity, status and failure reason."""
    manifest = load(folder)
    if manifest is None:
        raise PastilError(f"{folder}: no {MANIFEST}; not a sweep directory (pass run files to inspect them)")
    runs = manifest["runs"]
    counts = collections.Counter(r["status"] for r in runs)
    return {"path": str(folder), "kind": "sweep", "grid_hash": manifest["grid_hash"],
            "pastil_version": manifest["pastil_version"], "created_utc": manifest["created_utc"],
            "updated_utc": manifest["updated_utc"], "status": {s: counts.get(s, 0) for s in (DONE, FAILED, PENDING)},
            "runs": [{k: r.get(k) for k in ("file", "task", "learner", "variant", "seed", "status", "reason")}
                     for r in runs]}
