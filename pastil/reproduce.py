"""``pastil reproduce``: the README's main job.

The quick reproduction runs every appendix study (each writes its HDF5 file and regenerates its figures from it),
then a small set of learning runs — HA-PASTIL on the three tasks and all four learners on Push, one seed — and
draws the chapter-5 and Appendix-H figures those runs support, from the run files alone. ``full`` runs more seeds
of every task and learner (the thesis grid of issue 5 will replace it).
"""

from __future__ import annotations

from pathlib import Path

from pastil.studies import STUDIES, run_study

QUICK_RUNS = [("push", "ha-pastil"), ("lift", "ha-pastil"), ("reuse", "ha-pastil"), ("push", "pastil"),
              ("push", "position-only"), ("push", "mean-var")]


def reproduce(out: Path, *, force: bool = False, full: bool = False) -> list[Path]:
    """Run the reproduction into ``out``; print and return the files written."""
    from analysis.learning import all_figures
    from analysis.tables import write_tables
    from pastil.dataset import rounds_table
    from pastil.learning import LEARNERS
    from pastil.run import run_file_name, run_to_file
    from pastil.tasks import TASKS

    out = Path(out)
    written: list[Path] = []
    for name in STUDIES:
        print(f"study {name}: {STUDIES[name][1]}", flush=True)
        paths = run_study(name, out / "studies", force=force)
        written += paths
        print(f"  {paths[0]} and {len(paths) - 1} figure files", flush=True)
    grid = [(t, l, s) for t in TASKS for l in LEARNERS for s in range(5)] if full else \
        [(t, l, 0) for t, l in QUICK_RUNS]
    runs = []
    for task, learner, seed in grid:
        path = out / "runs" / run_file_name(task, learner, "default", seed)
        if path.exists() and not force:
            print(f"run {task} {learner} seed {seed}: kept {path}", flush=True)
        else:
            print(f"run {task} {learner} seed {seed} ...", flush=True)
            path, _ = run_to_file(task, learner, seed=seed, out_dir=out / "runs", force=force)
        runs.append(path)
    figures = all_figures(runs, out / "figures")
    tables = write_tables(runs, out / "tables")
    written += runs + figures + tables
    table = rounds_table(runs)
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
    print(f"\nstudies: {out / 'studies'}\nruns:    {out / 'runs'}\nfigures: {out / 'figures'} and "
          f"{out / 'studies' / 'figures'}\ntables:  {out / 'tables'}")
    return written
