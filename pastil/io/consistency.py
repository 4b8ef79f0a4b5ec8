"""The configuration-consistency rules: which settings of a run file depart from its profile, whether a stored
configuration is the one wanted, and the refusal of files that mix configurations or repeat a seed (what every
table, figure and claim reads through)."""

from __future__ import annotations

import functools
import json
import os
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

from pastil import config as cfgmod
from pastil.errors import DataFileError
from pastil.io.readers import damaged, open_run
from pastil.records import RunRecord


def changed_settings(run: RunRecord, profile: str = "default") -> dict[str, Any]:
    """The settings of a run (dotted keys) that differ from ``profile``'s configuration of its task, learner and
    variant, with their values. A key missing from an older file has its default."""
    return _departures(run.task, run.learner, run.variant, run.config, profile)


@functools.lru_cache(maxsize=None)
def _resolved_defaults(task: str, learner: str, variant: str, profile: str) -> tuple[tuple[str, Any], ...]:
    from pastil.config.run_config import resolve_config  # imports this module's readers' users: pastil.tasks, learners

    return tuple(_flat(cfgmod.to_dict(resolve_config(task, learner, variant, profile=profile))).items())


def _flat(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        out |= _flat(v, f"{prefix}{k}.") if isinstance(v, Mapping) else {f"{prefix}{k}": v}
    return out


def same_config(stored: Mapping[str, Any], wanted: Mapping[str, Any], task: str, learner: str) -> bool:
    """Whether a run file's stored ``config`` is the configuration ``wanted`` (both as JSON gives them back).

    A setting added to pastil after the file was written is missing from it; the file was made with that setting's
    default (a new setting's default keeps the behaviour from before it existed), so a missing key reads as its
    default for ``task`` and ``learner``, and a sweep or an attribution extended by a later pastil keeps its runs.
    """
    mine, theirs = _flat(stored), _flat(wanted)  # to_dict's values are JSON's: lists, not tuples
    defaults = dict(_resolved_defaults(task, learner, "default", "default"))
    return {k: mine.get(k, defaults.get(k)) for k in theirs} == theirs and mine.keys() <= theirs.keys()


def _departures(task: str, learner: str, variant: str, config: Mapping[str, Any], profile: str) -> dict[str, Any]:
    mine = _flat(config)
    return {k: mine[k] for k, v in _resolved_defaults(task, learner, variant, profile)
            if k in mine and mine[k] != v and k != "profile"}


@dataclass(frozen=True)
class RunConfiguration:
    """Which configuration a run file belongs to: its identity, its profile and what departs from that profile.

    Attributes
    ----------
    path : str
        The file.
    task, learner, variant : str
        Its cell.
    seed : int
        Its seed.
    profile : str
        The profile it was resolved under.
    settings : dict
        Dotted key -> value of every setting that differs from ``profile``'s configuration of its cell: what
        ``--set``, ``--rounds``, a TOML file or an attribution factor changed.
    """

    path: str
    task: str
    learner: str
    variant: str
    seed: int
    profile: str
    settings: dict[str, Any]


def read_configuration(path: str | os.PathLike) -> RunConfiguration:
    """The configuration of one run file, from its attributes alone (no array is read).

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`open_run`.
    """
    with open_run(path) as f, damaged(path):
        a = f.attrs
        task, learner, variant = str(a["task"]), str(a["learner"]), str(a["variant"])
        config = json.loads(a["config"])
        seed = int(a["seed"])
    profile = str(config.get("profile", "default"))
    try:
        settings = _departures(task, learner, variant, config, profile)
    except ValueError as exc:  # a plugin's task or learner that is not installed here
        raise DataFileError(f"{path}: {exc}") from None
    return RunConfiguration(str(path), task, learner, variant, seed, profile, settings)


#: How far files must agree, from the widest scope to the narrowest: (scope, what groups the files, which settings
#: must be equal within a group). A learner's own rates (``learner.*``) differ between learners by design (and
#: between the attribution's rate configurations), a task's settings between tasks.
_SCOPES = (
    ("every task", lambda c: (), lambda key: not key.startswith(("learner.", "task."))),
    ("one task", lambda c: (c.task,), lambda key: not key.startswith("learner.")),
    ("one cell", lambda c: (c.task, c.learner, c.variant), lambda key: True),
)


def check_one_configuration(paths: Iterable[str | os.PathLike]) -> list[RunConfiguration]:
    """Refuse run files that mix configurations or repeat a seed; what every table, figure and claim reads.

    Files of one experiment share a profile and every setting their user chose. Within one cell (task, learner,
    variant) every setting must agree; between learners of a task all but the learners' own rates
    (``learner.*``); between tasks all but those and the tasks' own settings (``task.*``). Two files of one cell
    and seed are a duplicate, never averaged.

    Returns
    -------
    list of RunConfiguration
        The files' configurations, in the order given.

    Raises
    ------
    pastil.errors.DataFileError
        One line naming the duplicate seed's two files, or the settings that differ with an example file of each.
    """
    configurations = [read_configuration(p) for p in paths]
    seen: dict[tuple[str, str, str, int], str] = {}
    for c in configurations:
        identity = (c.task, c.learner, c.variant, c.seed)
        if identity in seen:
            raise DataFileError(f"{seen[identity]} and {c.path} are both {'/'.join(identity[:3])} seed {c.seed}: "
                                "one file per configuration and seed (pass one experiment's folder)")
        seen[identity] = c.path
    for scope, group_of, compared in _SCOPES:
        groups: dict[tuple[str, ...], list[RunConfiguration]] = {}
        for c in configurations:
            groups.setdefault(group_of(c), []).append(c)
        for members in groups.values():
            first = members[0]
            for other in members[1:]:
                differing = _differing(first, other, compared)
                if differing:
                    keys = ", ".join(f"{k} {a} vs {b}" for k, a, b in differing[:3])
                    raise DataFileError(
                        f"run files of two configurations ({scope} must share its settings): {keys}"
                        f"{', ...' if len(differing) > 3 else ''} ({first.path} vs {other.path}); draw each "
                        "configuration from its own folder")
    return configurations


def _differing(a: RunConfiguration, b: RunConfiguration, compared) -> list[tuple[str, Any, Any]]:
    """(key, value in a, value in b) of the compared settings, the profile first; an unchanged setting reads as
    ``default``."""
    out = [("profile", a.profile, b.profile)] if a.profile != b.profile else []
    for key in sorted(k for k in a.settings.keys() | b.settings.keys() if compared(k)):
        va, vb = a.settings.get(key, "default"), b.settings.get(key, "default")
        if va != vb:
            out.append((key, va, vb))
    return out
