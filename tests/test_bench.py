"""The speed-against-error benchmark: common start, errors against the reference, the table."""
import json

import numpy as np
import pytest

from cases import small_params
from taichi_adhesion.studies import bench
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.lattice import triangular
from taichi_adhesion.simulate.driver import run
from taichi_adhesion.scene import paper


@pytest.mark.slow
def test_run_from_a_given_initial_slab(tmp_path):
    """simulate.driver.run(initial=...) starts from those positions (bench: one start for all
    settings)."""
    params = small_params(slab={"columns": 20, "rows": 6}, ball={"R": 6.0})
    x0 = triangular(params.slab).positions * 1.05
    run(tmp_path / "a.h5", params, paper(5.0).truncated(0.2), progress=False, initial=x0)
    first = open_run(tmp_path / "a.h5").snapshots["position"].value[0]
    np.testing.assert_allclose(first, x0)
    with pytest.raises(ValueError, match=r"expected finite positions of shape \(120, 2\)"):
        run(tmp_path / "b.h5", params, paper(5.0).truncated(0.2), progress=False, initial=x0[:5])


SMALL = {"slab": {"columns": 60, "rows": 12}, "ball": {"R": 8.0}}
KNOBS = ("default", "1 thread", "f32", "PM h 4", "dissipation cut 4", "skin 1.0")


MEASURED = [s for s in bench.SETTINGS if s.label.split(" (")[0] in KNOBS]
"""The settings of bench.SETTINGS these tests measure (the rest are left to the study)."""


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    settings = MEASURED
    assert len(settings) == len(KNOBS)
    with pytest.MonkeyPatch.context() as mp:  # the workers' own equilibrium cache
        mp.setenv("TAICHI_ADHESION_CACHE", str(tmp_path_factory.mktemp("cache")))
        return out, bench.measure(out, settings, SMALL, t_end=13.0, progress=False)


@pytest.mark.slow
def test_every_knob_matches_the_reference_within_its_stated_error(results):
    """Each of the measured settings (MEASURED: every one of them there, none skipped, and no
    other) within its stated error."""
    _, res = results
    labels = {label for label in res if not label.startswith("_") and label != bench.REFERENCE.label}
    assert labels == {s.label for s in MEASURED}, (
        f"missing: {sorted({s.label for s in MEASURED} - labels)}, "
        f"unexpected: {sorted(labels - {s.label for s in MEASURED})}")
    for s in MEASURED:
        r = res[s.label]
        assert r["status"] == "complete", (s.label, r)
        assert r["ms_per_step"] > 0
        assert max(r["errors"].values()) <= s.tolerance, (s.label, r["errors"], s.tolerance)
        assert r["force_error"] <= s.force_tolerance, (s.label, r["force_error"])


@pytest.mark.slow
def test_thread_count_does_not_change_the_trajectory(results):
    """Gathers and serial deposits: 1 thread gives bitwise the 2-thread observables."""
    _, res = results
    one, two = (open_run(res[k]["out"]) for k in ("1 thread", bench.SETTINGS[0].label))
    for name in bench.OBSERVED:
        np.testing.assert_array_equal(one[name], two[name])


@pytest.mark.slow
def test_results_are_kept_and_reported(results, capsys):
    out, res = results
    stored = json.loads((out / "results.json").read_text())
    assert set(stored) == set(res)
    again = bench.measure(out, [s for s in bench.SETTINGS if s.label in res], SMALL, t_end=13.0,
                          progress=False)
    assert again == res  # nothing re-run
    text = bench.table(res)
    for label in res:
        if not label.startswith("_"):
            assert label in text
    front = bench.pareto(res)
    assert front and all(f in res for f in front)
    bench.plot(res, out / "p.png")
    assert (out / "p.png").stat().st_size > 10_000


def test_the_cli_hands_bench_its_arguments(capsys):
    from taichi_adhesion.cli import main
    with pytest.raises(SystemExit) as e:
        main(["bench", "--help"])
    assert e.value.code == 0 and "--t-end" in capsys.readouterr().out


def test_a_relative_error_of_zero_against_zero_is_zero():
    """Two runs whose ball left the slab alike (Fx 0 over the pull in both) agree: 0, not the
    NaN of 0/0; a difference against a zero scale is infinite, never hidden."""
    from taichi_adhesion.studies.bench import relative

    assert relative(0.0, 0.0) == 0.0
    assert relative(1e-3, 0.0) == float("inf")
    assert relative(1.0, 4.0) == 0.25
