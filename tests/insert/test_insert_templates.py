"""Templates and the discrete distribution: masses, number fractions, split rules, order."""

import math

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.insert import Distribution, ParticleTemplate
from pyliggghts.insert.distribution import exact_split, number_fractions
from pyliggghts.insert.random import ParkMiller
from pyliggghts.insert.templates import sphere_mass

from deckutil import command_from_line


def make_templates():
    t1 = ParticleTemplate.from_command(command_from_line(
        "fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.005"))
    t2 = ParticleTemplate.from_command(command_from_line(
        "fix pts2 all particletemplate/sphere 15485867 atom_type 2 density constant 2000 radius constant 0.007"))
    return {"pts1": t1, "pts2": t2}


def test_sphere_mass_uses_liggghts_operation_order():
    r, rho = 0.005, 2500.0
    assert sphere_mass(r, rho) == rho * ((((r * r) * r) * 4.0) * math.pi / 3.0)
    # the value LIGGGHTS printed in the reference dump (tests/insert/data/dump.one)
    assert sphere_mass(r, rho) == 0.0013089969389957472


def test_mass_fractions_become_number_fractions():
    fixes = make_templates()
    d = Distribution.from_command(command_from_line(
        "fix pdd1 all particledistribution/discrete 32452843 2 pts1 0.4 pts2 0.6"), fixes)
    m1, m2 = fixes["pts1"].expected_mass(), fixes["pts2"].expected_mass()
    w1, w2 = 0.4 / m1, 0.6 / m2
    assert d.fractions[0] == w1 / (w1 + w2)
    assert 20 * d.fractions[0] == pytest.approx(11.881, abs=1e-3)
    assert d.insertion_order == [1, 0]  # the larger template first
    assert d.volume_expect == 0.0 + fixes["pts1"].expected_volume() * d.fractions[0] + fixes["pts2"].expected_volume() * d.fractions[1]


def test_number_based_weights_are_only_normalised():
    w = number_fractions([1.0, 3.0], [1.0, 100.0], mass_based=False)
    assert list(w) == [0.25, 0.75]


def test_exact_split_gives_the_remainder_to_the_large_template():
    # 11.88/8.12 → (11, 8), one gap; u = 0.98793 > e_0 = 0.881 → (11, 9)
    fixes = make_templates()
    d = Distribution.from_command(command_from_line(
        "fix pdd1 all particledistribution/discrete 32452843 2 pts1 0.4 pts2 0.6"), fixes)
    assert list(d.split(20)) == [11, 9]
    one_draw = ParkMiller(32452843)
    one_draw.uniform()
    assert d.rng.seed == one_draw.seed  # exactly one distribution draw for one gap
    # integer products need no draw at all
    rng = ParkMiller(15485863)
    assert list(exact_split(10, np.array([0.5, 0.5]), rng)) == [5, 5]
    assert rng.seed == 15485863


def test_uncorrelated_split_draws_once_per_template():
    rng, ref = ParkMiller(15485863), ParkMiller(15485863)
    d = Distribution("d", "all", 15485863, list(make_templates().values()), [0.4, 0.6])
    d.rng = rng
    counts = d.split(20, exact=False)
    expect = [int(20 * w + ref.uniform()) for w in d.fractions]
    assert list(counts) == expect and rng.seed == ref.seed


def test_constant_templates_draw_nothing():
    t = make_templates()["pts1"]
    r, rho = t.generate(5)
    assert list(r) == [0.005] * 5 and list(rho) == [2500.0] * 5
    assert t.rng.seed == 15485863


@pytest.mark.parametrize("key, style", [("radius", "uniform 0.004 0.006"), ("radius", "gaussian 0.005 0.001"),
                                        ("radius", "gaussian number 0.008 2.5e-3"), ("density", "lognormal 7 0.1"),
                                        ("radius", "bogus 0.005")])
def test_only_constant_values_as_in_liggghts(key, style):
    # LIGGGHTS 3.8: "Fix particletemplate/sphere (id p): invalid radius random style" [obs]
    other = "density constant 2500" if key == "radius" else "radius constant 0.005"
    with pytest.raises(DeckError) as err:
        ParticleTemplate.from_command(command_from_line(
            f"fix p all particletemplate/sphere 15485863 {key} {style} {other}"))
    assert err.value.diagnostics[0].message == f"Fix particletemplate/sphere (id p): invalid {key} random style"
