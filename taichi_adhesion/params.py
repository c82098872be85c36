"""Model and numerics parameters as frozen, validated dataclasses.

Defaults are the published values of the paper (Section 3, last paragraph) except where
``docs/model.md`` documents a reading: harmonic bonds by default (Eq. 5 taken literally has no
force), U0adh negative (the text says U0adh < 0, the list prints 0.1), finite cutoffs.
Every dataclass validates itself on construction and raises ``ValueError`` naming the field,
the bad value and what is allowed; ``ModelParams`` also refuses combinations whose grids or
lists would not fit in memory (``MAX_*`` below), naming every field they depend on.
"""
from __future__ import annotations

import ast
import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Collection, Mapping

BOND_MODELS = ("harmonic", "eq5")
ANCHORS = ("glued", "free")
ATTRACTION_METHODS = ("direct", "pm", "off")
ADHESION_RULES = ("tether", "glue", "off")
DETACH_CRITERIA = ("stretch", "force", "displacement", "origin", "shear", "tension")
ANCHOR_PLACES = ("attach", "surface")
SLIP_RULES = ("none", "tangential")
REARM_RULES = ("immediate", "leave")
CONTACT_TERMS = ("kept", "replaced")
KINETICS = ("none", "bell")

MIN_LENGTH, MAX_LENGTH = 1e-12, 1e12  # the model's lengths are O(1e-5 … 1e3)
MAX_AUTOMATA = 10_000_000
MAX_CELLS = 100_000_000         # cells of the neighbour grid
MAX_LIST_SLOTS = 250_000_000    # automata × neighbour-list capacity (1 GB of int32)
MAX_PM_NODES = 20_000_000       # nodes of the particle-mesh grid (6 fields of them)
MAX_REACH = 1_000_000           # cells a direct attraction looks across (its loops are int32)
MAX_PM_TAPS = 2_000             # half-width of the particle-mesh kernel, in nodes (8 d / h)
MAX_GAUSSIAN_TABLE = 1 << 22   # intervals of the pair Gaussian's table (32 MiB of float64)
STENCIL = 2                    # neighbour cells per list radius (cells of side radius/STENCIL)
SWELL = 2.0
"""Bound on how much the minimised slab outgrows the lattice as built in each direction (the
K0 = 1 slab grows by 1.6, docs/model.md), for the size estimates."""


def _fail(cls: str, name: str, value: Any, allowed: str) -> None:
    raise ValueError(f"{cls}.{name} = {value!r} is invalid: {allowed}")


SETTING_KEYS = "GROUP.FIELD of the model parameters (e.g. adhesion.f_shear)"
"""What a setting's key is, as the errors of ``split_setting`` say it."""


def read_value(text: str) -> Any:
    """A setting's value written as text (``--set GROUP.FIELD=VALUE``): a Python literal,
    ``inf``/``-inf`` as TOML reads them (a float), or else the bare word (``glue``)."""
    if text.strip().lower() in ("inf", "+inf", "-inf"):
        return float(text)
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def split_setting(key: str, value: Any, keys: str = SETTING_KEYS) -> tuple[str, str]:
    """``"adhesion.dv_crit"`` as ``("adhesion", "dv_crit")``; ValueError naming the key and
    ``value`` unless it is GROUP.FIELD (``keys``: what the error says keys are)."""
    group, dot, name = key.partition(".")
    if not (dot and group and name) or "." in name:
        raise ValueError(f"{key} = {value!r} is invalid: keys are {keys}")
    return group, name


def setting_problem(group: str, name: str) -> str:
    """What is wrong with the setting ``group.name`` of the model parameters ('' if nothing):
    the one wording of ``--set``, study and space files for a group or field that does not
    exist (the groups, or the group's fields, in their order)."""
    groups = {f.name: f.default_factory for f in dataclasses.fields(ModelParams)}
    if group not in groups:
        return f"{group!r} is no parameter group; groups: {', '.join(groups)}"
    fields = [f.name for f in dataclasses.fields(groups[group])]
    return "" if name in fields else f"unknown field of {group}; fields: {', '.join(fields)}"


def setting_groups(settings: Mapping[str, Any], keys: str = SETTING_KEYS,
                   groups: Mapping[str, Mapping[str, Any]] | None = None) -> dict[str, dict[str, Any]]:
    """GROUP.FIELD settings as ``ModelParams.replace``'s groups, on top of a copy of ``groups``
    (ValueError naming a key that is not GROUP.FIELD, ``split_setting``, or names no group or
    field, ``setting_problem``)."""
    out = {k: dict(v) for k, v in (groups or {}).items()}
    for key, value in settings.items():
        group, name = split_setting(key, value, keys)
        problem = setting_problem(group, name)
        if problem:
            raise ValueError(f"{key} = {value!r} is invalid: {problem}")
        out.setdefault(group, {})[name] = value
    return out


def flat_settings(table: Mapping[str, Any], nested: Collection[str] | None = None) -> dict[str, Any]:
    """A TOML table's settings with GROUP.FIELD keys: ``{"ball": {"R": 8}}`` (TOML's
    ``ball.R = 8``) and ``{"ball.R": 8}`` both as ``ball.R``. ``nested``: the keys whose table
    value is a group of settings (None: every key's); another table value is kept."""
    flat: dict[str, Any] = {}
    for key, value in table.items():
        if isinstance(value, dict) and (nested is None or "." not in key and key in nested):
            flat.update({f"{key}.{name}": v for name, v in value.items()})
        else:
            flat[key] = value
    return flat


def is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _positive(obj: Any, *names: str) -> None:
    for n in names:
        v = getattr(obj, n)
        if not (is_number(v) and math.isfinite(v) and v > 0):
            _fail(type(obj).__name__, n, v, "must be a finite number > 0")


def _length(obj: Any, *names: str) -> None:
    """Lengths in [MIN_LENGTH, MAX_LENGTH]: their ratios and squares stay far from overflow in
    the engine's constants (e.g. exp(−(rc/c)²))."""
    for n in names:
        v = getattr(obj, n)
        if not (is_number(v) and MIN_LENGTH <= v <= MAX_LENGTH):
            _fail(type(obj).__name__, n, v, f"must be a length in [{MIN_LENGTH:g}, {MAX_LENGTH:g}]")


def _non_negative(obj: Any, *names: str) -> None:
    for n in names:
        v = getattr(obj, n)
        if not (is_number(v) and math.isfinite(v) and v >= 0):
            _fail(type(obj).__name__, n, v, "must be a finite number >= 0")


def _finite(obj: Any, *names: str) -> None:
    for n in names:
        v = getattr(obj, n)
        if not (is_number(v) and math.isfinite(v)):
            _fail(type(obj).__name__, n, v, "must be a finite number")


def _choice(obj: Any, name: str, allowed: tuple[str, ...]) -> None:
    v = getattr(obj, name)
    if v not in allowed:
        _fail(type(obj).__name__, name, v, f"allowed values are {', '.join(allowed)}")


@dataclass(frozen=True)
class Slab:
    """The elastic slab: a triangular lattice of automata (paper: N = 8000, Lx = 200, Ly = 35).

    ``columns`` automata per row, ``rows`` rows of spacing sqrt(3)/2·spacing, odd rows shifted by
    half a spacing. The bottom row sits at ``bottom_y`` above the plate (Eq. 4). ``anchor``:
    ``"glued"`` holds the bottom row fixed (the elastomer adheres to the glass), ``"free"`` leaves
    it to the plate repulsion alone.
    """

    columns: int = 200
    rows: int = 40
    spacing: float = 1.0
    mass: float = 0.1
    bottom_y: float = 1.0  # > 0: above the plate
    anchor: str = "glued"

    def __post_init__(self) -> None:
        for n in ("columns", "rows"):
            v = getattr(self, n)
            if not (isinstance(v, int) and not isinstance(v, bool) and 2 <= v <= MAX_AUTOMATA // 2):
                _fail("Slab", n, v, f"must be an integer in [2, {MAX_AUTOMATA // 2}]")
        if self.columns * self.rows > MAX_AUTOMATA:
            _fail("Slab", "columns", self.columns, f"with Slab.rows = {self.rows} that is "
                  f"{self.columns * self.rows} automata, more than {MAX_AUTOMATA}")
        _positive(self, "mass")
        _length(self, "spacing", "bottom_y")
        _choice(self, "anchor", ANCHORS)

    @property
    def n(self) -> int:
        """Number of automata."""
        return self.columns * self.rows


@dataclass(frozen=True)
class Pair:
    """Automaton–automaton potential, Eq. 2: U = C·exp(-(r/c)²) − D·exp(-(r/d)²).

    Repulsion and attraction are separate terms with their own cutoffs, each in shifted-force
    form (energy and force go continuously to zero at the cutoff). ``attraction``: ``"direct"`` sums
    all pairs within ``attraction_cutoff``; ``"pm"`` evaluates the uncut sum on a particle–mesh
    grid of spacing ``pm_spacing`` (no cutoff; error set by the spacing, docs/performance.md);
    ``"off"`` drops the term.
    """

    C: float = 10.0
    c: float = 1.0
    D: float = 0.1
    d: float = 10.0
    repulsion_cutoff: float = 3.5
    attraction_cutoff: float = 30.0
    attraction: str = "pm"
    pm_spacing: float = 2.0

    def __post_init__(self) -> None:
        _length(self, "c", "d", "repulsion_cutoff", "attraction_cutoff", "pm_spacing")
        _non_negative(self, "C", "D")
        _choice(self, "attraction", ATTRACTION_METHODS)
        if self.attraction == "pm" and self.pm_spacing > 0.5 * self.d:
            _fail("Pair", "pm_spacing", self.pm_spacing,
                  f"must be <= d/2 = {0.5 * self.d:g} with Pair.d = {self.d!r} (the grid must "
                  f"resolve the attraction): lower pm_spacing or raise d")
        if self.attraction == "pm" and 8.0 * self.d / self.pm_spacing > MAX_PM_TAPS:
            _fail("Pair", "pm_spacing", self.pm_spacing,
                  f"with Pair.d = {self.d!r} the kernel spans 8·d/pm_spacing = "
                  f"{8.0 * self.d / self.pm_spacing:.3g} nodes, more than {MAX_PM_TAPS}: raise "
                  f"pm_spacing, lower d, or use attraction = 'direct'")


@dataclass(frozen=True)
class Plate:
    """Bottom plate, Eq. 4: U = C·exp(-y/c) on every automaton (paper: same C, c as Eq. 2)."""

    C: float = 10.0
    c: float = 1.0

    def __post_init__(self) -> None:
        _non_negative(self, "C")
        _length(self, "c")


@dataclass(frozen=True)
class Bonds:
    """Elastic bonds between initial lattice neighbours.

    ``model="harmonic"``: U = K0/2·(r − a)² (the paper's Hooke alternative, our default);
    ``model="eq5"``: U = K0·[1 − (r/a)²]·exp(−(r/R0)²), Eq. 5 taken literally.
    """

    model: str = "harmonic"
    K0: float = 1.0
    a: float = 1.0
    R0: float = 1e-5

    def __post_init__(self) -> None:
        _choice(self, "model", BOND_MODELS)
        _non_negative(self, "K0")
        _length(self, "a", "R0")


@dataclass(frozen=True)
class Ball:
    """The rigid ball (a disc in 2D) and its potentials, Eqs. 6, 7 and 13.

    Eq. 6: U = U0rep·exp(−(r − R)/Rrep); Eq. 7: U = U0adh·exp(−((r − R)/Radh)²), r the distance
    from the automaton to the centre. Both are cut (shifted-force) at r − R = ``cutoff``. ``gamma`` is the
    mobility of the overdamped vertical motion (Eq. 13).
    """

    R: float = 30.0
    U0rep: float = 1.0
    Rrep: float = 1.0
    U0adh: float = -0.1
    Radh: float = 0.1
    gamma: float = 0.1
    cutoff: float = 15.0

    def __post_init__(self) -> None:
        _length(self, "R", "Rrep", "Radh", "cutoff")
        _positive(self, "gamma")
        _non_negative(self, "U0rep")
        _finite(self, "U0adh")
        if self.U0adh > 0:
            _fail("Ball", "U0adh", self.U0adh, "must be <= 0 (Eq. 7 is an attraction, U0adh < 0)")


@dataclass(frozen=True)
class Dissipation:
    """Pairwise velocity dissipation, Eqs. 9–10: f_i = −η Σ_j (v_i − v_j)·exp(−(r_ij/cv)²)."""

    eta: float = 0.25
    cv: float = 2.0
    cutoff: float = 6.0

    def __post_init__(self) -> None:
        _non_negative(self, "eta")
        _length(self, "cv", "cutoff")


@dataclass(frozen=True)
class Adhesion:
    """The adhesion rule, Eqs. 11–12.

    Attach a free automaton when |r − R| ≤ ``dR_crit`` and its speed relative to the ball is at
    most ``dv_crit`` (``math.inf`` disables the velocity test). Readings (``rule``):

    - ``"tether"``: a spring ``k`` ties the automaton to a ball-fixed anchor set at attachment;
      the spring acts back on the ball.
    - ``"glue"``: the automaton moves rigidly with the ball; the slab's force on it goes to the
      ball.
    - ``"off"``: no rule.

    Detachment (``detach``): ``"stretch"``: k·|r − anchor| > f_crit (tether only);
    ``"force"``: |slab force on the automaton| > f_crit; ``"displacement"``:
    k·|r − r_attach| > f_crit, r_attach the lab-frame position at attachment; ``"origin"``:
    k·|r − r0| > f_crit, r0 the automaton's own starting place (the slab the run began from:
    Section 3's "displacements from the equilibrium (original) distances"); ``"shear"``
    (glue only): with f the slab force on the automaton and n = (r − X_ball)/|r − X_ball| the
    outward normal, the tangential part |f − (f·n)·n| > ``f_shear`` or the outward (tensile)
    normal part f·n > f_crit — glue that holds in tension up to f_crit but slips in shear at
    f_shear; a compressive normal force (f·n < 0) never releases it.

    ``spread``: each attachment draws its own threshold factor q = 1 + spread·u, u uniform in
    [−1, 1] from a hash of (``seed``, automaton, attachment count), and uses q·f_crit (and
    q·f_shear) — deterministic, so that the bonds of one contact do not all break in the same
    step. 0 (default): one threshold.

    ``refractory``: time after a detachment during which the automaton cannot attach again
    (0, the default: only not in the step it detached). Without it a glued automaton, released
    at the ball's own velocity and still within δR_crit, passes the attach test at once.

    The tether's bond (docs/model.md, "A bond that slides"): ``anchor`` places the ball-frame
    anchor at the automaton's offset at attachment (``"attach"``: the spring starts unstretched)
    or on the automaton's radius at ``rest`` beyond the ball surface (``"surface"``: the spring
    pulls the captured automaton to the surface, Eq. 11's "segment follows the ball, being
    practically glued to it by the adhesion force"). ``slip = "tangential"``: the anchor slides
    along the ball so that the spring's tangential force never exceeds q·``f_shear`` (the bond
    slips, Coulomb-like, instead of being dragged). ``detach = "tension"``: release when the
    spring's outward normal force k·(r − X − anchor)·n exceeds q·f_crit (peeling; compression
    and shear never release it).

    ``contact``: ``"kept"`` (default): Eqs. 6–7 act on a tethered automaton as on a free one;
    ``"replaced"``: while its bond holds, the bond replaces them (as the glue reading drops
    them for glued automata: the segment is "practically glued" to the surface).

    ``rearm``: ``"immediate"`` (default) lets a released automaton attach again in the next
    step; ``"leave"`` only once it has been farther than δR_crit from the ball surface — a
    peeled automaton stays released until the slab carries it out of the belt and back.

    ``kinetics`` (docs/kinetics.md): ``"none"`` (default): a bond forms in the step its capture
    test passes and lasts until a detachment criterion releases it. ``"bell"``: bonds form and
    break at rates (Bell, Science 200, 618, 1978). A free automaton that passes the capture
    test binds with probability 1 − exp(−``k_on``·dt) per step; a bound one unbinds with
    probability 1 − exp(−``k_off``·exp(|f|/``f_beta``)·dt), f its bond's force (the tether's
    spring force; for glue the slab's force on it); the detachment criterion stays as a
    deterministic cap. The draws come from Philox4x32-10 keyed on (``seed``, automaton within
    its member, step), a stream apart from ``spread``'s.
    """

    rule: str = "tether"
    detach: str = "stretch"
    dR_crit: float = 1.0
    dv_crit: float = 1.0
    k: float = 3.0
    f_crit: float = 3.0
    f_shear: float = 1.0
    spread: float = 0.0
    seed: int = 0
    refractory: float = 0.0
    anchor: str = "attach"
    rest: float = 0.0
    slip: str = "none"
    rearm: str = "immediate"
    contact: str = "kept"
    kinetics: str = "none"
    k_on: float = 2.0
    k_off: float = 0.05
    f_beta: float = 0.5

    def __post_init__(self) -> None:
        _choice(self, "rule", ADHESION_RULES)
        _choice(self, "kinetics", KINETICS)
        _non_negative(self, "k_on", "k_off")
        _positive(self, "f_beta")
        if self.kinetics != "none" and self.rule == "off":
            _fail("Adhesion", "kinetics", self.kinetics, "needs a bond: Adhesion.rule = 'tether' "
                  "or 'glue', not 'off'; use kinetics='none'")
        _choice(self, "detach", DETACH_CRITERIA)
        _choice(self, "anchor", ANCHOR_PLACES)
        _choice(self, "slip", SLIP_RULES)
        _choice(self, "rearm", REARM_RULES)
        _choice(self, "contact", CONTACT_TERMS)
        _finite(self, "rest")
        _length(self, "dR_crit")  # before the belt is compared with it
        if abs(self.rest) > self.dR_crit:
            _fail("Adhesion", "rest", self.rest, f"must lie within the capture belt, |rest| <= "
                  f"Adhesion.dR_crit = {self.dR_crit:g}")
        if self.rule != "tether":
            for name, plain in (("anchor", "attach"), ("slip", "none"), ("contact", "kept")):
                if getattr(self, name) != plain:
                    _fail("Adhesion", name, getattr(self, name),
                          f"needs rule='tether' (a bond to an anchor), not Adhesion.rule = "
                          f"{self.rule!r}; use {name}={plain!r}")
            if self.detach == "tension":
                _fail("Adhesion", "detach", self.detach, f"'tension' needs rule='tether', not "
                      f"Adhesion.rule = {self.rule!r}")
        _non_negative(self, "refractory")
        _positive(self, "k", "f_crit", "f_shear")
        if not (is_number(self.spread) and 0 <= self.spread < 1):
            _fail("Adhesion", "spread", self.spread, "must be a number in [0, 1)")
        if not (isinstance(self.seed, int) and not isinstance(self.seed, bool) and 0 <= self.seed < 2**31):
            _fail("Adhesion", "seed", self.seed, "must be an integer in [0, 2^31)")
        if not (is_number(self.dv_crit) and (0 < self.dv_crit <= MAX_LENGTH or self.dv_crit == math.inf)):
            _fail("Adhesion", "dv_crit", self.dv_crit,
                  f"must be a speed in (0, {MAX_LENGTH:g}] or math.inf (which disables it)")
        if self.rule == "glue" and self.detach == "stretch":
            _fail("Adhesion", "detach", self.detach,
                  "'stretch' needs rule='tether', not Adhesion.rule = 'glue'; use 'force' or "
                  "'displacement' with 'glue'")
        if self.rule == "tether" and self.detach == "shear":
            _fail("Adhesion", "detach", self.detach,
                  "'shear' needs rule='glue', not Adhesion.rule = 'tether' (a tether's force is "
                  "its spring); use 'stretch' with 'tether'")


@dataclass(frozen=True)
class Numerics:
    """Time step and neighbour-search settings.

    ``skin``: the neighbour list holds pairs within cutoff + skin and is rebuilt when an automaton
    has moved more than skin/2. ``margin``: empty space around the slab covered by the cell grid;
    an automaton leaving the grid is an error. ``neighbour_capacity``: slots per automaton in the
    neighbour list (0 = estimated from the lattice density with a factor 2 headroom).
    ``gaussian_table``: intervals M of the linearly interpolated tables in r² of the pair terms
    (engine/tables.py): the Eq. 9 weight w = exp(−r²/cv²) over r² below the dissipation cutoff,
    and the Eq. 2 repulsion's shifted-force factor over r² below its cutoff; each table is 0
    beyond its cutoff. One multiply and one load per pair instead of an exponential (and, for
    the repulsion, a square root, a division and the cutoff branch). Relative error at most
    (rc²/(s²·M))²/8 (s = cv for the weight, c for the repulsion): 3.8e-8 for both at the
    defaults. 0 = the exponential.
    """

    dt: float = 0.02
    skin: float = 0.5
    margin: float = 40.0
    neighbour_capacity: int = 0
    gaussian_table: int = 16384

    def __post_init__(self) -> None:
        _positive(self, "dt")
        _length(self, "skin", "margin")
        v = self.neighbour_capacity
        if not (isinstance(v, int) and not isinstance(v, bool) and v >= 0):
            _fail("Numerics", "neighbour_capacity", v, "must be an integer >= 0 (0 = automatic)")
        v = self.gaussian_table
        if not (isinstance(v, int) and not isinstance(v, bool) and (v == 0 or 16 <= v <= MAX_GAUSSIAN_TABLE)):
            _fail("Numerics", "gaussian_table", v,
                  f"must be 0 (the exponential) or an integer in [16, {MAX_GAUSSIAN_TABLE}]")


def _too_big(what: str, fields: str, instead: str) -> None:
    raise ValueError(f"these parameters need {what}: {fields}; use {instead}")


def neighbour_capacity(cutoff: float, spacing: float) -> int:
    """Neighbour-list slots per automaton for a list radius ``cutoff`` on a triangular lattice
    of ``spacing``: twice the mean count (the engine's default, Numerics.neighbour_capacity = 0)."""
    ratio = min(cutoff / spacing, 1e9)  # spacing may be tiny: no overflow, no division by zero
    return int(2.0 * math.pi * ratio * ratio * 2.0 / math.sqrt(3.0)) + 16


@dataclass(frozen=True)
class ModelParams:
    """Every setting of the model and its numerics; defaults are the paper's values."""

    slab: Slab = field(default_factory=Slab)
    pair: Pair = field(default_factory=Pair)
    plate: Plate = field(default_factory=Plate)
    bonds: Bonds = field(default_factory=Bonds)
    ball: Ball = field(default_factory=Ball)
    dissipation: Dissipation = field(default_factory=Dissipation)
    adhesion: Adhesion = field(default_factory=Adhesion)
    numerics: Numerics = field(default_factory=Numerics)

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            expected = f.default_factory  # type: ignore[misc]
            if not isinstance(v, expected):  # type: ignore[arg-type]
                _fail("ModelParams", f.name, v, f"must be a {expected.__name__} instance")
        self._check_sizes()

    def _check_sizes(self) -> None:
        """Refuse grids and lists that would not fit in memory, naming the fields they need."""
        s, nu, pair = self.slab, self.numerics, self.pair
        extent = [SWELL * s.columns * s.spacing + 2 * nu.margin, SWELL * s.rows * s.spacing + 2 * nu.margin]
        slab = (f"Slab.columns = {s.columns}, Slab.rows = {s.rows}, Slab.spacing = {s.spacing!r}, "
                f"Numerics.margin = {nu.margin!r}")
        lists = (f"Pair.repulsion_cutoff = {pair.repulsion_cutoff!r}, Dissipation.cutoff = "
                 f"{self.dissipation.cutoff!r}, Numerics.skin = {nu.skin!r}")
        list_cut = self.short_cutoff + nu.skin
        cells = math.prod(max(1.0, STENCIL * e / list_cut) for e in extent)
        if cells > MAX_CELLS:
            _too_big(f"a neighbour grid of {cells:.3g} cells (at most {MAX_CELLS:g})", f"{slab}, {lists}",
                     "a smaller slab or margin, or longer cutoffs")
        slots = s.n * self.neighbour_slots
        if slots > MAX_LIST_SLOTS:
            _too_big(f"a neighbour list of {slots:.3g} slots (at most {MAX_LIST_SLOTS:g})",
                     f"{slab}, {lists}, Numerics.neighbour_capacity = {nu.neighbour_capacity!r}",
                     "fewer automata, shorter cutoffs or a smaller capacity")
        reach = (pair.attraction_cutoff + nu.skin) / list_cut
        if pair.attraction == "direct" and reach > MAX_REACH:
            _too_big(f"a direct attraction reaching {reach:.3g} neighbour cells (at most {MAX_REACH:g}): "
                     f"Pair.attraction_cutoff = {pair.attraction_cutoff!r}", lists,
                     "a shorter attraction_cutoff (longer than the slab sums every pair already) or 'pm'")
        nodes = math.prod(e / pair.pm_spacing + 7 for e in extent)
        if pair.attraction == "pm" and nodes > MAX_PM_NODES:
            _too_big(f"a particle-mesh grid of {nodes:.3g} nodes (at most {MAX_PM_NODES:g})",
                     f"{slab}, Pair.pm_spacing = {pair.pm_spacing!r}",
                     "a coarser pm_spacing, a smaller slab, or attraction = 'direct'")

    @property
    def short_cutoff(self) -> float:
        """The largest short-range cutoff: Eq. 2 repulsion, and Eq. 9 dissipation unless η = 0
        (then the dissipation is off and its cutoff does not widen the neighbour list)."""
        if self.dissipation.eta == 0:
            return self.pair.repulsion_cutoff
        return max(self.pair.repulsion_cutoff, self.dissipation.cutoff)

    @property
    def neighbour_slots(self) -> int:
        """Neighbour-list slots per automaton: Numerics.neighbour_capacity, or (0) twice the
        mean count within the list radius (short cutoff + skin)."""
        automatic = neighbour_capacity(self.short_cutoff + self.numerics.skin, self.slab.spacing)
        return self.numerics.neighbour_capacity or automatic

    def replace(self, **groups: dict[str, Any]) -> "ModelParams":
        """A copy with some fields changed, e.g. ``p.replace(ball={"R": 20})``."""
        kw = {}
        for name, changes in groups.items():
            if name not in {f.name for f in dataclasses.fields(self)}:
                _fail("ModelParams", name, changes, "unknown parameter group")
            group = getattr(self, name)
            known = {f.name for f in dataclasses.fields(group)}
            for key in changes:
                if key not in known:
                    _fail(type(group).__name__, key, changes[key],
                          f"unknown field; fields are {', '.join(sorted(known))}")
            kw[name] = dataclasses.replace(group, **changes)
        return dataclasses.replace(self, **kw)

    def with_settings(self, settings: Mapping[str, Any], keys: str = SETTING_KEYS) -> "ModelParams":
        """A copy with GROUP.FIELD settings applied, e.g. ``p.with_settings({"adhesion.dv_crit":
        math.inf})``: ``replace`` with ``setting_groups(settings, keys)``."""
        return self.replace(**setting_groups(settings, keys))

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Nested plain dict (for files and hashing)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, groups: dict[str, dict[str, Any]]) -> "ModelParams":
        """The inverse of ``to_dict``: the defaults with ``groups`` applied (missing fields keep
        their defaults; unknown ones raise ValueError naming them)."""
        if not isinstance(groups, dict) or not all(isinstance(g, dict) for g in groups.values()):
            _fail("ModelParams", "groups", groups, "must be a dict of dicts (group -> field -> value)")
        return cls().replace(**groups)
