"""What one Taichi kernel launch costs on the CPU: parallel against serialised loops.

    python benchmarks/launch_overhead.py [--threads 2] [--n 8000]

Times (median of 3000 calls) a kernel adding 1 to n f64 values as a parallel loop, the same
loop with ``ti.loop_config(serialize=True)``, and a parallel loop of 10 elements. The
difference is the thread pool's dispatch: why the engine runs its light per-step loops serially
(engine/integrate.py ``advance``).
"""
import argparse
import time

import numpy as np
import taichi as ti


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--n", type=int, default=8000)
    args = ap.parse_args()
    ti.init(arch=ti.cpu, cpu_max_num_threads=args.threads, default_fp=ti.f64, log_level="warn")
    n = args.n
    x = ti.field(ti.f64, n)

    @ti.kernel
    def parallel():
        for i in range(n):
            x[i] += 1.0

    @ti.kernel
    def serial():
        ti.loop_config(serialize=True)
        for i in range(n):
            x[i] += 1.0

    @ti.kernel
    def tiny():
        for i in range(10):
            x[i] += 1.0

    print(f"# {args.threads} threads, n = {n}; median of 3000 calls")
    for name, kernel in (("parallel loop", parallel), ("serialised loop", serial),
                         ("parallel loop of 10", tiny)):
        for _ in range(100):
            kernel()
        samples = []
        for _ in range(3000):
            t0 = time.perf_counter()
            kernel()
            samples.append(time.perf_counter() - t0)
        print(f"{name}: {1e6 * float(np.median(samples)):.1f} µs per call")


if __name__ == "__main__":
    main()
