"""Variables and LAMMPS formulas: precedence, math functions, formats, index/loop semantics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pyliggghts.variables import (VariableError, VariableStore, evaluate_formula, format_equal,
                                         format_immediate)


def ev(text, store=None, env=None):
    return evaluate_formula(text, store or VariableStore(), env)


@pytest.mark.parametrize("formula, value", [
    ("1+2*3", 7.0), ("(1+2)*3", 9.0), ("7-3-2", 2.0), ("8/4/2", 1.0),
    ("-2^2", 4.0),      # unary minus binds tighter than ^ (LIGGGHTS prints 4)
    ("2^3^2", 64.0),    # ^ is left-associative (LIGGGHTS prints 64)
    ("10%4", 2.0), ("2>1", 1.0), ("2>1 && 3<2", 0.0), ("0 || 3", 1.0), ("!0", 1.0), ("1==1.0", 1.0),
    ("sqrt(16)+ln(1)", 4.0), ("floor(2.7)+ceil(2.1)", 5.0), ("round(2.5)", 3.0), ("abs(-3)", 3.0),
    ("atan2(1,1)*4", math.pi), ("PI", math.pi), ("5.e-1*2", 1.0), ("1e3", 1000.0),
])
def test_formula_values(formula, value):
    assert ev(formula) == value


def test_immediate_prints_twenty_significant_digits_like_liggghts():
    store = VariableStore()
    store.define("b", "equal", ["2.5e-3"])
    assert format_immediate(ev("v_b*2", store)) == "0.0050000000000000001041"
    assert format_immediate(math.log(10)) == "2.3025850929940459011"


def test_equal_substitution_uses_15_significant_digits():
    store = VariableStore()
    store.define("x", "equal", ["1/3"])
    assert store.text("x", None) == "0.333333333333333"
    assert format_equal(1.000262919035692) == "1.00026291903569"


def test_errors_have_liggghts_wording():
    with pytest.raises(VariableError, match="Divide by 0"):
        ev("1/0")
    with pytest.raises(VariableError, match="Power by 0"):
        ev("2^0")
    with pytest.raises(VariableError, match="Invalid thermo keyword 'nosuch'"):
        ev("nosuch+1")
    with pytest.raises(VariableError, match="Invalid syntax"):
        ev("1+")


def test_command_line_index_variable_wins_over_the_deck():
    store = VariableStore.from_command_line({"n": "5"})
    store.define("n", "index", ["7", "8"])
    assert store.text("n", None) == "5"
    with pytest.raises(VariableError, match="Cannot redefine variable 'n' as a different style"):
        store.define("n", "equal", ["3"])


def test_loop_with_pad_and_next_exhaustion():
    store = VariableStore()
    store.define("d", "loop", ["8", "10", "pad"])
    seen = [store.text("d", None)]
    while not store.next(["d"]):
        seen.append(store.text("d", None))
    assert seen == ["08", "09", "10"]
    assert "d" not in store


def test_a_loop_of_ten_trillion_values_costs_nothing_until_read():
    import tracemalloc

    store = VariableStore()
    tracemalloc.start()
    store.define("i", "loop", ["10000000000000"])
    store.define("u", "uloop", ["10000000000000"])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 100_000
    assert store.text("i", None) == "1" and store.text("u", None) == "1"
    assert not store.next(["i"]) and store.text("i", None) == "2"
    assert len(store.variables["i"].values) == 10_000_000_000_000


def test_string_is_redefined_but_index_is_not():
    store = VariableStore()
    store.define("s", "string", ["a"])
    store.define("s", "string", ["b"])
    store.define("i", "index", ["1"])
    store.define("i", "index", ["2"])
    assert (store.text("s", None), store.text("i", None)) == ("b", "1")


class AtomEnv:
    def __init__(self):
        self.x = np.array([0.0, 0.5, 1.0])

    def thermo_keyword(self, name):
        return 42.0 if name == "step" else None

    def atom_value(self, name):
        return self.x if name == "x" else None

    def compute_value(self, ref, index, per_atom):
        raise VariableError("none")

    def group_function(self, name, args):
        return 3.0


def test_atom_style_variables_evaluate_per_atom():
    store = VariableStore()
    store.define("g", "equal", ["step/2"])
    store.define("a", "atom", ["v_g*x+1"])
    values = store.evaluate("a", AtomEnv(), per_atom=True)
    assert values.tolist() == [1.0, 11.5, 22.0]
    with pytest.raises(VariableError, match="Atom-style variable 'a' used in an equal-style formula"):
        store.evaluate("a", AtomEnv())
    assert ev("count(all)*2", store, AtomEnv()) == 6.0


def test_v_reference_in_a_formula_goes_through_15_digit_text():
    """LIGGGHTS 3.8 printed mass(all) = 0.16362461737446681864 but v_m = 0.16362461737446701293."""
    store = VariableStore()
    store.define("m", "equal", ["0.16362461737446681864"])
    store.define("n", "equal", ["v_m"])
    assert format_immediate(store.evaluate("m", None)) == "0.16362461737446681864"
    assert format_immediate(store.evaluate("n", None)) == "0.16362461737446701293"
    store.define("s", "string", ["2.5abc"])
    assert ev("v_s*2", store) == 5.0  # atof reads the numeric prefix
