"""Mesh storage and topology as LIGGGHTS 3.8 builds them (geometry/mesh.py)."""

from __future__ import annotations

import numpy as np

from pyliggghts.geometry.mesh import TriMesh, accepted_triangles, build_topology

SQUARE = np.array([[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]]], float)


def test_flat_square_split_on_its_diagonal():
    mesh = TriMesh(SQUARE, np.array([2, 9]))
    assert build_topology(mesh) == (0, 0)
    # the diagonal (edge 2 of triangle 0, edge 1 of triangle 1) takes no contacts; outer edges do
    assert mesh.edge_active.tolist() == [[True, True, False], [False, True, True]]
    # the diagonal's end corners belong to the higher id only
    assert mesh.corner_active.tolist() == [[False, True, False], [True, True, True]]
    assert mesh.neigh_faces[:, 0].tolist() == [1, 0]
    np.testing.assert_array_equal(mesh.surface_norm[:, 2], [1.0, 1.0])
    assert mesh.area.tolist() == [0.5, 0.5] and mesh.area_acc.tolist() == [0.5, 1.0]


def test_a_fold_keeps_the_shared_edge_in_the_higher_id():
    ridge = SQUARE.copy()
    ridge[1, 2, 2] = -0.3
    mesh = TriMesh(ridge, np.array([1, 2]))
    build_topology(mesh)
    assert mesh.edge_active.tolist() == [[True, True, False], [True, True, True]]


def test_degenerate_and_duplicate_triangles():
    tris = np.concatenate([SQUARE, SQUARE[:1], [[[0, 0, 0], [0, 0, 0], [1, 0, 0]]]])
    assert accepted_triangles(tris).tolist() == [0, 1, 2]  # two equal nodes: dropped silently
    assert accepted_triangles(tris, remove_duplicates=True).tolist() == [0, 1]
    mesh = TriMesh(tris[:3], np.arange(3))
    duplicates, _ = build_topology(mesh)
    assert duplicates == 1 and mesh.duplicate_pairs == [(0, 2)]


def test_nodes_equal_within_precision_are_shared():
    shifted = SQUARE.copy()
    shifted[1, 1] += 5e-9  # below the default precision 1e-8
    mesh = TriMesh(shifted, np.arange(2))
    build_topology(mesh)
    assert mesh.neigh_faces[0, 0] == 1
    shifted[1, 1] += 5e-8
    mesh = TriMesh(shifted, np.arange(2))
    build_topology(mesh)
    assert mesh.neigh_faces[0, 0] == -1 and mesh.edge_active.all()


def test_only_node_two_is_ever_flagged_obtuse():
    tri = np.array([[[0, 0, 0], [1, 0, 0], [0.5, 0.1, 0]], [[0.5, 0.1, 0], [0, 0, 0], [1, 0, 0]]], float)
    mesh = TriMesh(tri, np.arange(2))
    assert mesh.obtuse.tolist() == [2, -1]  # the same obtuse corner, at node 2 and then at node 0
