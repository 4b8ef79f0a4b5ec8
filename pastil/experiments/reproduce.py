"""``pastil reproduce``: the README's main job.

The reproduction runs every appendix study (each writes its HDF5 file, and its figures are drawn from it), those
that simulate the arm under each profile (:data:`pastil.studies.SIMULATED`), then, under each profile (ours and the
thesis's by default; :mod:`pastil.config.profiles`), a sweep preset
(:data:`pastil.experiments.sweep.PRESETS`: ``quick`` by default, a few minutes on 2 cores; ``thesis`` with ``full``, the
whole grid of chapter 5 with the 5.3.3 ablations), and draws the chapter-5 and Appendix-H figures, the tables those runs
support and the claims report, from the run files alone. Ours goes into ``out`` (run files under ``out/runs``, the
sweep's manifest at ``out/manifest.json``), the thesis profile's into ``out/profile-thesis``; a rerun resumes. Last,
one run of ours per task is replayed as an animation (:data:`analysis.catalog.REPLAYS`, :mod:`pastil.gui.replay`).
With ``full``, the one-factor attribution follows (:mod:`pastil.experiments.attribution`, into ``out/attribution``:
hours on 2 cores, resumable like every sweep).
"""

from __future__ import annotations

import contextlib
from pathlib import Path

from pastil.dataset import study_name
from pastil.errors import ConfigError, PastilError
from pastil.studies import SIMULATED, STUDIES, run_study


def _complete_study(path: Path) -> bool:
    """Whether ``path`` is a complete file of the study it is named after (a partial or foreign one is redone)."""
    try:
        return study_name(path) == path.stem
    except PastilError:
        return False


def _study_with_figures(name: str, out_dir: Path, *, force: bool = False, profile: str = "default") -> list[Path]:
    """Run the study ``name`` under ``profile`` into ``out_dir`` and draw its figures from its file into
    ``out_dir/figures``.

    Module-level, so that a worker process runs the study and draws its figures in one job.

    Returns
    -------
    list of Path
        The study's HDF5 file, then its figure files.
    """
    from analysis.figures import study_figures

    path = run_study(name, out_dir, force=force, profile=profile)
    return [path, *study_figures(path, Path(out_dir) / "figures")]


def studies_of(out: Path, profile: str) -> dict[str, Path]:
    """The file of every study a profile's claims read, by name: ours in ``out/studies``; another profile's own
    (those that simulate the arm) in its :func:`profile_folder`'s ``studies``, the others ours (they depend on no
    profile)."""
    own = profile_folder(out, profile) / "studies"
    return {name: (own if name in SIMULATED and profile != "default" else Path(out) / "studies") / f"{name}.h5"
            for name in STUDIES}


def _run_studies(out: Path, profiles: tuple[str, ...], *, force: bool, workers: int | None,
                 written: list[Path]) -> None:
    """Run the studies of ``profiles`` (:func:`studies_of`) not yet complete, on the sweep's kind of process pool,
    reporting in order: each study of :data:`pastil.studies.STUDIES` (longest first) ours in ``out/studies``, then each
    other profile's own, so that a few workers start with the longest of every profile."""
    from pastil._util.writing import remove_stale_partials

    files = {profile: studies_of(out, profile) for profile in dict.fromkeys(("default", *profiles))}
    wanted = {(profile, name): of[name] for name in STUDIES for profile, of in files.items()
              if profile == "default" or name in SIMULATED}
    for folder in {path.parent for path in wanted.values()}:
        remove_stale_partials(folder)
    todo = {key: (_study_with_figures, (key[1], path.parent), {"force": True, "profile": key[0]})
            for key, path in wanted.items() if force or not _complete_study(path)}
    with _on_pool(todo, workers) as futures:
        for (profile, name), path in wanted.items():
            under = "" if profile == "default" else f" (profile {profile})"
            print(f"study {name}{under}: {STUDIES[name][1]}", flush=True)
            if (profile, name) not in futures:
                # like the sweep, a rerun keeps what is complete and does the rest
                print(f"  kept {path}", flush=True)
                continue
            paths = futures[profile, name].result()
            written += paths
            print(f"  {paths[0]} and {len(paths) - 1} figure files", flush=True)


@contextlib.contextmanager
def _on_pool(jobs: dict, workers: int | None):
    """Submit ``jobs`` (name -> (function, args, kwargs)) to the sweep's kind of process pool and yield their
    futures by name; an interruption (Ctrl-C, SIGTERM) or an error while they are awaited stops every worker."""
    from pastil.experiments.sweep.executor import check_workers, open_backend, sigterm_as_interrupt

    with sigterm_as_interrupt(), open_backend(min(check_workers(workers), max(len(jobs), 1))) as backend:
        futures = {name: backend.executor.submit(fn, *args, **kwargs) for name, (fn, args, kwargs) in jobs.items()}
        try:
            yield futures
        except BaseException:
            backend.stop_now()
            raise


def profile_folder(out: Path, profile: str) -> Path:
    """Where a profile's sweep, figures and tables go: ``out`` itself for ours, ``out/profile-<name>`` for others."""
    return Path(out) if profile == "default" else Path(out) / f"profile-{profile}"


def reproduce(out: Path, *, force: bool = False, full: bool = False, workers: int | None = None,
              rounds: int | None = None, profiles: str | tuple[str, ...] = ("default", "thesis")) -> list[Path]:
    """Run the reproduction into ``out``; print and return the files written.

    The studies run under each of ``profiles`` (those that depend on none once, :func:`studies_of`); the sweep, its
    figures, tables and the claims are made under each of ``profiles``
    (comma-separated text or a tuple; ours into ``out``, the others into :func:`profile_folder`). A rerun keeps
    complete study and run files and does the rest. ``force`` redoes the studies and lets the sweep replace
    another sweep's manifest; ``workers`` local processes run the studies and the sweep (default or 0: one per core);
    ``rounds`` replaces every run's number of correction rounds (a smoke reproduction: every figure and table,
    from shorter learning).
    """
    from pastil.config.profiles import check_profile
    from pastil.experiments.sweep import PRESETS
    from pastil.experiments.sweep.executor import check_workers

    names = tuple(p.strip() for p in profiles.split(",")) if isinstance(profiles, str) else tuple(profiles)
    for name in names:
        check_profile(name)
    if not names:
        raise ConfigError("no profile given; expected e.g. default,thesis")
    out = Path(out)
    # a bad value fails before any work
    check_workers(workers)
    grids = {name: PRESETS["thesis" if full else "quick"].with_overrides(rounds=rounds, profile=name) for name in names}
    written: list[Path] = []
    _run_studies(out, names, force=force, workers=workers, written=written)
    for name, grid in grids.items():
        print(f"\n== profile {name} ==", flush=True)
        written += _reproduce_profile(profile_folder(out, name), grid, studies_of(out, name), force=force,
                                      workers=workers)
    if "default" in grids:
        written += _replays(profile_folder(out, "default"), force=force, workers=workers)
    if full:
        written += _attribution(out / "attribution", rounds=rounds, workers=workers, force=force)
    return written


def _attribution(folder: Path, *, rounds: int | None, workers: int | None, force: bool) -> list[Path]:
    """The one-factor attribution at its default seeds into ``folder`` (resumable), and its table and figure.

    Its ``default`` and ``thesis`` columns are sweeps of their own, on the attribution's seeds, rather than the
    thesis grid's runs: every column then has the same seeds and the same cells, which the comparison needs.
    """
    from analysis.attribution_table import write_attribution
    from pastil.experiments.attribution import run_attribution

    print(f"\n== the attribution (one factor at a time) into {folder} ==", flush=True)
    run_attribution(folder, rounds=rounds, workers=workers, force=force)
    tables = write_attribution(folder)
    print("\n".join(f"  {path}" for path in tables), flush=True)
    return tables


def _replays(folder: Path, *, force: bool, workers: int | None) -> list[Path]:
    """Animate one run of each task of the sweep in ``folder`` (:data:`analysis.catalog.REPLAYS`), round 0 beside
    the final execution, on ``workers`` processes; return the animations. A rerun keeps an animation made after its
    run file."""
    from analysis.catalog import REPLAY_RUN, REPLAYS, replay_file
    from pastil.experiments.sweep import RUNS
    from pastil.gui.replay import render
    from pastil.run import run_file_name

    learner, variant, seed = REPLAY_RUN
    print(f"\nreplays of {learner} seed {seed}, round 0 beside the final execution:", flush=True)
    runs = {task: (folder / RUNS / run_file_name(task, learner, variant, seed), replay_file(folder, task))
            for task in REPLAYS}
    todo = {task: (render, (run,), {"compare": True, "out": out}) for task, (run, out) in runs.items()
            if run.is_file() and (force or not out.is_file() or out.stat().st_mtime_ns < run.stat().st_mtime_ns)}
    written = []
    with _on_pool(todo, workers) as futures:
        for task, (run, out) in runs.items():
            if not run.is_file():
                print(f"  {task}: no replay, the sweep has no {run}", flush=True)
                continue
            if task not in futures:
                print(f"  {out} (made after its run file, kept)", flush=True)
            else:
                try:
                    print(f"  {futures[task].result()}", flush=True)
                except PastilError as exc:  # a run file a pastil before schema 3 wrote, which the sweep kept
                    print(f"  {task}: no replay ({exc})", flush=True)
                    continue
            written.append(out)
    return written


def _reproduce_profile(folder: Path, grid, studies: dict[str, Path], *, force: bool,
                       workers: int | None) -> list[Path]:
    """One profile's sweep into ``folder``, its figures, tables and claims (on the study files ``studies``, by
    name); returns the files written."""
    from analysis.claims import evaluate, report, write_scorecard
    from analysis.figures import all_figures
    from analysis.tables import write_tables
    from pastil.dataset import rounds_table
    from pastil.experiments.sweep import run_sweep
    from pastil.io import manifest as sweep_manifest

    summary = run_sweep(grid, folder, workers=workers, force=force)
    print("\n".join(summary.lines()), flush=True)
    if summary.interrupted:
        raise KeyboardInterrupt
    runs = [folder / r["file"] for r in sweep_manifest.load(folder)["runs"] if r["status"] == sweep_manifest.DONE]
    if not runs:
        raise PastilError(f"no run of the sweep in {folder} completed; see {folder / sweep_manifest.FAILURES}")
    figures = all_figures(runs, folder / "figures")
    tables = write_tables(runs, folder / "tables")
    table = rounds_table(runs).query("variant == 'default'")
    final = table[table.label == "final"].pivot_table(index="task", columns="learner", values="cost")
    first = table[table["round"] == 0].pivot_table(index="task", columns="learner", values="cost")
    print("\ncost of round 0 (the demonstration) -> after the last update, mean over seeds:")
    for task in final.index:
        cells = [f"{lr} {first.loc[task, lr]:.3f} -> {final.loc[task, lr]:.3f}" for lr in final.columns
                 if final.loc[task, lr] == final.loc[task, lr]]
        print(f"  {task:<6} " + "; ".join(cells))
    for path in tables:
        if path.suffix == ".md":
            print(f"\n{path.stem} (final cost over seeds):\n{path.read_text()}", end="")
    verdicts = evaluate(runs, studies)
    tables += write_scorecard(verdicts, folder / "tables")
    print("\nthe scorecard: the thesis's qualitative claims, decided on these runs and the studies' files:")
    print(report(verdicts))
    study_folders = sorted({path.parent for path in studies.values()})
    print(f"\nstudies: {', '.join(map(str, study_folders))}\nruns:    {folder / 'runs'}\nfigures: {folder / 'figures'} "
          f"and {', '.join(str(f / 'figures') for f in study_folders)}\ntables:  {folder / 'tables'}")
    return runs + figures + tables
