"""The wall kernel's `atoms` list (the engine's candidates near a plane): visiting only
the atoms that can touch gives the bits of the full visit, and the loop's candidate rule
keeps every atom within 1.1 skin of the plane."""

from __future__ import annotations

import numpy as np

from pyliggghts.engine.kernels import WallKernel

from .common import HERTZ_HISTORY, materials
from .driver import sphere_mass

RADIUS = 0.001


def scene(n=400, seed=5):
    rng = np.random.default_rng(seed)
    x = np.column_stack([rng.uniform(-0.01, 0.01, n), rng.uniform(-0.01, 0.01, n),
                         rng.uniform(0.0008, 0.004, n)])  # a band of atoms over and into the floor
    v = rng.normal(0.0, 0.2, (n, 3))
    omega = rng.normal(0.0, 50.0, (n, 3))
    return x, v, omega


def visit(wall, x, v, omega, atoms, history):
    n = len(x)
    f = np.zeros((n, 3))
    torque = np.zeros((n, 3))
    for _ in range(3):  # three steps: the shear history is carried and advanced
        wall.compute(x, v, omega, np.full(n, RADIUS), np.full(n, sphere_mass(RADIUS, 2500.0)),
                     np.zeros(n, np.int32), np.ones(n, np.uint8), n, history, 1e-6, True, f, torque,
                     atoms=atoms)
    return f, torque, history


def test_candidate_visit_is_bit_identical_to_the_full_visit():
    wall = WallKernel(HERTZ_HISTORY, materials(restitution=0.5, friction=0.5), ("zplane", 0.0), 0)
    x, v, omega = scene()
    n = len(x)
    full = visit(wall, x, v, omega, None, np.zeros((n, wall.history_size)))
    gap = np.abs(x[:, 2]) - RADIUS
    near = np.flatnonzero(gap <= 1.1 * 0.0004).astype(np.int64)
    assert 0 < len(near) < n  # the test must exercise both kinds of atoms
    part = visit(wall, x, v, omega, near, np.zeros((len(near), wall.history_size)))  # row q: atom near[q]
    touching = gap <= 0.0
    assert touching.sum() > 20
    assert np.abs(full[0][touching]).min() > 0.0  # real contact forces, not zeros
    for a, b in zip(full[:2], part[:2]):
        assert np.array_equal(a.view(np.int64), b.view(np.int64))  # bit for bit, signs of zeros too
    assert np.array_equal(full[2][near].view(np.int64), part[2].view(np.int64))
    far = np.setdiff1d(np.arange(n), near)
    assert not full[2][far].any()  # the rows the compact history leaves out are all zero
