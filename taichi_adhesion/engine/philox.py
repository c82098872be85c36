"""Philox4x32-10, the counter-based generator of Salmon, Moraes, Dror & Shaw (SC'11, "Parallel
random numbers: as easy as 1, 2, 3"; the Random123 library), in Taichi and in NumPy.

A draw is a pure function of a 128-bit counter and a 64-bit key: no state, so a run gives the
same numbers at any thread count, after a resume (the counter is rebuilt from the checkpointed
step) and as an ensemble member (the counter holds the automaton's index within its member).
The adhesion kinetics (adhesion.py) draws one number per automaton and step with the counter
(automaton, step low word, step high word, 0): 2^32 automata × 2^64 steps, none sharing an input.
``uniform`` makes one double in [0, 1) of 53 bits from two of the four output words.
``philox`` (NumPy) is the same function for the known-answer vectors and the tests.
"""
from __future__ import annotations

import numpy as np
import taichi as ti

M0, M1 = 0xD2511F53, 0xCD9E8D57  # the round multipliers
W0, W1 = 0x9E3779B9, 0xBB67AE85  # the key's Weyl increments (golden ratio, √3 − 1)
ROUNDS = 10


@ti.func
def _mulhilo(a, b):
    p = ti.cast(a, ti.u64) * ti.cast(b, ti.u64)
    return ti.cast(p >> ti.u64(32), ti.u32), ti.cast(p & ti.u64(0xFFFFFFFF), ti.u32)


@ti.func
def philox4x32(c0, c1, c2, c3, k0, k1):
    """The four 32-bit output words for counter (c0, c1, c2, c3) and key (k0, k1), all u32."""
    x0, x1, x2, x3 = c0, c1, c2, c3
    a, b = k0, k1
    for _ in ti.static(range(ROUNDS)):
        hi0, lo0 = _mulhilo(ti.u32(M0), x0)
        hi1, lo1 = _mulhilo(ti.u32(M1), x2)
        x0, x1, x2, x3 = hi1 ^ x1 ^ a, lo1, hi0 ^ x3 ^ b, lo0
        a, b = a + ti.u32(W0), b + ti.u32(W1)
    return x0, x1, x2, x3


@ti.func
def uniform(c0, c1, c2, c3, k0, k1) -> ti.f64:
    """A double in [0, 1), a multiple of 2^−53, from output words 0 (27 bits) and 1 (26)."""
    x0, x1, _, _ = philox4x32(c0, c1, c2, c3, k0, k1)
    high = ti.cast(x0 >> ti.u32(5), ti.u64)
    low = ti.cast(x1 >> ti.u32(6), ti.u64)
    return ti.cast((high << ti.u64(26)) | low, ti.f64) * (1.0 / 9007199254740992.0)


def philox(counter: np.ndarray, key: np.ndarray) -> np.ndarray:
    """Philox4x32-10 in NumPy: counters [..., 4] and keys [..., 2] of uint32 (broadcast) to the
    output words [..., 4]."""
    x = [np.asarray(counter, dtype=np.uint64)[..., j].copy() for j in range(4)]
    k = np.asarray(key, dtype=np.uint64)
    a, b = k[..., 0].copy(), k[..., 1].copy()
    mask = np.uint64(0xFFFFFFFF)
    for _ in range(ROUNDS):
        p0, p1 = np.uint64(M0) * x[0], np.uint64(M1) * x[2]
        x = [(p1 >> np.uint64(32)) ^ x[1] ^ a, p1 & mask, (p0 >> np.uint64(32)) ^ x[3] ^ b,
             p0 & mask]
        a, b = (a + np.uint64(W0)) & mask, (b + np.uint64(W1)) & mask
    return np.stack(np.broadcast_arrays(*x), axis=-1).astype(np.uint32)


def uniforms(counter: np.ndarray, key: np.ndarray) -> np.ndarray:
    """``uniform`` in NumPy: the doubles of counters [..., 4] and keys [..., 2]."""
    words = philox(counter, key).astype(np.uint64)
    bits = ((words[..., 0] >> np.uint64(5)) << np.uint64(26)) | (words[..., 1] >> np.uint64(6))
    return bits.astype(np.float64) / 9007199254740992.0
