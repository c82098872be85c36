"""ns per evaluation of exp(−x), x ∈ [0, 9], in a Taichi CPU kernel: the library exponential
against the alternatives tried for the pair Gaussian (docs/performance.md, third session).

    python benchmarks/exp_micro.py [--threads 1]

Variants: the library call (ti.exp); an inlined degree-13 polynomial after reduction by ln 2;
a 64-entry table of 2^(k/64) with a degree-5 polynomial; linear interpolation in a table of
16384 intervals (the engine's Numerics.gaussian_table). Each kernel sums 10^6 values; the best
of 15 alternated rounds is reported with the largest relative error against numpy.exp.
"""

import argparse
import datetime
import math
import platform
import time

import numpy as np
import taichi as ti

N = 1_000_000
LN2_HI, LN2_LO = 0.6931471803691238, 1.9082149292705877e-10
LN2_64_HI, LN2_64_LO = 0.010830424493178725, 2.030704202170295e-10


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    ti.init(arch=ti.cpu, default_fp=ti.f64, cpu_max_num_threads=args.threads, log_level="error")
    xs = np.random.default_rng(0).uniform(0.0, 9.0, N)
    x = ti.field(ti.f64, N)
    x.from_numpy(xs)
    exp2_64 = ti.field(ti.f64, 64)
    exp2_64.from_numpy(2.0 ** (np.arange(64) / 64.0))
    m = 16384
    table = ti.field(ti.f64, m + 2)
    table.from_numpy(np.exp(-np.arange(m + 2) * 9.0 / m))

    @ti.func
    def library(v):
        return ti.exp(-v)

    @ti.func
    def polynomial(v):
        k = ti.cast(v * 1.4426950408889634 + 0.5, ti.i64)  # round(v / ln 2), v >= 0
        t = ti.cast(k, ti.f64)
        r = t * LN2_HI - v + t * LN2_LO  # −v + k ln 2, |r| <= ln 2 / 2
        p = 1.0 / 479001600.0
        for c in ti.static([1 / 39916800, 1 / 3628800, 1 / 362880, 1 / 40320, 1 / 5040, 1 / 720,
                            1 / 120, 1 / 24, 1 / 6, 0.5, 1.0, 1.0]):
            p = p * r + c
        return p * ti.bit_cast((1023 - k) << 52, ti.f64)

    @ti.func
    def table64(v):
        k = ti.cast(v * 92.33248261689366 + 0.5, ti.i64)  # round(64 v / ln 2)
        t = ti.cast(k, ti.f64)
        r = t * LN2_64_HI - v + t * LN2_64_LO
        p = 1.0 / 120.0
        for c in ti.static([1 / 24, 1 / 6, 0.5, 1.0, 1.0]):
            p = p * r + c
        j = -k  # exp(−v) = 2^(j/64) · e^r
        return p * exp2_64[ti.cast(j & 63, ti.i32)] * ti.bit_cast(((j >> 6) + 1023) << 52, ti.f64)

    @ti.func
    def interpolated(v):
        t = v * (m / 9.0)
        k = ti.cast(t, ti.i32)
        a = table[k]
        return a + (t - k) * (table[k + 1] - a)

    def summing(fn):
        @ti.kernel
        def run() -> ti.f64:
            s = 0.0
            for i in range(N):
                s += fn(x[i])
            return s
        return run

    def values(fn):
        out = ti.field(ti.f64, N)

        @ti.kernel
        def run():
            for i in range(N):
                out[i] = fn(x[i])
        run()
        return out.to_numpy()

    variants = {"library ti.exp": library, "inlined polynomial (degree 13)": polynomial,
                "2^(k/64) table + degree 5": table64, "linear table, 16384 intervals": interpolated}
    kernels = {name: summing(fn) for name, fn in variants.items()}
    for k in kernels.values():
        k()
    best = {name: math.inf for name in kernels}
    for _ in range(15):
        for name, k in kernels.items():
            t0 = time.perf_counter()
            k()
            best[name] = min(best[name], time.perf_counter() - t0)
    ref = np.exp(-xs)
    print(f"# {datetime.date.today()}, {platform.machine()}, {args.threads} thread(s), f64, "
          f"10^6 values; command: python benchmarks/exp_micro.py --threads {args.threads}\n")
    print("| exp(−x) by | ns per value | max relative error |")
    print("|---|---|---|")
    for name, fn in variants.items():
        err = np.max(np.abs(values(fn) / ref - 1.0))
        print(f"| {name} | {1e9 * best[name] / N:.2f} | {err:.1e} |")


if __name__ == "__main__":
    main()
