"""Fast, draw-for-draw identical placement of one event's spheres.

The region generator is used only for candidates during an event, so its draws can be made
ahead in chunks and the generator rewound afterwards to just after the last draw used.
A chunk's points get their region test (inside, and for all_in not closer than r to the
surface) in one vectorised call. A compiled scan then walks the points in draw order with
the try counter, the box-border redraw and the overlap test. The velocity draws belong to
another generator and never influence which candidate is accepted, so they are made
afterwards, as many as the scan says the real loop would have made, in the same order.
The overlap partners sit in a cell grid; the test itself is unchanged
((dx·dx + dy·dy) + dz·dz ≤ (r + r_o)², any partner), so the grid only skips far partners.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pyliggghts.insert.random import ParkMiller
from pyliggghts.insert.random_kernels import park_miller_uniforms_states

FOUND, REFILL, EXHAUSTED = 0, 1, 2


# ---- cell grid of overlap partners -------------------------------------------------------


@njit(cache=True, error_model="numpy")
def _cell_of(p, grid_lo, inv_cell, ncell):
    """Cell index of point p, clamped to the grid (far points land in edge cells)."""
    c = np.empty(3, dtype=np.int64)
    for k in range(3):
        i = int(np.floor((p[k] - grid_lo[k]) * inv_cell[k]))
        c[k] = min(max(i, 0), ncell[k] - 1)
    return c


@njit(cache=True, error_model="numpy")
def grid_add(j, x, grid_lo, inv_cell, ncell, head, next_in_cell):
    """Put partner j (position x[j]) at the front of its cell's list."""
    c = _cell_of(x[j], grid_lo, inv_cell, ncell)
    cell = (c[0] * ncell[1] + c[1]) * ncell[2] + c[2]
    next_in_cell[j] = head[cell]
    head[cell] = j


@njit(cache=True, error_model="numpy")
def grid_overlaps(p, r, x, radius, grid_lo, inv_cell, ncell, head, next_in_cell):
    """True if a partner in the 27 cells around p overlaps a sphere of radius r at p:
    (dx·dx + dy·dy) + dz·dz ≤ (r_o + r)², dx = x_o − p."""
    c = _cell_of(p, grid_lo, inv_cell, ncell)
    for i in range(max(c[0] - 1, 0), min(c[0] + 2, ncell[0])):
        for j in range(max(c[1] - 1, 0), min(c[1] + 2, ncell[1])):
            for k in range(max(c[2] - 1, 0), min(c[2] + 2, ncell[2])):
                o = head[(i * ncell[1] + j) * ncell[2] + k]
                while o >= 0:
                    dx = x[o, 0] - p[0]
                    dy = x[o, 1] - p[1]
                    dz = x[o, 2] - p[2]
                    reach = radius[o] + r
                    if dx * dx + dy * dy + dz * dz <= reach * reach:
                        return True
                    o = next_in_cell[o]
    return False


@njit(cache=True, error_model="numpy")
def scan_candidates(points, ok, start, r, box_lo, box_hi, border, overlapcheck, tries, maxtry,
                    x, radius, grid_lo, inv_cell, ncell, head, next_in_cell):
    """Walk points[start:] as the insertion loop would for one sphere of radius r.

    A point with ok False is a redraw inside the region generator (no try). Each ok point
    is one try; on the try that reaches maxtry the point is discarded (EXHAUSTED). With the
    border check a point closer than r to a box face is redrawn (next try). Otherwise one
    velocity is drawn, then the overlap test decides. Returns (status, index of the last
    point used, velocity draws made, tries).
    """
    n_velocity = 0
    if tries >= maxtry:
        return EXHAUSTED, start - 1, n_velocity, tries
    for i in range(start, len(points)):
        if not ok[i]:
            continue
        tries += 1
        if tries >= maxtry:
            return EXHAUSTED, i, n_velocity, tries
        p = points[i]
        if border:
            d = np.inf
            for k in range(3):
                d = min(d, abs(p[k] - box_lo[k]), abs(box_hi[k] - p[k]))
            if d < r:
                continue
        n_velocity += 1
        if overlapcheck and grid_overlaps(p, r, x, radius, grid_lo, inv_cell, ncell, head, next_in_cell):
            continue
        return FOUND, i, n_velocity, tries
    return REFILL, len(points) - 1, n_velocity, tries


# ---- Python side -------------------------------------------------------------------------


class CandidateStream:
    """Region-generator points in [lo, hi], drawn ahead in chunks; `ok(r)` is the region test
    of every point from the read position on; `rewind()` leaves the generator just after the
    last draw used."""

    def __init__(self, region, rng: ParkMiller, lo, hi, all_in: bool, chunk: int = 1024) -> None:
        self.region, self.rng, self.all_in = region, rng, all_in
        self.lo, self.ext = lo, hi - lo
        self.chunk = chunk
        self.state_before = rng.seed  # generator state before the current chunk
        self.pos = 0  # next unread point of the chunk
        self._draw()

    def _draw(self) -> None:
        u, self.states = park_miller_uniforms_states(np.int64(self.state_before), np.int64(3 * self.chunk))
        self.points = self.lo + u.reshape(-1, 3) * self.ext
        self.inside = self.region.inside(self.points)
        self._ok_radius = None

    def refill(self) -> None:
        """The chunk is used up: continue from its last state with a larger one."""
        self.state_before = int(self.states[-1])
        self.chunk = min(2 * self.chunk, 65536)
        self.pos = 0
        self._draw()

    def ok(self, r: float) -> np.ndarray:
        if not self.all_in:
            return self.inside
        cached = self._ok_radius
        if cached is None or cached[0] != r or cached[1] > self.pos:
            ok = np.zeros(len(self.points), dtype=bool)
            rest = self.points[self.pos:]
            ok[self.pos:] = self.inside[self.pos:] & ~self.region.near_surface(rest, r)
            self._ok, self._ok_radius = ok, (r, self.pos)
        return self._ok

    def rewind(self) -> None:
        """Generator state = just after the last draw of the last point read."""
        self.rng.seed = int(self.states[3 * self.pos - 1]) if self.pos else int(self.state_before)


class PartnerGrid:
    """Overlap partners (existing atoms and images, then this event's spheres) in cells of
    at least the largest possible contact distance."""

    def __init__(self, x_old, r_old, capacity: int, lo, hi, max_new_radius: float) -> None:
        n_old = len(r_old)
        self.x = np.empty((n_old + capacity, 3))
        self.radius = np.empty(n_old + capacity)
        self.x[:n_old], self.radius[:n_old] = x_old, r_old
        self.count = n_old
        reach = max_new_radius + max(float(r_old.max()) if n_old else 0.0, max_new_radius)
        self.grid_lo = np.asarray(lo, float) - reach
        span = np.asarray(hi, float) + reach - self.grid_lo
        # cells a little wider than the reach, so rounding in the cell index cannot hide a partner
        ncell = np.maximum(1, np.minimum(np.floor(span / max(1.001 * reach, 1e-300)), 128)).astype(np.int64)
        self.ncell = ncell
        self.inv_cell = ncell / span
        self.head = np.full(int(ncell.prod()), -1, dtype=np.int64)
        self.next_in_cell = np.full(n_old + capacity, -1, dtype=np.int64)
        for j in range(n_old):
            grid_add(j, self.x, self.grid_lo, self.inv_cell, self.ncell, self.head, self.next_in_cell)

    def add(self, p, r) -> None:
        j = self.count
        self.x[j], self.radius[j] = p, r
        grid_add(j, self.x, self.grid_lo, self.inv_cell, self.ncell, self.head, self.next_in_cell)
        self.count += 1
