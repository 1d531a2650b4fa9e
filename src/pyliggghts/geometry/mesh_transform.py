"""Rigid transformations of a TriMesh with LIGGGHTS 3.8's arithmetic.

`fix mesh/surface ... move | scale | rotate` applies each keyword at once, in deck order, to the
freshly read mesh (`move_mesh`, `scale_mesh`, `rotate_mesh`); `fix move/mesh` calls the same
incremental steps every time step (`translate`, `rotate_about`). What each step changes:

    translate      nodes += d and centers += d (the centroids are shifted, not recomputed)
    rotate_about   nodes rotated (about an origin), centroids recomputed from the new nodes,
                   edge vectors, edge normals and surface normals rotated by the same quaternion
                   (not recomputed); edge lengths, areas and bounding radii kept
    scale          nodes *= s; centroids and bounding radii recomputed; edge lengths *= s and
                   areas *= s·s; unit vectors kept

A rotation is the quaternion q = (cos(φ/2), â·sin(φ/2)) applied as q ⊗ (0, v) ⊗ q*, with the
Hamilton product written out term by term as 3.8 writes it (`quat_product`).
"""

from __future__ import annotations

import math

import numpy as np

from pyliggghts.geometry.mesh import TriMesh, triangle_centers, update_centers

# the import keyword `rotate ... angle a` turns degrees into radians with pi cut to 8 decimals
IMPORT_PI = 3.14159265
# the import `rotate` refuses an axis shorter than this
MIN_AXIS_LENGTH = 1e-5


def quat_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a ⊗ b for quaternions (w, x, y, z) on the last axis, summed term by term left to right."""
    a0, a1, a2, a3 = (a[..., k] for k in range(4))
    b0, b1, b2, b3 = (b[..., k] for k in range(4))
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3
    out[..., 1] = a0 * b1 + b0 * a1 + a2 * b3 - a3 * b2
    out[..., 2] = a0 * b2 + b0 * a2 + a3 * b1 - a1 * b3
    out[..., 3] = a0 * b3 + b0 * a3 + a1 * b2 - a2 * b1
    return out


def conjugate(q: np.ndarray) -> np.ndarray:
    return np.concatenate([q[..., :1], -q[..., 1:]], axis=-1)


def rotate_vectors(v: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Vectors v[..., 3] rotated by the unit quaternion q: the vector part of q ⊗ (0, v) ⊗ q*."""
    v = np.asarray(v, dtype=np.float64)
    pure = np.concatenate([np.zeros(v.shape[:-1] + (1,)), v], axis=-1)
    q = np.asarray(q, dtype=np.float64)
    return quat_product(quat_product(q, pure), conjugate(q))[..., 1:]


def unit_axis(axis) -> np.ndarray:
    """axis · (1/|axis|) with |axis| = √((x² + y²) + z²); a zero axis stays zero."""
    a = np.asarray(axis, dtype=np.float64)
    norm = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    inv = 0.0 if norm == 0.0 else 1.0 / norm
    return a * inv


def rotation_quaternion(angle: float, axis) -> np.ndarray:
    """(cos(φ/2), axis·sin(φ/2)), φ/2 computed as φ·0.5; `axis` is used as given."""
    half = angle * 0.5
    s = math.sin(half)
    a = np.asarray(axis, dtype=np.float64)
    return np.array([math.cos(half), a[0] * s, a[1] * s, a[2] * s])


def translate(mesh: TriMesh, d) -> None:
    """One incremental move by d: nodes and centroids shifted, nothing else changes."""
    d = np.asarray(d, dtype=np.float64)
    mesh.nodes += d
    mesh.center += d


def rotate_about(mesh: TriMesh, angle: float, axis, origin) -> np.ndarray:
    """One incremental rotation by `angle` (radians) about `axis` through `origin`, as 3.8's
    mesh rotate: the axis is normalised (again, even if it is a unit vector), the shift to and
    from the origin is skipped when |origin|² = 0. Returns the quaternion used."""
    a = np.asarray(axis, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):  # a zero axis gives NaN, as in 3.8
        a = a * (np.float64(1.0) / np.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]))
    q = rotation_quaternion(angle, a)
    origin = np.asarray(origin, dtype=np.float64)
    shifted = float(origin[0] * origin[0] + origin[1] * origin[1] + origin[2] * origin[2]) > 0.0
    # in place: whoever holds the mesh's arrays sees the moved mesh
    nodes = rotate_vectors(mesh.nodes - origin if shifted else mesh.nodes, q)
    mesh.nodes[...] = nodes + origin if shifted else nodes
    mesh.center[...] = triangle_centers(mesh.nodes)
    mesh.edge_vec[...] = rotate_vectors(mesh.edge_vec, q)
    mesh.edge_norm[...] = rotate_vectors(mesh.edge_norm, q)
    mesh.surface_norm[...] = rotate_vectors(mesh.surface_norm, q)
    return q


def scale(mesh: TriMesh, factor: float) -> None:
    """Nodes times `factor`; centroids and bounding radii from the new nodes; lengths and areas
    scaled by the factor's power (1·s, 1·s·s) as 3.8's property containers scale them."""
    mesh.nodes *= factor
    update_centers(mesh)
    mesh.edge_len = mesh.edge_len * (1.0 * factor)
    area_factor = 1.0 * factor * factor
    mesh.area = mesh.area * area_factor
    mesh.area_acc = mesh.area_acc * area_factor


# ---- the import keywords of fix mesh/surface ------------------------------------------------


def move_mesh(mesh: TriMesh, d) -> None:
    """`move dx dy dz`."""
    translate(mesh, d)


def scale_mesh(mesh: TriMesh, s: float) -> None:
    """`scale s`."""
    scale(mesh, s)


def rotate_mesh(mesh: TriMesh, axis, angle_degrees: float) -> None:
    """`rotate axis ax ay az angle a`: about the axis through the origin, a in degrees.
    Raises ValueError (3.8's message) for an axis shorter than 1e-5."""
    a = np.asarray(axis, dtype=np.float64)
    if math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) < MIN_AXIS_LENGTH:
        raise ValueError("illegal magnitude of rotation axis")
    rotate_about(mesh, angle_degrees * IMPORT_PI / 180.0, a, (0.0, 0.0, 0.0))
