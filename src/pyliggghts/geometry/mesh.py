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

from dataclasses import dataclass, field

import numpy as np

# default curvature: the cosine of the largest angle between two triangles that still counts
# as flat (about 0.256°)
DEFAULT_CURVATURE = 1.0 - 1e-5
DEFAULT_PRECISION = 1e-8
MAX_NEIGHBOURS = 5  # edge neighbours per triangle 3.8 accepts
NO_OBTUSE_ANGLE = -1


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


def conveyor_velocity(mesh: TriMesh, velocity) -> np.ndarray:
    """float64[n, 3, 3]: `surface_vel`'s node velocities: v without its normal part, scaled
    back to |v| (the belt slides along every triangle at the given speed)."""
    v = np.asarray(velocity, float)
    n = mesh.surface_norm
    along = v - n * _dot(n, v)[:, None]
    return _rescaled(np.repeat(along[:, None, :], 3, axis=1), _norm(v))


def rotating_surface_velocity(mesh: TriMesh, origin, axis, omega: float) -> np.ndarray:
    """float64[n, 3, 3]: `surface_ang_vel`'s node velocities: ω â × (node − origin) without its
    normal part, scaled back to the speed of the rotation at the node."""
    axis = np.asarray(axis, float)
    unit = axis * (1.0 / _norm(axis))
    arm = mesh.nodes - np.asarray(origin, float)
    tangential = _cross(arm, unit) * -omega
    n = mesh.surface_norm[:, None, :]
    along = tangential - n * _dot(tangential, n)[..., None]
    return _rescaled(along, _norm(tangential))


def _rescaled(v: np.ndarray, speed) -> np.ndarray:
    """v / |v| · speed where |v| > 0 (3.8's order: times 1/|v|, then times the speed)."""
    length = _norm(v)
    moving = length > 0.0
    out = v.copy()
    out[moving] = (v[moving] * (1.0 / length[moving])[:, None]) * np.broadcast_to(speed, length.shape)[moving][:, None]
    return out


# 3.8 keeps an element whose centroid is within [lo, hi + this) of a fixed boundary
_BOX_BORDER = 1.0e-8


def outside_fixed_box(mesh: TriMesh, domain) -> np.ndarray:
    """bool[n]: triangles whose centroid is outside the box across a fixed ('f') boundary,
    which 3.8's mesh exchange loses (an error). Periodic and shrink-wrapped sides are not
    checked: 3.8 wraps the element or grows the box around the mesh."""
    c = mesh.center
    out = np.zeros(mesh.n, bool)
    for k, (lo_style, hi_style) in enumerate(domain.boundary):
        if lo_style == "f":
            out |= ~(c[:, k] >= domain.lo[k])
        if hi_style == "f":
            out |= ~(c[:, k] < domain.hi[k] + _BOX_BORDER)
    return out


def _close(a: float, b: float, precision: float) -> bool:
    """3.8's compDouble: equal, or within precision (symmetric for finite values)."""
    if a == b:
        return True
    x = a if b == 0.0 else a - b
    return -precision < x < precision


def _nodes_equal(p, q, precision: float) -> bool:
    return _close(p[0], q[0], precision) and _close(p[1], q[1], precision) and _close(p[2], q[2], precision)


def equal_node_pairs(points: np.ndarray, precision: float) -> np.ndarray:
    """int64[m, 2]: the index pairs (a < b) of rows of `points` equal per component to within
    `precision` (3.8's node comparison). Points are hashed by cells 4·precision wide, each also
    filed under the next cell along an axis where it lies within precision of that face, so
    every equal pair shares a cell; the candidates are then compared exactly."""
    n = len(points)
    if n < 2:
        return np.zeros((0, 2), np.int64)
    if precision <= 0.0:  # exact equality: equal rows
        _, group = np.unique(points, axis=0, return_inverse=True)
        keys, owners = group.reshape(-1, 1), np.arange(n)
    else:
        h = 4.0 * precision
        cell = np.floor(points / h)
        low = points - cell * h < precision
        high = (cell + 1.0) * h - points < precision
        keys_list, owner_list = [], []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    shift = np.array([dx, dy, dz])
                    ok = np.ones(n, bool)
                    for axis, d in enumerate(shift):
                        if d == -1:
                            ok &= low[:, axis]
                        elif d == 1:
                            ok &= high[:, axis]
                    idx = np.flatnonzero(ok)
                    keys_list.append(cell[idx] + shift)
                    owner_list.append(idx)
        keys = np.concatenate(keys_list)
        owners = np.concatenate(owner_list)
    _, group = np.unique(keys, axis=0, return_inverse=True)
    group = group.reshape(-1)
    order = np.lexsort((owners, group))
    group, owners = group[order], owners[order]
    pairs = []
    for d in range(1, len(group)):  # members d places apart in the same cell
        same = group[d:] == group[:-d]
        if not same.any():
            break
        idx = np.flatnonzero(same)
        pairs.append(np.stack([np.minimum(owners[idx], owners[idx + d]), np.maximum(owners[idx], owners[idx + d])],
                              axis=1))
    if not pairs:
        return np.zeros((0, 2), np.int64)
    cand = np.unique(np.concatenate(pairs), axis=0)
    pa, pb = points[cand[:, 0]], points[cand[:, 1]]
    close = ((pa == pb) | (np.abs(pa - pb) < precision)).all(axis=1)
    return cand[close].astype(np.int64)


def _degenerate(tri, precision: float) -> bool:
    return (_nodes_equal(tri[0], tri[1], precision) or _nodes_equal(tri[1], tri[2], precision)
            or _nodes_equal(tri[0], tri[2], precision))


def _shared_triangle_pairs(nodes: np.ndarray, precision: float) -> dict:
    """{(i, j) with j < i: [(node of i, node of j), ...]} for triangles with equal nodes, the
    matches in 3.8's comparison order (i's node outer, j's inner)."""
    pairs = equal_node_pairs(nodes.reshape(-1, 3), precision)
    out: dict = {}
    for a, b in pairs.tolist():
        ta, tb = a // 3, b // 3
        if ta == tb:
            continue
        if ta < tb:
            a, b, ta, tb = b, a, tb, ta
        out.setdefault((ta, tb), []).append((a % 3, b % 3))
    for matches in out.values():
        matches.sort()
    return out


def accepted_triangles(triangles: np.ndarray, precision: float = DEFAULT_PRECISION,
                       remove_duplicates: bool = False) -> np.ndarray:
    """Indices of the file's triangles 3.8 keeps: a triangle with two equal nodes is dropped
    silently; with `heal auto_remove_duplicates`, so is one whose three nodes all equal those
    of an earlier kept triangle."""
    tris = np.asarray(triangles, dtype=np.float64).reshape(-1, 3, 3)
    keep = [t for t, tri in enumerate(tris.tolist()) if not _degenerate(tri, precision)]
    if not remove_duplicates:
        return np.asarray(keep, dtype=np.int64)
    kept = tris[keep]
    centers = triangle_centers(kept)
    rbound = np.max(_norm(centers[:, None, :] - kept), axis=1) if len(kept) else np.zeros(0)
    dropped = set()
    for (i, j), matches in sorted(_shared_triangle_pairs(kept, precision).items()):
        # 3.8 compares each new triangle with the kept earlier ones (bounding spheres first)
        if len(matches) == 3 and j not in dropped and _spheres_touch(centers, rbound, i, j):
            dropped.add(i)
    return np.asarray([t for k, t in enumerate(keep) if k not in dropped], dtype=np.int64)


def _spheres_touch(center, rbound, i: int, j: int) -> bool:
    d = center[i] - center[j]
    radsum = rbound[i] + rbound[j]
    return not (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) > radsum * radsum


def _edge_of(k1: int, k2: int) -> int:
    """The edge joining nodes k1 and k2 (edge k runs from node k to node k+1)."""
    return 2 if k1 + k2 == 2 else min(k1, k2)


def build_topology(mesh: TriMesh) -> tuple[int, int]:
    """Edge neighbours, active edges and active corners, as 3.8 decides them.

    Each pair of triangles sharing two nodes is handled once (the later id against the
    earlier ones, in id order). Returns (number of duplicate pairs, triangles with more than
    5 neighbours): both are fatal in 3.8 (`interp/mesh.py` reports them)."""
    n = mesh.n
    curv = mesh.curvature
    nodes = mesh.nodes.tolist()
    normal = mesh.surface_norm.tolist()
    edge_norm = mesh.edge_norm.tolist()
    center, rbound = mesh.center, mesh.rbound
    neigh: list[list[int]] = [[] for _ in range(n)]
    edge_active = [[True, True, True] for _ in range(n)]
    duplicates = []
    shared = _shared_triangle_pairs(mesh.nodes, mesh.precision)
    for (i, j) in sorted(shared):
        if not _spheres_touch(center, rbound, i, j):
            continue
        matches = shared[(i, j)]
        if len(matches) >= 3:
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
    too_many = sum(len(nb) > MAX_NEIGHBOURS for nb in neigh)
    mesh.neigh_faces[:] = -1
    for t, nb in enumerate(neigh):
        nb = nb[:MAX_NEIGHBOURS]
        mesh.neigh_faces[t, :len(nb)] = nb
    mesh.edge_active[:] = edge_active
    mesh.corner_active[:] = _corner_activity(mesh, neigh, edge_active, shared)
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


def _corner_activity(mesh: TriMesh, neigh, edge_active, shared) -> list[list[bool]]:
    """A corner is active in the highest id of the triangles around it (those holding the node,
    reached through edge neighbours), unless two of their edges at it are colinear with
    different far ends, or none of them has an active edge there."""
    prec = mesh.precision
    curv = mesh.curvature
    nodes = mesh.nodes.tolist()
    edge_vec = mesh.edge_vec.tolist()
    # holder[(t, k)]: {u: the first node of u equal to node k of t}
    holder: dict = {}
    for (i, j), matches in shared.items():
        for ki, kj in matches:
            holder.setdefault((i, ki), {}).setdefault(j, kj)
            holder.setdefault((j, kj), {})
    for (i, j), matches in shared.items():
        for ki, kj in sorted(matches, key=lambda m: (m[1], m[0])):
            holder[(j, kj)].setdefault(i, ki)
    active = [[False, False, False] for _ in range(mesh.n)]
    for i in range(mesh.n):
        for k in range(3):
            around = holder.get((i, k), {})
            if not around:  # a corner of this triangle alone
                prev = (k + 2) % 3
                active[i][k] = (edge_active[i][k] or edge_active[i][prev]) and not _colinear_pair(
                    [(edge_vec[i][k], nodes[i][(k + 1) % 3]), (edge_vec[i][prev], nodes[i][prev])], curv, prec)
                continue
            if max(around) < i or _highest_reachable(i, around, neigh):
                found = _reachable(i, around, neigh)
                edges = []  # (unit edge vector, far end) of both edges at the node, per triangle
                any_active = False
                for t in found:
                    kk = k if t == i else around[t]
                    prev = (kk + 2) % 3
                    edges.append((edge_vec[t][kk], nodes[t][(kk + 1) % 3]))
                    edges.append((edge_vec[t][prev], nodes[t][prev]))
                    any_active = any_active or edge_active[t][kk] or edge_active[t][prev]
                active[i][k] = any_active and not _colinear_pair(edges, curv, prec)
    return active


def _reachable(i: int, around: dict, neigh) -> list[int]:
    """The triangles holding the node that edge neighbours lead to from i (i first)."""
    visited = {i}
    stack = [i]
    found = []
    while stack:
        t = stack.pop()
        if t != i and t not in around:
            continue
        found.append(t)
        for u in neigh[t][:MAX_NEIGHBOURS]:
            if u not in visited:
                visited.add(u)
                stack.append(u)
    return found


def _highest_reachable(i: int, around: dict, neigh) -> bool:
    """No triangle of higher id than i holds the node among those reachable from i."""
    visited = {i}
    stack = [i]
    while stack:
        t = stack.pop()
        if t != i:
            if t not in around:
                continue
            if t > i:
                return False
        for u in neigh[t][:MAX_NEIGHBOURS]:
            if u not in visited:
                visited.add(u)
                stack.append(u)
    return True


def _colinear_pair(edges, curvature: float, precision: float) -> bool:
    for a in range(len(edges)):
        va, ea = edges[a]
        for b in range(a + 1, len(edges)):
            vb, eb = edges[b]
            if abs(va[0] * vb[0] + va[1] * vb[1] + va[2] * vb[2]) > curvature and not _nodes_equal(ea, eb, precision):
                return True
    return False
