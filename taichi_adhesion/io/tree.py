"""The parameter tree of a run file: what a file of given inputs records, the scene read back,
the differences between a file's inputs and requested ones, and whether a file is a
complete (to reuse) or an unfinished (to resume) run of given inputs.

The encoder itself is :func:`encoding.encode_tree` (the writer's) and its decoder
:func:`encoding.decode`: :func:`recorded` is a tree encoded, then decoded, so that what is
compared is what a file stores. No Taichi.
"""
from __future__ import annotations

import math
import os
from typing import Any, Iterator

from ..params import ModelParams
from ..scene import Scene
from .encoding import decode, encode_tree
from .layout import NONE
from .reader import open_run


def recorded(tree: dict[str, Any]) -> dict[str, Any]:
    """``tree`` as a run file gives it back (encoded, then decoded leaf by leaf)."""
    return _decoded(encode_tree(tree))


def _decoded(tree: dict[str, Any]) -> dict[str, Any]:
    return {k: _decoded(v) if isinstance(v, dict) else decode(v) for k, v in tree.items()}


def recorded_inputs(params: ModelParams, scene: Scene) -> dict[str, Any]:
    """The model and scene trees as a run file of these inputs records them."""
    return recorded({"model": params.to_dict(), "scene": scene.to_dict()})


def stored_scene(tree: dict[str, Any]) -> Scene:
    """The scene of a run file's ``parameters["scene"]`` (encoded by :func:`encoding.encode_tree`)."""
    phases = tree["phases"]
    if isinstance(phases, dict):  # keyed "00", "01", ...: in their numbers' order ("100" after "99")
        phases = [phases[k] for k in sorted(phases, key=int)]
    phases = list(phases)
    return Scene.from_dict(_none({**tree, "phases": [_none(p, *OPTIONAL_PHASE_KEYS)
                                                     for p in phases]}, "ball_x"))


OPTIONAL_PHASE_KEYS = ("load", "k_drive", "mobility")
"""The phase settings that may be None."""


def _none(d: dict, *keys: str) -> dict:
    """``d`` with the NONE stored for each optional key of ``keys`` back as None."""
    return {**d, **{key: None for key in keys if d.get(key) == NONE}}


def first_difference(parameters: dict, params: ModelParams, scene: Scene) -> str | None:
    """The first model or scene setting in which a run file's recorded ``parameters`` differ
    from ``params`` and ``scene``, as ``"model.bonds.K0 = 10.0 (requested 3.0)"``; None when
    they are equal."""
    return next(_differences(parameters, recorded_inputs(params, scene), ""), None)


def differences(parameters: dict, params: ModelParams, scene: Scene) -> list[str]:
    """Every setting in which ``parameters`` differ from ``params`` and ``scene`` (as
    :func:`first_difference` names one)."""
    return list(_differences(parameters, recorded_inputs(params, scene), ""))


def _differences(have: Any, want: Any, where: str) -> Iterator[str]:
    if isinstance(want, dict):
        if not isinstance(have, dict):
            yield f"{where or 'parameters'} = {have!r} (requested a group)"
            return
        for key, value in want.items():
            name = f"{where}.{key}" if where else key
            if key not in have:
                yield f"{name} missing (requested {value!r})"
            else:
                yield from _differences(have[key], value, name)
        return
    same = have == want or (isinstance(want, float) and isinstance(have, float)
                            and math.isnan(want) and math.isnan(have))
    if not same:
        yield f"{where} = {have!r} (requested {want!r})"


def reusable(path: str | os.PathLike, params: ModelParams, scene: Scene) -> bool:
    """True if ``path`` is a complete run of ``params`` and ``scene`` (to reuse as it is); False
    if it is no complete run (to run or resume). A complete run of other inputs is a
    ValueError naming the first difference: reusing it would be silently wrong, and running
    over it would lose it."""
    try:
        old = open_run(path)
    except (OSError, ValueError, KeyError):
        return False
    if not old.complete:
        return False
    diff = first_difference(old.parameters, params, scene)
    if diff is not None:
        raise ValueError(f"{path} is a complete run of other parameters ({diff}): delete it or "
                         f"choose another output directory")
    return True


def resumable(path: str | os.PathLike, params: ModelParams, scene: Scene, precision: str) -> bool:
    """True if ``path`` is an unfinished run (running or interrupted) of ``params`` and
    ``scene`` in ``precision`` (f64, f32), with a checkpoint to resume from."""
    try:
        old = open_run(path)
    except (OSError, ValueError, KeyError):
        return False
    return (old.status in ("running", "interrupted") and old.checkpoint_step is not None
            and old.metadata.get("precision") == precision
            and first_difference(old.parameters, params, scene) is None)
