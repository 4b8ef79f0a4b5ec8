"""The appendix studies' files: one flat layout (datasets, one group deep) that every study writes and its figures
read."""

from __future__ import annotations

import dataclasses
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import h5py
import numpy as np

from pastil.io.provenance import atomic_h5, open_checked, stamp
from pastil.io.readers import damaged
from pastil.sim.engines import DEFAULT_ENGINE


@dataclass(frozen=True)
class StudyData:
    """The content of an appendix study's file (:mod:`pastil.studies`): its name, configuration and arrays.

    Attributes
    ----------
    name : str
        The study's name (``pastil study NAME``).
    config : dict
        Its configuration, as stored.
    arrays : dict of str to ndarray
        The file's top-level datasets, by name.
    groups : dict of str to dict of str to ndarray
        The datasets of each top-level group, by group and name (``dmp-increments`` keeps one group per
        trajectory); empty for a flat study.
    """

    name: str
    config: dict[str, Any]
    arrays: dict[str, np.ndarray]
    groups: dict[str, dict[str, np.ndarray]] = dataclasses.field(default_factory=dict)

    @property
    def engine(self) -> str:
        """The physics engine the study simulated in: its configuration's ``engine``, or the default engine for a
        file written before studies took one (and for a study that simulates nothing)."""
        return str(self.config.get("engine", DEFAULT_ENGINE))

    @property
    def profile(self) -> str:
        """The profile whose control law and robot the study simulated under: its configuration's ``profile``, or
        ours for a file written before studies took one (and for a study that simulates nothing)."""
        return str(self.config.get("profile", "default"))


def read_study(path: str | os.PathLike, max_schema_version: int = 1) -> StudyData:
    """Read a study file's datasets, top-level and one group deep (each study's are listed in its module's
    ``run``; their units are in the names, e.g. ``t_s``, ``force_n``).

    Raises
    ------
    pastil.errors.DataFileError
        Missing, partial, corrupt, foreign, not a study file, or of a schema newer than ``max_schema_version``.
    """
    with open_checked(path, kind="study", max_schema_version=max_schema_version) as f, damaged(path):
        config = json.loads(f.attrs["config"])
        groups = {name: _datasets(g) for name, g in f.items() if isinstance(g, h5py.Group)}
        return StudyData(name=str(config["study"]), config=config, arrays=_datasets(f), groups=groups)


def write_study(path: str | os.PathLike, config: Mapping[str, Any],
                arrays: Mapping[str, np.ndarray | Mapping[str, np.ndarray]], *, schema_version: int,
                force: bool = False, compress: bool = False) -> Path:
    """Write one appendix study's file atomically, in the layout :func:`read_study` reads.

    Parameters
    ----------
    path : path
        Destination ``<out_dir>/<name>.h5``; its folder is created.
    config : mapping
        The study's configuration, stored as the file's ``config``; ``config["study"]`` is its name
        (:func:`study_name`).
    arrays : mapping
        Top-level datasets by name; a mapping as a value is a group of datasets one level deep.
    schema_version : int
        The version of the study's own layout, which its figure functions check.
    force : bool
        Overwrite an existing file. Without it an existing file is refused and left untouched.
    compress : bool
        Store every dataset with gzip and shuffle (lossless), for large arrays such as images.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    pastil.errors.OutputExistsError
        ``path`` exists and ``force`` is False.
    pastil.errors.WriteError
        The file cannot be written; the study is then kept in a rescue folder if one has room, as a run is.
    """
    path = Path(path)
    options = {"compression": "gzip", "shuffle": True} if compress else {}
    with atomic_h5(path, force=force, result="the study") as f:
        stamp(f, kind="study", schema_version=schema_version, config=dict(config))
        for name, value in arrays.items():
            if isinstance(value, Mapping):
                g = f.create_group(name)
                for inner, array in value.items():
                    g.create_dataset(inner, data=array, **options)
            else:
                f.create_dataset(name, data=value, **options)
    return path


def study_name(path: str | os.PathLike) -> str:
    """The name of the study a complete pastil study file holds.

    Any schema version is accepted here: each study's figure functions refuse the versions they cannot read.

    Raises
    ------
    pastil.errors.DataFileError
        ``path`` is missing, partial, corrupt, foreign or not a study file (one line naming why).
    """
    with open_checked(path, kind="study", max_schema_version=sys.maxsize) as f:
        return str(json.loads(f.attrs["config"])["study"])


def _datasets(g: h5py.Group) -> dict[str, np.ndarray]:
    return {name: ds[()] for name, ds in g.items() if isinstance(ds, h5py.Dataset)}
