"""Engines — the fields and compiled kernels of one structure — kept for the next Simulation.

Taichi compiles a data-oriented object's kernels for that object: its fields and the constants
its kernels read at compile time. A Simulation that built its own objects compiled every kernel
again (1–3 s; docs/performance.md). An ``Engine`` holds those objects; it is built once per
``EngineKey`` — everything its kernels bake in: the structure of the parameters
(structure.py), not their values — and the ``POOL`` lends a free engine of the key to the next
Simulation, which resets its fields and writes its parameter values (``Engine.load``) and gives
it back when it is closed or garbage-collected. Two Simulations alive at once never share an
engine.
"""
from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .. import runtime
from ..lattice import Lattice
from ..params import ModelParams
from ..runtime import Runtime
from .adhesion import AdhesionRule
from .arena import Arena
from .forces import Forces
from .grid import CellGrid
from .integrate import Integrator
from .minimise import Fire
from .state import State
from .structure import Structure

# Slabs (members) up to this many automata run the per-automaton integrator loop serially on
# the CPU, one thread per member.
SERIAL_LIMIT = 1 << 16


@dataclass(frozen=True)
class EngineKey:
    """What an engine's kernels are compiled for: the runtime, the parameters' structure (the
    readings and shapes, structure.py; their values are run-time values), the automata per
    member, the members, and the cell grid's rectangle [lo, hi] (from the slab's extent and
    Numerics.margin)."""

    runtime: Runtime
    structure: Structure
    per: int
    members: int
    lo: tuple[float, float]
    hi: tuple[float, float]

    @classmethod
    def of(cls, runtime: Runtime, params: ModelParams, lattice: Lattice,
           members: int) -> "EngineKey":
        margin = params.numerics.margin
        lo = lattice.positions.min(axis=0) - margin
        hi = lattice.positions.max(axis=0) + margin
        return cls(runtime, Structure.of(params), lattice.n, members, (float(lo[0]), float(lo[1])),
                   (float(hi[0]), float(hi[1])))


class Engine:
    """The Taichi objects of one structure, their fields in one ``Arena``: ``state``, ``grid``,
    ``forces``, ``rule``, ``integrator``, ``fire``."""

    def __init__(self, key: EngineKey) -> None:
        st, rt = key.structure, key.runtime
        self.key = key
        self.arena = Arena()
        self.state = State(key.per, rt.real, self.arena, key.members)
        self.grid = CellGrid(self.state.x, np.array(key.lo), np.array(key.hi), st.list_cutoff,
                             st.neighbour_slots, rt.real, self.arena, members=key.members)
        cpu = rt.backend in ("x64", "arm64")
        self.forces = Forces(st, self.state, self.grid, self.arena, deterministic=cpu)
        self.rule = AdhesionRule(st, self.state, self.arena, self.forces)
        self.integrator = Integrator(st, self.state, self.rule, self.grid,
                                     by_member=cpu and key.per <= SERIAL_LIMIT, arena=self.arena)
        self.fire = Fire(self.state, self.integrator.v.inv_m, self.arena)
        self.arena.finalize()
        self.used = False
        self.generation = runtime.generation()

    @property
    def alive(self) -> bool:
        """False once Taichi has been restarted (runtime.restart) since it was built."""
        return self.generation == runtime.generation()

    def load(self, params: ModelParams, lattice: Lattice) -> None:
        """Every field back to its initial value (a new engine's are), the values of
        ``params`` (of this engine's structure) written, then the slab of ``lattice`` in every
        member."""
        if Structure.of(params) != self.key.structure:
            raise ValueError("these parameters are of another structure than this engine's")
        if self.used:
            self.arena.reset()
        self.used = True
        self.grid.builds = 0
        p = params
        # Pairs that can come within the repulsion cutoff before the next rebuild come first.
        self.arena.write_values([*self.grid.configure(p.pair.repulsion_cutoff + p.numerics.skin),
                                 *self.forces.configure(p), *self.rule.configure(p),
                                 *self.integrator.configure(p)])
        self.state.load(lattice)

    def free(self) -> None:
        """Give the fields back to Taichi (a restart took them already); the engine cannot be
        used afterwards."""
        if self.alive:
            self.arena.free()


class Pool:
    """Free engines by key, the least recently returned given back to Taichi first when more
    than ``limit`` automata are kept (freeing a tree makes Taichi recompile the kernels of the
    engines still alive, so the pool keeps rather than frees)."""

    def __init__(self, limit: int = 1 << 20) -> None:
        self.limit = limit
        self._free: OrderedDict[int, Engine] = OrderedDict()
        # A collected Simulation gives its engine back from the garbage collector, which may
        # run inside ``acquire`` (any allocation) or in another thread.
        self._lock = threading.RLock()

    def acquire(self, key: EngineKey, build: Callable[[EngineKey], Engine] = Engine) -> Engine:
        """A free engine of ``key`` (taken out of the pool), else a new one."""
        with self._lock:
            for token, engine in list(self._free.items()):
                if not engine.alive:
                    self._free.pop(token, None)  # its fields went with a restart
                elif engine.key == key and self._free.pop(token, None) is not None:
                    return engine
        return build(key)

    def release(self, engine: Engine) -> None:
        """Take ``engine`` back (its Simulation is closed or gone)."""
        if not engine.alive:
            return
        with self._lock:
            self._free[id(engine)] = engine
            while self._free and self.kept() > self.limit:
                _, oldest = self._free.popitem(last=False)
                oldest.free()

    def kept(self) -> int:
        """Automata held by the free engines."""
        with self._lock:
            return sum(e.key.per * e.key.members for e in self._free.values())

    def clear(self) -> None:
        """Give every free engine's memory back to Taichi."""
        with self._lock:
            while self._free:
                _, engine = self._free.popitem()
                engine.free()


POOL = Pool()
