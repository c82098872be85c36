"""Throughput of the nine Figure 2 loads: nine sequential runs against one batched ensemble.

    python benchmarks/ensemble.py [--t-end 60] [--threads 2] [--arch cpu] [--preset calibrated]
                                  [--variants sequential processes ensemble] [--repeats 1]
                                  [--out runs/ensemble]

Each variant runs in a fresh process (Taichi start and kernel compilation included, as a user
meets them), on the same starting slab (relaxed once beforehand, from the slab cache), writing
every run file of ``simulate.driver.run`` into its own directory. Before the timings each
variant runs once for two steps (``--no-warm`` to skip), so that Taichi's on-disk kernel cache
holds every kernel and no variant pays a first-ever compilation that a user pays once:
- sequential: the nine loads one after the other, ``--threads`` threads (``sweep``);
- processes: ``sweep --jobs <cores>``, processes of one thread each (make_figures' default;
  CPU only);
- ensemble: one ``Simulation(members=9)`` on ``--threads`` threads (``sweep --ensemble``).
With --repeats R the variants alternate R times (A B C A B C …, so that the machine's load
drifts over all alike) and the medians are reported.
Reported: wall time, throughput relative to sequential, and the largest difference of Fx,
D_ind and A (every record of every load) from the sequential runs, i.e. the error the speed
was bought at.
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from taichi_adhesion.studies.worker import WorkerFailed, answer, launch as launch_worker

LOADS = (-50.0, -45.0, -10.0, -5.0, 0.0, 25.0, 50.0, 75.0, 100.0)
VARIANTS = ("sequential", "processes", "ensemble")
COMPARED = ("Fx", "indentation", "contact_length")


def protocol(preset_name: str, t_end: float):
    from taichi_adhesion.presets import preset
    from taichi_adhesion.scene import paper

    scene = paper()
    return preset(preset_name), (scene if t_end >= scene.duration else scene.truncated(t_end))


def worker(variant: str, threads: int, preset_name: str, t_end: float, out: str,
           arch: str) -> dict:
    import taichi_adhesion as ta
    from taichi_adhesion.simulate.sweep import sweep

    cores = os.cpu_count() or 1
    ta.runtime.init(arch=arch, threads=1 if variant == "processes" else threads)
    params, scene = protocol(preset_name, t_end)
    t0 = time.perf_counter()
    sweep(LOADS, out, params, scene, jobs=cores if variant == "processes" else 1,
          progress=False, ensemble=variant == "ensemble")
    return {"variant": variant, "wall_s": time.perf_counter() - t0,
            "layout": f"{cores} processes × 1 thread" if variant == "processes"
            else f"1 process × {threads} threads"}


def differences(out: Path, variant: str, scene_name: str) -> dict[str, float]:
    """Largest |difference| of each compared observable from the sequential runs."""
    from taichi_adhesion.io.h5md import open_run

    worst = {k: 0.0 for k in COMPARED}
    for load in LOADS:
        name = f"{scene_name}_P{load:+g}.h5"
        a, b = open_run(out / variant / name), open_run(out / "sequential" / name)
        for k in COMPARED:
            x, y = a.observables[k].value, b.observables[k].value
            worst[k] = max(worst[k], float(np.abs(x - y).max()) if x.shape == y.shape else np.inf)
    return worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=60.0, help="simulated time per run (default 60)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--arch", choices=("cpu", "cuda"), default="cpu")
    ap.add_argument("--preset", default="calibrated")
    ap.add_argument("--variants", nargs="+", choices=VARIANTS, default=list(VARIANTS))
    ap.add_argument("--out", type=Path, default=Path("runs/ensemble"))
    ap.add_argument("--repeats", type=int, default=1, help="alternated repeats (medians)")
    ap.add_argument("--no-warm", action="store_true", help="skip the two-step warm-up runs")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        answer(worker, args.worker)
        return
    if "sequential" not in args.variants:
        ap.error("--variants must include sequential (the baseline)")
    if args.arch != "cpu" and "processes" in args.variants:
        ap.error("--variants processes is a CPU layout; leave it out with --arch cuda")
    args.variants = [v for v in VARIANTS if v in args.variants]  # the baseline first
    from taichi_adhesion.simulate.equilibrium import relaxed_slab

    params, scene = protocol(args.preset, args.t_end)
    relaxed_slab(params)  # into the cache, outside the timings
    def launch(variant: str, t_end: float, out: Path) -> dict:
        out.mkdir(parents=True, exist_ok=True)
        for f in out.glob("*.h5"):
            f.unlink()
        try:
            return launch_worker([sys.executable, __file__],
                                 [variant, args.threads, args.preset, t_end, str(out), args.arch])
        except WorkerFailed as e:
            sys.exit(f"the {variant} run failed: {e}")

    if not args.no_warm:
        for variant in args.variants:
            launch(variant, 2 * params.numerics.dt, args.out / "warm" / variant)
    walls: dict[str, list[float]] = {v: [] for v in args.variants}
    rows = {}
    for k in range(max(1, args.repeats)):
        for variant in args.variants:
            rows[variant] = launch(variant, args.t_end, args.out / variant)
            walls[variant].append(rows[variant]["wall_s"])
            print(f"[ensemble bench] round {k + 1} {variant}: {walls[variant][-1]:.1f} s",
                  file=sys.stderr)
    for variant in args.variants:
        rows[variant]["wall_s"] = float(np.median(walls[variant]))
    rows = list(rows.values())
    base = rows[0]["wall_s"]
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    print(f"# {now}, {platform.machine()}, {os.cpu_count()} cores, arch {args.arch}, f64, N = 8000 per "
          f"run, preset {args.preset}, paper scene to t = {scene.duration:g} "
          f"({int(round(scene.duration / params.numerics.dt))} steps of dt = "
          f"{params.numerics.dt:g}), loads {', '.join(f'{v:g}' for v in LOADS)}; command: "
          f"python benchmarks/ensemble.py {' '.join(sys.argv[1:])}\n")
    print("| variant | layout | wall [s] (median) | each repeat [s] | throughput vs sequential "
          "| max |ΔFx| | max |ΔD_ind| | max |ΔA| |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        d = differences(args.out, r["variant"], scene.name)
        each = ", ".join(f"{w:.1f}" for w in walls[r["variant"]])
        print(f"| {r['variant']} | {r['layout']} | {r['wall_s']:.1f} | {each} "
              f"| {base / r['wall_s']:.2f}× | {d['Fx']:.2g} | {d['indentation']:.2g} "
              f"| {d['contact_length']:.2g} |")


if __name__ == "__main__":
    main()
