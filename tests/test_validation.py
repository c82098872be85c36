"""The automated claims on synthetic runs: each check can pass and can fail."""
import numpy as np

from taichi_adhesion.validation import detachment, positive_loads, shear_stress
from test_summary import synthetic


def test_detachment_passes_only_at_the_overdamped_rate(tmp_path):
    good = {p: synthetic(tmp_path / f"g{p}.h5", p, lambda t, p=p: 0.0 if t < 12 else -0.1 * abs(p) * (t - 12),
                         lambda t: 20.0 if t < 13 else 0.0) for p in (-45.0, -50.0)}
    assert detachment(good).passed is False  # Fz = P in the synthetic file, not 0
    # With Fz = 0 after detaching the claim holds; a slower rise fails it.
    for p, run in good.items():
        run.observables["Fz"].value[:] = 0.0
    assert detachment(good).passed
    slow = {p: synthetic(tmp_path / f"s{p}.h5", p, lambda t, p=p: -0.05 * abs(p) * max(t - 12, 0),
                         lambda t: 0.0) for p in (-45.0, -50.0)}
    for run in slow.values():
        run.observables["Fz"].value[:] = 0.0
    assert not detachment(slow).passed


def test_positive_loads_need_monotonic_growth_and_settling(tmp_path):
    runs = {p: synthetic(tmp_path / f"p{p}.h5", p, lambda t, p=p: min(t, 4.0) * (1 + p / 50),
                         lambda t, p=p: 10.0 + p) for p in (0.0, 25.0, 50.0)}
    assert positive_loads(runs).passed
    creeping = {p: synthetic(tmp_path / f"c{p}.h5", p, lambda t, p=p: 0.2 * t * (1 + p / 50),
                             lambda t, p=p: 10.0 + p) for p in (0.0, 25.0, 50.0)}
    assert not positive_loads(creeping).passed


def test_shear_stress_needs_one_tau_and_a_steady_slide(tmp_path):
    # synthetic(): Fx = −0.5·A, so Fx/A = 0.5 at every load and constant in time
    runs = {p: synthetic(tmp_path / f"t{p}.h5", p, lambda t: 1.0, lambda t, p=p: 10.0 + p)
            for p in (0.0, 25.0, 50.0)}
    claim = shear_stress(runs)
    assert claim.passed and "τ0 = 0.50" in claim.measured
    growing = {p: synthetic(tmp_path / f"u{p}.h5", p, lambda t: 1.0, lambda t, p=p: (10.0 + p) * (1 + t / 10))
               for p in (0.0, 25.0, 50.0)}
    assert not shear_stress(growing).passed
