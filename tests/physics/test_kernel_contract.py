"""The kernel contract of docs/architecture.md: newton-off ghosts, frozen partners, touch
flags, history columns and their update rules, wall history reset on separation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pyliggghts.engine.kernels import PairKernel, WallKernel

from .common import HERTZ_HISTORY, Y_EFF, materials
from .driver import sphere_mass

RADIUS = 0.005
MASS = sphere_mass(RADIUS, 2500.0)
BETA_HALF = math.log(0.5) / math.sqrt(math.log(0.5) ** 2 + math.pi**2)


@pytest.fixture(scope="module")
def kernel():
    return PairKernel(HERTZ_HISTORY, materials(restitution=0.5, friction=0.5))


def pair_call(kernel, x1, v1, frozen=(0, 0), nlocal=2, history=None, update=True):
    x = np.array([[0.0, 0.0, 0.0], x1])
    v = np.array([[0.0, 0.0, 0.0], v1])
    f = np.zeros((2, 3))
    torque = np.zeros((2, 3))
    history = np.zeros((1, kernel.history_size)) if history is None else history
    touch = np.zeros(1, np.uint8)
    first = np.array([0, 1, 1] if nlocal == 2 else [0, 1])
    kernel.compute(x, v, np.zeros((2, 3)), np.full(2, RADIUS), np.full(2, MASS), np.zeros(2, np.int32),
                   np.array(frozen, np.uint8), nlocal, first, np.array([1]), history, touch, 1e-6, update, f, torque)
    return f, torque, history, touch


def hertz_normal_force(overlap, v_n, m_eff, r_eff=0.5 * RADIUS):
    """k_n δ − γ_n v_n with k_n = (4/3) Y* √(R*δ), γ_n = −2√(5/6) β √(2 Y* √(R*δ) m*)."""
    s = math.sqrt(r_eff * overlap)
    gamma_n = -2.0 * math.sqrt(5.0 / 6.0) * BETA_HALF * math.sqrt(2.0 * Y_EFF * s * m_eff)
    return (4.0 / 3.0) * Y_EFF * s * overlap - gamma_n * v_n


def test_pair_force_is_equal_and_opposite_and_matches_hertz(kernel):
    overlap, speed = 1e-4, -0.2
    f, _, _, touch = pair_call(kernel, (2 * RADIUS - overlap, 0.0, 0.0), (speed, 0.0, 0.0))
    expected = hertz_normal_force(overlap, speed, 0.5 * MASS)
    assert f[1, 0] == pytest.approx(expected, rel=1e-12)
    assert f[0, 0] == -f[1, 0]
    assert touch[0] == 1


def test_frozen_partner_makes_the_effective_mass_the_other_mass(kernel):
    overlap, speed = 1e-4, -0.2
    f, _, _, _ = pair_call(kernel, (2 * RADIUS - overlap, 0.0, 0.0), (speed, 0.0, 0.0), frozen=(1, 0))
    assert f[1, 0] == pytest.approx(hertz_normal_force(overlap, speed, MASS), rel=1e-12)


def test_ghost_partner_gets_no_force(kernel):
    f, torque, _, _ = pair_call(kernel, (2 * RADIUS - 1e-4, 1e-4, 0.0), (-0.2, 0.3, 0.0), nlocal=1)
    assert np.any(f[0] != 0.0) and np.any(torque[0] != 0.0)
    assert np.all(f[1] == 0.0) and np.all(torque[1] == 0.0)


def test_touching_spheres_do_not_interact(kernel):
    f, _, _, touch = pair_call(kernel, (2 * RADIUS, 0.0, 0.0), (-0.2, 0.0, 0.0))
    assert touch[0] == 0 and np.all(f == 0.0)


def test_shear_history_advances_only_when_updating(kernel):
    _, _, history, _ = pair_call(kernel, (2 * RADIUS - 1e-4, 0.0, 0.0), (0.0, 0.01, 0.0), update=False)
    assert np.all(history == 0.0)
    _, _, history, _ = pair_call(kernel, (2 * RADIUS - 1e-4, 0.0, 0.0), (0.0, 0.01, 0.0), update=True)
    # ξ += vtr dt with vtr = v_i − v_j = −0.01 ŷ (no spin), then projected (no normal part)
    assert history[0] == pytest.approx([0.0, -0.01 * 1e-6, 0.0], abs=1e-22)


def test_separated_pair_keeps_its_history(kernel):
    """Only the neighbour rebuild drops a pair history, not the separation."""
    stale = np.array([[1e-7, -2e-7, 3e-8]])
    _, _, history, touch = pair_call(kernel, (2 * RADIUS + 1e-4, 0.0, 0.0), (0.0, 0.0, 0.0), history=stale.copy())
    assert touch[0] == 0 and np.all(history == stale)


def test_wall_history_is_zeroed_when_the_particle_leaves_the_wall():
    wall = WallKernel(HERTZ_HISTORY, materials(), ("zplane", 0.0), 0)
    assert wall.history_size == 3
    history = np.full((2, 3), 1e-7)
    x = np.array([[0.0, 0.0, RADIUS - 1e-5], [0.0, 0.0, RADIUS + 1e-5]])
    f = np.zeros((2, 3))
    wall.compute(x, np.array([[0.1, 0.0, 0.0], [0.1, 0.0, 0.0]]), np.zeros((2, 3)), np.full(2, RADIUS),
                 np.full(2, MASS), np.zeros(2, np.int32), np.ones(2, np.uint8), 2, history, 1e-6, True, f,
                 np.zeros((2, 3)))
    assert np.all(history[1] == 0.0) and np.all(f[1] == 0.0)
    # the touching one advanced: ξ + vtr dt, with its normal (z) part projected out
    assert history[0] == pytest.approx([1e-7 + 0.1 * 1e-6, 1e-7, 0.0], abs=1e-20)
    assert f[0, 2] > 0.0


def test_cylinder_wall_pushes_from_inside_and_from_outside():
    wall = WallKernel(HERTZ_HISTORY, materials(), ("zcylinder", 0.02, 0.0, 0.0), 0)
    x = np.array([[0.02 - RADIUS + 1e-5, 0.0, 0.0], [0.0, 0.02 + RADIUS - 1e-5, 0.0]])
    f = np.zeros((2, 3))
    wall.compute(x, np.zeros((2, 3)), np.zeros((2, 3)), np.full(2, RADIUS), np.full(2, MASS),
                 np.zeros(2, np.int32), np.ones(2, np.uint8), 2, np.zeros((2, 3)), 1e-6, True, f, np.zeros((2, 3)))
    assert f[0, 0] < 0.0 and f[0, 1] == 0.0  # inside: towards the axis
    assert f[1, 1] > 0.0 and f[1, 0] == 0.0  # outside: away from the axis
    elastic = (4.0 / 3.0) * Y_EFF * math.sqrt(RADIUS) * 1e-5**1.5  # R* = particle radius, no curvature
    assert -f[0, 0] == pytest.approx(elastic, rel=1e-9)
