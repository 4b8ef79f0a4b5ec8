"""Registries by name that also find plugins: learners and tasks defined outside pastil, declared as entry points.

A distribution makes its learner usable by ``pastil run``, ``sweep`` and ``tune`` by declaring an entry point in
the group ``pastil.learners`` (tasks: ``pastil.tasks``), e.g. in its ``pyproject.toml``::

    [project.entry-points."pastil.learners"]
    my-learner = "my_package.learners:REGISTRATION"

where ``REGISTRATION`` is what the built-in registry holds for a name: a ``(class, configuration dataclass)`` pair,
the class built from an instance of the dataclass. The entry point's name is the learner's name.

Plugins are found through :func:`importlib.metadata.entry_points`, read afresh at every look-up: a package
installed while Python runs is seen at once, and nothing is imported before its name is used. Listing the names
(iterating the registry: ``--help``, error messages, ``all``) reads only the entry points' names. A name of the
package's own, or one added at run time (``LEARNERS["mine"] = ...``), shadows a plugin of the same name.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping, MutableMapping
from importlib.metadata import entry_points

from pastil.errors import PastilError


class PluginError(PastilError):
    """A plugin's entry point cannot be loaded, is ambiguous, or does not name a (class, dataclass) pair."""


class Registry(MutableMapping):
    """Name -> ``(class, configuration dataclass)``: the given entries, then the entry points of ``group``.

    Parameters
    ----------
    kind : str
        What the registry holds, for messages (``"learner"``, ``"task"``).
    group : str
        The entry-point group of its plugins (``"pastil.learners"``).
    entries : mapping
        The built-in entries, in the order the registry lists them.
    """

    def __init__(self, kind: str, group: str, entries: Mapping[str, tuple[type, type]]):
        self.kind = kind
        self.group = group
        self._entries = dict(entries)

    def __getitem__(self, name: str) -> tuple[type, type]:
        if name in self._entries:
            return self._entries[name]
        found = entry_points(group=self.group, name=name)
        if not found:
            raise KeyError(name)
        if len(found) > 1:
            values = ", ".join(ep.value for ep in found)
            raise PluginError(f"{len(found)} plugins register the {self.kind} {name!r} ({self.group}): {values}")
        (ep,) = found
        where = f"plugin {self.kind} {name!r} ({self.group}: {ep.value})"
        try:
            value = ep.load()
        except Exception as exc:  # a plugin's import may raise anything; name the plugin in one line
            raise PluginError(f"{where} cannot be loaded: {type(exc).__name__}: {' '.join(str(exc).split())}") \
                from exc
        if not (isinstance(value, tuple) and len(value) == 2 and callable(value[0])
                and isinstance(value[1], type) and dataclasses.is_dataclass(value[1])):
            raise PluginError(f"{where} is not a (class, configuration dataclass) pair: {value!r}")
        return value

    @property
    def builtin(self) -> tuple[str, ...]:
        """The package's own names (and those added at run time): the defaults of grids and the attribution, which
        reproduce the thesis whatever plugins are installed."""
        return tuple(self._entries)

    def __contains__(self, name: object) -> bool:
        # without loading: a broken plugin is "there", and fails by name when it is used
        return name in self._entries or bool(entry_points(group=self.group, name=name))

    def __iter__(self) -> Iterator[str]:
        plugins = (ep.name for ep in entry_points(group=self.group) if ep.name not in self._entries)
        yield from dict.fromkeys([*self._entries, *plugins])

    def __len__(self) -> int:
        return sum(1 for _ in self)

    def __setitem__(self, name: str, entry: tuple[type, type]) -> None:
        self._entries[name] = entry

    def __delitem__(self, name: str) -> None:
        del self._entries[name]

    def __repr__(self) -> str:
        return f"Registry({self.kind!r}, {self.group!r}, names={list(self)})"
