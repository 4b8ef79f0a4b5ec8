"""Configuration: frozen dataclasses overridden from TOML and ``--set``, and what a run is configured by.

- :mod:`~pastil.config.settings`: the generic machinery (set by dotted key, parse by annotated type, to and from
  the JSON-able dict of a run file, TOML out), re-exported here, the face it has always had;
- :mod:`~pastil.config.run_config`: a run's :class:`~pastil.config.run_config.RunConfig`, resolved from the
  defaults, a profile, a variant, a TOML file and ``--set``;
- :mod:`~pastil.config.profiles`: every departure from the thesis as a named factor, and the two profiles;
- :mod:`~pastil.config.variants`: the ablations of section 5.3.3 and the rounds per task.

Nothing here loads the simulator (``pastil config`` and the analysis resolve configurations without PyBullet);
only ``run_config`` imports the registries of tasks, learners and teachers, so this package sits above them.
"""

from pastil.config.settings import (
    apply_overrides,
    check_range,
    from_dict,
    keys,
    load_toml,
    parse_assignments,
    read_toml,
    resolve,
    to_dict,
    to_toml,
    unit_of,
)

__all__ = ["parse_assignments", "read_toml", "load_toml", "apply_overrides", "resolve", "to_dict", "from_dict",
           "keys", "check_range", "to_toml", "unit_of"]
