"""Press the ball with a load of your choice and drag it at a speed of your choice, through
the Python API, then print the steady friction force and the contact length.

    python examples/custom_load_and_speed.py                             # the paper's slab, N = 8000
    TAICHI_ADHESION_EXAMPLE_QUICK=1 python examples/custom_load_and_speed.py  # a small slab, seconds

Writes ``custom_load.h5`` in the current directory (read it with ``plot_run.py``).
"""
import os

import taichi_adhesion as ta
from taichi_adhesion.presets import preset
from taichi_adhesion.scene import Phase, Scene
from taichi_adhesion.analysis.summary import summarise

LOAD = 40.0   # P: positive presses the ball into the slab
SPEED = 0.5   # Vx of the pull phase (the paper pulls at 1)
QUICK = os.environ.get("TAICHI_ADHESION_EXAMPLE_QUICK") == "1"


def main() -> None:
    ta.runtime.init(arch="cpu", precision="f64")         # or arch="gpu"
    params = preset("calibrated")                         # or preset("paper"), or ta.ModelParams()
    if QUICK:
        params = params.replace(slab={"columns": 30, "rows": 8}, ball={"R": 8.0})
    scale = 0.1 if QUICK else 1.0                         # the quick run also shortens the phases
    scene = Scene(name="custom", load=LOAD, snapshot_every=50 if QUICK else 250, phases=(
        Phase("relax", 2.0 * scale, ball="rest"),         # the ball held on the surface
        Phase("load", 10.0 * scale, ball="load"),         # Eq. 13 under the load P
        Phase("pull", 30.0 * scale, ball="pull", vx=SPEED),
    ))
    result = ta.run("custom_load.h5", params, scene, overwrite=True)  # the example's own output
    s = summarise(ta.open_run(result.path), window=10.0 * scale)
    print(f"{result.path}: {result.status}, {result.steps} steps in {result.wall_s:.1f} s")
    print(f"P = {LOAD:g}, Vx = {SPEED:g}: steady Fx = {s.Fx_slide:.3g}, contact length A = "
          f"{s.A_slide:.3g}, indentation D = {s.D_slide:.3g}, detached: {s.detached}")


if __name__ == "__main__":
    main()
