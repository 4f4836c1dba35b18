"""The names of the OMPL benchmark log format as mprrt writes it: the status enum's values, the
property types, the run and progress properties and the version line's prefix (see
:mod:`mprrt.bench.ompl_log` for what each means)."""

#: The values of the ``status`` enum, in the order their indices count.
STATUSES = ("found", "not_found", "invalid_start", "invalid_goal", "timeout", "error", "crashed")
#: Property types: the grammar's BOOLEAN, INTEGER, REAL; ENUM, which OMPL writes for ``status``;
#: STRING, which OMPL's page names as a convention for properties a user adds.
TYPES = ("BOOLEAN", "INTEGER", "REAL", "ENUM", "STRING")

_RUN_PROPERTIES = (
    ("solved", "BOOLEAN"),
    ("status", "ENUM"),
    ("time", "REAL"),
    ("first solution time", "REAL"),
    ("solution length", "REAL"),
    ("solution cost", "REAL"),
    ("solution segments", "INTEGER"),
    ("solution clearance", "REAL"),
    ("valid", "BOOLEAN"),
    ("iterations", "INTEGER"),
    ("nodes", "INTEGER"),
    ("seed", "INTEGER"),
    ("problem", "INTEGER"),
)
_PROGRESS_PROPERTIES = (("time", "REAL"), ("best cost", "REAL"), ("iterations", "INTEGER"))
#: The first line of every log mprrt writes: how stale ones are told from a user's own files.
_VERSION_PREFIX = "mprrt version "
