"""A ball's approach and retreat read against the theories (taichi_adhesion/analysis/pulloff.py,
issue 22 items 3–4) on synthetic traces whose answers are known: the pull-off is the retreat's
least load, a retreat still falling at its end reached none (``unreached``: the radii the
report's exponent and summary both name as bounds), two speeds' loads compared on the slower's
heights, and the pull-off's exponent in R."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from taichi_adhesion.analysis import pulloff as po


@dataclass(frozen=True)
class Pass:
    """The samples ``quasi_static``, ``pulloff`` and ``reached`` read: the ball's height, its
    load and whether it was retreating."""

    height: np.ndarray
    load: np.ndarray
    retreating: np.ndarray


def approach_and_retreat(P0: float, end: float = 3.0, shift: float = 0.0, n: int = 201) -> Pass:
    """Down from 1.5 to −2 and up to ``end``: a Hertz-like load on the approach, on the retreat
    a pull to P0 at height 1 that then relaxes to 0 (past ``end`` if end < 1: no pull-off
    reached; at end = 3 the heights step by 0.025 through 1); ``shift`` added to the retreat's
    load."""
    down = np.linspace(1.5, -2.0, n)
    up = np.linspace(-2.0, end, n)
    pull = np.where(up < 1.0, P0 * (up + 2.0) / 3.0, P0 * np.exp(-(up - 1.0)))
    load = np.concatenate([np.clip(-down, 0.0, None) ** 1.5, 10.0 * (-up).clip(0.0) ** 1.5 + pull
                           + shift])
    return Pass(np.concatenate([down, up]), load, np.repeat([False, True], n))


def test_the_pulloff_is_the_retreat_s_least_load():
    trace = approach_and_retreat(-5.0)
    k = po.pulloff(trace)
    assert trace.retreating[k] and trace.height[k] == pytest.approx(1.0, abs=1e-12)
    assert trace.load[k] == pytest.approx(-5.0, rel=1e-12)
    assert po.reached(trace)
    falling = approach_and_retreat(-5.0, end=0.5)  # still pulling harder at its end
    assert po.pulloff(falling) == falling.load.size - 1 and not po.reached(falling)


def test_unreached_names_the_radii_without_a_pull_off_in_order():
    """The report's summary and exponent line read the same radii from it (issue 37 item 5)."""
    reached, falling = approach_and_retreat(-5.0), approach_and_retreat(-5.0, end=0.5)
    assert po.unreached({120.0: falling, 30.0: reached, 60.0: falling}) == [60.0, 120.0]
    assert po.unreached({30.0: reached, 60.0: reached}) == []


def test_quasi_static_compares_two_speeds_on_the_slower_s_heights():
    slow = approach_and_retreat(-5.0)
    same = po.quasi_static(slow, slow)
    assert same["pulloff"] == (pytest.approx(-5.0, rel=1e-12),) * 2
    assert same["loading"] == 0.0 and same["unloading"] == 0.0
    # the faster one's retreat 0.1 × |the pull-off| lower throughout, its approach the same
    fast = approach_and_retreat(-5.0, shift=-0.1 * 5.0)
    moved = po.quasi_static(slow, fast)
    assert moved["loading"] == pytest.approx(0.0, abs=1e-12)
    assert moved["unloading"] == pytest.approx(0.1, rel=1e-9)


def test_the_exponent_of_a_power_law_is_its_power():
    R = [30.0, 60.0, 120.0]
    assert po.exponent(R, [-3.0 * r ** (1 / 3) for r in R]) == pytest.approx(1 / 3, rel=1e-12)
    assert po.exponent(R, [-3.0 * r**0.5 for r in R]) == pytest.approx(0.5, rel=1e-12)
