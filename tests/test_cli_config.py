"""Configuration you can see: ``pastil config`` prints TOML that ``--config`` reads back, every ``--set`` example of
the help and the docs is a real setting, and ``--help`` shows defaults and what each command does."""

from __future__ import annotations

import argparse
import re
import tomllib
from pathlib import Path

import pytest

from pastil import config as cfgmod
from pastil.cli import build_parser, main
from pastil.learning import LEARNERS
from pastil.run import resolve_config
from pastil.tasks import TASKS

ROOT = Path(__file__).resolve().parents[1]


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_config_prints_toml_that_config_reads_back_to_the_same_configuration(tmp_path, capsys):
    options = ["--learner", "pastil", "--variant", "constant-stiffness-eval", "--profile", "thesis"]
    assignments = ["task.oracle.max_force_n=100", "rounds=4"]
    assert main(["config", "lift", *options, *[a for s in assignments for a in ("--set", s)]]) == 0
    text = capsys.readouterr().out
    (tmp_path / "lift.toml").write_text(text)
    printed = resolve_config("lift", "pastil", "constant-stiffness-eval", profile="thesis", assignments=assignments)
    # read back alone, without the profile, variant and overrides that made it: the file says everything
    assert resolve_config("lift", "pastil", toml_path=tmp_path / "lift.toml") == printed
    assert printed.controller.max_spring_force_n is None  # the thesis's "no cap", which TOML writes "none"

    def flat(table, prefix=""):
        for key, value in table.items():
            yield from flat(value, f"{prefix}{key}.") if isinstance(value, dict) else [f"{prefix}{key}"]

    assert sorted(flat(tomllib.loads(text))) == sorted(cfgmod.keys(printed))  # every key
    lines = text.splitlines()
    comment = lines[lines.index("max_force_n = 100.0") - 1]
    assert comment.startswith("# default 148.5 N. ") and "Saturation of the force's norm" in comment


def test_config_refuses_an_unknown_key_in_one_line(capsys):
    assert main(["config", "push", "--set", "learner.alpha=2000"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("pastil: error: unknown configuration key 'learner.alpha'") and err.count("\n") == 1


def _examples() -> dict[str, str]:
    """Every ``KEY=VALUE`` a help text or a docs page offers for ``--set``, to where it appears."""
    found = {}
    for name, parser in _subcommands().items():
        for action in parser._actions:
            if action.dest == "set":
                found.update((m, f"pastil {name} --help") for m in re.findall(r"\b[a-z_]+(?:\.[a-z_0-9]+)+=\S+",
                                                                             action.help))
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]:
        text = page.read_text()
        found.update((m, page.name) for m in re.findall(r"--set[\s=]+([a-z_][\w.]*=[^\s`'\"]+)", text))
    with pytest.raises(ValueError) as refused:
        cfgmod.parse_assignments(["no-equals-sign"])
    found.update((m, "the --set error") for m in re.findall(r"e\.g\. ([\w.]+=[^\s)]+)", str(refused.value)))
    # "--set task.oracle.stiffness_n_per_m=..." is a placeholder, as is KEY=VALUE (upper case, not matched)
    return {example.rstrip(".,;)"): where for example, where in found.items() if not example.endswith("=...")}


def _accepted(example: str) -> bool:
    for task in TASKS:
        for learner in LEARNERS:
            try:
                resolve_config(task, learner, assignments=[example])
                return True
            except ValueError:
                continue
    return False


def test_every_set_example_in_the_help_and_the_docs_is_accepted():
    examples = _examples()
    assert {"task.oracle.max_force_n=100", "controller.inertia=unit", "task.duration_s=2.5"} <= set(examples)
    refused = {example: where for example, where in examples.items() if not _accepted(example)}
    assert not refused, f"--set examples that no task and learner accept: {refused}"


def test_help_shows_what_each_command_does_and_every_default():
    commands = _subcommands()
    assert {"run", "config", "inspect", "figures", "sweep", "tune", "study", "reproduce", "attribution",
            "bench"} <= set(commands)
    for name, parser in commands.items():
        assert parser.description and parser.description[0].isupper(), f"{name}: no description"
        # compared without white space, which the help's line wrapping adds
        assert "".join(parser.description.split()) in "".join(parser.format_help().split()), name
        for action in parser._actions:
            if action.option_strings and not any(action.default is x for x in (None, False, argparse.SUPPRESS)) \
                    and action.default != []:
                help_text = " ".join(parser._get_formatter()._expand_help(action).split())
                assert "default" in help_text, f"pastil {name} {action.option_strings[0]}: no default shown"
    run_help = " ".join(commands["run"].format_help().split())
    assert "(default: data/runs, under the current folder)" in run_help
    assert "(default: ha-pastil)" in run_help
    assert "several: pastil sweep --seeds) (default: 0)" in run_help  # a default of 0 is shown too
