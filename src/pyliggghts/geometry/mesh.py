"""Triangle meshes as LIGGGHTS 3.8 stores them (`fix mesh/surface`).

Every triangle keeps its own three nodes in file order (no shared node table); a triangle's
id is its index among the accepted triangles. The per-triangle quantities follow from the
nodes (`refresh_geometry`), with 3.8's float conventions: a vector divided by a scalar is a
multiplication by the inverse, |v| = √((v0² + v1²) + v2²), edge k runs from node k to node k+1.

The topology (`build_topology`) pairs the triangles that share an edge (two nodes equal to
within `precision`) and decides which edges and corners take part in contacts: a sphere on a
flat seam must touch one triangle, not two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# default curvature: the cosine of the largest angle between two triangles that still counts
# as flat (about 0.256°)
DEFAULT_CURVATURE = 1.0 - 1e-5
DEFAULT_PRECISION = 1e-8
MAX_NEIGHBOURS = 5  # edge neighbours per triangle 3.8 accepts
NO_OBTUSE_ANGLE = -1


class MeshError(ValueError):
    """A mesh 3.8 refuses (duplicate triangles, too many neighbours, a sliver): the message,
    and the 0-based triangle whose file line it concerns (or None)."""

    def __init__(self, message: str, triangle: int | None = None):
        super().__init__(message)
        self.triangle = triangle


@dataclass(eq=False)
class TriMesh:
    """One mesh's triangles: nodes and per-triangle quantities as float64 arrays, n triangles.

    nodes[t, k]        node k of triangle t (moved in place by `fix move/mesh`)
    line[t]            the file line of its facet (ASCII STL) or its 1-based facet index
    center, rbound     centroid ((0 + n0) + n1) + n2 times 1/3, and the largest centroid-node distance
    edge_len[t, k]     |n_{k+1} − n_k|;  edge_vec[t, k]: the unit vector along it
    surface_norm[t]    unit (e0 × e1): right-handed in the node order
    edge_norm[t, k]    unit (e_k × normal): in the plane, pointing out of the triangle
    area, area_acc     area and its running sum over the ids (insertion picks triangles by it)
    obtuse[t]          2 if the angle at node 2 is obtuse, else −1 (3.8 flags node 2 only)
    neigh_faces[t]     ids of the edge neighbours, −1 padded (at most 5)
    edge_active, corner_active   bool[n, 3]: may a contact be at this edge / node
    node_velocity      float64[n, 3, 3]: the node velocities a moving mesh gives the contact law
    has_velocity       True once 3.8 would hold node velocities for the mesh (a fix move/mesh set up
                       on it, or surface_vel / surface_ang_vel); dump mesh/vtk writes `v` only then
    """

    nodes: np.ndarray
    line: np.ndarray
    precision: float = DEFAULT_PRECISION
    curvature: float = DEFAULT_CURVATURE
    has_velocity: bool = False
    center: np.ndarray = field(init=False)
    rbound: np.ndarray = field(init=False)
    edge_len: np.ndarray = field(init=False)
    edge_vec: np.ndarray = field(init=False)
    edge_norm: np.ndarray = field(init=False)
    surface_norm: np.ndarray = field(init=False)
    area: np.ndarray = field(init=False)
    area_acc: np.ndarray = field(init=False)
    obtuse: np.ndarray = field(init=False)
    neigh_faces: np.ndarray = field(init=False)
    edge_active: np.ndarray = field(init=False)
    corner_active: np.ndarray = field(init=False)
    node_velocity: np.ndarray = field(init=False)

    def __post_init__(self):
        self.nodes = np.ascontiguousarray(self.nodes, dtype=np.float64).reshape(-1, 3, 3)
        self.line = np.ascontiguousarray(self.line, dtype=np.int64)
        n = len(self.nodes)
        self.neigh_faces = np.full((n, MAX_NEIGHBOURS), -1, np.int32)
        self.edge_active = np.ones((n, 3), bool)
        self.corner_active = np.ones((n, 3), bool)
        self.node_velocity = np.zeros((n, 3, 3))
        update_centers(self)
        refresh_geometry(self)

    @property
    def n(self) -> int:
        return len(self.nodes)


def _norm(v: np.ndarray) -> np.ndarray:
    """|v| over the last axis, summed left to right."""
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1] + v[..., 2] * v[..., 2])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _scaled_by_inverse(v: np.ndarray, s: np.ndarray) -> np.ndarray:
    """v / s as 3.8 does it: v · (1/s)."""
    return v * (1.0 / s)[..., None]


def triangle_centers(nodes: np.ndarray) -> np.ndarray:
    return (((0.0 + nodes[:, 0]) + nodes[:, 1]) + nodes[:, 2]) * (1.0 / 3.0)


def update_centers(mesh: TriMesh) -> None:
    """Centroids and bounding radii from the current nodes."""
    mesh.center = triangle_centers(mesh.nodes)
    if mesh.n:
        mesh.rbound = np.max(_norm(mesh.center[:, None, :] - mesh.nodes), axis=1)
    else:
        mesh.rbound = np.zeros(0)


# fallbacks of the normal of a degenerate triangle, in 3.8's order: (edge a, edge b or a fixed vector)
_PROBE_1 = np.array([1.1233, 2.123231, -3.3343434])
_PROBE_2 = np.array([1.1233, -2.123231, 3.3343434])


def _surface_normals(edge_vec: np.ndarray) -> np.ndarray:
    normal = _cross(edge_vec[:, 0], edge_vec[:, 1])
    for a, b in ((1, 2), (2, 0), (0, _PROBE_1), (1, _PROBE_1), (0, _PROBE_2), (1, _PROBE_2)):
        small = _norm(normal) < 1e-15
        if not small.any():
            break
        other = edge_vec[small, b] if isinstance(b, int) else b
        normal[small] = _cross(edge_vec[small, a], other)
    return _scaled_by_inverse(normal, _norm(normal))


def refresh_geometry(mesh: TriMesh) -> None:
    """Edge vectors and lengths, normals, edge normals, areas and the obtuse flag from the
    nodes (3.8 recomputes these at every run setup, and on re-neighbouring steps of a moving
    mesh; in between a rotating mesh rotates them instead)."""
    nodes = mesh.nodes
    edge = np.roll(nodes, -1, axis=1) - nodes
    mesh.edge_len = _norm(edge)
    mesh.edge_vec = _scaled_by_inverse(edge, mesh.edge_len)
    mesh.surface_norm = _surface_normals(mesh.edge_vec)
    edge_norm = _cross(mesh.edge_vec, mesh.surface_norm[:, None, :])
    length = _norm(edge_norm)
    small = length < 1e-15
    edge_norm = _scaled_by_inverse(edge_norm, np.where(small, 1.0, length))
    if small.any():
        edge_norm[small] = np.roll(mesh.edge_vec, -1, axis=1)[small]
    mesh.edge_norm = edge_norm
    mesh.obtuse = np.where(_dot(mesh.edge_vec[:, 2], mesh.edge_vec[:, 1]) > 0.0, 2, NO_OBTUSE_ANGLE).astype(np.int8)
    mesh.area = 0.5 * _norm(_cross(mesh.edge_vec[:, 0], mesh.edge_vec[:, 1])) * mesh.edge_len[:, 0] \
        * mesh.edge_len[:, 1]
    acc = np.empty_like(mesh.area)
    total = 0.0
    for t, a in enumerate(mesh.area.tolist()):  # a running sum in id order, as 3.8 adds it
        total = a if t == 0 else total + a
        acc[t] = total
    mesh.area_acc = acc


def same_node(a, b, precision: float) -> bool:
    """3.8's node equality: per component equal, or |a − b| < precision (|a| < precision if b = 0)."""
    for ca, cb in zip(a, b):
        if ca == cb:
            continue
        if cb == 0.0:
            if not abs(ca) < precision:
                return False
        elif not abs(ca - cb) < precision:
            return False
    return True
