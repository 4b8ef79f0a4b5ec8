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


# dataset name in a round group -> (where it lies in a RoundRecord, units): ``part.field`` of its executions (``nc``,
# ``corr``) or its ``update``, or a field of the round. The reference and the stiffness are stored once, the ξ_nc's:
# a round's two executions share them (and its draws).
ROUND_ARRAYS = {
    "xi_ref": ("nc.reference", POSE_UNITS),
    "xi_nc": ("nc.pose", POSE_UNITS),
    "xi_corr": ("corr.pose", POSE_UNITS),
    "stiffness": ("nc.stiffness", "N/m"),
    "dK": ("update.dK", "N/m"),
    "dP": ("update.dP", POSE_UNITS),
    "segment": ("update.segment", "code"),
    "prev_segment": ("update.prev_segment", "code"),
    "dw_k": ("update.dw_k", "N/m"),
    "dw_p": ("update.dw_p", "m or rad"),
    "w_k": ("w_k", "N/m"),
    "w_p": ("w_p", "m or rad"),
    "oracle_force": ("corr.teacher_force_n", "N"),  # whoever the teacher is (the name is older than the teachers)
}


# dataset name in a final or evaluation group -> (ExecutionRecord field, units)
FINAL_ARRAYS = {"xi": ("pose", POSE_UNITS), "stiffness": ("stiffness", "N/m")}


# The joint positions of a round's and of a final group's executions: dataset name -> where it lies in the record; a
# record read from an older file has None, and a record built without them (a synthetic one) is written without them.
ROUND_JOINTS = {"q_nc": "nc.q", "q_corr": "corr.q"}


FINAL_JOINTS = {"q": "q"}


# An execution's ``extras`` subgroup: its moving bodies' positions as ``<body>_xyz<suffix>`` (m), its ``limits<suffix>``
# and, in a final or evaluation group, its reference as ``xi_ref``; the suffix is ``_nc`` or ``_corr`` in a round
# group, empty in a final or evaluation group.
ROUND_SUFFIXES = {"nc": "_nc", "corr": "_corr"}
BODY_SUFFIX = "_xyz"
LIMITS = "limits"
FINAL_REFERENCE = "xi_ref"


# Whole-array chunks up to this size: the arrays of a run are read whole, and one chunk compresses best.
WHOLE_CHUNK_BYTES = 1 << 20


def round_name(index: int) -> str:
    return f"round_{index:03d}"
