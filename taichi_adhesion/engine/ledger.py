"""The energy ledger: every automaton's work per force term, and the jumps of the adhesion
rule's events, accumulated each step in f64 (docs/model.md, "The energy ledger").

Velocity Verlet (integrate.py) moves a free automaton's velocity by half kicks v → v + h·f/m,
each of which changes ½m|v|² by exactly h·f·v + h²·f·f/(2m). With f = Σ_t f_t over the terms,
the term t's share is W_t = h·f_t·v + h²·f_t·f/(2m), so that Σ_t W_t is the kinetic energy's
change to round-off: over a step, the integrator's discrete work–kinetic-energy theorem
ΔKE = Σ_t (dt/4)·[f_t,n·(v_n + v_n+½) + f_t,n+1·(v_n+½ + v_n+1)]. A force evaluation stores
f_t·v and f_t·f per automaton and term (``f_dot_v``, ``f_dot_f``); a kick after it, at a
velocity v + c·f/m (c: the kicks' time since the evaluation, ``kicked``), books
h·(f_t·v) + h·(c + h/2)·(f_t·f)/m.

Besides the kicks (columns ``TERMS``):
- ``glue``: the kinetic energy a glued automaton is given by following the ball (its velocity
  set to the ball's: at capture and every step while glued);
- ``events``: the potential energy the rule's events change by hand: a capture (the ball's
  Eqs. 6–7 switched off for a glued or replaced automaton, a stretched surface spring put in),
  a release (the spring's energy gone, Eqs. 6–7 back) and a tether's slip;
- per member, ``drive_work``: the work the drive does on the conservative terms by moving the
  ball, −½(F_n + F_n+1)·ΔX per step (the trapezoid), F the conservative force on the ball.

So ΔKE = Σ_t W_t + W_glue exactly (to round-off), and the mismatch ε = ΔU + Σ_cons W_t −
W_drive − W_events is velocity Verlet's energy error: O(dt²) over a fixed time, O(dt) where an
adhesion event switches a force inside a step (docs/energy_ledger.md).
"""

import taichi as ti

from ..terms import LEDGER, TERMS

COLUMNS = LEDGER[:-1]
"""The ledger's columns per automaton: the kicks' work of each term, then the jumps (the last,
the drive's work, is per member)."""
GLUE, EVENTS = COLUMNS.index("glue"), COLUMNS.index("events")


@ti.func
def kicks(state, i, h0, h1, c, inv_m):
    """Book two successive half kicks of automaton i: h0 (none if 0) at the offset c since the
    evaluation, then h1 at c + h0; each W_t += h·(f_t·v) + h·(c + h/2)·(f_t·f)/m (the module
    docstring). Each half kick is booked by itself, in the order made, so that the books do
    not depend on how the steps are chunked (integrate.py); the two share one pass over the
    books."""
    b0 = h0 * (c + 0.5 * h0) * inv_m
    c1 = c + h0
    b1 = h1 * (c1 + 0.5 * h1) * inv_m
    for t in ti.static(range(len(TERMS))):
        fv, ff = state.f_dot_v[i, t], state.f_dot_f[i, t]
        w = state.work[i, t]
        if h0 > 0.0:
            w = w + h0 * fv + b0 * ff
        state.work[i, t] = w + h1 * fv + b1 * ff


@ti.func
def book(state, i, column: ti.template(), value):
    """Add ``value`` to automaton i's ``column`` (GLUE or EVENTS)."""
    state.work[i, column] = state.work[i, column] + ti.cast(value, ti.f64)


@ti.func
def carry(state, i, v_old, v_new, mass):
    """The kinetic energy given to automaton i by setting its velocity (glue)."""
    book(state, i, GLUE, 0.5 * mass * (v_new.norm_sqr() - v_old.norm_sqr()))
