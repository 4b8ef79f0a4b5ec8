"""Configuration as nested frozen dataclasses, overridden from a TOML file and ``--set key=value`` strings.

The machinery is generic: a task or learner defines its own frozen dataclass (units in the field names,
ranges checked in ``__post_init__``); this module only sets fields by dotted key, parses values by the
field's annotated type, and converts a configuration to and from the JSON-able dict stored in run files.

Supported field types: ``float``, ``int``, ``bool``, ``str``, ``tuple[float, ...]``, ``tuple[int, ...]``,
fixed-length tuples such as ``tuple[float, float, float]``, ``X | None`` of those, and nested dataclasses.
NaN and infinity are refused everywhere: a configuration is a set of finite physical quantities.

Examples
--------
With module-level dataclasses ``Run(rounds: int = 10, learner: Learner = Learner())`` and
``Learner(alpha: float = 1.0)``::

    cfg = resolve(Run(), toml_path="push.toml", assignments=["learner.alpha=2.5", "rounds=12"])
    # Run(rounds=12, learner=Learner(alpha=2.5))
    assert from_dict(Run, json.loads(json.dumps(to_dict(cfg)))) == cfg
"""

from __future__ import annotations

import dataclasses
import difflib
import inspect
import json
import math
import os
import re
import tomllib
import types
import typing
from typing import Any, Iterable, Mapping, TypeVar

from pastil.errors import ConfigError

__all__ = [
    "parse_assignments",
    "read_toml",
    "load_toml",
    "apply_overrides",
    "resolve",
    "to_dict",
    "from_dict",
    "keys",
    "check_range",
    "to_toml",
    "unit_of",
]

C = TypeVar("C")

_TRUE = {"true", "yes", "on", "1"}
_FALSE = {"false", "no", "off", "0"}


def parse_assignments(items: Iterable[str]) -> dict[str, str]:
    """Split ``--set`` strings ``"key=value"`` into a dict of dotted key to raw text (later ones win).

    Raises
    ------
    pastil.errors.ConfigError
        An item without ``=`` or with an empty key.
    """
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ConfigError(f"--set expects key=value (e.g. task.duration_s=2.5), got {item!r}")
        out[key] = value.strip()
    return out


def read_toml(path: str | os.PathLike, what: str) -> dict[str, Any]:
    """The tables of a TOML file; an unreadable or invalid file is a one-line ConfigError naming it as ``what``."""
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {os.fspath(path)}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{os.fspath(path)}: invalid TOML ({exc})") from None


def load_toml(path: str | os.PathLike) -> dict[str, Any]:
    """Read a TOML file into a flat dict of dotted keys (``[learner] alpha = 2.5`` -> ``learner.alpha``).

    Raises
    ------
    pastil.errors.ConfigError
        The file cannot be read or is not valid TOML (the message names the file).
    """
    data = read_toml(path, "configuration file")

    flat: dict[str, Any] = {}

    def walk(table: Mapping[str, Any], prefix: str) -> None:
        for key, value in table.items():
            if isinstance(value, dict):
                walk(value, f"{prefix}{key}.")
            else:
                flat[f"{prefix}{key}"] = value

    walk(data, "")
    return flat


def apply_overrides(cfg: C, overrides: Mapping[str, Any], *, from_text: bool = False) -> C:
    """Return a copy of ``cfg`` with the dotted keys of ``overrides`` set.

    Parameters
    ----------
    cfg : dataclass instance
        The configuration to start from (nested frozen dataclasses).
    overrides : mapping of str to value
        Dotted key (``"task.oracle.max_force_n"``) to value.
    from_text : bool
        Values are command-line text (``"2.5"``, ``"true"``, ``"1,2,3"``) parsed by the field's type;
        otherwise they are typed values (from TOML or JSON) checked against it.

    Raises
    ------
    pastil.errors.ConfigError
        An unknown key (with the valid keys nearby), a value of the wrong type (key, expected type, value),
        a NaN or infinite number, or a range check of a dataclass's ``__post_init__`` (one line each).
    """
    nested: dict[str, Any] = {}
    for key, value in overrides.items():
        node = nested
        parts = key.split(".")
        for part in parts[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ConfigError(f"configuration key {key!r} conflicts with {part!r} set as a value")
            node = child
        if isinstance(node.get(parts[-1]), dict):
            raise ConfigError(f"configuration key {key!r} names a group of settings, not one setting")
        node[parts[-1]] = _Raw(value, from_text)
    return _replace(cfg, nested, "")


def resolve(default: C, *, toml_path: str | os.PathLike | None = None, assignments: Iterable[str] = ()) -> C:
    """The configuration a run uses: ``default``, then the TOML file, then ``--set`` assignments.

    Parameters
    ----------
    default : dataclass instance
        The task's and learner's defaults.
    toml_path : path, optional
        A TOML file of overrides (tables for nested groups).
    assignments : iterable of str
        ``key=value`` strings from ``--set``; they win over the file.
    """
    cfg = default
    if toml_path is not None:
        cfg = apply_overrides(cfg, load_toml(toml_path))
    return apply_overrides(cfg, parse_assignments(assignments), from_text=True)


def to_dict(cfg: Any) -> dict[str, Any]:
    """The configuration as a JSON-able dict (tuples become lists, nested dataclasses dicts)."""
    if not (dataclasses.is_dataclass(cfg) and not isinstance(cfg, type)):
        raise ValueError(f"expected a dataclass instance, got {type(cfg).__name__}")

    def plain(value: Any) -> Any:
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
        if isinstance(value, tuple):
            return [plain(v) for v in value]
        return value

    return plain(cfg)


def from_dict(template: type[C] | C, data: Mapping[str, Any]) -> C:
    """Rebuild a configuration from :func:`to_dict` output (e.g. the ``config`` stored in a run file).

    Parameters
    ----------
    template : dataclass type or instance
        The type to build, or an instance whose nested field values give the nested types (needed when a
        field is annotated with a base class and holds a task-specific subclass).
    data : mapping
        Nested dict of values. Keys missing from it keep the template's (or the field's) default, so a file
        written before a parameter was added still loads; unknown keys are refused.
    """
    if isinstance(template, type):
        if not dataclasses.is_dataclass(template):
            raise ValueError(f"expected a dataclass type, got {template.__name__}")
        return _build(template, data, "")
    return _replace(template, _raw_tree(data), "")


def keys(cfg: Any) -> list[str]:
    """Every settable dotted key of a configuration (type or instance), in field order."""
    out: list[str] = []
    for f, hint in _fields(cfg):
        inner = None if isinstance(cfg, type) else getattr(cfg, f.name)
        if not dataclasses.is_dataclass(inner):
            inner = _dataclass_in(hint)
        if inner is not None:
            out.extend(f"{f.name}.{k}" for k in keys(inner))
        else:
            out.append(f.name)
    return out


def check_range(name: str, value: float, *, low: float | None = None, high: float | None = None,
                low_inclusive: bool = True, high_inclusive: bool = True) -> None:
    """Raise ``ConfigError("name must be in [low, high], got value")`` when ``value`` is outside the range.

    Meant for a configuration dataclass's ``__post_init__``.
    """
    too_low = low is not None and (value < low if low_inclusive else value <= low)
    too_high = high is not None and (value > high if high_inclusive else value >= high)
    if too_low or too_high:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        brackets = ("[" if low_inclusive and low is not None else "(") + lo + ", " + hi + (
            "]" if high_inclusive and high is not None else ")")
        raise ConfigError(f"{name} must be in {brackets}, got {value!r}")


#: Unit of a field from its name's suffix (the convention of every configuration dataclass), longest first.
_UNIT_SUFFIXES = (
    ("_nms_per_rad", "N m s/rad"), ("_nm_per_rad", "N m/rad"), ("_n_s_per_m", "N s/m"), ("_n_per_m2", "N/m^2"),
    ("_n_per_m", "N/m"), ("_n_m", "N m"), ("_m2", "m^2"), ("_kg", "kg"), ("_rad", "rad"), ("_m", "m"), ("_s", "s"),
    ("_n", "N"),
)


def unit_of(name: str) -> str:
    """The unit a field name declares by its suffix (``max_force_n`` -> ``"N"``), or ``""`` when it has none."""
    return next((unit for suffix, unit in _UNIT_SUFFIXES if name.endswith(suffix)), "")


def to_toml(cfg: Any, default: Any = None) -> str:
    """The configuration as a TOML document that :func:`resolve` reads back to ``cfg``, every key commented.

    Parameters
    ----------
    cfg : dataclass instance
        The configuration to write (nested frozen dataclasses).
    default : dataclass instance, optional
        The same configuration at its defaults; each key's comment then gives its default value.

    Returns
    -------
    str
        Scalars of a group before its sub-tables (``[task.oracle]``); above each key, a comment of its default, its
        unit (from the name's suffix) and the first sentence of its docstring entry. ``None``, which TOML
        cannot express, is written ``"none"``, as on the command line.
    """
    lines: list[str] = []
    _toml_group(cfg, default, "", lines)
    return "\n".join(lines).lstrip("\n") + "\n"


def _toml_group(cfg: Any, default: Any, prefix: str, lines: list[str]) -> None:
    groups = []
    described = _attribute_docs(type(cfg))
    for f, _ in _fields(cfg):
        value = getattr(cfg, f.name)
        ref = None if default is None else getattr(default, f.name)
        if dataclasses.is_dataclass(value):
            groups.append((f.name, value, ref))
            continue
        unit = f" {unit_of(f.name)}" if unit_of(f.name) else ""
        note = [f"default {_toml_value(ref)}{unit}" if default is not None else unit.strip(), described.get(f.name)]
        if any(note):
            lines.append("# " + ". ".join(n for n in note if n))
        lines.append(f"{f.name} = {_toml_value(value)}")
    for name, value, ref in groups:
        lines += ["", f"[{prefix}{name}]"]
        _toml_group(value, ref, f"{prefix}{name}.", lines)


def _toml_value(value: Any) -> str:
    if value is None:
        return '"none"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a TOML basic string
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise ValueError(f"cannot write {value!r} ({type(value).__name__}) as TOML")


def _attribute_docs(cls: type) -> dict[str, str]:
    """Field name -> first sentence of its entry under ``Attributes`` in the numpydoc of ``cls`` or a base."""
    entries: dict[str, list[str]] = {}
    for klass in reversed(cls.__mro__):
        doc = inspect.cleandoc(klass.__doc__ or "").splitlines()
        if "Attributes" not in doc:
            continue
        text: list[str] = []
        for line in doc[doc.index("Attributes") + 2:]:
            if line and not line.startswith(" "):
                if " : " not in line:
                    break  # the next section
                text = []  # shared by the names of a "a, b : float" entry
                entries.update((name.strip(), text) for name in line.split(" : ")[0].split(","))
            else:
                text.append(line.strip())
    # a sentence ends at a full stop before a capital ("eq. 2.2" does not end one)
    return {name: re.split(r"\.\s+(?=[A-Z])", " ".join(text).strip())[0].rstrip(".") for name, text in entries.items()}


# --------------------------------------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class _Raw:
    """A leaf value and whether it is command-line text."""

    value: Any
    from_text: bool


class _NotFinite(ConfigError):
    """A NaN or infinite number, reported as such rather than as a type mismatch."""


def _raw_tree(data: Mapping[str, Any]) -> dict[str, Any]:
    return {k: _raw_tree(v) if isinstance(v, Mapping) else _Raw(v, False) for k, v in data.items()}


def _fields(cfg: Any) -> list[tuple[dataclasses.Field, Any]]:
    cls = cfg if isinstance(cfg, type) else type(cfg)
    try:
        hints = typing.get_type_hints(cls)
    except NameError as exc:
        raise ConfigError(
            f"cannot resolve the field types of {cls.__name__} ({exc}); define it at module level"
        ) from None
    return [(f, hints[f.name]) for f in dataclasses.fields(cls) if f.init]


def _dataclass_in(hint: Any) -> type | None:
    """The dataclass type of a field annotated ``D`` or ``D | None``, else None."""
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        return hint
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if _is_union(hint) and len(args) == 1:
        return _dataclass_in(args[0])
    return None


def _is_union(hint: Any) -> bool:
    return typing.get_origin(hint) in (typing.Union, types.UnionType)


def _unknown(key: str, prefix: str, valid: list[str]) -> ConfigError:
    full = prefix + key
    close = difflib.get_close_matches(key, valid, n=3, cutoff=0.6)
    hint = f"; did you mean {' or '.join(repr(prefix + c) for c in close)}?" if close else ""
    where = f"under '{prefix[:-1]}'" if prefix else "at the top level"
    return ConfigError(f"unknown configuration key {full!r}{hint} (valid {where}: {', '.join(valid)})")


def _post_init_errors(cls: type, prefix: str, make: Any) -> Any:
    try:
        return make()
    except (ValueError, TypeError) as exc:
        where = prefix[:-1] if prefix else cls.__name__
        message = " ".join(str(exc).split())
        raise ConfigError(f"{where}: {message}") from None


def _replace(cfg: C, tree: Mapping[str, Any], prefix: str) -> C:
    fields = dict((f.name, hint) for f, hint in _fields(cfg))
    changes: dict[str, Any] = {}
    for key, sub in tree.items():
        if key not in fields:
            raise _unknown(key, prefix, list(fields))
        current = getattr(cfg, key)
        nested_type = _dataclass_in(fields[key])
        is_group = nested_type is not None or dataclasses.is_dataclass(current)
        if isinstance(sub, dict):
            if not is_group:
                raise ConfigError(f"configuration key {prefix + key!r} is a single setting, not a group")
            # an optional group that is None starts from its defaults
            start = _build(nested_type, {}, prefix + key + ".") if current is None else current
            changes[key] = _replace(start, sub, prefix + key + ".")
        else:
            if is_group:
                inner = current if current is not None else nested_type
                raise ConfigError(
                    f"configuration key {prefix + key!r} is a group of settings; set one of "
                    + ", ".join(f"{prefix}{key}.{k}" for k in keys(inner))
                )
            changes[key] = _coerce(fields[key], sub.value, prefix + key, sub.from_text)
    if not changes:
        return cfg
    return _post_init_errors(type(cfg), prefix, lambda: dataclasses.replace(cfg, **changes))


def _build(cls: type[C], data: Mapping[str, Any], prefix: str) -> C:
    if not isinstance(data, Mapping):
        raise ConfigError(f"configuration key {prefix[:-1]!r} is a group of settings, got {data!r}")
    fields = dict((f.name, (f, hint)) for f, hint in _fields(cls))
    for key in data:
        if key not in fields:
            raise _unknown(key, prefix, list(fields))
    kwargs: dict[str, Any] = {}
    for name, (f, hint) in fields.items():
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(f"configuration key {prefix + name!r} is missing and has no default")
            continue
        nested_type = _dataclass_in(hint)
        value = data[name]
        if nested_type is not None and value is not None:
            kwargs[name] = _build(nested_type, value, prefix + name + ".")
        else:
            kwargs[name] = _coerce(hint, value, prefix + name, False)
    return _post_init_errors(cls, prefix, lambda: cls(**kwargs))


def _type_name(hint: Any) -> str:
    if isinstance(hint, type):
        return hint.__name__
    return str(hint).replace("typing.", "")


def _coerce(hint: Any, value: Any, key: str, from_text: bool) -> Any:
    """Check (typed) or parse (text) ``value`` for a field annotated ``hint``."""

    def wrong() -> ConfigError:
        shown = repr(value)
        return ConfigError(f"configuration key {key!r} expects {_type_name(hint)}, got {shown}")

    if _is_union(hint):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        # TOML has no null: "none" there is the same spelling as on the command line (to_toml writes it)
        if type(None) in typing.get_args(hint) and (
            value is None or ((from_text or isinstance(value, str)) and str(value).strip().lower() in ("none", "null"))
        ):
            return None
        for arg in args:
            try:
                return _coerce(arg, value, key, from_text)
            except _NotFinite:
                raise
            except ValueError:
                continue
        raise wrong()

    origin = typing.get_origin(hint)
    if origin is tuple:
        args = typing.get_args(hint)
        if from_text:
            text = str(value).strip()
            if text[:1] in "[(" and text[-1:] in "])":
                text = text[1:-1]
            items: list[Any] = [s.strip() for s in text.split(",") if s.strip()]
        elif isinstance(value, (list, tuple)):
            items = list(value)
        else:
            raise wrong()
        if len(args) == 2 and args[1] is Ellipsis:
            elem_types = [args[0]] * len(items)
        else:
            elem_types = list(args)
            if len(items) != len(elem_types):
                raise ConfigError(
                    f"configuration key {key!r} expects {len(elem_types)} values ({_type_name(hint)}), "
                    f"got {len(items)}: {value!r}"
                )
        try:
            return tuple(_coerce(t, v, key, from_text) for t, v in zip(elem_types, items))
        except _NotFinite:
            raise
        except ValueError:
            raise wrong() from None

    if hint is bool:
        if from_text:
            text = str(value).strip().lower()
            if text in _TRUE:
                return True
            if text in _FALSE:
                return False
            raise wrong()
        if isinstance(value, bool):
            return value
        raise wrong()

    if hint is int:
        if from_text:
            try:
                return int(str(value).strip())
            except ValueError:
                raise wrong() from None
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise wrong()

    if hint is float:
        if from_text:
            try:
                number = float(str(value).strip())
            except ValueError:
                raise wrong() from None
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            number = float(value)
        else:
            raise wrong()
        if not math.isfinite(number):
            raise _NotFinite(f"configuration key {key!r} must be a finite number, got {value!r}")
        return number

    if hint is str:
        if from_text or isinstance(value, str):
            return str(value)
        raise wrong()

    raise ConfigError(f"configuration key {key!r} has a field type pastil cannot set: {_type_name(hint)}")
