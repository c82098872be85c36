"""The energy ledger (engine/ledger.py, analysis/energy.py): ΔKE = Σ_t W_t + W_glue to round-off
on every adhesion reading, each column needed for it, the books restored bitwise from a
checkpoint, velocity Verlet's energy error ε of second order, and `info --energy`."""
import dataclasses

import numpy as np
import pytest

from cases import small_params
from clirun import cli_here
from taichi_adhesion import Simulation
from taichi_adhesion.analysis.energy import balance
from taichi_adhesion.io.h5md import RunWriter, open_run
from taichi_adhesion.simulate.observables import OBSERVABLES, Reference, measure_members
from taichi_adhesion.terms import CONSERVATIVE, KINETIC, LEDGER

TOL = 1e-10
"""The identity's tolerance, relative to Σ|W|: f64 round-off over a few hundred steps is ~1e-15."""

READINGS = {
    "tether": {},
    "surface_slip": {"anchor": "surface", "slip": "tangential", "rest": 0.3},
    "glue": {"rule": "glue", "detach": "force"},
    "bell": {"kinetics": "bell", "k_on": 2.0, "k_off": 0.05, "f_beta": 2.0},
    "off": {"rule": "off"},
}


def pressed(params, dt: float | None = None) -> Simulation:
    """A Simulation of ``params`` with the ball placed 0.6 into the slab, pressed at P = 5 and
    pulled at Vx = 1 (every term at work)."""
    if dt is not None:
        params = dataclasses.replace(params, numerics=dataclasses.replace(params.numerics, dt=dt))
    sim = Simulation(params)
    x = sim.positions
    sim.set_ball((x[:, 0].mean(), x[:, 1].max() + params.ball.R - 0.6))
    sim.drive(load=5.0, vx=1.0, vertical=True)
    return sim


def books_after(sim: Simulation, chunks=(40, 40, 40)):
    """(ΔKE, the ledger's change) after each chunk of steps."""
    ke0, l0 = sim.kinetic_energy(), sim.ledgers()[0]
    out = []
    for n in chunks:
        sim.step(n)
        out.append((sim.kinetic_energy() - ke0, dict(zip(LEDGER, sim.ledgers()[0] - l0))))
    return out


def residual(dke: float, books: dict, columns) -> float:
    return abs(dke - sum(books[c] for c in columns))


def check_identity(sim: Simulation, active) -> None:
    """The identity closes within TOL·Σ|W| after every chunk; at the end, every column of
    ``active`` is over 100 tolerances, and leaving any one out breaks the identity."""
    for dke, books in books_after(sim):
        scale = sum(abs(v) for v in books.values())
        assert residual(dke, books, KINETIC) <= TOL * scale, books
    tol = TOL * scale
    for c in active:
        assert abs(books[c]) >= 100 * tol, (c, books[c], tol)
    for c in KINETIC:
        if abs(books[c]) >= 100 * tol:
            assert residual(dke, books, [k for k in KINETIC if k != c]) > tol, c
    for c in set(KINETIC) - set(active):  # a term that did not act booked nothing
        assert books[c] == 0.0, (c, books[c])


def test_identity_closes_and_needs_every_term():
    """The small tethered slab pressed and pulled: every term but the glue acts."""
    with pressed(small_params()) as sim:
        check_identity(sim, [c for c in KINETIC if c != "glue"])


@pytest.mark.slow
@pytest.mark.parametrize("reading", [r for r in READINGS if r != "tether"])
def test_identity_closes_on_each_reading(reading):
    """Each adhesion reading (a surface anchor with slip, the glue, Bell kinetics, no rule); the
    glue's own column is needed where it holds automata."""
    params = small_params(adhesion=READINGS[reading])
    idle = {"glue": ("tether",), "off": ("tether", "glue")}.get(reading, ("glue",))
    with pressed(params) as sim:
        check_identity(sim, [c for c in KINETIC if c not in idle])


def test_the_books_do_not_depend_on_the_chunks():
    """60 steps in one call, or in calls of 7, 23 and 30 (a chunk's closing half kick is then
    booked at its end, not at the next step's start): bitwise the same books and state."""
    params = small_params()
    with pressed(params) as a, pressed(params) as b:
        a.step(60)
        for n in (7, 23, 30):
            b.step(n)
        assert np.array_equal(a.ledgers(), b.ledgers())
        assert np.array_equal(a.velocities, b.velocities)


@pytest.mark.slow
def test_checkpoint_restores_the_books_bitwise():
    """A run restored from a checkpoint books every later step as the run that went on."""
    params = small_params()
    with pressed(params) as a:
        a.step(30)
        cp = a.checkpoint()
        a.step(25)
        with Simulation(params) as b:
            b.restore(cp)
            b.step(25)
            assert np.array_equal(a.ledgers(), b.ledgers())
            assert np.array_equal(a.positions, b.positions)


@pytest.mark.slow
def test_energy_error_is_second_order_without_events():
    """Without the adhesion rule (no force switches inside a step) ε over a fixed time falls
    four-fold when dt halves (measured 3.97 and 4.00 here; 3 to 5 allows the O(dt³) rest)."""
    params = small_params(adhesion={"rule": "off"})
    eps = []
    for dt in (0.02, 0.01, 0.005):
        with pressed(params, dt) as sim:
            u0, l0 = sim.potential_energy(), sim.ledgers()[0]
            sim.step(int(round(2.0 / dt)))
            books = dict(zip(LEDGER, sim.ledgers()[0] - l0))
            eps.append(sim.potential_energy() - u0 + sum(books[c] for c in CONSERVATIVE)
                       - books["drive"] - books["events"])
    ratios = [eps[0] / eps[1], eps[1] / eps[2]]
    assert all(3.0 < r < 5.0 for r in ratios), (eps, ratios)


def ledger_run(path, sim: Simulation, records: int = 6, every: int = 10):
    """A run file of ``sim`` with the observables measured as the driver measures them."""
    x = sim.positions
    ref = Reference(surface_y=float(x[:, 1].max()), spacing=1.0, R=sim.params.ball.R,
                    dR_crit=sim.params.adhesion.dR_crit)
    w = RunWriter(path, n_particles=sim.n, box=np.array([[0.0, 0.0], [40.0, 40.0]]),
                  parameters={}, metadata={"creator_version": "t"}, observables=OBSERVABLES)
    for _ in range(records):
        w.write_observables(sim.steps, sim.time, measure_members(sim, ref, 1)[0])
        sim.step(every)
    w.set_status("complete")
    w.close()


def test_info_energy_prints_the_balance(tmp_path, capsys):
    """`info --energy` on a run with the ledger: every column, and the identity to round-off;
    on a run without one, a one-line refusal."""
    with pressed(small_params()) as sim:
        ledger_run(tmp_path / "run.h5", sim)
    out = cli_here(capsys, "info", "--energy", str(tmp_path / "run.h5"))
    assert out.returncode == 0, out.stderr
    for name in LEDGER:
        assert f"    {name} " in out.stdout
    line = next(s for s in out.stdout.splitlines() if "identity" in s)
    relative = float(line.split(", ")[1].split(" of")[0])
    assert relative <= TOL
    books = balance(open_run(tmp_path / "run.h5"))
    assert len(books.time) == 6 and np.all(np.abs(books.residual) <= TOL * books.scale)
    assert books.kinetic[-1] != 0.0

    observables = {k: v for k, v in OBSERVABLES.items() if k != "energy_ledger"}
    w = RunWriter(tmp_path / "old.h5", n_particles=1, box=np.array([[0.0, 0.0], [1.0, 1.0]]),
                  parameters={}, metadata={"creator_version": "t"}, observables=observables)
    w.write_observables(0, 0.0, {k: (np.zeros(s) if s else 0.0) for k, s in observables.items()})
    w.close()
    old = cli_here(capsys, "info", "--energy", str(tmp_path / "old.h5"))
    assert old.returncode == 2
    assert "records no energy ledger" in old.stderr


def test_the_ledger_table_gives_the_error_ratio_between_dt_and_its_half():
    """studies.ledger.table: ε(dt)/ε(dt/2) on the row at dt of each preset and slab (4.0 for a
    second-order error), none where no half-step row shares its slab; ε against D in percent."""
    from taichi_adhesion.studies.ledger import Row, table

    rows = [Row("paper", "20 x 8", 0.02, 100.0, 1e-15, -0.4, 0.5, 10.0),
            Row("paper", "20 x 8", 0.01, 100.0, 1e-15, -0.1, 0.2, 10.0),
            Row("paper", "40 x 8", 0.02, 100.0, 1e-15, -0.4, 0.5, 10.0)]
    lines = table(rows)
    assert lines[2].endswith("| 5.00% | 4 |")
    assert lines[3].endswith("| 2.00% |  |") and lines[4].endswith("| 5.00% |  |")
