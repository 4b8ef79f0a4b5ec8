"""The grid of a sweep: blocks of tasks × learners × variants × seeds, the presets, and the resolved runs.

A grid is a tuple of :class:`Block` (the thesis grid needs three: Push and Lift with 20 seeds, Reuse with 10, the
5.3.3 ablations on Reuse). Resolving a grid gives one :class:`RunSpec` per run, carrying its fully resolved
:class:`pastil.config.run_config.RunConfig`, so a worker needs nothing but the spec and the spec's key names
exactly what the run computes.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

from pastil import config as cfgmod
from pastil.config.profiles import check_profile
from pastil.config.run_config import check_rounds
from pastil.config.variants import VARIANTS
from pastil.errors import ConfigError
from pastil.learning import LEARNERS
from pastil.tasks import TASKS

__all__ = ["Block", "Grid", "RunSpec", "PRESETS", "parse_seeds", "parse_names", "load_grid", "resolve_runs"]


def parse_seeds(text: str | int | Iterable[int]) -> tuple[int, ...]:
    """Seeds from ``"0-19"``, ``"0,3,5-7"``, ``7`` or a list of ints, in order, without duplicates.

    Raises
    ------
    pastil.errors.ConfigError
        A descending range (``"5-2"``), a negative seed, or text that is not integers and ranges.
    """
    if isinstance(text, bool):
        raise ConfigError(f"seeds must be integers or ranges like 0-19, got {text!r}")
    if isinstance(text, int):
        items: list[Any] = [text]
    elif isinstance(text, str):
        items = [part.strip() for part in text.split(",")]
    else:
        items = list(text)
    seeds: list[int] = []
    for item in items:
        if isinstance(item, str) and "-" in item.lstrip("-"):
            lo_text, _, hi_text = item.partition("-")
            lo, hi = _seed(lo_text, text), _seed(hi_text, text)
            if hi < lo:
                raise ConfigError(f"seed range {item!r} is descending; expected low-high with low <= high, e.g. 2-5")
            seeds.extend(range(lo, hi + 1))
        else:
            seeds.append(_seed(item, text))
    if not seeds:
        raise ConfigError("no seeds given; expected e.g. 0-19 or 0,3,5")
    return tuple(dict.fromkeys(seeds))


def _seed(item: Any, whole: Any) -> int:
    try:
        value = int(item) if not isinstance(item, bool) else None
    except (TypeError, ValueError):
        value = None
    if value is None or (isinstance(item, float) and item != value):
        raise ConfigError(f"seeds must be integers or ranges like 0-19, got {whole!r}")
    if value < 0:
        raise ConfigError(f"seeds must be >= 0, got {value} in {whole!r}")
    return value


def parse_names(text: str | Iterable[str], registry: Mapping[str, Any], kind: str) -> tuple[str, ...]:
    """Names from ``"push,lift"``, a list, or ``"all"`` (every registered name), checked against ``registry``."""
    items = [p.strip() for p in text.split(",")] if isinstance(text, str) else [str(p) for p in text]
    if items == ["all"]:
        return tuple(registry)
    unknown = [name for name in items if name not in registry]
    if unknown or not items:
        raise ConfigError(f"unknown {kind} {unknown or items}; expected some of: {', '.join(registry)}, or all")
    return tuple(dict.fromkeys(items))


@dataclass(frozen=True)
class Block:
    """One rectangular part of a grid: every combination of its tasks, learners, variants and seeds.

    Attributes
    ----------
    rounds : int or None
        Correction rounds; None for the task's default (10 for Push and Lift, 15 for Reuse).
    assignments : tuple of str
        ``key=value`` overrides of the run configuration, as ``--set``.
    profile : str
        The profile its runs are resolved under (:data:`pastil.config.profiles.PROFILES`).
    """

    tasks: tuple[str, ...]
    learners: tuple[str, ...] = LEARNERS.builtin
    variants: tuple[str, ...] = ("default",)
    seeds: tuple[int, ...] = (0,)
    rounds: int | None = None
    assignments: tuple[str, ...] = ()
    profile: str = "default"

    def __post_init__(self):
        check_profile(self.profile)
        object.__setattr__(self, "tasks", parse_names(self.tasks, TASKS, "task"))
        object.__setattr__(self, "learners", parse_names(self.learners, LEARNERS, "learner"))
        object.__setattr__(self, "variants", parse_names(self.variants, VARIANTS, "variant"))
        object.__setattr__(self, "seeds", parse_seeds(self.seeds))
        object.__setattr__(self, "assignments", tuple(self.assignments))
        check_rounds(self.rounds)


#: Keys of a block in a TOML grid file, to the :class:`Block` field they set.
_FILE_KEYS = {"tasks": "tasks", "learners": "learners", "variants": "variants", "seeds": "seeds",
              "rounds": "rounds", "set": "assignments", "profile": "profile"}


@dataclass(frozen=True)
class Grid:
    """A sweep's grid: the union of its blocks' runs."""

    blocks: tuple[Block, ...]

    def with_overrides(self, assignments: Iterable[str] = (), rounds: int | None = None,
                       profile: str | None = None) -> "Grid":
        """The grid with ``--set`` assignments appended to every block, and ``--rounds`` and ``--profile``
        replacing theirs."""
        assignments = tuple(assignments)
        return Grid(tuple(dataclasses.replace(b, assignments=b.assignments + assignments,
                                              rounds=b.rounds if rounds is None else rounds,
                                              profile=b.profile if profile is None else profile)
                          for b in self.blocks))

    def to_dict(self) -> dict[str, Any]:
        """The grid in the form of a grid file (stored in the manifest)."""
        def block(b: Block) -> dict[str, Any]:
            values = {key: getattr(b, field) for key, field in _FILE_KEYS.items()}
            return {k: list(v) if isinstance(v, tuple) else v for k, v in values.items() if v is not None}

        return {"block": [block(b) for b in self.blocks]}


#: Named grids. ``thesis``: the experiments of chapter 5 (Push and Lift, 4 learners, 20 seeds; Reuse, 4 learners,
#: 10 seeds; the ablations of 5.3.3 on Reuse with HA-PASTIL, 10 seeds). ``quick``: the same grid with two seeds (so
#: a spread and a Welch test exist), a few minutes on 2 cores.
PRESETS: dict[str, Grid] = {
    "thesis": Grid((
        Block(tasks=("push", "lift"), seeds=range(20)),
        Block(tasks=("reuse",), seeds=range(10)),
        Block(tasks=("reuse",), learners=("ha-pastil",),
              variants=("high-initial-stiffness", "no-stiffness-learning", "constant-stiffness-eval"),
              seeds=range(10)),
    )),
    "quick": Grid((
        Block(tasks=("push", "lift", "reuse"), seeds=(0, 1)),
        Block(tasks=("reuse",), learners=("ha-pastil",),
              variants=("high-initial-stiffness", "no-stiffness-learning", "constant-stiffness-eval"), seeds=(0, 1)),
    )),
}


def choose_grid(preset: str | None = None, grid_file: str | os.PathLike | None = None, **block: Any) -> Grid:
    """The grid of a sweep: a preset of :data:`PRESETS` by name, a grid file (:func:`load_grid`), or one block of
    the given :class:`Block` fields (``tasks`` at least); exactly one of the three.

    Raises
    ------
    pastil.errors.ConfigError
        None or more than one of the three, block fields beside a preset or file, an unknown preset.
    """
    if preset and grid_file:
        raise ConfigError("give --preset or --grid, not both")
    if (preset or grid_file) and block:
        raise ConfigError(f"--{'/--'.join(block)} cannot change a preset or grid file; use --set and --rounds")
    if preset:
        if preset not in PRESETS:
            raise ConfigError(f"unknown preset {preset!r}; expected one of: {', '.join(PRESETS)}")
        return PRESETS[preset]
    if grid_file:
        return load_grid(grid_file)
    if "tasks" not in block:
        raise ConfigError("give --preset NAME, --grid FILE, or --tasks (with --learners, --variants, --seeds)")
    return Grid((Block(**block),))


def load_grid(path: str | os.PathLike) -> Grid:
    """Read a TOML grid file: the keys of one block at the top level, or an array of ``[[block]]`` tables.

    Keys of a block: ``tasks``, ``learners``, ``variants`` (lists, comma-separated text or ``"all"``), ``seeds``
    (``"0-19"`` or a list of ints), ``rounds`` (int), ``set`` (list of ``"key=value"``).

    Raises
    ------
    pastil.errors.ConfigError
        An unreadable or invalid file, an unknown key (named, with the expected ones), or a bad value.
    """
    data = cfgmod.read_toml(path, "grid file")
    tables = data["block"] if set(data) == {"block"} and isinstance(data["block"], list) else [data]
    blocks = []
    for i, table in enumerate(tables):
        where = f"{os.fspath(path)}" + (f", block {i + 1}" if len(tables) > 1 else "")
        unknown = sorted(set(table) - set(_FILE_KEYS))
        if unknown:
            raise ConfigError(f"{where}: unknown grid key(s) {unknown}; expected some of: {', '.join(_FILE_KEYS)}")
        if "tasks" not in table:
            raise ConfigError(f"{where}: a block needs 'tasks'")
        sets = table.get("set", [])
        if not isinstance(sets, list) or not all(isinstance(s, str) for s in sets):
            raise ConfigError(f"{where}: 'set' must be a list of \"key=value\" strings, got {sets!r}")
        try:
            blocks.append(Block(**{_FILE_KEYS[k]: v for k, v in table.items()}))
        except ValueError as exc:
            raise ConfigError(f"{where}: {exc}") from None
    if not blocks:
        raise ConfigError(f"{os.fspath(path)}: no block in the grid file")
    return Grid(tuple(blocks))


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep, all a worker needs: its identity, its resolved configuration and its seed.

    ``key`` names the computation (Dask identifies tasks by key and would run identical keys once): task,
    learner, variant, seed and the hash of the resolved configuration.
    """

    task: str
    learner: str
    variant: str
    seed: int
    cfg: Any  # pastil.config.run_config.RunConfig
    config_hash: str

    @property
    def file_name(self) -> str:
        from pastil.run import run_file_name

        return run_file_name(self.task, self.learner, self.variant, self.seed)

    @property
    def key(self) -> str:
        return f"pastil-run-{self.task}-{self.learner}-{self.variant}-seed{self.seed}-{self.config_hash}"

    @property
    def stored_config(self) -> dict[str, Any]:
        """The ``config`` attribute its run file must hold (as JSON round-trips it)."""
        return json.loads(json.dumps(cfgmod.to_dict(self.cfg) | {"task_name": self.task,
                                                                  "learner_name": self.learner}))

    @property
    def executions(self) -> int:
        """Episodes the run executes (2 per round, the final one, the constant-stiffness ones): its cost."""
        return 2 * self.cfg.rounds + 1 + len(self.cfg.constant_stiffness_evaluations_n_per_m)


def config_hash(cfg: Any) -> str:
    """The first 12 hex digits of the SHA-256 of the resolved configuration's sorted JSON."""
    return hashlib.sha256(json.dumps(cfgmod.to_dict(cfg), sort_keys=True).encode()).hexdigest()[:12]


def resolve_runs(grid: Grid) -> list[RunSpec]:
    """Every run of ``grid``, in block order, each with its resolved configuration.

    Raises
    ------
    pastil.errors.ConfigError
        A bad override (named by :func:`pastil.config.run_config.resolve_config`), or two blocks giving the same
        (task, learner, variant, seed) different configurations (they would share one file).
    """
    from pastil.config.run_config import resolve_config

    runs: dict[str, RunSpec] = {}
    for block in grid.blocks:
        for task in block.tasks:
            for learner in block.learners:
                for variant in block.variants:
                    cfg = resolve_config(task, learner, variant, profile=block.profile,
                                         assignments=block.assignments, rounds=block.rounds)
                    digest = config_hash(cfg)
                    for seed in block.seeds:
                        spec = RunSpec(task, learner, variant, seed, cfg, digest)
                        seen = runs.setdefault(spec.file_name, spec)
                        if seen.config_hash != digest:
                            raise ConfigError(f"the grid gives {spec.file_name} two configurations "
                                             f"({seen.config_hash} and {digest}); a run has one file")
    return list(runs.values())
