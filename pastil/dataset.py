"""The run file: how a :class:`~pastil.records.RunRecord` lies in HDF5, and the reader API over it.

This is the only way anything reads or writes a pastil file; the modules behind it (:mod:`pastil.io`) are private,
and ``docs/dataset.md`` describes the layout for readers with plain h5py. Arrays are stored bit-for-bit (gzip +
shuffle + Fletcher-32, lossless), so a read gives back exactly what the run produced.

Examples
--------
>>> path = write_run("data/push_ha-pastil_default_s3.h5", record)   # doctest: +SKIP
>>> run = read_run(path)                                              # doctest: +SKIP
>>> costs_table([path]).query("component == 'total'")                 # doctest: +SKIP
"""

from pastil.io.consistency import (
    RunConfiguration,
    changed_settings,
    check_one_configuration,
    read_configuration,
    same_config,
)
from pastil.io.frames import costs_table, rounds_table
from pastil.io.inspect import folder_summary, folder_summary_data, summary, summary_data
from pastil.io.readers import (
    open_run,
    read_evaluations,
    read_final,
    read_round,
    read_run,
    read_schema_version,
    read_task,
    read_time,
    run_identity,
)
from pastil.io.schema import JOINT_UNITS, JOINTS_SINCE_VERSION, KIND, POSE_UNITS, SCHEMA_VERSION
from pastil.io.studies import StudyData, read_study, study_name, write_study
from pastil.io.writer import write_run

__all__ = ["SCHEMA_VERSION", "JOINTS_SINCE_VERSION", "KIND", "write_run", "read_run", "open_run", "read_schema_version",
           "run_identity", "read_time", "read_round",
           "read_final", "read_evaluations", "read_task", "costs_table", "rounds_table", "summary", "changed_settings",
           "RunConfiguration", "read_configuration", "check_one_configuration", "same_config",
           "StudyData", "read_study", "write_study", "study_name",
           # the facts of ``pastil inspect``, for the command line; and the units of the layout
           "summary_data", "folder_summary", "folder_summary_data", "POSE_UNITS", "JOINT_UNITS"]
