"""The ``pastil`` command: parse, call one function, print. Bad input (a :class:`pastil.errors.PastilError`) and
the machine's refusals (an ``OSError``) become one line and exit 1; any other exception is a bug, shown with its
traceback and a line asking for a report.

Data (paths written, summaries, tables) goes to stdout, diagnostics (progress, skips, errors) to stderr.

Each command is a module of this package with ``add_parser(sub)`` and ``main(args)``, named in :data:`COMMANDS`
with its one-line summary (the shape of pip's ``commands/__init__.py``). Only the module of the command given is
imported, so ``pastil --help`` lists every command from the table alone and ``pastil config`` loads neither
PyBullet nor pandas.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import traceback

from pastil import __version__
from pastil._util.threads import limit_blas_threads
from pastil.cli._common import Help
from pastil.errors import PastilError, one_line_warnings

#: Where to report a bug (pastil names no project address: not in the README, not in CITATION.cff).
REPORT = "please report it with the command you ran and the traceback above"
#: The exit status of a bug: Python's own for an uncaught exception; argparse's 2 means a usage error, which a bug
#: is not, and 130 an interrupt.
BUG_STATUS = 1

#: Command name -> (its module, its summary in ``pastil --help``), in the order ``pastil --help`` lists them.
COMMANDS: dict[str, tuple[str, str]] = {
    "study": ("pastil.cli.study", "Run an appendix study: simulate, write its HDF5 file and draw its figures."),
    "run": ("pastil.cli.run", "Teach the robot a task from oracle corrections (Algorithm 1); save the run to one HDF5 "
                              "file."),
    "teach": ("pastil.cli.teach", "Teach the robot a task yourself: correct it with the mouse in PyBullet's window "
                                  "(Algorithm 1 with a person as the teacher); save the run to one HDF5 file."),
    "config": ("pastil.cli.config", "Print the configuration a run would use: every key with its value, default and "
                                    "unit, as TOML that --config reads back."),
    "figures": ("pastil.cli.figures", "Draw every figure and table from the run and study files under a folder, "
                                      "without simulating."),
    "tune": ("pastil.cli.tune", "Choose the learners' rates: score every candidate on every task and tuning seed."),
    "bench": ("pastil.cli.bench", "Measure how fast pastil simulates and learns, as ratios within one run."),
    "reproduce": ("pastil.cli.reproduce", "Reproduce the thesis: every study, then under each profile the sweep, its "
                                          "figures and tables, and the thesis's claims checked."),
    "sweep": ("pastil.cli.sweep", "Run a grid of tasks x learners x variants x seeds on every core or a Dask cluster."),
    "attribution": ("pastil.cli.attribution", "Find which departure from the thesis flips which of its claims, one "
                                              "factor at a time."),
    "render": ("pastil.cli.render", "Replay one execution of a run file as an animation, with the reference, the "
                                    "path, the teacher's force and the stiffness drawn."),
    "inspect": ("pastil.cli.inspect", "Summarise run files, a folder of run files, or a sweep directory."),
}


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of the command line: every command's options, or only those of ``command`` (the others then
    appear in ``pastil --help`` by their summary alone, and their modules are not imported)."""
    parser = argparse.ArgumentParser(
        prog="pastil", formatter_class=Help,
        description="PASTIL and HA-PASTIL, interactive imitation learning of position and stiffness, reproduced in "
                    "PyBullet: run, sweep and inspect learning runs, and draw the thesis's figures and tables.",
        epilog="`pastil COMMAND --help` gives a command's options and their defaults.")
    parser.add_argument("--version", action="version", version=f"pastil {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, summary) in COMMANDS.items():
        if command is None or name == command:
            importlib.import_module(module).add_parser(sub)
        else:
            sub.add_parser(name, help=summary)
    return parser


def _command_in(argv: list[str]) -> str:
    """The command ``argv`` names: its first word that is no option (pastil's own options take no value); "" when
    there is none or it is no command, which argparse then reports."""
    word = next((a for a in argv if not a.startswith("-")), "")
    return word if word in COMMANDS else ""


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status."""
    limit_blas_threads()  # before numpy loads: the command line is a process of its own, unlike an import
    os.environ.setdefault("MPLBACKEND", "Agg")  # the command line draws into files, with or without a display
    one_line_warnings()
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(_command_in(argv)).parse_args(argv)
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
    except (PastilError, OSError) as exc:
        # bad input (a setting, a name, a file) or the machine (a missing file, a full disk): the user's to fix, and
        # the message says what; an OSError's names the file
        print(f"pastil: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("pastil: interrupted; completed files are kept, partial ones removed", file=sys.stderr)
        return 130
    except Exception:  # anything else is pastil's bug: its traceback is what a report needs
        traceback.print_exc()
        print(f"pastil: this is a bug in pastil {__version__}, not in your input: {REPORT}", file=sys.stderr)
        return BUG_STATUS


if __name__ == "__main__":
    sys.exit(main())
