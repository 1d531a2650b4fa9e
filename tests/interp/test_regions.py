"""Region membership (surface points count as inside, side out is the complement)."""

import numpy as np

from pyliggghts.geometry.regions import Block, Cylinder, Region, Sphere


def test_block_includes_its_faces():
    r = Region("b", Block((0, 0, 0), (1, 1, 1)))
    pts = np.array([[0.5, 0.5, 0.5], [1.0, 1.0, 1.0], [1.0000001, 0.5, 0.5], [-0.1, 0.5, 0.5]])
    assert r.contains(pts).tolist() == [True, True, False, False]


def test_side_out_is_the_complement():
    pts = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 2.0]])
    assert Region("s", Sphere((0, 0, 0), 1.0), side_in=False).contains(pts).tolist() == [False, True]


def test_cylinder_axis_and_centre_order():
    # y axis: centre (c1, c2) is in (x, z)
    r = Region("c", Cylinder(1, 0.5, -0.5, 0.25, 0.0, 2.0))
    pts = np.array([[0.5, 1.0, -0.5], [0.75, 1.0, -0.5], [0.5, 2.5, -0.5], [0.76, 1.0, -0.5]])
    assert r.contains(pts).tolist() == [True, True, False, False]
    lo, hi = r.extent()
    assert lo.tolist() == [0.25, 0.0, -0.75] and hi.tolist() == [0.75, 2.0, -0.25]
