"""Taichi runtime: initialised once per process with an arch, a precision and a thread count."""
from __future__ import annotations

import os
from dataclasses import dataclass

import taichi as ti

ARCHS = ("cpu", "gpu", "cuda", "vulkan", "metal")
PRECISIONS = ("f32", "f64")
CACHE_LIMIT = 1 << 30
"""The size in bytes Taichi's disk cache of compiled kernels may reach before Taichi drops a
quarter of it, least recently used first, when a program ends (its
``offline_cache_max_size_of_files``; the default, 100 MiB, is less than the test suite's ~2500
kernels, so that a warm suite compiled again what its last reset dropped: docs/performance.md).
The environment variable TI_OFFLINE_CACHE_MAX_SIZE_OF_FILES overrides it."""


@dataclass(frozen=True)
class Runtime:
    """What the process was initialised with. ``backend`` is the arch Taichi actually runs on."""

    arch: str
    precision: str
    threads: int | None
    backend: str

    @property
    def real(self):
        """The Taichi float type of all fields and kernels."""
        return ti.f64 if self.precision == "f64" else ti.f32

    @property
    def numpy_dtype(self) -> str:
        return "float64" if self.precision == "f64" else "float32"


_current: Runtime | None = None
_generation = 0
"""How many times ``restart`` has reset Taichi: an engine built in another generation is gone."""


def _taichi_arch(arch: str):
    return {"cpu": ti.cpu, "gpu": ti.gpu, "cuda": ti.cuda, "vulkan": ti.vulkan, "metal": ti.metal}[arch]


def init(arch: str = "cpu", precision: str = "f64", threads: int | None = None) -> Runtime:
    """Initialise Taichi once. A repeated call with the same settings returns the same runtime;
    a call with different settings raises ``RuntimeError`` (Taichi fields do not survive a reset).

    arch: one of ``cpu`` (default), ``gpu`` (any GPU backend), ``cuda``, ``vulkan``, ``metal``.
    precision: ``f64`` (default) or ``f32``. threads: CPU threads (None = Taichi's default).
    """
    global _current
    if arch not in ARCHS:
        raise ValueError(f"arch = {arch!r} is invalid: allowed values are {', '.join(ARCHS)}")
    if precision not in PRECISIONS:
        raise ValueError(f"precision = {precision!r} is invalid: allowed values are f32, f64")
    if threads is not None and (not isinstance(threads, int) or isinstance(threads, bool) or threads < 1):
        raise ValueError(f"threads = {threads!r} is invalid: must be an integer >= 1 or None")
    if _current is not None:
        if (_current.arch, _current.precision, _current.threads) != (arch, precision, threads):
            raise RuntimeError(
                f"Taichi is already initialised with arch={_current.arch}, precision={_current.precision}, "
                f"threads={_current.threads}; cannot re-initialise with arch={arch}, precision={precision}, "
                f"threads={threads} in the same process (start a new process)")
        return _current
    target = _taichi_arch(arch)
    fp = ti.f64 if precision == "f64" else ti.f32
    kwargs = dict(arch=target, default_fp=fp, default_ip=ti.i32, offline_cache=True,
                  log_level=os.environ.get("TAICHI_ADHESION_LOG", "warn"))
    if threads is not None:
        kwargs["cpu_max_num_threads"] = threads
    if "TI_OFFLINE_CACHE_MAX_SIZE_OF_FILES" not in os.environ:
        kwargs["offline_cache_max_size_of_files"] = CACHE_LIMIT
    ti.init(**kwargs)
    backend = ti.lang.impl.current_cfg().arch.name
    if arch != "cpu" and backend in ("x64", "arm64"):
        ti.reset()
        raise RuntimeError(f"arch = {arch!r} was requested but Taichi found no such device "
                           f"(it would fall back to the CPU); use arch='cpu'")
    if precision == "f64":
        from taichi._lib import core
        if not core.is_extension_supported(ti.lang.impl.current_cfg().arch, ti.extension.data64):
            ti.reset()
            raise RuntimeError(f"precision = 'f64' is not supported on backend {backend}; use precision='f32'")
    _current = Runtime(arch=arch, precision=precision, threads=threads, backend=backend)
    return _current


def restart() -> Runtime:
    """Reset Taichi and initialise it again with the same settings. Every field and compiled
    kernel of the process is gone: the pool drops the engines built before (engine/pool.py),
    and a Simulation built before must not be used again. Taichi numbers its fields (SNodes)
    from 0 again, and its disk cache finds a kernel by those numbers, so engines built in the
    same order after a restart load their kernels from the cache whatever ran before it."""
    global _current, _generation
    if _current is None:
        return init()
    settings = (_current.arch, _current.precision, _current.threads)
    ti.reset()
    _current = None
    _generation += 1
    return init(*settings)


def generation() -> int:
    """The number of ``restart`` calls so far."""
    return _generation


def current() -> Runtime:
    """The active runtime, initialising the defaults (cpu, f64) if nothing was asked for."""
    return _current if _current is not None else init()


def is_initialised() -> bool:
    return _current is not None
