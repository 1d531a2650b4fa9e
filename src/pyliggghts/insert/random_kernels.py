"""The compiled Park–Miller loops (numba) behind `random.ParkMiller.uniforms` and the placement
scan: the same recurrence as `random._step`, many draws per call. Kept apart so that reading
an insertion fix (and `--check`) does not load numba.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pyliggghts.insert.lehmer import MODULUS, MULTIPLIER, RECIPROCAL, SCHRAGE_Q, SCHRAGE_R


@njit(cache=True, error_model="numpy")
def park_miller_step(seed):
    """Next state: a·s mod m, Schrage's form  a·(s − k·q) − r·k (+ m if negative), k = s div q."""
    k = seed // SCHRAGE_Q
    seed = MULTIPLIER * (seed - k * SCHRAGE_Q) - SCHRAGE_R * k
    if seed < 0:
        seed += MODULUS
    return seed


@njit(cache=True, error_model="numpy")
def park_miller_uniforms(seed, n):
    """n uniforms u_k = s_k·(1/m) from the states after `seed`; returns (u: float64[n], state)."""
    out = np.empty(n, dtype=np.float64)
    for i in range(n):
        seed = park_miller_step(seed)
        out[i] = seed * RECIPROCAL
    return out, seed


@njit(cache=True, error_model="numpy")
def park_miller_uniforms_states(seed, n):
    """Like park_miller_uniforms, plus the state after each draw (int64[n]), so a caller that
    draws ahead can rewind the generator to just after the last draw it really used."""
    out = np.empty(n, dtype=np.float64)
    states = np.empty(n, dtype=np.int64)
    for i in range(n):
        seed = park_miller_step(seed)
        out[i] = seed * RECIPROCAL
        states[i] = seed
    return out, states
