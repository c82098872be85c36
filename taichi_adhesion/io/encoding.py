"""The parameter tree as a run file stores it: :func:`encode_tree` (the one encoder: a nested
dict of plain values validated and turned into groups and attribute values), :func:`write_tree`,
:func:`read_tree` and :func:`decode` (an attribute back as plain Python). io/tree.py compares
trees through these; NumPy and h5py only."""
from __future__ import annotations

from typing import Any

import h5py
import numpy as np

from .layout import NONE, checked_name


def encode_tree(tree: object, where: str = "parameters") -> dict[str, Any]:
    """The one encoder of a parameter tree: validate a nested dict of plain values and turn it
    into what HDF5 stores, a dict per group and an attribute value per leaf. A non-empty list of
    dicts (a scene's phases) is a group of groups keyed "00", "01", ...; None is stored as
    ``NONE``; lists and tuples of numbers or of strings are arrays. Raises ValueError naming
    the first bad key or value."""
    if not isinstance(tree, dict):
        raise ValueError(f"{where} must be a dict, got {type(tree).__name__}")
    out: dict[str, Any] = {}
    for key, value in tree.items():
        path = f"{where}/{checked_name(key, f'{where} key')}"
        if isinstance(value, (list, tuple)) and value and all(isinstance(v, dict) for v in value):
            value = {f"{i:02d}": item for i, item in enumerate(value)}
        out[key] = encode_tree(value, path) if isinstance(value, dict) else _encode_value(value, path)
    return out


def _encode_value(value: object, where: str) -> Any:
    if value is None:
        return NONE
    if isinstance(value, (bool, int, float, str, np.bool_, np.integer, np.floating)):
        return value
    if isinstance(value, (list, tuple, np.ndarray)):
        try:
            array = np.asarray(value)
        except ValueError:  # ragged nested lists
            array = np.asarray(None)  # dtype object: rejected below
        if array.dtype.kind in "biuf":
            return array
        if array.dtype.kind == "U" and all(isinstance(x, str) for x in np.asarray(value, dtype=object).flat):
            return array.astype(h5py.string_dtype())
    raise ValueError(f"{where} = {value!r} cannot be stored: allowed are str, int, float, bool, None, "
                     "dicts and rectangular lists of numbers or of strings")


def write_tree(group: h5py.Group, tree: dict[str, Any]) -> None:
    for key, value in tree.items():
        if isinstance(value, dict):
            write_tree(group.create_group(key, track_order=True), value)
        else:
            group.attrs[key] = value


def read_tree(group: h5py.Group) -> dict[str, Any]:
    tree = {key: decode(value) for key, value in group.attrs.items()}
    tree.update((key, read_tree(sub)) for key, sub in group.items())
    return tree


def decode(value: Any) -> Any:
    """An attribute value as plain Python (str, int, float, bool, nested lists)."""
    if isinstance(value, np.ndarray):
        return decode(value.tolist())
    if isinstance(value, list):
        return [decode(x) for x in value]
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value
