"""fix property/global → MaterialTable: shapes, 0-based layout, implied values, soft/hard."""

import numpy as np
import pytest

from pyliggghts.config.contact import ContactSpec, NormalModel, TangentialModel
from pyliggghts.config.validate import material_table, parse_float
from pyliggghts.deck.commands import Word
from pyliggghts.deck.errors import DeckError, SourceSpan
from pyliggghts.deck.parser import parse_line
from pyliggghts.deck.source import read_deck

HERTZ = ContactSpec(NormalModel.HERTZ, TangentialModel.HISTORY)


def props(text: str):
    out = {}
    for line in read_deck("in.mat", text):
        cmd = parse_line(line)
        out[cmd.args[3].text] = cmd
    return out


THREE_TYPES = """\
fix m1 all property/global youngsModulus peratomtype 5e6 1e7 2e7
fix m2 all property/global poissonsRatio peratomtype 0.45 0.3 0.25
fix m3 all property/global coefficientRestitution peratomtypepair 3 0.5 0.6 0.7 0.6 0.8 0.9 0.7 0.9 1.0
fix m4 all property/global coefficientFriction peratomtypepair 3 0.1 0.2 0.3 0.2 0.4 0.5 0.3 0.5 0.6
"""


def test_material_table_has_per_type_and_pair_arrays_zero_based():
    table = material_table(props(THREE_TYPES), [HERTZ], 3, "si")
    assert table.n_types == 3
    np.testing.assert_array_equal(table.youngs_modulus, [5e6, 1e7, 2e7])
    assert table.restitution.shape == (3, 3)
    assert table.restitution[0, 2] == 0.7 and table.restitution[2, 1] == 0.9
    assert table.friction[1, 1] == 0.4
    # Y* of types 1-3 from the deck values
    expected = 1.0 / ((1.0 - 0.45 ** 2) / 5e6 + (1.0 - 0.25 ** 2) / 2e7)
    assert table.y_eff[0, 2] == pytest.approx(expected, rel=1e-15)


def test_later_definition_wins_and_last_value_is_used():
    text = THREE_TYPES + "fix m5 all property/global youngsModulus peratomtype 6e6 6e6 6e6\n"
    table = material_table(props(text), [HERTZ], 3, "si")
    np.testing.assert_array_equal(table.youngs_modulus, [6e6, 6e6, 6e6])


def test_soft_and_hard_particles_lift_the_youngs_modulus_bounds():
    text = THREE_TYPES.replace("5e6 1e7 2e7", "1e5 1e7 5e9")
    with pytest.raises(DeckError) as info:
        material_table(props(text), [HERTZ], 3, "si")
    assert [d.message for d in info.value.diagnostics] == [
        "youngsModulus >= 5e6 required for SI units (use command 'soft_particles yes' to override) (type 1: 1e5)"]
    with pytest.raises(DeckError) as info:
        material_table(props(text), [HERTZ], 3, "si", soft_particles=True)
    assert [d.message for d in info.value.diagnostics] == [
        "youngsModulus <= 1e9 required for SI units (use command 'hard_particles yes' to override) (type 3: 5e9)"]
    table = material_table(props(text), [HERTZ], 3, "si", soft_particles=True, hard_particles=True)
    assert table.youngs_modulus[2] == 5e9


def test_boundary_values_accepted_as_liggghts_does():
    # e = 0.051 and 1.0, nu = 0 and 0.5, Y = 5e6 exactly are legal
    text = """\
fix m1 all property/global youngsModulus peratomtype 5e6 1e9
fix m2 all property/global poissonsRatio peratomtype 0 0.5
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.051 1.0 1.0 1.0
fix m4 all property/global coefficientFriction peratomtypepair 2 -0.5 0 0 0
"""
    table = material_table(props(text), [HERTZ], 2, "si")
    assert table.restitution[0, 0] == 0.051 and table.friction[0, 0] == -0.5


def test_every_problem_is_collected():
    text = """\
fix m1 all property/global youngsModulus peratomtype 1e5
fix m2 all property/global poissonsRatio peratomtype 0.45 0.7
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.6 0.7 0.9
"""
    with pytest.raises(DeckError) as info:
        material_table(props(text), [HERTZ], 2, "si", origins=[SourceSpan("in.mat", 9)])
    assert [(d.line, d.message) for d in info.value.diagnostics] == [
        (1, "Fix property/global (id m1): Length not sufficient for variable youngsModulus for usage with "
            "model hertz (1 value for 2 atom types)"),
        (2, "0 <= poissonsRatio <= 0.5 required (type 2: 0.7)"),
        (3, "Fix property/global (id m3): per-atomtype property matrix must be symmetric "
            "(coefficientRestitution: value for types 1-2 is 0.6, for types 2-1 it is 0.7)"),
        (9, "Could not locate a fix/property storing value(s) for coefficientFriction as requested by "
            "tangential_model history."),
    ]
    assert info.value.diagnostics[-1].hint == (
        "add: fix m all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5")


def test_implied_positional_values_fill_missing_properties():
    spec = ContactSpec(NormalModel.HERTZ_STIFFNESS, TangentialModel.HISTORY)
    implied = {"kn": 2e5, "kt": 2e5 * 2 / 7, "gamman": 50.0, "gammat": 25.0, "coefficientFriction": 0.5}
    table = material_table({}, [spec], 2, "si", implied=implied)
    np.testing.assert_array_equal(table.kn, np.full((2, 2), 2e5))
    assert table.friction.shape == (2, 2)


@pytest.mark.parametrize("text", ["1e", "nan", "inf", "1.5.2", "--1", "e5", "0x10", ""])
def test_bad_numbers_are_refused(text):
    with pytest.raises(DeckError) as info:
        parse_float(Word(text, SourceSpan("in.x", 3, 7)), "kn")
    assert info.value.diagnostics[0].message in (f"expected a number for kn, got '{text}'",)
    assert info.value.diagnostics[0].line == 3


@pytest.mark.parametrize("text, value", [("5.e6", 5e6), ("1e-5", 1e-5), (".5", 0.5), ("+2", 2.0), ("-0.0", -0.0)])
def test_c_style_numbers_are_read(text, value):
    assert parse_float(Word(text, SourceSpan("in.x", 1)), "x") == value
