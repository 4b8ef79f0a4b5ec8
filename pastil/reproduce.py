"""``pastil reproduce``: the README's main job.

Until the learning experiments land, the quick reproduction runs every appendix study, which writes its HDF5
file and regenerates its figures from that file.
"""

from __future__ import annotations

from pathlib import Path

from pastil.studies import STUDIES, run_study


def reproduce(out: Path, *, force: bool = False, full: bool = False) -> list[Path]:
    """Run the reproduction into ``out``; print and return the files written."""
    written: list[Path] = []
    for name in STUDIES:
        print(f"study {name}: {STUDIES[name][1]}", flush=True)
        paths = run_study(name, Path(out) / "studies", force=force)
        for path in paths:
            print(f"  {path}")
        written += paths
    return written
