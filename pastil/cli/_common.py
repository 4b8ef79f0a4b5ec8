"""What every command's module shares: the options of a run, the parsing of seeds, the formatter that shows every
default, and the guarded import of the analysis."""

from __future__ import annotations

import argparse
from pathlib import Path

from pastil.errors import ConfigError, PastilError

DEFAULT_OUT = Path("data")


def seeds(text: str | None, default: tuple[int, ...] | None = None) -> tuple[int, ...] | None:
    """``--seeds`` of every command, in the syntax of :func:`pastil.experiments.sweep.grid.parse_seeds` (``0-19,3``);
    parsed here rather than by argparse, so that a bad value is one line like every other error."""
    from pastil.experiments.sweep.grid import parse_seeds

    return default if text is None else parse_seeds(text)


def one_seed(text: str) -> int:
    """``run --seed``: one seed, in the same syntax."""
    try:
        return int(text)  # a negative one is refused by the run, as from Python
    except ValueError:
        found = seeds(text)
    if len(found) != 1:
        raise ConfigError(f"a run has one seed, got {text!r}; for several: pastil sweep --seeds {text}")
    return found[0]


def analysis_module(module: str):
    """Import ``analysis.<module>``, refusing an ``analysis`` that is not pastil's (a user's own module of that name
    earlier on ``sys.path``), which would otherwise fail with a puzzling ImportError."""
    import importlib

    found = importlib.import_module("analysis")
    ours = Path(__file__).resolve().parents[2] / "analysis"
    where = Path(getattr(found, "__file__", None) or getattr(found, "__path__", ["?"])[0]).resolve()
    if where.parent != ours:
        raise PastilError(f"the module 'analysis' at {where} shadows pastil's analysis package ({ours}); "
                          "rename it or run from another folder")
    return importlib.import_module(f"analysis.{module}")


def check_gui(args: argparse.Namespace) -> None:
    """``--gui`` without a display fails here, in one line, before any progress is drawn; so do ``--speed``
    without ``--gui``, which it would not pace, and a ``--speed`` it refuses."""
    speed = getattr(args, "speed", None)
    if speed is not None and not args.gui:
        raise ConfigError("--speed paces the GUI; give it with --gui")
    if speed is not None:
        from pastil.gui.viewer import check_speed

        check_speed(speed)
    if args.gui:
        from pastil.sim.world import require_display

        require_display()


class Help(argparse.ArgumentDefaultsHelpFormatter):
    """Every option's default in its help, unless the help already says it or there is none to show."""

    def _get_help_string(self, action: argparse.Action) -> str:
        # by identity: a default of 0 is shown, though 0 == False
        shown = not any(action.default is nothing for nothing in (None, False, argparse.SUPPRESS))
        if not shown or action.default == [] or "(default" in (action.help or ""):
            return action.help or ""
        return super()._get_help_string(action)


def out_help(what: str, default: Path) -> str:
    return f"{what} (default: {default}, under the current folder)"


def command(sub: argparse._SubParsersAction, name: str, more: str = "") -> argparse.ArgumentParser:
    """The parser of command ``name``; its summary, from :data:`pastil.cli.COMMANDS`, is its entry in ``pastil
    --help`` and the first line of its own ``--help``, followed by ``more``."""
    from pastil.cli import COMMANDS

    line = COMMANDS[name][1]
    return sub.add_parser(name, help=line, description=f"{line} {more}".strip(), formatter_class=Help)


def profile_help() -> str:
    from pastil.config.profiles import PROFILES

    return "; ".join(f"{k}: {v}" for k, v in PROFILES.items())


def run_options(p: argparse.ArgumentParser) -> None:
    """The options that say which run: of ``run``, ``teach`` and ``config``."""
    from pastil.config.variants import VARIANTS
    from pastil.learning import LEARNERS
    from pastil.tasks import TASKS

    p.add_argument("task", help=f"one of: {', '.join(TASKS)}")
    p.add_argument("--learner", default="ha-pastil", help=f"one of: {', '.join(LEARNERS)}")
    p.add_argument("--rounds", type=int,
                   help="correction rounds, an integer >= 1 (default: 10 for push and lift, 15 for reuse)")
    p.add_argument("--variant", default="default", help=f"one of: {', '.join(VARIANTS)}")
    p.add_argument("--profile", default="default", help=f"whose side of every departure: {profile_help()}")
    p.add_argument("--config", type=Path, metavar="FILE",
                   help="a TOML file of configuration overrides (pastil config prints a complete one)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one setting (after --config), e.g. learner.alpha_n_per_m2=2000 or "
                        "task.oracle.max_force_n=100; pastil config lists every key")
