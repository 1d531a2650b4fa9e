"""The shape of `region mesh/tet`: a set of tetrahedra, as LIGGGHTS 3.8's RegTetMesh holds it.

Placement of the file's points: p' = R·((p + move)·scale), with R the rotation 3.8 builds from
the three angles in degrees (about x, then y, then z: R = Rz·Ry·Rx), written out term by term
in its order of operations. Each tetrahedron is stored with positive volume: when the file's
node order gives a negative one, nodes 0 and 3 swap.

Signed volume of (v0, v1, v2, v3): ((A × B) · C)/6 with A = v3 − v1, B = v2 − v1, C = v0 − v1.
A point is inside a tetrahedron when the four volumes with the point in place of one node
are all > 0 (a point on a face, edge or node is outside), and inside the region when it is in
the region's bounding box (the nodes' extent) and inside any tetrahedron. (3.8 also asks for
the processor's sub-domain, the box padded by 1e-8 at its faces; a point strictly inside a
tetrahedron is inside the box, since every node must be, so that test never decides.)

3.8 additionally pairs the tetrahedra by shared faces to build the region's surface (used only
by the `all_in` insertion test, which pyliggghts does not offer for these regions); of its
checks this module keeps the one a plain file can trip: two tetrahedra on the same four nodes
(`duplicate_pair`, exact coordinates; 3.8 compares them to within 1e-12).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# a point this far outside a tetrahedron's node extent (relative to the tetrahedron's size)
# has an exactly negative volume; closer points get the full test
_BOX_MARGIN = 1.0e-6


def place_points(points: np.ndarray, scale: float, move, angles_deg) -> np.ndarray:
    """The file's points moved, scaled and rotated as 3.8 does on reading (float64[n, 3])."""
    phix, phiy, phiz = (a * math.pi / 180.0 for a in angles_deg)
    cx, sx = math.cos(phix), math.sin(phix)
    cy, sy = math.cos(phiy), math.sin(phiy)
    cz, sz = math.cos(phiz), math.sin(phiz)
    p = np.asarray(points, dtype=np.float64)
    a = (p[:, 0] + move[0]) * scale
    b = (p[:, 1] + move[1]) * scale
    c = (p[:, 2] + move[2]) * scale
    out = np.empty_like(p)
    out[:, 0] = a * cy * cz + b * (cz * sx * sy - cx * sz) + c * (cx * cz * sy + sx * sz)
    out[:, 1] = a * cy * sz + c * (-cz * sx + cx * sy * sz) + b * (cx * cz + sx * sy * sz)
    out[:, 2] = c * cx * cy + b * cy * sx - a * sy
    return out


def signed_volume(v0, v1, v2, v3) -> np.ndarray:
    """((A × B) · C)/6 over the last axis (arrays broadcast), in 3.8's order of operations."""
    a = v3 - v1
    b = v2 - v1
    c = v0 - v1
    cp0 = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    cp1 = -a[..., 0] * b[..., 2] + a[..., 2] * b[..., 0]
    cp2 = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return (cp0 * c[..., 0] + cp1 * c[..., 1] + cp2 * c[..., 2]) / 6.0


def orient(nodes: np.ndarray) -> np.ndarray:
    """nodes float64[n, 4, 3] with nodes 0 and 3 swapped where the volume is negative."""
    nodes = np.array(nodes, dtype=np.float64)
    flip = signed_volume(nodes[:, 0], nodes[:, 1], nodes[:, 2], nodes[:, 3]) < 0.0
    nodes[flip, 0], nodes[flip, 3] = nodes[flip, 3].copy(), nodes[flip, 0].copy()
    return nodes


@dataclass(frozen=True, eq=False)
class TetMesh:
    """nodes float64[n, 4, 3] (positively oriented), volume float64[n], and the region's
    bounding box lo/hi float64[3] (the extent of all nodes)."""

    nodes: np.ndarray
    volume: np.ndarray
    lo: np.ndarray
    hi: np.ndarray

    @classmethod
    def from_nodes(cls, nodes: np.ndarray) -> "TetMesh":
        nodes = orient(nodes)
        volume = signed_volume(nodes[:, 0], nodes[:, 1], nodes[:, 2], nodes[:, 3])
        flat = nodes.reshape(-1, 3)
        lo = flat.min(axis=0) if len(flat) else np.full(3, 1.0e20)
        hi = flat.max(axis=0) if len(flat) else np.full(3, -1.0e20)
        return cls(nodes, volume, lo, hi)

    @property
    def total_volume(self) -> float:
        return float(sum(self.volume.tolist()))

    def inside(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        result = np.zeros(len(x), dtype=bool)
        candidates = np.flatnonzero(np.all((x >= self.lo) & (x <= self.hi), axis=1))
        if len(candidates) == 0:
            return result
        pts = x[candidates]
        tet_lo = self.nodes.min(axis=1)
        tet_hi = self.nodes.max(axis=1)
        pad = _BOX_MARGIN * (tet_hi - tet_lo).max(axis=1, keepdims=True)
        found = np.zeros(len(pts), dtype=bool)
        for t in range(len(self.nodes)):
            near = np.flatnonzero(~found & np.all((pts >= tet_lo[t] - pad[t]) & (pts <= tet_hi[t] + pad[t]), axis=1))
            if len(near):
                found[near[inside_tet(self.nodes[t], pts[near])]] = True
        result[candidates] = found
        return result

    def extent(self):
        return self.lo.copy(), self.hi.copy()


def duplicate_pair(nodes: np.ndarray) -> tuple[int, int] | None:
    """(i, j), j < i: the first tetrahedron i whose four nodes are those of an earlier one j."""
    seen: dict[tuple, int] = {}
    for i, tet in enumerate(np.asarray(nodes, dtype=np.float64).tolist()):
        key = tuple(sorted(map(tuple, tet)))
        if key in seen:
            return i, seen[key]
        seen[key] = i
    return None


def inside_tet(n: np.ndarray, p: np.ndarray) -> np.ndarray:
    """bool[m]: points p float64[m, 3] strictly inside tetrahedron n float64[4, 3]."""
    return ((signed_volume(n[0], n[1], n[2], p) > 0.0) & (signed_volume(n[0], n[1], p, n[3]) > 0.0)
            & (signed_volume(n[0], p, n[2], n[3]) > 0.0) & (signed_volume(p, n[1], n[2], n[3]) > 0.0))
