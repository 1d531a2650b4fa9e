"""The import keywords of fix mesh/surface (move, scale, rotate) and the quaternion helpers,
with LIGGGHTS 3.8's arithmetic. The centroids after each transform were confirmed bit for bit
against the binary (tests/engine/test_mesh_motion_liggghts.py selects each triangle with a
zero-size region block at the predicted centroid)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pyliggghts.geometry import mesh_transform as mt
from pyliggghts.geometry.mesh import TriMesh, refresh_geometry, triangle_centers

TRI = [[[0.1, 0.2, 0.05], [0.7, 0.15, 0.1], [0.3, 0.8, -0.05]],
       [[0.7, 0.15, 0.1], [0.9, 0.75, 0.0], [0.3, 0.8, -0.05]]]


def two_triangles() -> TriMesh:
    return TriMesh(np.array(TRI), [3, 10])


def scalar_quatquat(a, b):
    """math_extra.h's quatquat in plain floats (the oracle for the array version)."""
    return (a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + b[0] * a[1] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] + b[0] * a[2] + a[3] * b[1] - a[1] * b[3],
            a[0] * b[3] + b[0] * a[3] + a[1] * b[2] - a[2] * b[1])


def scalar_rotate(v, q):
    t = scalar_quatquat(q, (0.0, *v))
    return list(scalar_quatquat(t, (q[0], -q[1], -q[2], -q[3]))[1:])


def test_quaternion_product_is_hamiltons():
    i, j, k = np.eye(4)[1], np.eye(4)[2], np.eye(4)[3]
    assert np.array_equal(mt.quat_product(i, j), k)
    assert np.array_equal(mt.quat_product(j, i), -k)
    assert np.array_equal(mt.quat_product(k, k), [-1.0, 0.0, 0.0, 0.0])
    a, b = np.array([0.5, -1.0, 2.0, 0.25]), np.array([1.5, 0.5, -0.75, 3.0])
    # term by term: w = a0b0 − a1b1 − a2b2 − a3b3, x = a0b1 + b0a1 + a2b3 − a3b2, ...
    assert mt.quat_product(a, b).tolist() == [0.75 + 0.5 + 1.5 - 0.75, 0.25 - 1.5 + 6.0 + 0.1875,
                                              -0.375 + 3.0 + 0.125 + 3.0, 1.5 + 0.375 + 0.75 - 1.0]


def test_rotate_vectors_quarter_turn_about_z():
    q = mt.rotation_quaternion(math.pi / 2, (0.0, 0.0, 1.0))
    v = mt.rotate_vectors(np.array([1.0, 0.0, 0.5]), q)
    assert v == pytest.approx([0.0, 1.0, 0.5], abs=1e-15)
    assert q.tolist() == [math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)]
    w = (0.3, -1.2, 0.7)
    q = mt.rotation_quaternion(0.4, mt.unit_axis((1.0, 2.0, -0.5)))
    assert mt.rotate_vectors(np.array(w), q).tolist() == scalar_rotate(w, q)


def test_move_shifts_nodes_and_centroids_and_keeps_the_rest():
    m = two_triangles()
    center, normal, rbound = m.center.copy(), m.surface_norm.copy(), m.rbound.copy()
    mt.move_mesh(m, (0.1, 0.2, 0.3))
    assert np.array_equal(m.nodes, np.array(TRI) + np.array([0.1, 0.2, 0.3]))
    # the centroid is shifted, not recomputed: 3.8's value differs from the recomputed one
    assert np.array_equal(m.center, center + np.array([0.1, 0.2, 0.3]))
    assert not np.array_equal(m.center, triangle_centers(m.nodes))
    assert m.center[0, 0] == 0.46666666666666656 and triangle_centers(m.nodes)[0, 0] == 0.4666666666666666
    assert np.array_equal(m.surface_norm, normal) and np.array_equal(m.rbound, rbound)


def test_scale_recomputes_centroids_and_radii_and_scales_lengths_and_areas():
    m = two_triangles()
    length, area = m.edge_len.copy(), m.area.copy()
    mt.scale_mesh(m, 2.0)
    assert np.array_equal(m.nodes, 2.0 * np.array(TRI))
    assert np.array_equal(m.center, triangle_centers(m.nodes))
    assert np.array_equal(m.edge_len, length * 2.0) and np.array_equal(m.area, area * 4.0)
    fresh = TriMesh(2.0 * np.array(TRI), [3, 10])
    assert np.array_equal(m.rbound, fresh.rbound)


def test_rotate_uses_pi_cut_to_eight_decimals_and_rotates_the_normals():
    m = two_triangles()
    normal = m.surface_norm.copy()
    mt.rotate_mesh(m, (0.0, 0.0, 2.0), 90.0)
    angle = 90.0 * 3.14159265 / 180.0
    assert angle != math.pi / 2
    q = (math.cos(angle * 0.5), 0.0, 0.0, math.sin(angle * 0.5))  # axis (0, 0, 2) normalised
    assert m.nodes[0, 0].tolist() == scalar_rotate(TRI[0][0], q)
    assert m.nodes[0, 0] == pytest.approx([-0.2, 0.1, 0.05], abs=1e-8)
    assert abs(m.nodes[0, 0, 0] + 0.2) > 1e-10  # the short pi shows at 1e-9
    assert np.array_equal(m.center, triangle_centers(m.nodes))
    q = mt.rotation_quaternion(angle, (0.0, 0.0, 1.0))
    assert np.array_equal(m.surface_norm, mt.rotate_vectors(normal, q))


def test_rotate_refuses_a_tiny_axis():
    with pytest.raises(ValueError, match="illegal magnitude of rotation axis"):
        mt.rotate_mesh(two_triangles(), (1e-6, 0.0, 0.0), 10.0)


def test_keywords_apply_in_deck_order():
    a, b = two_triangles(), two_triangles()
    mt.move_mesh(a, (0.1, 0.2, 0.3))
    mt.scale_mesh(a, 2.0)
    mt.scale_mesh(b, 2.0)
    mt.move_mesh(b, (0.1, 0.2, 0.3))
    assert np.allclose(a.nodes - b.nodes, 0.1 * np.array([1.0, 2.0, 3.0]))
    c, d = two_triangles(), two_triangles()
    mt.rotate_mesh(c, (1.0, 0.0, 1.0), 30.0)
    mt.move_mesh(c, (0.1, 0.2, 0.3))
    mt.move_mesh(d, (0.1, 0.2, 0.3))
    mt.rotate_mesh(d, (1.0, 0.0, 1.0), 30.0)
    assert not np.allclose(c.nodes, d.nodes, atol=1e-3)


def test_rotated_normals_differ_from_recomputed_ones_in_the_last_bits():
    m = two_triangles()
    for _ in range(7):
        mt.rotate_about(m, 0.3, (0.3, -0.2, 1.0), (0.1, 0.0, 0.2))
    rotated = m.surface_norm.copy()
    refresh_geometry(m)
    assert np.allclose(rotated, m.surface_norm, atol=1e-15)
    assert not np.array_equal(rotated, m.surface_norm)
