"""The Park–Miller "minimal standard" generator every insertion fix draws from.

s ← 16807·s mod (2³¹ − 1) with Schrage's factorisation (no 64-bit product needed), and
u = s·(1/(2³¹ − 1)) with the reciprocal computed once. The first value comes from the
advanced state: the seed itself is never returned. Gaussian deviates use the polar
Box–Muller method, which makes two deviates per accepted pair; the second is cached and
returned by the next call.
"""

from __future__ import annotations

import math

import numpy as np

from pyliggghts.insert.lehmer import MODULUS, MULTIPLIER, RECIPROCAL, SCHRAGE_Q, SCHRAGE_R


def _step(seed: int) -> int:
    # pure-Python twin of park_miller_step (one draw is cheaper without the dispatch)
    k = seed // SCHRAGE_Q
    seed = MULTIPLIER * (seed - k * SCHRAGE_Q) - SCHRAGE_R * k
    return seed + MODULUS if seed < 0 else seed


class ParkMiller:
    """One generator: integer state plus the cached second Gaussian deviate."""

    __slots__ = ("seed", "_gauss_saved", "_gauss_second")

    def __init__(self, seed: int) -> None:
        self.reset(seed)

    def reset(self, seed: int) -> None:
        """Plain reset: the state becomes `seed`, the Gaussian cache is dropped."""
        if not 0 < seed < MODULUS:
            raise ValueError(f"Park–Miller seed must be in 1..{MODULUS - 1}, got {seed}")
        self.seed = int(seed)
        self._gauss_saved = False
        self._gauss_second = 0.0

    def uniform(self) -> float:
        """u in (0, 1)."""
        self.seed = _step(self.seed)
        return self.seed * RECIPROCAL

    def uniforms(self, n: int) -> np.ndarray:
        """The next n uniforms, in draw order (one compiled loop; MC volumes draw 3·10⁵)."""
        from pyliggghts.insert.random_kernels import park_miller_uniforms  # numba: only when drawing in bulk

        out, self.seed = park_miller_uniforms(np.int64(self.seed), np.int64(n))
        self.seed = int(self.seed)
        return out

    def gaussian(self) -> float:
        """Standard normal deviate, polar Box–Muller.

        v1 = 2u₁ − 1, v2 = 2u₂ − 1 until 0 < s = v1² + v2² < 1; fac = √(−2 ln s / s);
        returns v2·fac now and v1·fac on the next call.
        """
        if self._gauss_saved:
            self._gauss_saved = False
            return self._gauss_second
        while True:
            v1 = 2.0 * self.uniform() - 1.0
            v2 = 2.0 * self.uniform() - 1.0
            rsq = v1 * v1 + v2 * v2
            if 0.0 < rsq < 1.0:
                break
        fac = math.sqrt(-2.0 * math.log(rsq) / rsq)
        self._gauss_second = v1 * fac
        self._gauss_saved = True
        return v2 * fac

    def get_state(self) -> tuple[int, bool, float]:
        """Everything needed to continue the sequence (for restart files)."""
        return self.seed, self._gauss_saved, self._gauss_second

    def set_state(self, state: tuple[int, bool, float]) -> None:
        self.seed, self._gauss_saved, self._gauss_second = int(state[0]), bool(state[1]), float(state[2])
