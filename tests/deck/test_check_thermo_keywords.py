"""`--check` and the run judge `thermo_style custom` keywords alike (interp.vocabulary.thermo_keyword_problem).

LIGGGHTS 3.8 rejects the LAMMPS temperature, pressure and potential-energy keywords ("Invalid
keyword in thermo_style custom command" [obs]); the keywords it accepts are
output.thermo.LIGGGHTS_KEYWORDS and pyliggghts computes the ones in output.thermo.HEADERS.
"""

from __future__ import annotations

import io

import pytest

from deck_helpers import deck, errors
from pyliggghts.checker import analyse
from pyliggghts.interp.vocabulary import thermo_keyword_problem
from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file
from pyliggghts.output import thermo


@pytest.mark.parametrize("key", ["temp", "pe", "press", "etotal", "enthalpy", "evdwl", "pxx"])
def test_lammps_keywords_liggghts_dropped_are_errors_with_a_hint(key):
    # no did-you-mean: 'temp' would suggest 'step'
    assert errors(deck({21: f"thermo_style custom step {key}"})) == [
        f"in.bad:21:26: error: Invalid keyword '{key}' in thermo_style custom command"]
    diag = analyse("in.bad", text=deck({21: f"thermo_style custom step {key}"})).diagnostics[0]
    assert diag.hint == ("LIGGGHTS 3.8 has no temperature, pressure or potential-energy keywords; "
                         "ke is the kinetic energy")


def test_typo_keeps_the_did_you_mean():
    assert errors(deck({21: "thermo_style custom step atoms kee"})) == [
        "in.bad:21:32: error: Invalid keyword 'kee' in thermo_style custom command — did you mean 'ke'?"]
    assert analyse("in.bad", text=deck({21: "thermo_style custom step atoms kee"})).diagnostics[0].hint is None


def test_keywords_liggghts_accepts_but_pyliggghts_does_not_compute():
    for key in sorted(thermo.LIGGGHTS_KEYWORDS - set(thermo.HEADERS)):
        assert errors(deck({21: f"thermo_style custom step {key}"})) == [
            f"in.bad:21:26: error: thermo keyword '{key}' is valid in LIGGGHTS 3.8 but pyliggghts does not compute it"]


def test_every_computed_keyword_passes():
    text = deck({21: "thermo_style custom " + " ".join(thermo.HEADERS)})
    assert errors(text) == []


@pytest.mark.parametrize("key", ["temp", "erotate", "fmax", "kee", "Step"])
def test_run_refuses_at_the_same_place_with_the_same_words(tmp_path, key):
    text = deck({21: f"thermo_style custom step {key}"})
    checked = analyse("in.bad", text=text).diagnostics
    (tmp_path / "in.bad").write_text(text)
    with pytest.raises(DeckError) as info:
        run_file("in.bad", cwd=str(tmp_path), screen=io.StringIO())
    ran = info.value.diagnostics[0]
    assert len(checked) == 1
    assert (ran.message, ran.hint, ran.span.line, ran.span.column) == (
        checked[0].message, checked[0].hint, checked[0].span.line, checked[0].span.column)


def test_formula_with_a_keyword_liggghts_dropped_warns_at_the_name():
    text = deck({21: 'variable t equal "2*temp + count(temp) + sqrt(pe) + v_press + c_etotal + ke"'})
    report = analyse("in.bad", text=text)
    assert [(d.severity, d.span.column, d.span.end_column, d.message) for d in report.diagnostics] == [
        ("warning", 21, 25, "variable 't' uses 'temp', which LIGGGHTS 3.8 does not have: evaluating it stops "
                            "with 'Invalid thermo keyword in variable formula'"),
        ("warning", 47, 49, "variable 't' uses 'pe', which LIGGGHTS 3.8 does not have: evaluating it stops "
                            "with 'Invalid thermo keyword in variable formula'")]
    assert report.ok  # a warning: the deck may never evaluate it
    assert errors(deck({21: "variable t atom x+etotal"})) == [
        "in.bad:21:19: warning: variable 't' uses 'etotal', which LIGGGHTS 3.8 does not have: evaluating it "
        "stops with 'Invalid thermo keyword in variable formula'"]
    assert errors(deck({21: "variable t equal ke*atoms+step"})) == []
