"""``pastil config``: the configuration a run would use, as TOML that ``--config`` reads back."""

from __future__ import annotations

import argparse

from pastil import __version__
from pastil.cli._common import (
    command,
    run_options,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil config``: its options."""
    config = command(sub, "config", "Nothing is simulated.")
    run_options(config)
    config.set_defaults(func=main)



def main(args: argparse.Namespace) -> int:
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
