"""The run file's layout as names: the values that the writer, the reader, repair and the
exports agree on (the layout itself is drawn in io/h5md.py), and the two checks of what the
file can hold that the writer and the tree's encoder share. Standard library only."""
from __future__ import annotations

CREATOR = "taichi_adhesion"
"""The H5MD creator's name, and the package's group in the file (``/taichi_adhesion``)."""
FORMAT = 1
"""The layout's version (``/taichi_adhesion@format``): the reader reads this one only."""
STATUSES = ("running", "complete", "failed", "interrupted")
"""A run's status (``/taichi_adhesion/status``)."""
LIBVER = ("v110", "latest")
"""HDF5 file format bounds of every file written: SWMR needs the 1.10 format; readable by any
HDF5 >= 1.10."""
MESSAGE_BYTES = 4096
"""The size of the status message and diagnosis datasets (UTF-8, cut at a character)."""
CHECKPOINT = "checkpoint"
"""The checkpoint's subgroup of ``/taichi_adhesion``."""
NONE = "none"
"""How a None of the parameter tree is stored (HDF5 attributes have no null)."""
UNIT = "1"
"""The H5MD ``unit`` of every dimensionful dataset: the model's reduced units (pure numbers)."""
CONTACT = "contact"
"""The contact map's subgroup of ``/taichi_adhesion``."""
CONTACT_RECORDS = "contact_records"
"""The counter of the contact map's committed records, in ``/taichi_adhesion``."""
PROVENANCE = {
    "/taichi_adhesion@writer_host": "host name of the writing machine",
    "/taichi_adhesion@writer_pid": "process id of the writer",
    "/taichi_adhesion/metadata@git_commit": "commit of the code",
    "/taichi_adhesion/metadata@git_tree": "whether the code matched that commit",
    "/taichi_adhesion/metadata@creator_version": "package version",
    "/h5md/creator@version": "package version (H5MD header)",
    "/taichi_adhesion/metadata@author": "$USER who ran it",
    "/h5md/author@name": "$USER who ran it (H5MD header)",
    "/taichi_adhesion/metadata@resumed_from_step": "where a resumed run was resumed",
}
"""The attributes (``object path@name``) that two runs of the same inputs legitimately differ
in, each with why: provenance, not physics (scripts/compare_runs.py, simulate/killstorm.py)."""
SERIES = (("particles/slab", "snapshot_records"), ("observables", "observable_records"),
          (f"{CREATOR}/{CONTACT}", CONTACT_RECORDS))
"""Each group of time-dependent elements and the counter of its committed records."""


def checked_name(name: object, what: str) -> str:
    """``name`` if the file can hold it as a group, dataset or attribute name (a non-empty
    string without '/'); else a ValueError naming it as ``what``."""
    if not isinstance(name, str) or not name or "/" in name or name == ".":
        raise ValueError(f"{what} name {name!r} is invalid: must be a non-empty string without '/'")
    return name


def utf8_prefix(text: str, limit: int) -> bytes:
    """``text`` as UTF-8, cut to at most ``limit`` bytes at a character boundary."""
    return text.encode()[:limit].decode(errors="ignore").encode()
