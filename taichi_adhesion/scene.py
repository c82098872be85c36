"""Scenes: a protocol as data — an ordered list of phases, each with a duration, what the ball
does, and which physics terms it needs. Built-in scenes reproduce the paper's protocols;
scenes also load from TOML files (unknown keys and bad values are errors naming key and line).
"""
from __future__ import annotations

import dataclasses
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from .terms import TERMS

BALL_MODES = ("rest", "load", "pull", "lift")
"""rest: the ball is held still; load: overdamped vertical motion under the load P (Eq. 13);
pull: horizontal speed vx (of the ball, or of the drive's stage) with Eq. 13 acting
vertically; lift: prescribed vertical speed vy (kinematic, no Eq. 13)."""

DRIVES = ("rigid", "spring")
"""How a pull phase moves the ball horizontally: rigid, at exactly vx; spring, through a spring
of stiffness k_drive from a stage moving at vx (docs/model.md, "The spring drive")."""


class SceneError(ValueError):
    """A scene (or scene file) with a bad key or value."""


def _fail(where: str, key: str, value: Any, allowed: str) -> None:
    raise SceneError(f"{where}: {key} = {value!r} is invalid: {allowed}")


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


@dataclass(frozen=True)
class Phase:
    """One stage of a protocol.

    duration: simulated time (> 0). ball: one of BALL_MODES. load: P for 'load'/'pull' (None =
    the scene's load). vx: horizontal speed for 'pull'. vy: vertical speed for 'lift'.
    drop: physics terms this phase does not need (e.g. the ball terms while it is far away).
    drive: one of DRIVES, for 'pull'; a spring takes k_drive (> 0), and optionally the ball's
    mass ball_mass (0: overdamped) and its horizontal mobility (None: Eq. 13's γ).
    """

    name: str
    duration: float
    ball: str = "rest"
    load: float | None = None
    vx: float = 0.0
    vy: float = 0.0
    drop: tuple[str, ...] = ()
    drive: str = "rigid"
    k_drive: float | None = None
    ball_mass: float = 0.0
    mobility: float | None = None

    def __post_init__(self) -> None:
        where = f"phase {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            _fail("phase", "name", self.name, "must be a non-empty string")
        if not (_number(self.duration) and self.duration > 0):
            _fail(where, "duration", self.duration, "must be a finite number > 0")
        if self.ball not in BALL_MODES:
            _fail(where, "ball", self.ball, f"allowed values are {', '.join(BALL_MODES)}")
        if self.load is not None and not _number(self.load):
            _fail(where, "load", self.load, "must be a finite number")
        for k in ("vx", "vy"):
            if not _number(getattr(self, k)):
                _fail(where, k, getattr(self, k), "must be a finite number")
        if self.ball == "pull" and self.vx == 0:
            _fail(where, "vx", self.vx, "a 'pull' phase needs vx != 0")
        if self.ball == "lift" and self.vy == 0:
            _fail(where, "vy", self.vy, "a 'lift' phase needs vy != 0")
        self._check_drive(where)
        if not isinstance(self.drop, (list, tuple)):
            _fail(where, "drop", self.drop, "must be a list of term names")
        object.__setattr__(self, "drop", tuple(self.drop))
        for t in self.drop:
            if t not in TERMS:
                _fail(where, "drop", t, f"unknown term; terms are {', '.join(TERMS)}")

    def _check_drive(self, where: str) -> None:
        if self.drive not in DRIVES:
            _fail(where, "drive", self.drive, f"allowed values are {', '.join(DRIVES)}")
        if self.drive == "rigid":
            for k, default in (("k_drive", None), ("ball_mass", 0.0), ("mobility", None)):
                if getattr(self, k) != default:
                    _fail(where, k, getattr(self, k), "only a drive = 'spring' phase takes it")
            return
        if self.ball != "pull":
            _fail(where, "drive", self.drive, "only a 'pull' phase is driven through a spring")
        if not (_number(self.k_drive) and self.k_drive > 0):
            _fail(where, "k_drive", self.k_drive, "a spring drive needs a finite k_drive > 0")
        if not (_number(self.ball_mass) and self.ball_mass >= 0):
            _fail(where, "ball_mass", self.ball_mass, "must be a finite number >= 0")
        if self.mobility is not None and not (_number(self.mobility) and self.mobility > 0):
            _fail(where, "mobility", self.mobility, "must be a finite number > 0, or absent "
                  "(Eq. 13's γ)")


@dataclass(frozen=True)
class Scene:
    """A protocol: phases in order, the default load, the ball's start, the recording triggers.

    ball_x: initial x of the ball centre (None: a quarter of the slab width from its left edge).
    ball_gap: initial gap between the ball's bottom and the slab top (negative: overlap, at most
    Ball.Rrep deep: the runner refuses deeper starts, which Eq. 6 would blow up).
    record_every: steps between observable records; snapshot_every: steps between snapshots
    of positions and velocities (0: none); contact_every: steps between records of the contact
    map, the slab's top row and the ball (0: none; docs/friction.md).
    """

    name: str
    phases: tuple[Phase, ...]
    load: float = 25.0
    ball_x: float | None = None
    ball_gap: float = 0.0
    record_every: int = 10
    snapshot_every: int = 250
    contact_every: int = 0
    description: str = ""

    def __post_init__(self) -> None:
        where = f"scene {self.name!r}"
        object.__setattr__(self, "phases", tuple(self.phases))
        if not self.phases:
            _fail(where, "phases", [], "a scene needs at least one phase")
        if not _number(self.load):
            _fail(where, "load", self.load, "must be a finite number")
        if self.ball_x is not None and not _number(self.ball_x):
            _fail(where, "ball_x", self.ball_x, "must be a finite number or absent")
        if not _number(self.ball_gap):
            _fail(where, "ball_gap", self.ball_gap, "must be a finite number")
        for k, lo in (("record_every", 1), ("snapshot_every", 0), ("contact_every", 0)):
            v = getattr(self, k)
            if not (isinstance(v, int) and not isinstance(v, bool) and v >= lo):
                _fail(where, k, v, f"must be an integer >= {lo}")
        names = [p.name for p in self.phases]
        if len(set(names)) != len(names):
            _fail(where, "phases", names, "phase names must be unique")

    @property
    def duration(self) -> float:
        return sum(p.duration for p in self.phases)

    @property
    def boundaries(self) -> list[float]:
        """Times at which each phase ends."""
        out, t = [], 0.0
        for p in self.phases:
            t += p.duration
            out.append(t)
        return out

    def with_load(self, load: float) -> "Scene":
        return dataclasses.replace(self, load=load)

    def with_vx(self, vx: float) -> "Scene":
        """The scene with every pull phase at speed ``vx`` (SceneError if it has none)."""
        if not any(p.ball == "pull" for p in self.phases):
            _fail(f"scene {self.name!r}", "vx", vx, "the scene has no pull phase")
        return dataclasses.replace(self, phases=tuple(
            dataclasses.replace(p, vx=vx) if p.ball == "pull" else p for p in self.phases))

    @property
    def spring(self) -> bool:
        """Whether a phase pulls the ball through the drive's spring."""
        return any(p.drive == "spring" for p in self.phases)

    def with_drive(self, k_drive: float, ball_mass: float = 0.0,
                   mobility: float | None = None) -> "Scene":
        """The scene with every pull phase driven through a spring of stiffness ``k_drive``
        (math.inf: the rigid drive) from a ball of mass ``ball_mass`` and ``mobility``
        (SceneError if it has no pull phase, or for a bad value)."""
        if not any(p.ball == "pull" for p in self.phases):
            _fail(f"scene {self.name!r}", "k_drive", k_drive, "the scene has no pull phase")
        drive = ({"drive": "rigid", "k_drive": None, "ball_mass": 0.0, "mobility": None}
                 if k_drive == math.inf else
                 {"drive": "spring", "k_drive": k_drive, "ball_mass": ball_mass,
                  "mobility": mobility})
        return dataclasses.replace(self, phases=tuple(
            dataclasses.replace(p, **drive) if p.ball == "pull" else p for p in self.phases))

    def truncated(self, t_end: float) -> "Scene":
        """The scene cut at t_end (the last phase shortened, later ones dropped)."""
        if not (_number(t_end) and t_end > 0):
            _fail(f"scene {self.name!r}", "t_end", t_end, "must be a finite number > 0")
        phases, t = [], 0.0
        for p in self.phases:
            if t >= t_end:
                break
            phases.append(dataclasses.replace(p, duration=min(p.duration, t_end - t)))
            t += p.duration
        if t < t_end:  # extend the last phase
            last = phases[-1]
            phases[-1] = dataclasses.replace(last, duration=last.duration + t_end - t)
        return dataclasses.replace(self, phases=tuple(phases))

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Scene":
        """The inverse of ``to_dict`` (phases a list of dicts); bad keys raise SceneError."""
        where = f"scene {d.get('name', '?')!r}"
        unknown = sorted(set(d) - SCENE_KEYS - {"phases"})
        if unknown:
            _fail(where, unknown[0], d[unknown[0]], f"unknown key (allowed: {', '.join(sorted(SCENE_KEYS))})")
        phases = []
        for ph in d.get("phases", ()):
            bad = sorted(set(ph) - PHASE_KEYS)
            if bad:
                _fail(where, bad[0], ph[bad[0]], f"unknown phase key (allowed: {', '.join(sorted(PHASE_KEYS))})")
            phases.append(Phase(**ph))
        return cls(**{**d, "phases": tuple(phases)})


def paper(load: float = 25.0) -> Scene:
    """Figure 2 / Videos S1–S3: relax t ∈ [0, 2] (ball at rest on the surface), load until
    t = 12 (Eq. 13), then pull at Vx = 1 with Eq. 13 acting vertically."""
    return Scene(name="paper", load=load, description=paper.__doc__.split(":")[0], phases=(
        Phase("relax", 2.0, "rest"),
        Phase("load", 10.0, "load"),
        Phase("pull", 48.0, "pull", vx=1.0),
    ))


def indent(load: float = 100.0) -> Scene:
    """Figure 4: vertical indentation under the load, no pulling."""
    return Scene(name="indent", load=load, ball_x=None, description="vertical indentation", phases=(
        Phase("relax", 2.0, "rest"),
        Phase("load", 18.0, "load"),
    ))


def lift(load: float = -40.0) -> Scene:
    """Figure 5: the ball pulled away by a negative load, no pulling."""
    return Scene(name="lift", load=load, description="negative load, no pull", phases=(
        Phase("relax", 2.0, "rest"),
        Phase("load", 18.0, "load"),
    ))


def hold(load: float = 25.0) -> Scene:
    """The paper scene's relax and load, then the load held to t = 40 with no pull: the
    equilibrium indentation D_eq that `settled` compares D(12) with, and (a snapshot every 2
    time units) the still fields of the field claims' null set (docs/validation.md)."""
    return Scene(name="hold", load=load, description="the load held, no pull",
                 snapshot_every=100, phases=(
                     Phase("relax", 2.0, "rest"),
                     Phase("load", 10.0, "load"),
                     Phase("hold", 28.0, "load"),
                 ))


def still(load: float = 0.0) -> Scene:
    """No ball: the starting slab left alone to t = 40 with the ball 20 above it (beyond every
    ball term's reach), a snapshot every 2 time units: the field claims' null set without a
    ball (docs/validation.md). The load is unused (the ball is held at rest)."""
    return Scene(name="still", load=load, description="the slab alone", ball_gap=20.0,
                 snapshot_every=100, phases=(Phase("relax", 40.0, "rest"),))


BUILTIN = {"paper": paper, "indent": indent, "lift": lift, "hold": hold, "still": still}


def builtin(name: str, load: float | None = None) -> Scene:
    if name not in BUILTIN:
        raise SceneError(f"unknown scene {name!r}: built-in scenes are {', '.join(BUILTIN)} "
                         f"(or give the path of a .toml file)")
    return BUILTIN[name]() if load is None else BUILTIN[name](load)


# --- TOML ------------------------------------------------------------------------------------
SCENE_KEYS = {f.name for f in dataclasses.fields(Scene)} - {"phases"}
PHASE_KEYS = {f.name for f in dataclasses.fields(Phase)}


def line_of(text: str, key: str, occurrence: int = 0) -> int | None:
    """1-based line of the occurrence-th `key =` assignment in a TOML text."""
    pat = re.compile(rf"^\s*{re.escape(key)}\s*=", re.M)
    hits = [text.count("\n", 0, m.start()) + 1 for m in pat.finditer(text)]
    return hits[occurrence] if occurrence < len(hits) else (hits[-1] if hits else None)


def load_toml(path: str | Path) -> tuple[Scene, dict[str, dict[str, Any]]]:
    """Read a scene file: a ``[scene]`` table, ``[[phase]]`` tables, and optional
    ``[params.<group>]`` tables of model overrides (returned, to pass to
    ``ModelParams.replace``). Errors name the file, the key and its line."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise SceneError(f"cannot read scene file {path}: {e.strerror}") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SceneError(f"{path}: not valid TOML: {e}") from None

    def where(key: str, occurrence: int = 0) -> str:
        line = line_of(text, key, occurrence)
        return f"{path}:{line}" if line else str(path)

    for key in doc:
        if key not in ("scene", "phase", "params"):
            raise SceneError(f"{where(key)}: unknown key {key!r} (allowed: [scene], [[phase]], [params.<group>])")
    head = dict(doc.get("scene", {}))
    for key in head:
        if key not in SCENE_KEYS:
            raise SceneError(f"{where(key)}: unknown key {key!r} in [scene] (allowed: {', '.join(sorted(SCENE_KEYS))})")
    raw_phases = doc.get("phase", [])
    if not isinstance(raw_phases, list) or not raw_phases:
        raise SceneError(f"{path}: a scene file needs at least one [[phase]] table")
    seen: dict[str, int] = {}
    phases = []
    for ph in raw_phases:
        for key in ph:
            if key not in PHASE_KEYS:
                raise SceneError(f"{where(key, seen.get(key, 0))}: unknown key {key!r} in [[phase]] "
                                 f"(allowed: {', '.join(sorted(PHASE_KEYS))})")
        try:
            phases.append(Phase(**ph))
        except TypeError as e:
            raise SceneError(f"{path}: [[phase]] {ph.get('name', '?')!r}: {e}") from None
        except SceneError as e:
            key = str(e).split(": ", 1)[1].split(" =")[0]
            raise SceneError(f"{where(key, seen.get(key, 0))}: {e}") from None
        for key in ph:
            seen[key] = seen.get(key, 0) + 1
    try:
        scene = Scene(name=head.pop("name", path.stem), phases=tuple(phases), **head)
    except SceneError as e:
        key = str(e).split(": ", 1)[1].split(" =")[0]
        raise SceneError(f"{where(key)}: {e}") from None
    overrides = doc.get("params", {})
    if not isinstance(overrides, dict) or not all(isinstance(v, dict) for v in overrides.values()):
        raise SceneError(f"{where('params')}: [params.<group>] tables expected")
    return scene, overrides


def resolve(name_or_path: str, load: float | None = None) -> tuple[Scene, dict[str, dict[str, Any]]]:
    """A built-in scene by name, or a scene file by path (then ``load`` overrides its load)."""
    if name_or_path in BUILTIN:
        return builtin(name_or_path, load), {}
    if name_or_path.endswith(".toml") or Path(name_or_path).exists():
        scene, overrides = load_toml(name_or_path)
        return (scene if load is None else scene.with_load(load)), overrides
    return builtin(name_or_path, load), {}
