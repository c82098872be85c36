"""Read a run file with plain h5py and NumPy (no taichi_adhesion needed) and plot the speed
of every automaton at the last snapshot, with the ball, and the friction force over time.

    python examples/plot_run.py custom_load.h5 [run.png]

The layout (H5MD 1.1, see the README): snapshots in /particles/slab/<field>/{step,time,value},
observables in /observables/<name>/{step,time,value}, parameters as attributes under
/parameters. Only the first /taichi_adhesion/{snapshot,observable}_records records are
committed (a killed run may have written more).
"""
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(path: str, out: str) -> None:
    with h5py.File(path, "r", swmr=True) as f:
        n_snap = int(f["taichi_adhesion/snapshot_records"][()])
        n_obs = int(f["taichi_adhesion/observable_records"][()])
        x = f["particles/slab/position/value"][n_snap - 1]    # (N, 2) at the last snapshot
        v = f["particles/slab/velocity/value"][n_snap - 1]
        t_snap = f["particles/slab/position/time"][n_snap - 1]
        t = f["observables/Fx/time"][:n_obs]
        Fx = f["observables/Fx/value"][:n_obs]
        A = f["observables/contact_length/value"][:n_obs]
        ball = f["observables/ball_position/value"][:n_obs]
        R = f["parameters/model/ball"].attrs["R"]
    k = int(np.argmin(np.abs(t - t_snap)))                    # the ball at the snapshot's time

    fig, (ax_v, ax_f) = plt.subplots(1, 2, figsize=(12, 4), layout="constrained")
    speed = np.linalg.norm(v, axis=1)
    sc = ax_v.scatter(x[:, 0], x[:, 1], c=speed, s=4, cmap="magma")
    ax_v.add_patch(plt.Circle(ball[k], R, color="steelblue", alpha=0.6))
    ax_v.set(aspect="equal", xlabel="x", ylabel="y", title=f"|v| at t = {t_snap:.3g}")
    fig.colorbar(sc, ax=ax_v, label="|v|")
    ax_f.plot(t, Fx, label="$F_x$")
    ax_f.plot(t, A, label="contact length A")
    ax_f.set(xlabel="t", title="friction force and contact")
    ax_f.legend()
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2] if len(sys.argv) == 3 else "run.png")
