"""The physics engines by name: which class builds a :class:`pastil.sim.protocol.World`, chosen once from
:data:`ENGINES`.

``"pybullet"`` is the reference engine of the package and of every table; ``"mujoco"`` the second engine, the
optional ``mujoco`` extra. Each is imported only when asked for, so that choosing one never loads the other.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import importlib.util

from pastil.errors import ConfigError
from pastil.sim.protocol import World

#: Engine name -> ``module:class`` of its world.
ENGINES: dict[str, str] = {
    "pybullet": "pastil.sim.world:World",
    "mujoco": "pastil.sim.mujoco_world:MujocoWorld",
}
#: The engine of a run that names none, and of a file written before runs named one.
DEFAULT_ENGINE = "pybullet"
#: The engine of the GUI (``--gui``, ``pastil teach``, the replays): PyBullet's own window draws its world.
GUI_ENGINE = "pybullet"


def check_engine(engine: str) -> None:
    """ConfigError naming the engines for a name not in :data:`ENGINES` (nothing is imported)."""
    if engine not in ENGINES:
        raise ConfigError(f"unknown engine {engine!r}; expected one of: {', '.join(ENGINES)}")


def check_gui_engine(engine: str, needed_by: str) -> None:
    """ConfigError, in one line, when ``needed_by`` (``--gui``, ``pastil teach``) is asked of another engine than the
    GUI's."""
    if engine != GUI_ENGINE:
        raise ConfigError(f"{needed_by} shows {GUI_ENGINE}'s world only; run it with engine={GUI_ENGINE} "
                          f"(got engine={engine})")


def installed_engines() -> tuple[str, ...]:
    """The engines of :data:`ENGINES` whose package is installed (none is imported), the reference engine first."""
    return tuple(e for e in ENGINES if e == DEFAULT_ENGINE or importlib.util.find_spec(e) is not None)


def engine_version(engine: str) -> str:
    """The installed version of ``engine``'s package (each engine's distribution is named as the engine), for the
    provenance of a run file."""
    check_engine(engine)
    return importlib.metadata.version(engine)


def world_class(engine: str) -> type[World]:
    """The world class of ``engine``; ConfigError naming the engines for an unknown name, and
    :class:`pastil.errors.MissingDependencyError` when its package is not installed (at the first world built)."""
    check_engine(engine)
    module, name = ENGINES[engine].split(":")
    return getattr(importlib.import_module(module), name)
