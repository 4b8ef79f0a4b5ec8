"""The physics engines by name: which class builds a :class:`pastil.sim.protocol.World`, chosen once from
:data:`ENGINES`.

``"pybullet"`` is the reference engine of the package and of every table; ``"mujoco"`` the second engine, the
optional ``mujoco`` extra. Each is imported only when asked for, so that choosing one never loads the other.
"""

from __future__ import annotations

import importlib

from pastil.errors import ConfigError
from pastil.sim.protocol import World

#: Engine name -> ``module:class`` of its world.
ENGINES: dict[str, str] = {
    "pybullet": "pastil.sim.world:World",
    "mujoco": "pastil.sim.mujoco_world:MujocoWorld",
}
#: The engine of a run that names none.
DEFAULT_ENGINE = "pybullet"


def world_class(engine: str) -> type[World]:
    """The world class of ``engine``; ConfigError naming the engines for an unknown name, and
    :class:`pastil.errors.MissingDependencyError` when its package is not installed (at the first world built)."""
    try:
        module, name = ENGINES[engine].split(":")
    except KeyError:
        raise ConfigError(f"unknown engine {engine!r}; expected one of: {', '.join(ENGINES)}") from None
    return getattr(importlib.import_module(module), name)
