"""Periodic boundaries: ghost pairs computed from both sides, wrapping at reneighbouring."""

import numpy as np

from engine_helpers import HERTZ_HISTORY, by_tag, make_system
from pyliggghts.engine import loop
from pyliggghts.engine.periodic import wrap_positions


def _pair(shift_x, boundary):
    # two spheres touching across x = ±0.05 (or the same pair moved into the box interior)
    x = np.array([[0.0485, 0.001, 0.0], [-0.0485, -0.001, 0.0005]])
    v = np.array([[0.3, 0.0, 0.05], [-0.2, 0.1, 0.0]])
    if shift_x:
        x[1, 0] += 0.1
        x += np.array([-0.05, 0.0, 0.0])
    return make_system(x, 0.002, v, omega=[[0.0, 0.0, 5.0], [1.0, 0.0, 0.0]], lo=(-0.05,) * 3,
                       hi=(0.05,) * 3, boundary=boundary, spec=HERTZ_HISTORY, skin=0.0005,
                       dt=1e-6, sort_every=0)


def test_pair_across_the_boundary_gets_equal_and_opposite_forces_from_both_sides():
    system = _pair(False, ("p", "f", "f"))
    loop.run(system, 0)
    f = system.state.f
    assert system.run_state.nghost == 2
    assert np.abs(f[0]).max() > 1e-3
    # each side computes the contact itself: not exact negatives, but within an ulp or two
    np.testing.assert_allclose(f[0], -f[1], rtol=0, atol=4 * np.spacing(np.abs(f).max()))


def test_periodic_pair_follows_the_shifted_non_periodic_trajectory():
    per = _pair(False, ("p", "f", "f"))
    flat = _pair(True, ("f", "f", "f"))
    seen = []
    for _ in range(3):
        loop.run(per, 700, pre=False)
        loop.run(flat, 700, pre=False, on_step=lambda s: seen.append(np.abs(flat.state.torque).max()))
    xp = by_tag(per, "x")
    xf = by_tag(flat, "x")
    # periodic coordinates map onto the shifted copy: atom 1 by −0.05, atom 2 by +0.05
    xp[0, 0] -= 0.05
    xp[1, 0] += 0.05
    xp[:, 0] = (xp[:, 0] + 0.05) % 0.1 - 0.05
    np.testing.assert_allclose(xp, xf, rtol=0, atol=1e-12)
    for name in ("v", "omega", "f", "torque"):
        a, b = by_tag(per, name), by_tag(flat, name)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * max(1.0, np.abs(b).max()))
    assert max(seen) > 1e-6  # they did collide, with friction


def test_wrap_moves_coordinates_by_one_box_length_and_updates_images():
    lo, hi = np.array([-0.05, 0.0, 0.0]), np.array([0.05, 1.0, 1.0])
    x = np.array([[0.0500001, 0.5, 0.5], [-0.0500001, 0.5, 0.5], [0.05, 0.5, 0.5], [-0.05, 0.5, 0.5]])
    image = np.zeros((4, 3), np.int32)
    wrap_positions(x, image, 4, lo, hi, np.array([True, False, False]))
    assert x[0, 0] == 0.0500001 - 0.1 and image[0, 0] == 1
    assert x[1, 0] == -0.0500001 + 0.1 and image[1, 0] == -1
    assert x[2, 0] == 0.05 - 0.1 and image[2, 0] == 1
    assert x[3, 0] == -0.05 and image[3, 0] == 0
