"""The benchmark on CUDA, checked against the CPU: run it whenever a GPU is at hand.

    python benchmarks/gpu_check.py [--t-end 16] [--out runs/gpu_check]

Runs the paper's P = 25 protocol (shortened to --t-end: relaxation, loading and the start of
pulling) from the same minimised slab on the CPU (f64, the reference here) and on CUDA in f64
and f32, each in a fresh process (``taichi_adhesion.studies.bench.launch``), then prints one table:
ms/step, speed-up over the CPU, and the RMS relative differences of Fx, D_ind and A against the
CPU run, plus the largest force difference on the CPU run's snapshots. It also times the
bare force evaluation at N = 8k, 128k and 512k on CUDA (``scripts/bench_scaling.py``'s worker),
and the nine loads as nine sequential runs against one batched ensemble on CUDA
(``benchmarks/ensemble.py --arch cuda``, to the same --t-end).
Exits 1 if CUDA f64 differs from the CPU by more than --tolerance in any observable.
About 3–5 minutes on an H100 including compilation; record the output with the card's name
(``nvidia-smi -L``) in docs/performance.md.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np

from taichi_adhesion.studies import bench
from taichi_adhesion.studies.worker import WorkerFailed, launch as launch_worker

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=16.0)
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "gpu_check")
    ap.add_argument("--tolerance", type=float, default=1e-3,
                    help="largest allowed RMS relative difference, CUDA f64 vs CPU f64")
    ap.add_argument("--sizes", type=int, nargs="*", default=[8000, 128000, 512000])
    ap.add_argument("--no-ensemble", action="store_true", help="leave out the ensemble timing")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    try:
        card = subprocess.run(["nvidia-smi", "-L"], capture_output=True, text=True).stdout.strip()
    except OSError:  # no driver tools on this machine
        card = ""
    print(f"# {card or 'no nvidia-smi'}; command: python benchmarks/gpu_check.py "
          f"{' '.join(sys.argv[1:])}")
    cpu = bench.Setting("cpu f64 (2 threads)")
    runs = [(cpu, bench.launch(cpu, args.out, {}, args.t_end, None))]
    if runs[0][1]["status"] == "failed":
        sys.exit(f"the CPU run failed: {runs[0][1]['error']}")
    ref = runs[0][1]
    for precision in ("f64", "f32"):
        s = bench.Setting(f"cuda {precision}", precision=precision, arch="cuda")
        runs.append((s, bench.launch(s, args.out, {}, args.t_end, Path(ref["out"]))))
    print("\n| run | ms/step | speed-up vs CPU | Fx | D_ind | A | max force difference |")
    print("|---|---|---|---|---|---|---|")
    worst = 0.0
    for s, r in runs:
        if r["status"] == "failed":
            print(f"| {s.label} | failed: {r['error']} | | | | | |")
            worst = float("inf") if s.precision == "f64" else worst
            continue
        if r is ref:
            print(f"| {s.label} | {r['ms_per_step']:.2f} | 1 | (reference) | | | |")
            continue
        e = bench.observable_errors(Path(r["out"]), Path(ref["out"]))
        fe = bench.force_error(np.load(r["forces"]), np.load(ref["forces"]))
        if s.precision == "f64":
            worst = max(worst, *e.values())
        print(f"| {s.label} | {r['ms_per_step']:.2f} | {ref['ms_per_step'] / r['ms_per_step']:.1f} | "
              + " | ".join(f"{e[k]:.2g}" for k in bench.OBSERVED) + f" | {fe:.2g} |")
    if args.sizes:
        print("\n| N (CUDA f64, default model) | ms/step | ns per automaton-step |\n|---|---|---|")
        for n in args.sizes:
            k = (n / 8000) ** 0.5
            try:
                r = launch_worker([sys.executable, str(ROOT / "scripts" / "bench_scaling.py")],
                                  [int(round(200 * k)), int(round(40 * k)), 20, None, "cuda"])
            except WorkerFailed as e:
                print(f"| {n} | failed: {e} | |")
                continue
            print(f"| {r['n']} | {r['ms_per_step']:.2f} | {1e6 * r['ms_per_step'] / r['n']:.1f} |")
    if not args.no_ensemble:
        out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "ensemble.py"), "--arch",
                              "cuda", "--t-end", str(args.t_end), "--variants", "sequential",
                              "ensemble", "--out", str(args.out / "ensemble")],
                             capture_output=True, text=True)
        print("\n" + (out.stdout if out.returncode == 0 else
                      f"ensemble benchmark failed: {(out.stderr.strip().splitlines() or ['?'])[-1]}"))
    ok = worst <= args.tolerance
    print(f"\nCUDA f64 vs CPU f64: largest RMS relative difference {worst:.2g} "
          f"({'within' if ok else 'OVER'} the tolerance {args.tolerance:g})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
