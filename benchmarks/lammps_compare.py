"""Side-by-side timing against LAMMPS on the identical conservative workload.

    python benchmarks/lammps_compare.py --install        # once: LAMMPS into its own venv
    python benchmarks/lammps_compare.py [--threads 1 2] [--steps 2000] [--repeats 5] [--out F.md]

Workloads (the default 200 x 40 = 8000-automaton triangular slab as built, spacing 1, mass 0.1,
bottom row held, harmonic bonds K = 1, plate 10·exp(−y), velocity Verlet dt = 0.005, skin 0.5,
both engines reading the same initial configuration, LAMMPS from a data file written here):
  short: repulsive Gaussian 10·exp(−r²) cut at 3;
  long:  that plus the attraction −0.1·exp(−r²/100) cut at 25 (LAMMPS ``hybrid/overlay gauss``).
This engine runs each workload as LAMMPS does (direct sums with those cutoffs); for ``long`` it
also runs its particle–mesh attraction (no cutoff) and the full default model (all terms,
including the Eq. 9 dissipation that LAMMPS lacks). LAMMPS pairs are plain cut (no shift),
this engine's shifted-force: as a check that the workloads match, the initial forces of the
identical variants are compared with LAMMPS's plus the shift (the "force difference" column:
max over mobile automata, relative to the largest force). Every run is a fresh process with its thread count
(LAMMPS: OpenMP, ``-sf omp``). LAMMPS is never a dependency of the project: it lives in
``benchmarks/.lammps-venv`` (``--install``), used only here.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
LAMMPS_PIN = "lammps[mpi]==2025.7.22.4.0"
DT, SKIN, MARGIN = 0.005, 0.5, 40.0
REP_CUT, ATT_CUT = 3.0, 25.0


def install(venv: Path) -> None:
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    subprocess.run([str(venv / "bin" / "pip"), "install", "--quiet", LAMMPS_PIN], check=True)


def slab():
    from taichi_adhesion.lattice import triangular
    from taichi_adhesion.params import Slab
    return triangular(Slab())


def write_data(path: Path) -> None:
    """The slab as a LAMMPS data file (atom_style bond): ids 1..n in the engine's order."""
    lat = slab()
    x = lat.positions
    lo, hi = x.min(axis=0) - MARGIN, x.max(axis=0) + MARGIN
    bonds = [(i + 1, j + 1) for i in range(lat.n) for j in lat.bonds[i] if j > i]
    lines = ["slab for lammps_compare.py", "", f"{lat.n} atoms", f"{len(bonds)} bonds",
             "1 atom types", "1 bond types", "",
             f"{lo[0]} {hi[0]} xlo xhi", f"{lo[1]} {hi[1]} ylo yhi", "-0.5 0.5 zlo zhi", "",
             "Masses", "", "1 0.1", "", "Atoms # bond", ""]
    lines += [f"{i + 1} 1 1 {x[i, 0]:.17g} {x[i, 1]:.17g} 0.0" for i in range(lat.n)]
    lines += ["", "Bonds", ""] + [f"{k + 1} 1 {i} {j}" for k, (i, j) in enumerate(bonds)]
    path.write_text("\n".join(lines) + "\n")


def lammps_input(data: Path, workload: str, steps: int, dump: Path) -> str:
    """The input deck; steps = 0 dumps the initial forces instead of timing a run."""
    fixed = " ".join(str(i + 1) for i in np.flatnonzero(slab().fixed))
    if workload == "short":
        pair = [f"pair_style gauss {REP_CUT}", "pair_coeff 1 1 -10.0 1.0"]
    else:
        pair = [f"pair_style hybrid/overlay gauss {REP_CUT} gauss {ATT_CUT}",
                "pair_coeff 1 1 gauss 1 -10.0 1.0", "pair_coeff 1 1 gauss 2 0.1 0.01"]
    return "\n".join([
        "units lj", "dimension 2", "boundary f f p", "atom_style bond",
        f"read_data {data}", *pair,
        "bond_style harmonic", "bond_coeff 1 0.5 1.0",       # LAMMPS: K(r − r0)², ours K/2
        "special_bonds lj 1.0 1.0 1.0",                       # bonded pairs interact too
        f"neighbor {SKIN} bin", "neigh_modify every 1 delay 0 check yes",
        f"group bottom id {fixed}", "group mobile subtract all bottom",
        "variable fy atom 10.0*exp(-y)", "fix wall mobile addforce 0.0 v_fy 0.0",
        "fix move mobile nve", "fix flat all enforce2d", f"timestep {DT}",
        "thermo 0", f"run {steps}",
        f"write_dump all custom {dump} id {'x y' if steps else 'fx fy'} "
        "modify sort id format float %.17g",
    ]) + "\n"


def run_lammps(venv: Path, workload: str, steps: int, threads: int, work: Path) -> dict:
    data = work / "slab.data"
    dump = work / f"lammps_{workload}_{threads}.dump"
    inp = work / f"in.{workload}"
    inp.write_text(lammps_input(data, workload, steps, dump))
    log = work / f"log_{workload}_{threads}.lammps"
    env = dict(os.environ, OMP_NUM_THREADS=str(threads),
               LD_LIBRARY_PATH=f"{venv / 'lib'}:{os.environ.get('LD_LIBRARY_PATH', '')}")
    code = ("import sys; from lammps import lammps; "
            f"l = lammps(cmdargs=['-screen', 'none', '-log', {str(log)!r}, "
            f"'-sf', 'omp', '-pk', 'omp', '{threads}']); l.file({str(inp)!r}); l.close()")
    subprocess.run([str(venv / "bin" / "python"), "-c", code], env=env, check=True)
    text = log.read_text()
    loop = re.search(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", text)
    if loop is None:
        raise RuntimeError(f"no 'Loop time' in {log}")
    rows = np.loadtxt(dump, skiprows=9)
    return {"ms_per_step": 1e3 * float(loop.group(1)) / max(int(loop.group(2)), 1),
            "values": rows[np.argsort(rows[:, 0])][:, 1:3]}


def shift_forces(x: np.ndarray, workload: str) -> np.ndarray:
    """What this engine's shifted-force cutoffs add to LAMMPS's plain-cut pair forces:
    −Σ_j f_c/r·(x_i − x_j) over pairs within each cutoff (f_c = −U′(rc))."""
    from taichi_adhesion.engine.potentials import gaussian_cut
    terms = [(10.0, 1.0, REP_CUT)] + ([(-0.1, 10.0, ATT_CUT)] if workload == "long" else [])
    out = np.zeros_like(x)
    for i0 in range(0, len(x), 500):
        dx = x[i0:i0 + 500, None, :] - x[None, :, :]
        r = np.linalg.norm(dx, axis=2)
        for A, w, rc in terms:
            _, f_c = gaussian_cut(A, w, rc)
            inside = (r < rc) & (r > 0)
            out[i0:i0 + 500] -= np.einsum("ij,ijk->ik", np.where(inside, f_c / np.where(inside, r, 1), 0), dx)
    return out


def engine_variants(workload: str) -> dict[str, tuple[dict, tuple[str, ...] | None]]:
    """Label -> (ModelParams groups, terms; None = the model's defaults)."""
    base = {"bonds": {"model": "harmonic", "K0": 1.0}, "numerics": {"dt": DT, "skin": SKIN},
            "dissipation": {"eta": 0.0, "cutoff": REP_CUT}}
    rep = {"repulsion_cutoff": REP_CUT}
    if workload == "short":
        return {"identical (direct, rc = 3)":
                ({**base, "pair": {**rep, "attraction": "off"}}, ("repulsion", "bonds", "plate"))}
    return {
        "identical (direct attraction, rc = 25)":
            ({**base, "pair": {**rep, "attraction": "direct", "attraction_cutoff": ATT_CUT}},
             ("repulsion", "attraction", "bonds", "plate")),
        "PM attraction h = 2 (uncut, error 1e-5)":
            ({**base, "pair": {**rep, "attraction": "pm"}},
             ("repulsion", "attraction", "bonds", "plate")),
        "full default model (all terms, PM)":
            ({"bonds": {"model": "harmonic", "K0": 1.0}, "numerics": {"dt": DT}}, None),
    }


def engine_worker(spec: str) -> None:
    """Child process: time one engine variant; print JSON; save its initial forces."""
    args = json.loads(spec)
    import taichi as ti
    import taichi_adhesion as ta
    ta.runtime.init(threads=args["threads"])
    params = ta.ModelParams().replace(**args["groups"])
    sim = ta.Simulation(params, lattice=slab())
    if args["terms"] is not None:
        sim.set_terms(args["terms"])
    forces = sim.compute_forces()
    sim.step(5)  # compile
    sim.set_state(slab().positions)
    ti.sync()
    t0 = time.perf_counter()
    sim.step(args["steps"])
    ti.sync()
    ms = 1e3 * (time.perf_counter() - t0) / args["steps"]
    np.save(args["forces"], forces)
    print(json.dumps({"ms_per_step": ms, "builds": sim.grid.builds}))


def run_engine(groups: dict, terms, steps: int, threads: int, forces: Path) -> dict:
    """Time a variant in a fresh process; also returns its forces on the initial slab."""
    spec = json.dumps({"groups": groups, "terms": terms, "steps": steps, "threads": threads,
                       "forces": str(forces)})
    out = subprocess.run([sys.executable, __file__, "--engine-worker", spec], check=True,
                         capture_output=True, text=True).stdout
    result = json.loads(out.strip().splitlines()[-1])
    result["forces"] = np.load(forces)
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--install", action="store_true", help=f"pip install {LAMMPS_PIN} into --venv")
    ap.add_argument("--venv", type=Path, default=HERE / ".lammps-venv")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--workloads", nargs="+", default=["short", "long"], choices=["short", "long"])
    ap.add_argument("--repeats", type=int, default=1,
                    help="time every run this many times, LAMMPS and engine alternated; report "
                         "medians (this machine's run-to-run noise is ±20 %%)")
    ap.add_argument("--out", type=Path, help="also write the table to this markdown file")
    ap.add_argument("--engine-worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.engine_worker:
        return engine_worker(args.engine_worker)
    if args.install:
        install(args.venv)
        return
    if not (args.venv / "bin" / "python").exists():
        sys.exit(f"no LAMMPS venv at {args.venv}: run with --install first (or pass --venv)")
    lines = [f"# {datetime.date.today()}, {platform.machine()}, {os.cpu_count()} cores, "
             f"N = {slab().n}, dt = {DT}, {args.steps} steps, f64, medians of {args.repeats} "
             f"alternated repeats; command: python "
             f"benchmarks/lammps_compare.py {' '.join(sys.argv[1:])}", "",
             "| workload | engine | threads | ms/step | LAMMPS / engine | force difference |",
             "|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        write_data(work / "slab.data")
        for workload in args.workloads:
            for threads in args.threads:
                variants = engine_variants(workload)
                lmp_ms = []
                eng_ms: dict[str, list[float]] = {label: [] for label in variants}
                forces = {}
                for _ in range(args.repeats):  # alternated, so that drift hits all alike
                    lmp_ms.append(run_lammps(args.venv, workload, args.steps, threads,
                                             work)["ms_per_step"])
                    for label, (groups, terms) in variants.items():
                        eng = run_engine(groups, terms, args.steps, threads, work / "x.npy")
                        eng_ms[label].append(eng["ms_per_step"])
                        forces[label] = eng["forces"]
                # The same workload: LAMMPS's initial forces plus the cutoff shift are ours.
                f_lmp = run_lammps(args.venv, workload, 0, threads, work)["values"] \
                    + shift_forces(slab().positions, workload)
                mobile = ~slab().fixed
                lmp = float(np.median(lmp_ms))
                lines.append(f"| {workload} | LAMMPS 22 Jul 2025 | {threads} | {lmp:.2f} | 1 | — |")
                print(lines[-1], flush=True)
                for label, times in eng_ms.items():
                    ms = float(np.median(times))
                    dx = np.abs(forces[label] - f_lmp)[mobile].max() / np.abs(f_lmp).max() \
                        if label.startswith("identical") else float("nan")
                    lines.append(f"| {workload} | taichi_adhesion: {label} | {threads} | "
                                 f"{ms:.2f} | {lmp / ms:.2f}x | "
                                 f"{'—' if np.isnan(dx) else f'{dx:.2g}'} |")
                    print(lines[-1], flush=True)
    if args.out:
        args.out.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
