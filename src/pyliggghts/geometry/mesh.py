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
    """

    nodes: np.ndarray
    line: np.ndarray
    precision: float = DEFAULT_PRECISION
    curvature: float = DEFAULT_CURVATURE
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
    moving: bool = False  # a fix move/mesh moves it (its geometry is refreshed at rebuilds)
    has_velocity: bool = False  # node velocities take part in contacts (moved once, or surface_vel)
    nodes_at_build: np.ndarray | None = None  # the nodes at the last neighbour rebuild
    built_step: int = -1  # the step of the last neighbour rebuild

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


def _close(a: float, b: float, precision: float) -> bool:
    """3.8's compDouble: equal, or within precision (of zero when b is zero)."""
    if a == b:
        return True
    x = a if b == 0.0 else a - b
    return -precision < x < precision


def _nodes_equal(p, q, precision: float) -> bool:
    return _close(p[0], q[0], precision) and _close(p[1], q[1], precision) and _close(p[2], q[2], precision)


class _NodeIndex:
    """Finds the triangles that may hold a node equal (to within `precision`) to a given point:
    nodes hashed by a grid of cells one precision wide; a query also looks in the next cell
    along each axis where the point lies within precision of a cell face."""

    def __init__(self, precision: float):
        self.h = max(precision, 1e-300)
        self.cells: dict[tuple[int, int, int], list[int]] = {}

    def _keys(self, p):
        h = self.h
        base = [math.floor(c / h) for c in p]
        options = []
        for c, k in zip(p, base):
            opts = [k]
            if c - k * h < h:  # within one cell of the lower face
                opts.append(k - 1)
            if (k + 1) * h - c < h:
                opts.append(k + 1)
            options.append(opts)
        return [(a, b, c) for a in options[0] for b in options[1] for c in options[2]]

    def add(self, p, tri: int) -> None:
        h = self.h
        key = (math.floor(p[0] / h), math.floor(p[1] / h), math.floor(p[2] / h))
        self.cells.setdefault(key, []).append(tri)

    def near(self, p) -> set[int]:
        out: set[int] = set()
        for key in self._keys(p):
            hit = self.cells.get(key)
            if hit:
                out.update(hit)
        return out


def _degenerate(tri, precision: float) -> bool:
    return (_nodes_equal(tri[0], tri[1], precision) or _nodes_equal(tri[1], tri[2], precision)
            or _nodes_equal(tri[0], tri[2], precision))


def _shared_nodes(a, b, precision: float) -> int:
    return sum(_nodes_equal(p, q, precision) for p in a for q in b)


def accepted_triangles(triangles: np.ndarray, precision: float = DEFAULT_PRECISION,
                       remove_duplicates: bool = False) -> np.ndarray:
    """Indices of the file's triangles 3.8 keeps: a triangle with two equal nodes is dropped
    silently; with `heal auto_remove_duplicates`, so is one whose three nodes all equal those
    of an earlier kept triangle."""
    keep = []
    index = _NodeIndex(precision) if remove_duplicates else None
    tris = np.asarray(triangles, dtype=np.float64).tolist()
    for t, tri in enumerate(tris):
        if _degenerate(tri, precision):
            continue
        if index is not None:
            candidates = index.near(tri[0])
            if any(_shared_nodes(tris[keep[c]], tri, precision) == 3 for c in sorted(candidates)):
                continue
            for p in tri:
                index.add(p, len(keep))
        keep.append(t)
    return np.asarray(keep, dtype=np.int64)


def _broad_phase(mesh: TriMesh, i: int, j: int) -> bool:
    d = mesh.center[i] - mesh.center[j]
    radsum = mesh.rbound[i] + mesh.rbound[j]
    return not (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) > radsum * radsum


def _edge_of(k1: int, k2: int) -> int:
    """The edge joining nodes k1 and k2 (edge k runs from node k to node k+1)."""
    return 2 if k1 + k2 == 2 else min(k1, k2)


def build_topology(mesh: TriMesh) -> tuple[int, int]:
    """Edge neighbours, active edges and active corners, as 3.8 decides them.

    Each pair of triangles sharing two nodes is handled once (the later id against the
    earlier ones). Returns (number of duplicate pairs, triangles with more than 5 neighbours):
    both are fatal in 3.8 (`quality_problem`)."""
    n = mesh.n
    prec = mesh.precision
    curv = mesh.curvature
    nodes = mesh.nodes.tolist()
    normal = mesh.surface_norm.tolist()
    edge_norm = mesh.edge_norm.tolist()
    neigh: list[list[int]] = [[] for _ in range(n)]
    edge_active = [[True, True, True] for _ in range(n)]
    index = _NodeIndex(prec)
    duplicates = []
    for i in range(n):
        candidates = set()
        for p in nodes[i]:
            candidates |= index.near(p)
        for j in sorted(candidates):
            if not _broad_phase(mesh, i, j):
                continue
            matches = [(a, b) for a in range(3) for b in range(3) if _nodes_equal(nodes[i][a], nodes[j][b], prec)]
            if len(matches) == 3:
                duplicates.append((j, i))
            if len(matches) < 2:
                continue
            (ia1, jb1), (ia2, jb2) = matches[0], matches[1]
            i_edge, j_edge = _edge_of(ia1, ia2), _edge_of(jb1, jb2)
            neigh[i].append(j)
            neigh[j].append(i)
            ni, nj = normal[i], normal[j]
            coplanar = abs(ni[0] * nj[0] + ni[1] * nj[1] + ni[2] * nj[2]) >= curv
            if not coplanar or _coplanar_overlap(nodes, edge_norm, i, i_edge, j, j_edge):
                # the edge stays active in the higher id only (i > j here)
                edge_active[i][i_edge] = True
                edge_active[j][j_edge] = False
            else:
                edge_active[i][i_edge] = False
                edge_active[j][j_edge] = False
        for p in nodes[i]:
            index.add(p, i)
    too_many = sum(len(nb) > MAX_NEIGHBOURS for nb in neigh)
    mesh.neigh_faces[:] = -1
    for t, nb in enumerate(neigh):
        nb = nb[:MAX_NEIGHBOURS]
        mesh.neigh_faces[t, :len(nb)] = nb
    mesh.edge_active[:] = edge_active
    mesh.corner_active[:] = _corner_activity(mesh, neigh, edge_active)
    mesh.duplicate_pairs = duplicates
    return len(duplicates), too_many


def _coplanar_overlap(nodes, edge_norm, i, i_edge, j, j_edge) -> bool:
    """Do two coplanar edge neighbours lie on the same side of their shared edge?"""
    ref = nodes[i][i_edge]
    en = edge_norm[i][i_edge]
    far_i = nodes[i][(i_edge + 2) % 3]
    far_j = nodes[j][(j_edge + 2) % 3]
    d1 = (far_i[0] - ref[0]) * en[0] + (far_i[1] - ref[1]) * en[1] + (far_i[2] - ref[2]) * en[2]
    d2 = (far_j[0] - ref[0]) * en[0] + (far_j[1] - ref[1]) * en[1] + (far_j[2] - ref[2]) * en[2]
    return d1 * d2 > 0.0


def _corner_activity(mesh: TriMesh, neigh, edge_active) -> list[list[bool]]:
    """A corner is active in the highest id of the triangles around it (those holding the node,
    reached through edge neighbours), unless two of their edges at it are colinear with
    different far ends, or none of them has an active edge there."""
    prec = mesh.precision
    curv = mesh.curvature
    nodes = mesh.nodes.tolist()
    edge_vec = mesh.edge_vec.tolist()
    active = [[False, False, False] for _ in range(mesh.n)]
    for i in range(mesh.n):
        for k in range(3):
            point = nodes[i][k]
            visited = {i}
            stack = [i]
            highest = -1
            edges = []  # (unit edge vector, far end) of both edges at the node, per triangle
            any_active = False
            while stack:
                t = stack.pop()
                kk = next((a for a in range(3) if _nodes_equal(nodes[t][a], point, prec)), -1)
                if kk < 0:
                    continue
                highest = max(highest, t)
                prev = (kk + 2) % 3
                edges.append((edge_vec[t][kk], nodes[t][(kk + 1) % 3]))
                edges.append((edge_vec[t][prev], nodes[t][prev]))
                any_active = any_active or edge_active[t][kk] or edge_active[t][prev]
                for u in neigh[t][:MAX_NEIGHBOURS]:
                    if u not in visited:
                        visited.add(u)
                        stack.append(u)
            active[i][k] = any_active and highest == i and not _colinear_pair(edges, curv, prec)
    return active


def _colinear_pair(edges, curvature: float, precision: float) -> bool:
    for a in range(len(edges)):
        va, ea = edges[a]
        for b in range(a + 1, len(edges)):
            vb, eb = edges[b]
            if abs(va[0] * vb[0] + va[1] * vb[1] + va[2] * vb[2]) > curvature and not _nodes_equal(ea, eb, precision):
                return True
    return False
