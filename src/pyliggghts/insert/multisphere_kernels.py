"""The compiled Monte-Carlo loops of a clump template (numba): 3.8 draws its bounding sphere,
then 3·ntry points for the volume and centre of mass, 3·ntry for the inertia tensor and 3·ntry
for the volume weights, all from the template's Park–Miller generator in that order. Each
function takes the generator state and returns the state after its last draw.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from pyliggghts.insert.random_kernels import park_miller_step
from pyliggghts.insert.lehmer import RECIPROCAL

SHUFFLES = 200


@njit(cache=True, error_model="numpy")
def bounding_sphere(seed, x, r):
    """Best of 200 randomised passes: start from a random sphere, visit the others in random
    order (redraw while the drawn index is visited, k = trunc(u·n)); a sphere not contained
    moves the centre by d·f, f = (|d| + r − R)/(2|d|), and R grows by |d·f|.
    Returns (centre float64[3], radius, state)."""
    n = r.shape[0]
    best_r = 1e8
    best_x = np.zeros(3)
    visited = np.zeros(n, dtype=np.uint8)
    for _shuffle in range(SHUFFLES):
        visited[:] = 0
        nvisited = 0
        isphere = -1
        while isphere < 0 or visited[isphere] != 0:
            seed = park_miller_step(seed)
            isphere = int(seed * RECIPROCAL * n)
        nvisited += 1
        visited[isphere] = 1
        cx = x[isphere, 0]
        cy = x[isphere, 1]
        cz = x[isphere, 2]
        rb = r[isphere]
        while nvisited < n:
            while isphere < 0 or visited[isphere] != 0:
                seed = park_miller_step(seed)
                isphere = int(seed * RECIPROCAL * n)
            nvisited += 1
            visited[isphere] = 1
            d0 = x[isphere, 0] - cx
            d1 = x[isphere, 1] - cy
            d2 = x[isphere, 2] - cz
            dist = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            if dist + r[isphere] > rb:
                fact = (dist + r[isphere] - rb) / (2.0 * dist)
                d0 *= fact
                d1 *= fact
                d2 *= fact
                cx = cx + d0
                cy = cy + d1
                cz = cz + d2
                rb += math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if rb < best_r:
            best_r = rb
            best_x[0] = cx
            best_x[1] = cy
            best_x[2] = cz
    return best_x, best_r, seed


@njit(cache=True, error_model="numpy", inline="always")
def _draw_point(seed, lo, hi, p):
    for k in range(3):
        seed = park_miller_step(seed)
        p[k] = lo[k] + (hi[k] - lo[k]) * (seed * RECIPROCAL)
    return seed


@njit(cache=True, error_model="numpy", inline="always")
def _first_hit(p, x, r):
    """Index of the first sphere containing p (|p − x_j|² < r_j², summed x, y, z), or −1."""
    for j in range(r.shape[0]):
        d0 = p[0] - x[j, 0]
        d1 = p[1] - x[j, 1]
        d2 = p[2] - x[j, 2]
        if d0 * d0 + d1 * d1 + d2 * d2 < r[j] * r[j]:
            return j
    return -1


@njit(cache=True, error_model="numpy")
def volume_and_centre(seed, x, r, lo, hi, ntry):
    """Hits among ntry box points and their running mean c ← (c·k + p)/(k + 1).
    Returns (hits, centre float64[3], state)."""
    p = np.zeros(3)
    c = np.zeros(3)
    hits = 0
    for _ in range(ntry):
        seed = _draw_point(seed, lo, hi, p)
        if _first_hit(p, x, r) >= 0:
            k = float(hits)
            for a in range(3):
                c[a] = (c[a] * k + p[a]) / (k + 1.0)
            hits += 1
    return hits, c, seed


@njit(cache=True, error_model="numpy")
def inertia_sums(seed, x, r, lo, hi, ntry):
    """Σ over hit points of (y² + z², −xy, −xz; −yx, x² + z², −yz; −zx, −zy, x² + y²),
    each entry accumulated on its own as 3.8 does. Returns (sums float64[3,3], state)."""
    p = np.zeros(3)
    m = np.zeros((3, 3))
    for _ in range(ntry):
        seed = _draw_point(seed, lo, hi, p)
        if _first_hit(p, x, r) >= 0:
            m[0, 0] += p[1] * p[1] + p[2] * p[2]
            m[0, 1] -= p[0] * p[1]
            m[0, 2] -= p[0] * p[2]
            m[1, 0] -= p[1] * p[0]
            m[1, 1] += p[0] * p[0] + p[2] * p[2]
            m[1, 2] -= p[1] * p[2]
            m[2, 0] -= p[2] * p[0]
            m[2, 1] -= p[2] * p[1]
            m[2, 2] += p[0] * p[0] + p[1] * p[1]
    return m, seed


@njit(cache=True, error_model="numpy")
def volume_weights(seed, x, r, lo, hi, ntry):
    """Each sphere's share of the clump volume: a point inside n spheres gives each 1/n; the
    sums are divided by the number of points inside any sphere. Returns (weights, state)."""
    n = r.shape[0]
    p = np.zeros(3)
    w = np.zeros(n)
    inside = np.zeros(n, dtype=np.uint8)
    total = 0
    for _ in range(ntry):
        seed = _draw_point(seed, lo, hi, p)
        nhits = 0.0
        for j in range(n):
            d0 = p[0] - x[j, 0]
            d1 = p[1] - x[j, 1]
            d2 = p[2] - x[j, 2]
            inside[j] = 1 if d0 * d0 + d1 * d1 + d2 * d2 < r[j] * r[j] else 0
            if inside[j]:
                nhits += 1.0
        for j in range(n):
            if inside[j]:
                w[j] += 1.0 / nhits
        if nhits > 0.0:
            total += 1
    if total > 0:
        inv = 1.0 / float(total)
        for j in range(n):
            w[j] *= inv
    return w, seed
