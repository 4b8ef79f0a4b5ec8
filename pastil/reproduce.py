"""``pastil reproduce``: the README's main job.

The reproduction runs every appendix study (each writes its HDF5 file and regenerates its figures from it), then a
sweep preset (:data:`pastil.sweep.PRESETS`: ``quick`` by default, a few minutes on 2 cores; ``thesis`` with
``full``, the whole grid of chapter 5 with the 5.3.3 ablations) into ``out`` (run files under ``out/runs``, the
sweep's manifest at ``out/manifest.json``; a rerun resumes it), and draws the chapter-5 and Appendix-H figures and
the tables those runs support, from the run files alone.
"""

from __future__ import annotations

import os
from pathlib import Path

from pastil.errors import PastilError
from pastil.studies import STUDIES, run_study, study_name


def _complete_study(path: Path) -> bool:
    """Whether ``path`` is a complete file of the study it is named after (a partial or foreign one is redone)."""
    try:
        return study_name(path) == path.stem
    except PastilError:
        return False


def _run_studies(folder: Path, *, force: bool, workers: int | None, written: list[Path]) -> None:
    """Run the studies not yet complete in ``folder`` on the sweep's kind of process pool, reporting in order."""
    from pastil.provenance import remove_stale_partials
    from pastil.sweep.executor import open_backend, sigterm_as_interrupt

    remove_stale_partials(folder)
    todo = [name for name in STUDIES if force or not _complete_study(folder / f"{name}.h5")]
    with sigterm_as_interrupt(), open_backend(min(workers or os.cpu_count() or 1, max(len(todo), 1))) as backend:
        futures = {name: backend.executor.submit(run_study, name, folder, force=True) for name in todo}
        try:
            for name in STUDIES:
                print(f"study {name}: {STUDIES[name][1]}", flush=True)
                if name not in futures:
                    # like the sweep, a rerun keeps what is complete and does the rest
                    print(f"  kept {folder / f'{name}.h5'}", flush=True)
                    continue
                paths = futures[name].result()
                written += paths
                print(f"  {paths[0]} and {len(paths) - 1} figure files", flush=True)
        except BaseException:
            backend.stop_now()
            raise


def reproduce(out: Path, *, force: bool = False, full: bool = False, workers: int | None = None,
              rounds: int | None = None) -> list[Path]:
    """Run the reproduction into ``out``; print and return the files written.

    A rerun keeps complete study and run files and does the rest. ``force`` redoes the studies and lets the sweep
    replace another sweep's manifest in ``out``; ``workers`` local processes run the studies and the sweep
    (default: one per core); ``rounds`` replaces every run's number of correction rounds (a smoke reproduction:
    every figure and table, from shorter learning).
    """
    from analysis.claims import check
    from analysis.figures import all_figures
    from analysis.tables import write_tables
    from pastil.dataset import rounds_table
    from pastil.sweep import PRESETS, run_sweep
    from pastil.sweep import manifest as sweep_manifest

    out = Path(out)
    written: list[Path] = []
    grid = PRESETS["thesis" if full else "quick"].with_overrides(rounds=rounds)  # a bad value fails before any work
    _run_studies(out / "studies", force=force, workers=workers, written=written)
    summary = run_sweep(grid, out, workers=workers, force=force)
    print("\n".join(summary.lines()), flush=True)
    if summary.interrupted:
        raise KeyboardInterrupt
    runs = [out / r["file"] for r in sweep_manifest.load(out)["runs"] if r["status"] == sweep_manifest.DONE]
    if not runs:
        raise PastilError(f"no run of the sweep in {out} completed; see {out / sweep_manifest.FAILURES}")
    figures = all_figures(runs, out / "figures")
    tables = write_tables(runs, out / "tables")
    written += runs + figures + tables
    table = rounds_table(runs).query("variant == 'default'")
    final = table[table.label == "final"].pivot_table(index="task", columns="learner", values="cost")
    first = table[table["round"] == 0].pivot_table(index="task", columns="learner", values="cost")
    print("\ncost of round 0 (the demonstration) -> after the last update, mean over seeds:")
    for task in final.index:
        cells = [f"{l} {first.loc[task, l]:.3f} -> {final.loc[task, l]:.3f}" for l in final.columns
                 if final.loc[task, l] == final.loc[task, l]]
        print(f"  {task:<6} " + "; ".join(cells))
    for path in tables:
        if path.suffix == ".md":
            print(f"\n{path.stem} (final cost over seeds):\n{path.read_text()}", end="")
    print("\nthe thesis's qualitative claims, checked against these runs:")
    for claim in check(runs, out / "studies" / "repeatability.h5"):
        print(f"  {claim.line()}")
    print(f"\nstudies: {out / 'studies'}\nruns:    {out / 'runs'}\nfigures: {out / 'figures'} and "
          f"{out / 'studies' / 'figures'}\ntables:  {out / 'tables'}")
    return written
