"""Speed against error: the paper's P = 25 protocol under each knob setting, timed and compared
with a reference run (issue 5; results in docs/performance.md).

Every setting runs in a fresh process (precision and threads are per-process) from the same
starting slab (the default model's minimised slab), so differences are those of the knob:
- time: wall seconds per step inside ``Simulation.step`` after the first recorded chunk (which
  holds the kernels' compilation), median over chunks;
- observable error: RMS of (y − y_ref) over the load and pull phases relative to the RMS of
  y_ref, for Fx, D_ind and A, both series interpolated to a common time grid;
- force error: the setting's slab forces (ball terms left out) on the reference run's
  snapshots, max over automata of |F − F_ref| relative to the RMS of F_ref.
The reference: f64, dt = 0.005, attraction by particle–mesh at h = 1 (its force error against
the uncut direct sum is 9e-7, ``scripts/bench_forces.py``; an uncut direct sum costs 0.4 s per
evaluation, 80 minutes for this protocol), pair Gaussians by the exponential, not the table.
Results are kept in ``OUT/results.json``: a setting already measured is not run again.
"""
from __future__ import annotations

import datetime
import json
import os
import platform
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from .worker import WorkerFailed, launch as launch_worker

OBSERVED = ("Fx", "indentation", "contact_length")
PULL_START = 12.0  # the paper scene pulls from t = 12 on
SLAB_TERMS = ("repulsion", "attraction", "dissipation", "bonds", "plate")


@dataclass(frozen=True)
class Setting:
    """One point of the benchmark: ModelParams overrides, precision, threads and arch, and its
    stated errors: bounds on the largest observable error and on the force error against the
    reference (checked by tests/test_bench.py on a small slab; measured values at N = 8000 in
    docs/performance.md)."""

    label: str
    groups: dict = field(default_factory=dict)
    precision: str = "f64"
    threads: int = 2
    arch: str = "cpu"
    tolerance: float = 0.05
    force_tolerance: float = 1e-4


REFERENCE = Setting("reference", {"numerics": {"dt": 0.005, "gaussian_table": 0},
                                  "pair": {"pm_spacing": 1.0}})
SETTINGS = (
    Setting("default (f64, dt 0.02, PM h 2, diss. cut 6, skin 0.5, Gaussian table)"),
    Setting("exponential, no table", {"numerics": {"gaussian_table": 0}}),
    Setting("f32", precision="f32", tolerance=0.1, force_tolerance=1e-3),
    Setting("dt 0.01", {"numerics": {"dt": 0.01}}),
    Setting("dt 0.03", {"numerics": {"dt": 0.03}}, tolerance=0.1),
    Setting("PM h 1", {"pair": {"pm_spacing": 1.0}}),
    Setting("PM h 4", {"pair": {"pm_spacing": 4.0}}, force_tolerance=1e-3),
    Setting("direct attraction rc 25", {"pair": {"attraction": "direct", "attraction_cutoff": 25.0}},
            tolerance=0.1, force_tolerance=0.1),
    Setting("attraction off", {"pair": {"attraction": "off"}}, tolerance=float("inf"),
            force_tolerance=float("inf")),
    Setting("dissipation cut 4", {"dissipation": {"cutoff": 4.0}}, tolerance=0.1,
            force_tolerance=0.05),
    Setting("dissipation cut 5", {"dissipation": {"cutoff": 5.0}}, force_tolerance=0.01),
    Setting("skin 0.3", {"numerics": {"skin": 0.3}}),
    Setting("skin 1.0", {"numerics": {"skin": 1.0}}),
    Setting("1 thread", threads=1),
    Setting("f32, dissipation cut 5", {"dissipation": {"cutoff": 5.0}}, precision="f32",
            tolerance=0.1, force_tolerance=0.01),
)


def _params(setting: Setting, base_groups: dict):
    from ..params import ModelParams
    groups = {k: dict(v) for k, v in base_groups.items()}
    for k, v in setting.groups.items():
        groups.setdefault(k, {}).update(v)
    return ModelParams().replace(**groups)


def _scene(t_end: float):
    from ..scene import paper
    scene = paper(25.0)
    return scene if t_end >= scene.duration else scene.truncated(t_end)


def worker(spec: dict) -> dict:
    """In a fresh process: run one setting, return its timing (and save forces on snapshots)."""
    import taichi as ti
    from .. import runtime
    from ..engine.simulation import Simulation
    from ..simulate.equilibrium import SLAB_FTOL, cache_dir, cache_key, relaxed_slab
    from ..params import ModelParams
    from ..simulate.driver import run

    setting = Setting(**spec["setting"])
    runtime.init(arch=setting.arch, precision=setting.precision,
                 threads=setting.threads if setting.arch == "cpu" else None)
    base = ModelParams().replace(**spec["base"])
    # The common start: the f64 minimum (an f32 process reads the cache the f64 reference wrote).
    cached = cache_dir() / f"slab-{cache_key(base, SLAB_FTOL, 'f64')}.npy"
    x0 = np.load(cached) if cached.exists() else relaxed_slab(base, verbose=False)
    params = _params(setting, spec["base"])
    chunks: list[tuple[int, float]] = []
    step = Simulation.step

    def timed_step(self, n: int = 1) -> None:
        t0 = time.perf_counter()
        step(self, n)
        ti.sync()
        chunks.append((n, time.perf_counter() - t0))

    Simulation.step = timed_step
    try:
        result = run(spec["out"], params, _scene(spec["t_end"]), progress=False, initial=x0,
                     overwrite=True)  # a setting not in results.json is measured anew
    finally:
        Simulation.step = step
    per_step = [dt / n for n, dt in chunks[1:] if n > 0]
    forces = _snapshot_forces(params, x0, spec["snapshots"])
    np.save(spec["forces"], forces)
    return {"status": result.status, "steps": result.steps, "dt": params.numerics.dt,
            "ms_per_step": 1e3 * float(np.median(per_step)),
            "ms_per_step_mean": 1e3 * sum(dt for _, dt in chunks[1:]) / sum(n for n, _ in chunks[1:])}


def _snapshot_forces(params, x0: np.ndarray, snapshots: str) -> np.ndarray:
    """Slab forces (no ball) of this setting on the reference's snapshot states, [k, n, 2]."""
    import dataclasses
    from ..engine.simulation import Simulation
    from ..io.h5md import open_run
    from ..lattice import triangular
    snap = open_run(snapshots).snapshots
    sim = Simulation(params, lattice=dataclasses.replace(triangular(params.slab), positions=x0))
    terms = [t for t in SLAB_TERMS if t in sim.available_terms]
    out = []
    for x, v in zip(snap["position"].value, snap["velocity"].value):
        sim.set_state(x, v)
        out.append(sim.compute_forces(terms))
    return np.array(out)


def observable_errors(path: Path, ref_path: Path) -> dict[str, float]:
    """Errors of run ``path`` against run ``ref_path``, per OBSERVED name: ``name`` the RMS
    relative error of the series over the load and pull phases (a trajectory error), and
    ``mean name`` the relative error of its mean over the pull phase (e.g. the friction)."""
    from ..io.h5md import open_run
    run, ref = open_run(path), open_run(ref_path)
    t_ref = ref.observables["Fx"].time
    grid = np.arange(2.0, t_ref[-1] + 1e-9, 0.2)
    pull = grid >= PULL_START
    out = {}
    for name in OBSERVED:
        a, b = run.observables[name], ref.observables[name]
        if len(a) < 2 or a.time[-1] < grid[-1] - 1e-9:
            out[name] = out[f"mean {name}"] = float("nan")
            continue
        ya, yb = np.interp(grid, a.time, a.value), np.interp(grid, b.time, b.value)
        out[name] = relative(np.sqrt(np.mean((ya - yb) ** 2)), np.sqrt(np.mean(yb ** 2)))
        if pull.any():
            mb = yb[pull].mean()
            out[f"mean {name}"] = relative(abs(ya[pull].mean() - mb), abs(mb))
        else:  # a run that ends before the pull
            out[f"mean {name}"] = float("nan")
    return out


def relative(difference: float, scale: float) -> float:
    """``difference / scale``, 0 where the difference is 0 (e.g. two runs whose ball left the
    slab alike: Fx 0 over the pull in both), infinite where only the scale is 0."""
    if difference == 0:
        return 0.0
    return float(difference / scale) if scale else float("inf")


WORKER = (sys.executable, "-c", "import sys; from taichi_adhesion.studies.bench import worker; "
          "from taichi_adhesion.studies.worker import answer; answer(worker, sys.argv[-1])")
"""The command that runs :func:`worker` in a fresh interpreter, given ``--worker JSON``
(``studies.worker.launch``): the function by its import, not a program of this module's."""


def force_error(forces: np.ndarray, ref: np.ndarray) -> float:
    rms = np.sqrt(np.mean(np.sum(ref ** 2, axis=2)))
    return float(np.linalg.norm(forces - ref, axis=2).max() / rms)


def launch(setting: Setting, out_dir: Path, base: dict, t_end: float,
           snapshots: Path | None) -> dict:
    """Run ``worker`` in a fresh process; snapshots: the reference run (None: its own)."""
    key = "".join(c if c.isalnum() else "_" for c in setting.label)[:60]
    out = out_dir / f"{key}.h5"
    spec = {"setting": asdict(setting), "base": base, "t_end": t_end, "out": str(out),
            "forces": str(out_dir / f"{key}_forces.npy"), "snapshots": str(snapshots or out)}
    env = dict(os.environ, TAICHI_ADHESION_LOG="error")
    try:
        result = launch_worker(WORKER, [spec], env)
    except WorkerFailed as e:
        return {"status": "failed", "error": str(e), "out": spec["out"], "forces": spec["forces"]}
    return {**result, "out": spec["out"], "forces": spec["forces"]}


def measure(out_dir: Path, settings=SETTINGS, base: dict | None = None, t_end: float = 60.0,
            progress: bool = True) -> dict:
    """Run the reference and each setting (skipping those in results.json); return all results."""
    base = base or {}
    out_dir.mkdir(parents=True, exist_ok=True)
    store = out_dir / "results.json"
    results = json.loads(store.read_text()) if store.exists() else {}
    if results.get("_config") != {"base": base, "t_end": t_end}:
        results = {"_config": {"base": base, "t_end": t_end}}
    for setting in (REFERENCE, *settings):
        r = results.get(setting.label)
        if r is None or r["status"] == "failed":
            t0 = time.monotonic()
            r = launch(setting, out_dir, base, t_end, Path(results[REFERENCE.label]["out"])
                       if setting is not REFERENCE else None)
            r["setting"] = asdict(setting)
            if progress:
                print(f"[bench] {setting.label}: {r['status']}, "
                      f"{r.get('ms_per_step', float('nan')):.2f} ms/step "
                      f"({time.monotonic() - t0:.0f} s)", file=sys.stderr, flush=True)
        if setting is REFERENCE and r["status"] != "complete":
            raise RuntimeError(f"the reference run failed: {r.get('error')}")
        if setting is not REFERENCE and r["status"] != "failed" and \
                "mean Fx" not in r.get("errors", {}):
            ref = results[REFERENCE.label]
            r["errors"] = observable_errors(Path(r["out"]), Path(ref["out"]))
            r["force_error"] = force_error(np.load(r["forces"]), np.load(ref["forces"]))
        results[setting.label] = r
        store.write_text(json.dumps(results, indent=1))
    return results


def _error(r: dict, kind: str = "") -> float:
    """The setting's headline error: the largest RMS (kind "") or pull-mean (kind "mean ")
    relative error of its observables."""
    if "errors" not in r:
        return float("nan")
    return max(r["errors"].get(f"{kind}{k}", float("nan")) for k in OBSERVED)


def cost(r: dict) -> float:
    """Wall seconds per unit of simulated time (what a run costs; ms/step hides dt)."""
    return 1e-3 * r["ms_per_step"] / r["dt"]


def _cells(r: dict, kind: str) -> list[str]:
    e = r.get("errors")
    return [f"{e.get(kind + k, float('nan')):.2g}" if e else "(reference)" for k in OBSERVED]


def _failure(text: str) -> str:
    """A failure message for a table cell: without the exception's module path, shortened."""
    text = text.split(": ", 1)[1] if text.startswith("taichi_adhesion.") else text
    return (text[:150] + " …") if len(text) > 150 else text


def table(results: dict) -> str:
    rows = ["| setting | precision | threads | ms/step | s per unit time | speed vs default | "
            "RMS error Fx | D_ind | A | pull-mean error Fx | D_ind | A | max force error |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    default = results.get(SETTINGS[0].label)
    default = cost(default) if default and default["status"] != "failed" else None
    for label, r in results.items():
        if label.startswith("_"):
            continue
        st = r["setting"]
        if r["status"] == "failed":
            rows.append(f"| {label} | {st['precision']} | {st['threads']} | failed: "
                        f"{_failure(r.get('error', ''))} |" + " |" * 9)
            continue
        speed = f"{default / cost(r):.2f}" if default else ""
        fe = f"{r['force_error']:.2g}" if "force_error" in r else "(reference)"
        rows.append(f"| {label} | {st['precision']} | {st['threads']} | {r['ms_per_step']:.2f} | "
                    f"{cost(r):.3f} | {speed} | {' | '.join(_cells(r, ''))} | {' | '.join(_cells(r, 'mean '))} | "
                    f"{fe} |")
    return "\n".join(rows)


def pareto(results: dict, kind: str = "") -> list[str]:
    """Labels on the speed–error Pareto front (no other setting both faster and more accurate)."""
    pts = {k: (cost(r), _error(r, kind)) for k, r in results.items()
           if not k.startswith("_") and r["status"] != "failed" and "errors" in r
           and np.isfinite(_error(r, kind))}
    return [k for k, (t, e) in pts.items()
            if not any(t2 <= t and e2 <= e and (t2, e2) != (t, e) for t2, e2 in pts.values())]


def plot(results: dict, path: Path) -> None:
    """Two panels: time per step against the RMS (trajectory) and the pull-mean error; one
    colour per setting (legend on the right), the Pareto front as stars joined by a step line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
    labels = [k for k in results if not k.startswith("_")]
    colours = dict(zip(labels, plt.cm.tab20(np.linspace(0.0, 1.0, max(len(labels), 2)))))
    fig, axes = plt.subplots(1, 2, figsize=(14, 5.2))
    for ax, kind, what in zip(axes, ("", "mean "), ("RMS error of the series", "error of the pull-phase mean")):
        front = pareto(results, kind)
        for label in labels:
            r = results[label]
            e = _error(r, kind)
            if not np.isfinite(e):
                continue
            star = label in front
            ax.scatter(cost(r), e, color=colours[label], marker="*" if star else "o",
                       s=140 if star else 45, edgecolors="k", linewidths=0.4, zorder=3,
                       label=label.split(" (")[0])
        pts = sorted((cost(results[k]), _error(results[k], kind)) for k in front)
        if pts:
            ax.step(*zip(*pts), where="post", c="C3", lw=1, zorder=2)
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
            axis.set_minor_formatter(NullFormatter())
        ax.margins(x=0.15, y=0.1)
        ax.set_xlabel("wall seconds per unit of simulated time")
        ax.set_ylabel(f"largest {what} (Fx, D_ind, A)")
        ax.set_title(f"Pareto front (stars, red line): {', '.join(label.split(' (')[0] for label in front)}",
                     fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="center right", fontsize=8, title="setting")
    fig.suptitle("Speed against error: paper protocol, P = 25, N = 8000, against an f64 "
                 "dt = 0.005 PM h = 1 reference (Gaussians by the exponential)", fontsize=10)
    fig.tight_layout(rect=(0.0, 0.0, 0.8, 1.0))
    fig.savefig(path, dpi=130)
    plt.close(fig)


def selected(only: Sequence[str] | None = None) -> list[Setting]:
    """The settings whose label starts with one of ``only`` (all of them without it)."""
    return [s for s in SETTINGS if not only or any(s.label.startswith(p) for p in only)]


def run_bench(out_dir: Path, settings=SETTINGS, base: dict | None = None, t_end: float = 60.0,
              report: Path | None = None, plot_path: Path | None = None, command: str = "") -> str:
    """Measure ``settings`` (``measure``), print the table and the Pareto fronts, write them to
    ``report`` and the plot to ``plot_path`` if given; return the text. ``command``: the
    command line the text names."""
    results = measure(out_dir, settings, base, t_end)
    text = (f"# {datetime.date.today()}, {platform.machine()}, {os.cpu_count()} cores; "
            f"command: {command}\n\n"
            f"{table(results)}\n\nPareto front (RMS error): {', '.join(pareto(results))}; "
            f"(pull-mean error): {', '.join(pareto(results, 'mean '))}\n")
    print(text)
    if report:
        report.write_text(text)
    if plot_path:
        plot(results, plot_path)
    return text

