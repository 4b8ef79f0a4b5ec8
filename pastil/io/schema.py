"""The run file's layout: its schema version, the dataset names of a round's and a final group's arrays, their
units, and how a round's group is named. The writer and the readers share these; docs/dataset.md describes them for
readers with plain h5py."""

from __future__ import annotations

#: Version of the layout below; readers accept 1..SCHEMA_VERSION (see docs/dataset.md for the policy). Version 2:
#: the ``config`` holds the controller, the robot model and the profile, under which the stiffness (closed-loop
#: inertia), the features and ``w_p`` (DMP forcing) mean different things; a version-1 file was made with our
#: defaults of those and reads as such. Version 3: every execution's joint positions (``q_nc``, ``q_corr`` in a round,
#: ``q`` in ``final`` and each evaluation), which replay it; an older file reads with none (``None`` in the records).
SCHEMA_VERSION = 3


#: The first version whose executions carry their joint positions.
JOINTS_SINCE_VERSION = 3


#: The ``kind`` attribute of a run file.
KIND = "run"


POSE_UNITS = "m, m, m, rad, rad, rad"


#: The Panda's seven arm joints, then its two fingers.
JOINT_UNITS = "rad, rad, rad, rad, rad, rad, rad, m, m"


# dataset name in a round group -> (RoundRecord field, units)
ROUND_ARRAYS = {
    "xi_ref": ("xi_ref", POSE_UNITS),
    "xi_nc": ("xi_nc", POSE_UNITS),
    "xi_corr": ("xi_corr", POSE_UNITS),
    "stiffness": ("stiffness", "N/m"),
    "dK": ("dK", "N/m"),
    "dP": ("dP", POSE_UNITS),
    "segment": ("segment", "code"),
    "prev_segment": ("prev_segment", "code"),
    "dw_k": ("dw_k", "N/m"),
    "dw_p": ("dw_p", "m or rad"),
    "w_k": ("w_k", "N/m"),
    "w_p": ("w_p", "m or rad"),
    "oracle_force": ("oracle_force_n", "N"),
}


FINAL_ARRAYS = {"xi": ("xi", POSE_UNITS), "stiffness": ("stiffness", "N/m")}


# The joint positions of a round's and of a final group's executions (same dataset name as field); a record read
# from an older file has None, and a record built without them (a synthetic one) is written without them.
ROUND_JOINTS = ("q_nc", "q_corr")


FINAL_JOINTS = ("q",)


# Whole-array chunks up to this size: the arrays of a run are read whole, and one chunk compresses best.
WHOLE_CHUNK_BYTES = 1 << 20


def round_name(index: int) -> str:
    return f"round_{index:03d}"
