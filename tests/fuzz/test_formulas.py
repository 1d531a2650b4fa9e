"""Formulas at their limits: loops between variables are errors at the line that reads them;
long chains, deep parentheses and long runs of unary signs evaluate without recursion; values
beyond the double range print as LIGGGHTS 3.8 prints them (inf, -inf, -nan; checked against the
binary). Then a bounded hypothesis fuzz of the evaluator: random formulas give a value or a
VariableError, nothing else."""

from __future__ import annotations

import math

import pytest

from fuzz.hostile import main
from pyliggghts.variables import VariableError, VariableStore, evaluate_formula


def _run(tmp_path, monkeypatch, text: str):
    (tmp_path / "in.f").write_text(text)
    monkeypatch.chdir(tmp_path)
    return main(["-in", "in.f", "-log", "none"])


@pytest.mark.parametrize("deck, loop", [
    ("variable a equal v_a+1\nprint ${a}\n", "v_a -> v_a"),
    ("variable a equal v_b+1\nvariable b equal 2*v_c\nvariable c equal v_a\nprint $(v_a)\n", "v_a -> v_b -> v_c -> v_a"),
])
def test_a_variable_that_reads_itself_is_an_error_at_its_line(tmp_path, monkeypatch, deck, loop):
    rc, out, err = _run(tmp_path, monkeypatch, deck)
    line = deck.count("\n")
    assert rc == 2 and err.startswith(f"in.f:{line}:1: error: Variable has circular dependency: {loop}")
    assert "Traceback" not in err


def test_a_chain_of_3000_variables_deep_parentheses_and_unary_signs(tmp_path, monkeypatch):
    chain = "variable v0 equal 1\n" + "".join(f"variable v{k} equal v_v{k - 1}+1\n" for k in range(1, 3001))
    deck = (chain + 'print "chain ${v3000}"\n'
            + "variable p equal " + "(" * 500 + "2" + ")" * 500 + '\nprint "parens ${p}"\n'
            + "variable m equal " + "-" * 10000 + "2\n" + 'print "minus ${m} $(' + "-" * 9999 + '2)"\n')
    rc, out, err = _run(tmp_path, monkeypatch, deck)
    assert rc == 0, err
    assert "chain 3001" in out and "parens 2" in out and "minus 2 -2" in out  # 3.8: chain 3001, parens 2


def test_values_beyond_the_double_range_print_as_liggghts_does(tmp_path, monkeypatch):
    deck = ("variable e equal exp(1000)\nvariable f equal 10^10000\nvariable g equal -exp(1000)\n"
            "variable h equal exp(1000)-exp(1000)\n"
            'print "${e} ${f} ${g} ${h}"\nprint "$(exp(1000)) $(-10^10000) $((-8)^(1/3))"\n')
    rc, out, err = _run(tmp_path, monkeypatch, deck)
    assert rc == 0, err
    # liggghts 3.8 prints exactly these two lines
    assert "inf inf -inf -nan\n" in out and "inf -inf -nan\n" in out


def test_results_are_unchanged_by_the_stack_evaluator():
    store = VariableStore()
    store.define("a", "equal", ["2"])
    store.define("b", "equal", ["v_a*v_a+atan2(1,v_a)-(-v_a)^2"])
    values = [evaluate_formula(t, store, None) for t in
              ("v_b*2", "-2^2", "!0+!3", "2^-1", "-(1+2)*3", "7%3", "2^3^2", "1-2-3", "8/2/2", "1<2&&3>2||0")]
    # printed by liggghts 3.8 as 0.92729521800161196499 4 1 0.5 -9 1 64 -4 2 1
    assert values == [2 * 0.463647609000806, 4.0, 1.0, 0.5, -9.0, 1.0, 64.0, -4.0, 2.0, 1.0]
    with pytest.raises(VariableError, match="Arcsin of invalid value"):
        evaluate_formula("asin(2)", store, None)
    with pytest.raises(VariableError, match="takes 2 arguments"):
        evaluate_formula("atan2(1)", store, None)
    for bad in ("(1+2", "1+2)", "1,2", "exp(1", "+", "2 3", "()"):
        with pytest.raises(VariableError):
            evaluate_formula(bad, store, None)


hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

PIECES = ["1", "0", "2.5", "1e308", "1e-320", "-", "!", "+", "*", "/", "%", "^", "(", ")", ",", "==", "&&",
          "||", "<", "exp(", "sqrt(", "ln(", "log(", "asin(", "atan2(", "floor(", "round(", "ceil(", "ramp(",
          "stride(", "logfreq(", "count(", "v_a", "v_b", "v_self", "v_atom", "v_none", "PI", "step", "x[1]",
          "c_c[1]", "[", "]", "1e", ".", "inf", "nan", " "]


def _fuzz_store() -> VariableStore:
    store = VariableStore()
    store.define("a", "equal", ["3*2"])
    store.define("b", "equal", ["v_a^2-1"])
    store.define("self", "equal", ["v_b+v_self"])
    store.define("atom", "atom", ["x*2"])
    store.define("s", "string", ["v_a"])
    return store


@settings(max_examples=200, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(PIECES), min_size=1, max_size=25))
def test_random_formulas_give_a_value_or_a_variable_error(pieces):
    text = "".join(pieces)
    store = _fuzz_store()
    for per_atom in (False, True):
        try:
            value = evaluate_formula(text, store, None, per_atom=per_atom)
        except VariableError:
            continue
        assert isinstance(value, float) or math.isnan(float(value)) or value is not None
        assert store._known is None  # nothing of one evaluation is left behind


ENV_DECK = """atom_style granular
atom_modify map array
units si
region reg block -1 1 -1 1 -1 1 units box
create_box 2 reg
create_atoms 1 single 0.1 0.2 0.3 units box
create_atoms 2 single -0.1 0 0 units box
set atom 1 diameter 0.02 density 2500
set atom 2 diameter 0.02 density 2500
group one type 1
compute c all property/atom x
variable a equal 3*2
variable b equal v_a^2-1
variable self equal v_b+v_self
variable atom atom x*2
"""
ENV_PIECES = PIECES + ["mass(all)", "xcm(one,x)", "count(nogroup)", "bound(all,xmin)", "ke", "atoms", "vol",
                       "c_c", "c_none", "f_none[2]", "x[2]", "r[9]", "id[0]", "x", "radius", "time", "dt",
                       "stagger(", "xcm(", "mass(", "bound(all,", "lx", "cpu"]


@pytest.fixture(scope="module")
def deck_env(tmp_path_factory):
    import io

    from pyliggghts.interp.interpreter import run_file
    work = tmp_path_factory.mktemp("env")
    (work / "in.env").write_text(ENV_DECK)
    return run_file(str(work / "in.env"), log_file="none", screen=io.StringIO())


@settings(max_examples=200, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow,
                                                                                     HealthCheck.function_scoped_fixture])
@given(st.lists(st.sampled_from(ENV_PIECES), min_size=1, max_size=20))
def test_random_formulas_in_a_deck_give_a_value_or_a_variable_error(deck_env, pieces):
    text = "".join(pieces)
    for per_atom in (False, True):
        try:
            evaluate_formula(text, deck_env.variables, deck_env, per_atom=per_atom)
        except VariableError:
            continue
        assert deck_env.variables._known is None
