"""The thesis's tasks, registered by name: ``push`` (4.3), ``lift`` (4.4), ``reuse`` (4.5).

Besides these, a name may be a plugin's: an entry point of the group ``pastil.tasks`` (:mod:`pastil.plugins`).
"""

from __future__ import annotations

from pastil.errors import ConfigError
from pastil.plugins import Registry
from pastil.tasks.base import Scene, Task
from pastil.tasks.lift import LiftConfig, LiftTask
from pastil.tasks.push import PushConfig, PushTask
from pastil.tasks.reuse import ReuseConfig, ReuseTask

#: Task name -> (task class, its configuration dataclass): the thesis's three, then the plugins' (``pastil.tasks``).
TASKS = Registry("task", "pastil.tasks", {
    "push": (PushTask, PushConfig),
    "lift": (LiftTask, LiftConfig),
    "reuse": (ReuseTask, ReuseConfig),
})


def make_task(name: str, config=None) -> Task:
    """The task called ``name``, with its default configuration unless one is given."""
    if name not in TASKS:
        raise ConfigError(f"unknown task {name!r}; expected one of: {', '.join(TASKS)}")
    cls, config_cls = TASKS[name]
    return cls(config if config is not None else config_cls())


__all__ = ["TASKS", "make_task", "Scene", "Task", "LiftConfig", "PushConfig", "ReuseConfig"]
