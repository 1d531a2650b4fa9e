"""Park–Miller generator: the published check value, draw-order equivalence, Gaussian cache."""

import math

import numpy as np

from pyliggghts.insert.random import MODULUS, ParkMiller
from pyliggghts.insert.random_kernels import park_miller_uniforms


def test_park_miller_reaches_published_check_value_after_10000_steps():
    # Park & Miller (1988): from seed 1 the 10 000th state is 1043618065
    rng = ParkMiller(1)
    for _ in range(10000):
        rng.uniform()
    assert rng.seed == 1043618065


def test_first_uniform_comes_from_the_advanced_state():
    rng = ParkMiller(1)
    assert rng.uniform() == 16807 * (1.0 / MODULUS)
    assert rng.seed == 16807


def test_bulk_draws_equal_one_by_one_draws():
    a, b = ParkMiller(49979687 + 12), ParkMiller(49979687 + 12)
    bulk = a.uniforms(3000)
    single = np.array([b.uniform() for _ in range(3000)])
    assert np.array_equal(bulk, single)
    assert a.seed == b.seed
    u, state = park_miller_uniforms(np.int64(5), np.int64(0))
    assert len(u) == 0 and state == 5


def test_distribution_split_draw_of_spec_section_15():
    # the first draw of seed 32452843 is 0.98793..., which decides the 11 + 9 split
    assert abs(ParkMiller(32452843).uniform() - 0.98793) < 5e-6


def test_gaussian_returns_cached_second_deviate_without_drawing():
    rng = ParkMiller(15485863)
    ref = ParkMiller(15485863)
    while True:  # the polar method by hand
        v1 = 2.0 * ref.uniform() - 1.0
        v2 = 2.0 * ref.uniform() - 1.0
        rsq = v1 * v1 + v2 * v2
        if 0.0 < rsq < 1.0:
            break
    fac = math.sqrt(-2.0 * math.log(rsq) / rsq)
    assert rng.gaussian() == v2 * fac
    state = rng.seed
    assert rng.gaussian() == v1 * fac
    assert rng.seed == state  # the second deviate costs no draw


def test_gaussian_moments():
    rng = ParkMiller(86028121)
    g = np.array([rng.gaussian() for _ in range(20000)])
    assert abs(g.mean()) < 0.03 and abs(g.std() - 1.0) < 0.03


def test_state_round_trip_continues_the_sequence():
    rng = ParkMiller(67867967)
    rng.gaussian()
    saved = rng.get_state()
    expect = [rng.gaussian(), rng.uniform()]
    other = ParkMiller(15485863)
    other.set_state(saved)
    assert [other.gaussian(), other.uniform()] == expect
