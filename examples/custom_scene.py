"""Run the protocol of ``custom_scene.toml`` (beside this script) and report when the ball
lost contact.

    python examples/custom_scene.py                              # the paper's slab, N = 8000
    TAICHI_ADHESION_EXAMPLE_QUICK=1 python examples/custom_scene.py  # a small slab, short phases

Writes ``custom_scene.h5`` in the current directory.
"""
import dataclasses
import os
from pathlib import Path

import taichi_adhesion as ta
from taichi_adhesion.presets import preset
from taichi_adhesion.scene import load_toml

QUICK = os.environ.get("TAICHI_ADHESION_EXAMPLE_QUICK") == "1"


def main() -> None:
    scene, overrides = load_toml(Path(__file__).with_name("custom_scene.toml"))
    params = preset("calibrated").replace(**overrides)   # the file's [params.*] tables
    if QUICK:
        params = params.replace(slab={"columns": 30, "rows": 8}, ball={"R": 8.0})
        scene = dataclasses.replace(scene, phases=tuple(
            dataclasses.replace(p, duration=0.1 * p.duration) for p in scene.phases))
    ta.runtime.init()
    result = ta.run("custom_scene.h5", params, scene, overwrite=True)  # the example's own output
    run = ta.open_run(result.path)
    t, A = run.observables["contact_length"].time, run["contact_length"]
    lost = t[(t > scene.boundaries[-2]) & (A == 0)]       # during the last phase (pull_off)
    print(f"{result.path}: {result.status}; phases end at t = {scene.boundaries}")
    print(f"contact lost at t = {lost[0]:.3g}" if len(lost) else
          f"still in contact at t = {t[-1]:.3g} (A = {A[-1]:.3g})")


if __name__ == "__main__":
    main()
