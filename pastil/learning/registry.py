"""Learners by name, each with a frozen configuration dataclass that can be overridden field by field.

Besides the package's own, a name may be a plugin's: an entry point of the group ``pastil.learners``
(:mod:`pastil.plugins`).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Mapping

from pastil.errors import ConfigError
from pastil.learning.baselines import MeanVar, MeanVarConfig, PositionOnly, PositionOnlyConfig
from pastil.learning.ha_pastil import HaPastil, HaPastilConfig
from pastil.learning.learners import Learner
from pastil.learning.pastil import Pastil, PastilConfig
from pastil.plugins import Registry

#: Learner name -> (class, configuration class): the package's four, then the plugins' (``pastil.learners``).
LEARNERS = Registry("learner", "pastil.learners", {
    "pastil": (Pastil, PastilConfig),
    "ha-pastil": (HaPastil, HaPastilConfig),
    "position-only": (PositionOnly, PositionOnlyConfig),
    "mean-var": (MeanVar, MeanVarConfig),
})


def _entry(name: str) -> tuple[type, type]:
    if name not in LEARNERS:
        raise ConfigError(f"unknown learner {name!r}; expected one of: {', '.join(LEARNERS)}")
    return LEARNERS[name]


def learner_config(name: str, overrides: Mapping[str, Any] | None = None) -> Any:
    """The default configuration of learner ``name`` with fields replaced by ``overrides``."""
    config_cls = _entry(name)[1]
    overrides = dict(overrides or {})
    fields = {f.name for f in dataclasses.fields(config_cls)}
    unknown = sorted(set(overrides) - fields)
    if unknown:
        raise ConfigError(f"unknown field(s) {unknown} for learner {name!r}; "
                         f"expected some of: {', '.join(sorted(fields))}")
    return dataclasses.replace(config_cls(), **overrides)


def make_learner(name: str, config: Any = None) -> Learner:
    """A fresh learner ``name``; ``config`` is None, its configuration dataclass, or a dict of overrides."""
    cls, config_cls = _entry(name)
    if config is None or isinstance(config, Mapping):
        config = learner_config(name, config)
    elif not isinstance(config, config_cls):
        raise ValueError(f"expected a {config_cls.__name__} or a dict for learner {name!r}, "
                         f"got {type(config).__name__}")
    return cls(config)
