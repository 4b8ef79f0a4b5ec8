"""The ``pastil`` command: parse, call one function, print. Errors become one line and a non-zero exit.

Data (paths written, summaries, tables) goes to stdout, diagnostics (progress, skips, errors) to stderr.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from pathlib import Path

from pastil import __version__
from pastil._util.threads import limit_blas_threads
from pastil.errors import PastilError, one_line_warnings

DEFAULT_OUT = Path("data")


def _seeds(text: str | None, default: tuple[int, ...] | None = None) -> tuple[int, ...] | None:
    """``--seeds`` of every command, in the syntax of :func:`pastil.experiments.sweep.grid.parse_seeds` (``0-19,3``);
    parsed here rather than by argparse, so that a bad value is one line like every other error."""
    from pastil.experiments.sweep.grid import parse_seeds

    return default if text is None else parse_seeds(text)


def _one_seed(text: str) -> int:
    """``run --seed``: one seed, in the same syntax."""
    try:
        return int(text)  # a negative one is refused by the run, as from Python
    except ValueError:
        seeds = _seeds(text)
    if len(seeds) != 1:
        raise ValueError(f"a run has one seed, got {text!r}; for several: pastil sweep --seeds {text}")
    return seeds[0]


def _analysis(module: str):
    """Import ``analysis.<module>``, refusing an ``analysis`` that is not pastil's (a user's own module of that name
    earlier on ``sys.path``), which would otherwise fail with a puzzling ImportError."""
    import importlib

    found = importlib.import_module("analysis")
    ours = Path(__file__).resolve().parent.parent / "analysis"
    where = Path(getattr(found, "__file__", None) or getattr(found, "__path__", ["?"])[0]).resolve()
    if where.parent != ours:
        raise PastilError(f"the module 'analysis' at {where} shadows pastil's analysis package ({ours}); "
                          "rename it or run from another folder")
    return importlib.import_module(f"analysis.{module}")


def _check_gui(args: argparse.Namespace) -> None:
    """``--gui`` without a display fails here, in one line, before any progress is drawn; so does ``--speed``
    without ``--gui``, which it would not pace."""
    if args.gui:
        from pastil.sim.world import require_display

        require_display()
    elif getattr(args, "speed", None) is not None:
        raise ValueError("--speed paces the GUI; give it with --gui")


def _cmd_study(args: argparse.Namespace) -> int:
    from pastil.studies import STUDIES, run_study

    names = list(STUDIES) if args.name == "all" else [args.name]
    _check_gui(args)
    study_figures = _analysis("figures").study_figures
    for name in names:
        path = run_study(name, args.out, seed=_one_seed(args.seed), gui=args.gui, force=args.force)
        for written in [path, *study_figures(path, args.out / "figures")]:
            print(written)
    return 0


def _cmd_render(args: argparse.Namespace) -> int:
    from pastil.gui.replay import render

    print(render(args.file, execution=args.execution, round_index=args.round, compare=args.compare,
                 out=args.output))
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from pastil import bench

    groups = args.only.split(",") if args.only else None
    figures = bench.measure(groups, repeats=args.repeats)
    print(bench.format_json(figures) if args.json else bench.format_table(figures))
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from pastil.experiments.reproduce import reproduce

    reproduce(args.out, force=args.force, full=args.full, workers=args.workers, rounds=args.rounds,
              profiles=args.profile)
    return 0


class _Progress:
    """A run's progress over its executions (ξ_nc and ξ_corr of each round, then the final one); each call
    announces the next execution, so the one before it is done."""

    def __init__(self, label: str):
        self.label, self.bar = label, None

    def __call__(self, stage: str, round_index: int, rounds: int) -> None:
        from pastil._util.progress import bar

        if self.bar is None:
            self.bar = bar(2 * rounds + 1, self.label, "execution")
        else:
            self.bar.update(1)
        self.bar.set_postfix_str(f"round {min(round_index + 1, rounds)}/{rounds} {stage}")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.update(1)
            self.bar.close()


def _cmd_run(args: argparse.Namespace) -> int:
    from pastil.run import run_to_file

    seed = _one_seed(args.seed)
    _check_gui(args)
    progress = _Progress(f"{args.task} {args.learner} seed {seed}")
    try:
        path, record = run_to_file(
            args.task, args.learner, seed=seed, out_dir=args.out, variant=args.variant, profile=args.profile,
            rounds=args.rounds,
            toml_path=args.config, assignments=args.set, force=args.force, progress=progress, gui=args.gui,
            speed=1.0 if args.speed is None else args.speed,
        )
    finally:
        progress.close()
    for rnd in record.rounds:
        print(f"round {rnd.index:3d}  cost {rnd.cost['total']:.4f}")
    print(f"final      cost {record.final.cost['total']:.4f}")
    for name, ev in record.evaluations.items():
        print(f"{name:<10} cost {ev.cost['total']:.4f}")
    print(f"wrote {path}")
    return 0


def _cmd_teach(args: argparse.Namespace) -> int:
    from pastil.gui.teach import check_display, teach

    check_display()  # before anything: without a display, one line at once
    taught = teach(args.task, args.learner, seed=_one_seed(args.seed), out_dir=args.out, variant=args.variant,
                   profile=args.profile, rounds=args.rounds, toml_path=args.config, assignments=args.set,
                   start_path=args.start, force=args.force, speed=args.speed)
    status = {"done": 0, "stopped": 0, "window closed": 0, "interrupted": 130}.get(taught.ended, 1)
    if taught.record is None:
        print(f"pastil: {taught.ended} before any round was accepted; nothing written", file=sys.stderr)
        return status or 1
    if taught.ended != "done":
        print(f"pastil: {taught.ended}; the file holds the {len(taught.record.rounds)} rounds accepted",
              file=sys.stderr)
    print(f"wrote {taught.path}")
    return status


def _cmd_config(args: argparse.Namespace) -> int:
    from pastil.config import to_toml
    from pastil.config.run_config import resolve_config

    cfg = resolve_config(args.task, args.learner, args.variant, profile=args.profile, toml_path=args.config,
                         assignments=args.set, rounds=args.rounds)
    default = resolve_config(args.task, args.learner)
    print(f"# pastil {__version__}: the configuration of `pastil run {args.task} --learner {args.learner} "
          f"--variant {args.variant} --profile {args.profile}`{' with overrides' if args.set or args.config else ''}.")
    print("# Every key is set; `pastil run ... --config THIS.toml` reads it back. A default is the task's and")
    print("# learner's under the default profile and variant; a unit is the one the key's name ends in.")
    print(to_toml(cfg, default), end="")
    return 0


def _cmd_figures(args: argparse.Namespace) -> int:
    from pastil.dataset import study_name
    from pastil.io.datafolder import find_data

    all_figures, study_figures = _analysis("figures").all_figures, _analysis("figures").study_figures
    write_tables = _analysis("tables").write_tables
    data = find_data(args.data)
    for folder in data.nested_sweeps:
        print(f"pastil: left out {folder}: another sweep (pastil figures {folder} draws it)", file=sys.stderr)
    for reason in data.skipped:
        print(f"pastil: skipped {reason}", file=sys.stderr)
    if data.missing:
        missing = data.missing
        print(f"pastil: {len(missing)} of the sweep's {data.sweep_runs} runs have no complete file and are left out: "
              f"{', '.join(missing[:5])}{' ...' if len(missing) > 5 else ''}", file=sys.stderr)
    runs, studies = list(data.runs), list(data.studies)
    if not runs and not studies:
        raise PastilError(f"no complete run or study files under {args.data}")
    # the analysis says which figures it skips on stdout; here stdout is the list of files written
    with contextlib.redirect_stdout(sys.stderr):
        written = (all_figures(runs, args.out) + write_tables(runs, args.out)) if runs else []
        written += [p for study in studies for p in study_figures(study, args.out)]
        if runs:  # the claims read the runs and the studies found beside them
            claims = _analysis("claims")
            verdicts = claims.evaluate(runs, {study_name(p): p for p in studies})
            written += claims.write_scorecard(verdicts, args.out)
    for path in written:
        print(path)
    return 0


def _cmd_tune(args: argparse.Namespace) -> int:
    from pastil._util.progress import bar
    from pastil.experiments.tuning import CANDIDATES, TUNING_SEEDS, best, tune

    learners = list(CANDIDATES) if args.learners == "all" else args.learners.split(",")
    tasks = args.tasks.split(",")
    progress_bar = None

    def progress(n, total, row):
        nonlocal progress_bar
        if progress_bar is None:
            progress_bar = bar(total, "tuning", "run")
        progress_bar.set_postfix_str(f"{row['learner']} candidate {row['candidate']} {row['task']} seed "
                                     f"{row['seed']}: relative final cost {row['relative_final_cost']:.3f} "
                                     f"{row['failure']}", refresh=False)
        progress_bar.update(1)

    try:
        with contextlib.redirect_stdout(sys.stderr):  # the sensitivity figure's skip messages
            table = tune(learners, tasks, list(_seeds(args.seeds, TUNING_SEEDS)), profile=args.profile,
                         assignments=args.set, rounds=args.rounds, workers=args.workers, out=args.out,
                         progress=progress)
            _analysis("sensitivity").sensitivity(args.out / "tuning.csv", args.out)
    finally:
        if progress_bar is not None:
            progress_bar.close()
    print(best(table).reset_index().to_string(index=False))
    print(f"wrote tuning.csv, best.csv and the sensitivity figure (profile {args.profile}) to {args.out}",
          file=sys.stderr)
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from pastil.experiments.sweep import choose_grid, run_sweep

    flags = {k: getattr(args, k) for k in ("tasks", "learners", "variants") if getattr(args, k)}
    if args.seeds:
        flags["seeds"] = _seeds(args.seeds)
    grid = choose_grid(args.preset, args.grid, **flags)
    summary = run_sweep(grid.with_overrides(args.set, args.rounds, args.profile), args.out, workers=args.workers,
                        scheduler=args.scheduler, scheduler_timeout_s=args.scheduler_timeout, force=args.force)
    if summary.interrupted:
        print(f"pastil: interrupted; {summary.done} runs written this time, {summary.pending} not run; "
              f"rerun the same command to resume", file=sys.stderr)
        return 130
    print("\n".join(summary.lines()))
    return 1 if summary.failed else 0


def _cmd_inspect(args: argparse.Namespace) -> int:
    from pastil import dataset
    from pastil.experiments.sweep import manifest

    def facts(path: Path):
        if not path.is_dir():
            return dataset.summary_data(path) if args.json else dataset.summary(path)
        if (path / manifest.MANIFEST).exists():
            return manifest.summary_data(path) if args.json else manifest.summary(path)
        return dataset.folder_summary_data(path) if args.json else dataset.folder_summary(path)

    status, found = 0, []
    for path in args.files:
        try:
            found.append(facts(path))
        except PastilError as exc:
            # one bad file among many is reported and the others still shown
            print(f"pastil: error: {exc}", file=sys.stderr)
            status = 1
            continue
        if not args.json:
            print(("\n" if len(found) > 1 else "") + found[-1])
    if args.json:
        print(json.dumps(found, indent=1))
    return status


def _cmd_attribution(args: argparse.Namespace) -> int:
    from pastil.experiments.attribution import parse_configurations, run_attribution

    write_attribution = _analysis("attribution_table").write_attribution
    names = parse_configurations(args.configurations)  # an unknown name fails before any work
    if not args.analyse_only:
        # its line per configuration (runs done, wall time) is the attribution's report, on stdout
        run_attribution(args.out, _seeds(args.seeds), rounds=args.rounds, configurations=names,
                        workers=args.workers, tasks=args.tasks, learners=args.learners, extra=args.set,
                        ablations=not args.no_ablations, force=args.force)
    for path in write_attribution(args.out, names if args.configurations else None):
        print(path)
    return 0


class _Help(argparse.ArgumentDefaultsHelpFormatter):
    """Every option's default in its help, unless the help already says it or there is none to show."""

    def _get_help_string(self, action: argparse.Action) -> str:
        # by identity: a default of 0 is shown, though 0 == False
        shown = not any(action.default is nothing for nothing in (None, False, argparse.SUPPRESS))
        if not shown or action.default == [] or "(default" in (action.help or ""):
            return action.help or ""
        return super()._get_help_string(action)


def _out_help(what: str, default: Path) -> str:
    return f"{what} (default: {default}, under the current folder)"


def build_parser() -> argparse.ArgumentParser:
    from pastil.config.profiles import PROFILES
    from pastil.config.variants import VARIANTS
    from pastil.learning import LEARNERS
    from pastil.studies import STUDIES
    from pastil.tasks import TASKS

    parser = argparse.ArgumentParser(
        prog="pastil", formatter_class=_Help,
        description="PASTIL and HA-PASTIL, interactive imitation learning of position and stiffness, reproduced in "
                    "PyBullet: run, sweep and inspect learning runs, and draw the thesis's figures and tables.",
        epilog="`pastil COMMAND --help` gives a command's options and their defaults.")
    parser.add_argument("--version", action="version", version=f"pastil {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str, line: str, more: str = "") -> argparse.ArgumentParser:
        # ``line`` is the command's entry in ``pastil --help`` and the first line of its own --help
        return sub.add_parser(name, help=line, description=f"{line} {more}".strip(), formatter_class=_Help)

    profile_help = "; ".join(f"{k}: {v}" for k, v in PROFILES.items())

    def run_options(p: argparse.ArgumentParser) -> None:
        p.add_argument("task", help=f"one of: {', '.join(TASKS)}")
        p.add_argument("--learner", default="ha-pastil", help=f"one of: {', '.join(LEARNERS)}")
        p.add_argument("--rounds", type=int, help="correction rounds (default: 10 for push and lift, 15 for reuse)")
        p.add_argument("--variant", default="default", help=f"one of: {', '.join(VARIANTS)}")
        p.add_argument("--profile", default="default", help=f"whose side of every departure: {profile_help}")
        p.add_argument("--config", type=Path, metavar="FILE",
                       help="a TOML file of configuration overrides (pastil config prints a complete one)")
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override one setting (after --config), e.g. learner.alpha_n_per_m2=2000 or "
                            "task.oracle.max_force_n=100; pastil config lists every key")

    study = command("study", "Run an appendix study: simulate, write its HDF5 file and draw its figures.",
                    "Studies: " + "; ".join(f"{k}: {v[1]}" for k, v in STUDIES.items()))
    study.add_argument("name", help=f"one of: {', '.join(STUDIES)}, or 'all'")
    study.add_argument("--out", type=Path, default=DEFAULT_OUT / "studies",
                       help=_out_help("output folder", DEFAULT_OUT / "studies"))
    study.add_argument("--seed", default="0", help="seed of the study's random generator")
    study.add_argument("--gui", action="store_true", help="open the PyBullet GUI to watch")
    study.add_argument("--force", action="store_true", help="overwrite existing files")
    study.set_defaults(func=_cmd_study)

    run = command("run", "Teach the robot a task from oracle corrections (Algorithm 1); save the run to one HDF5 "
                         "file.", "Prints the cost of every round and the file written.")
    run_options(run)
    run.add_argument("--seed", default="0",
                     help="seed of the run's random generator, one integer >= 0 (several: pastil sweep --seeds)")
    run.add_argument("--out", type=Path, default=DEFAULT_OUT / "runs",
                     help=_out_help("output folder", DEFAULT_OUT / "runs"))
    run.add_argument("--force", action="store_true", help="overwrite an existing run file")
    run.add_argument("--gui", action="store_true",
                     help="watch the run in one PyBullet window: the camera on the task, the reference, the "
                          "stiffness and the teacher's force drawn (needs a display; the data are the same)")
    run.add_argument("--speed", type=float, metavar="X",
                     help="with --gui: simulated seconds per wall-clock second, e.g. 2 for twice real time, 0 or inf "
                          "for as fast as it goes (default: 1, real time)")
    run.set_defaults(func=_cmd_run)

    teach = command("teach", "Teach the robot a task yourself: correct it with the mouse in PyBullet's window "
                             "(Algorithm 1 with a person as the teacher); save the run to one HDF5 file.",
                    "Each round: watch xi_nc, SPACE, correct xi_corr by dragging the gripper with the left mouse "
                    "button (or the arrows and Page Up/Down; M: their force), then SPACE to learn or R to redo; P "
                    "pauses, Q stops. The file is rewritten after every accepted round, a complete run of the rounds "
                    "so far, with the teacher recorded as human. Needs a display.")
    run_options(teach)
    teach.add_argument("--seed", default="0", help="seed of the run's random generator, one integer >= 0")
    teach.add_argument("--out", type=Path, default=DEFAULT_OUT / "teach",
                       help=_out_help("output folder", DEFAULT_OUT / "teach"))
    teach.add_argument("--force", action="store_true", help="overwrite an existing run file")
    teach.add_argument("--from", dest="start", type=Path, metavar="FILE",
                       help="continue teaching from this run file's policy and learner state (a run of the same "
                            "task, learner, variant and settings; its rounds are not copied)")
    teach.add_argument("--speed", type=float, default=1.0, metavar="X",
                       help="simulated seconds per wall-clock second, e.g. 0.5 to correct at half speed")
    teach.set_defaults(func=_cmd_teach)

    config = command("config", "Print the configuration a run would use: every key with its value, default and "
                               "unit, as TOML that --config reads back.", "Nothing is simulated.")
    run_options(config)
    config.set_defaults(func=_cmd_config)

    figures = command("figures", "Draw every figure and table from the run and study files under a folder, "
                                 "without simulating.", "Prints the files written.")
    figures.add_argument("data", type=Path, help="folder searched recursively for run and study files")
    figures.add_argument("--out", type=Path, default=DEFAULT_OUT / "figures",
                         help=_out_help("output folder", DEFAULT_OUT / "figures"))
    figures.set_defaults(func=_cmd_figures)

    tune = command("tune", "Choose the learners' rates: score every candidate on every task and tuning seed.",
                   "PASTIL and HA-PASTIL share one (alpha, beta); writes tuning.csv, best.csv and a sensitivity "
                   "figure and prints the best candidates.")
    tune.add_argument("--learners", default="all", help="comma-separated learners, or 'all'")
    tune.add_argument("--tasks", default="push,lift,reuse", help="comma-separated tasks")
    tune.add_argument("--seeds", help="tuning seeds and ranges, >= 1000 (reported runs use seeds from "
                                                   "0), e.g. 1000-1002 or 1000,1005 (default 1000-1002)")
    tune.add_argument("--workers", type=int, default=1, help="parallel processes")
    tune.add_argument("--profile", default="default", help=f"the profile tuned under: {profile_help}")
    tune.add_argument("--rounds", type=int, help="correction rounds of every run (default: the task's)")
    tune.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                      help="override one setting of every run (not one a candidate sets), e.g. task.duration_s=2.5")
    tune.add_argument("--out", type=Path, default=DEFAULT_OUT / "tuning",
                      help=_out_help("output folder", DEFAULT_OUT / "tuning"))
    tune.set_defaults(func=_cmd_tune)

    bench = command("bench", "Measure how fast pastil simulates and learns, as ratios within one run.")
    bench.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    bench.add_argument("--only", help="comma-separated benchmark groups (default: all but sweep)")
    bench.add_argument("--repeats", type=int, default=5, help="interleaved repeats per figure (median)")
    bench.set_defaults(func=_cmd_bench)

    reproduce = command("reproduce", "Reproduce the thesis: every study, then under each profile the sweep, its "
                                     "figures and tables, and the thesis's claims checked.",
                        "A rerun keeps what is complete.")
    reproduce.add_argument("--out", type=Path, default=DEFAULT_OUT, help=_out_help("output folder", DEFAULT_OUT))
    reproduce.add_argument("--full", action="store_true",
                           help="the thesis preset's sweep instead of the quick one, then the one-factor attribution "
                           "at 10 seeds into OUT/attribution (hours on 2 cores; resumable)")
    reproduce.add_argument("--force", action="store_true", help="overwrite existing files")
    reproduce.add_argument("--workers", type=int,
                           help="local worker processes of the studies and the sweep (default: one per core)")
    reproduce.add_argument("--rounds", type=int,
                           help="correction rounds of every run (default: the task's); fewer make a smoke test")
    reproduce.add_argument("--profile", default="default,thesis",
                           help=f"comma-separated profiles to reproduce under: {profile_help}")
    reproduce.set_defaults(func=_cmd_reproduce)

    sweep = command("sweep", "Run a grid of tasks x learners x variants x seeds on every core or a Dask cluster.",
                    "A rerun skips complete files and resumes the rest.")
    sweep.add_argument("--preset", help="a named grid: thesis (chapter 5 and the 5.3.3 ablations) or quick")
    sweep.add_argument("--grid", type=Path, metavar="FILE", help="a TOML grid file (see docs/reproduction-notes.md)")
    sweep.add_argument("--tasks", help=f"comma-separated, or all ({', '.join(TASKS)})")
    sweep.add_argument("--learners", help=f"comma-separated, or all (default; {', '.join(LEARNERS)})")
    sweep.add_argument("--variants", help=f"comma-separated, or all (default: default; {', '.join(VARIANTS)})")
    sweep.add_argument("--seeds", help="seeds and ranges, e.g. 0-19 or 0,3,5-7 (default 0)")
    sweep.add_argument("--rounds", type=int, help="correction rounds of every run (default: the task's)")
    sweep.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override one setting of every run, e.g. task.duration_s=1.0")
    sweep.add_argument("--profile",
                       help=f"the profile of every run (default: the grid's, else default): {profile_help}")
    sweep.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    sweep.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on a Dask cluster (tls://host:8786, with the client's certificates from the Dask "
                            "configuration: docs/cluster.md), or 'local' for an embedded LocalCluster")
    sweep.add_argument("--scheduler-timeout", type=float, default=5.0, metavar="S",
                       help="seconds to wait for the scheduler to answer")
    sweep.add_argument("--out", type=Path, default=DEFAULT_OUT / "sweep",
                       help=_out_help("sweep directory", DEFAULT_OUT / "sweep"))
    sweep.add_argument("--force", action="store_true",
                       help="replace another sweep's manifest and overwrite run files of another configuration")
    sweep.set_defaults(func=_cmd_sweep)

    attribution = command(
        "attribution", "Find which departure from the thesis flips which of its claims, one factor at a time.",
        "Sweeps every configuration (default, thesis, default+FACTOR, thesis-FACTOR, and each alternative from "
        "both) into OUT/<configuration>/, then writes the claims x configurations table (CSV, Markdown, figure) "
        "into OUT. A rerun skips complete runs.")
    attribution.add_argument("--out", type=Path, default=DEFAULT_OUT / "attribution",
                             help=_out_help("attribution folder", DEFAULT_OUT / "attribution"))
    attribution.add_argument("--seeds", default="0-9", help="seeds of every configuration, e.g. 0-9")
    attribution.add_argument("--rounds", type=int, help="correction rounds of every run (default: the task's)")
    attribution.add_argument("--configurations", help="comma-separated configurations (default all; their profiles "
                                                      "are added)")
    attribution.add_argument("--tasks", default="all", help=f"comma-separated, or all ({', '.join(TASKS)})")
    attribution.add_argument("--learners", default="all", help=f"comma-separated, or all ({', '.join(LEARNERS)})")
    attribution.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                             help="override one setting of every run (smoke runs), e.g. task.duration_s=2.5")
    attribution.add_argument("--no-ablations", action="store_true",
                             help="leave out HA-PASTIL's Reuse runs under the 5.3.3 ablation variants (their claims "
                                  "are then not computable)")
    attribution.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    attribution.add_argument("--force", action="store_true",
                             help="replace a configuration folder's manifest of another grid (other seeds, rounds)")
    attribution.add_argument("--analyse-only", action="store_true",
                             help="only draw the table and figure from the existing folders")
    attribution.set_defaults(func=_cmd_attribution)

    render = command("render", "Replay one execution of a run file as an animation, with the reference, the path, "
                               "the teacher's force and the stiffness drawn.",
                     "Kinematic, from the joint positions the file logged (schema 3 on); needs no display. Writes a "
                     "GIF, or an MP4 where imageio-ffmpeg is installed; prints the file written.")
    render.add_argument("file", type=Path, help="a run file")
    render.add_argument("--round", type=int, metavar="N",
                        help="the round of nc or corr, and of --compare's left panel (default: 0)")
    render.add_argument("--execution", help="nc (the round's execution without the teacher), corr (with it) or "
                                            "final (default: nc)")
    render.add_argument("--compare", action="store_true",
                        help="the round's xi_nc (round 0 unless --round) beside the final execution, in one animation")
    # not ``dest="out"``: that is a folder every other command proves writable; this is a file
    render.add_argument("--out", dest="output", type=Path, metavar="PATH",
                        help="a .gif or .mp4 file (default: beside FILE, named <stem>_round000_nc.gif, "
                             "<stem>_final.gif or <stem>_compare.gif)")
    render.set_defaults(func=_cmd_render)

    inspect = command("inspect", "Summarise run files, a folder of run files, or a sweep directory.",
                      "Bad files are reported on stderr, one line each, and the others still shown.")
    inspect.add_argument("files", nargs="+", type=Path, metavar="PATH",
                         help="run files (.h5), folders of run files, or sweep directories")
    inspect.add_argument("--json", action="store_true", help="print one JSON list of summaries instead of text")
    inspect.set_defaults(func=_cmd_inspect)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status."""
    limit_blas_threads()  # before numpy loads: the command line is a process of its own, unlike an import
    os.environ.setdefault("MPLBACKEND", "Agg")  # the command line draws into files, with or without a display
    one_line_warnings()
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if getattr(args, "out", None) is not None:
            from pastil.io.provenance import ensure_writable

            ensure_writable(args.out)  # before anything is simulated, so that no work is lost to it
        status = args.func(args)
        sys.stdout.flush()  # a closed pipe shows here, not at the interpreter's exit
        return status
    except BrokenPipeError:
        # the reader of stdout left (`| head`), which is no error; whatever is still buffered goes nowhere
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (PastilError, ValueError, OSError) as exc:
        print(f"pastil: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("pastil: interrupted; completed files are kept, partial ones removed", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
