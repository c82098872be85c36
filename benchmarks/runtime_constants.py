"""Would physics constants read at run time (a parameter field) change the arithmetic?

    python benchmarks/runtime_constants.py

Taichi compiles with fast math: a division by a compile-time constant becomes a multiplication
by its folded reciprocal, and constants are re-associated; a constant loaded from a field at run
time is divided exactly. This evaluates the same expressions (the shapes of Eq. 2's Gaussian and
its shifted force) both ways on 10^5 random arguments (f64, CPU) and prints, per expression, how
many results differ in their bits: why the engine, whose parameters are run-time values,
multiplies by the reciprocals fast math folded instead of dividing (docs/performance.md,
"Parameters as run-time values").
"""
import numpy as np
import taichi as ti

C = 0.8123456789
EXPRESSIONS = ("x / C", "exp(-x / C²)", "(x - 0.3) / C · 2 / C² - 1.7 / C", "x² < C²")


def main() -> None:
    ti.init(arch=ti.cpu, default_fp=ti.f64, log_level="error")
    held = ti.field(ti.f64, 1)
    held[0] = C

    @ti.func
    def evaluate(x, k, y: ti.template(), i):
        y[i, 0] = x / k
        y[i, 1] = ti.exp(-x / (k * k))
        y[i, 2] = (x - 0.3) / k * 2.0 / (k * k) - 1.7 / k
        y[i, 3] = x * x < k * k

    @ti.kernel
    def compiled(x: ti.types.ndarray(), y: ti.types.ndarray()):
        for i in range(x.shape[0]):
            evaluate(x[i], C, y, i)

    @ti.kernel
    def loaded(x: ti.types.ndarray(), y: ti.types.ndarray()):
        for i in range(x.shape[0]):
            evaluate(x[i], held[0], y, i)

    x = np.random.default_rng(0).uniform(0.0, 3.0, 100_000)
    a, b = np.zeros((x.size, 4)), np.zeros((x.size, 4))
    compiled(x, a)
    loaded(x, b)
    print(f"{x.size} arguments in [0, 3), C = {C}: results whose bits differ")
    for k, name in enumerate(EXPRESSIONS):
        print(f"  {name:34s} {int((a[:, k] != b[:, k]).sum()):6d}")
    print(f"  x / C against numpy's exact quotient: compiled {int((a[:, 0] != x / C).sum())}, "
          f"loaded {int((b[:, 0] != x / C).sum())}")


if __name__ == "__main__":
    main()
