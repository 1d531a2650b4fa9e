"""The dry run of --check: variables, include, -var, clear, unfix, several runs."""

import pytest

from deck_helpers import deck, errors
from pyliggghts.checker import analyse


def test_equal_variable_is_substituted_with_15_significant_digits():
    # the packing tutorial's grow rate: %.15g of the formula's value, through the run's evaluator
    text = deck({17: "variable g equal (0.67/0.25)^(40/(3.*50000))"},
                "variable shown string ${g}\nprint 'unused'\nvariable check equal ${shown}==1.00026291903569\n"
                "if \"${check} == 0\" then \"print 'not %.15g'\" \"timestep -1\"\n")
    report = analyse("in.v", text=text)
    assert report.ok, report.diagnostics


def test_immediate_expression_and_index_variables_feed_numbers():
    text = deck({17: "variable dt index 1e-6 2e-6", 20: "set atom 1 diameter $(2*0.005) density ${rho}"})
    assert errors(text, variables={"rho": ["2500"]}) == []
    assert errors(text) == ["in.bad:20:40: error: undefined variable 'rho'"]


def test_run_time_values_are_not_guessed():
    # an atom-style variable (or c_/f_ references) only exists while running: no false errors;
    # after a run, positions and thermo keywords are unknown, so a line using them is not checked
    text = deck({17: "variable r atom 0.5*c_rad"},
                "variable t equal step\nrun ${t}\nvariable z1 equal z[1]\nrun $(v_z1+1)\n"
                "variable k equal ke\ntimestep ${k}\n")
    assert errors(text) == []


def test_values_known_before_any_run_are_checked():
    # before the first run the atoms are where the deck put them: z[1] = 0.05, so this is dt = -0.05
    text = deck({21: "variable dt equal 0.0-z[1]", 22: "timestep ${dt}"})
    assert errors(text) == ["in.bad:22:10: error: the time step must be > 0, got -0.05"]


def test_command_line_variable_cannot_change_style():
    text = deck({17: "variable dt equal 1e-6"})
    assert errors(text, variables={"dt": ["1e-6"]}) == [
        "in.bad:17:13: error: Cannot redefine variable 'dt' as a different style (it is 'index', this line "
        "says 'equal')"]


def test_include_is_followed_and_its_lines_are_checked(tmp_path):
    (tmp_path / "in.materials").write_text(
        "fix m1 all property/global youngsModulus peratomtype 5.e6 1.e7\n"
        "fix m2 all property/global poissonsRatio peratomtype 0.45 0.9\n")
    main = tmp_path / "in.main"
    main.write_text(deck({11: "include in.materials", 12: "# (in the include)"}))
    report = analyse(main, cwd=str(tmp_path))  # file names resolve as in a run started there
    assert [(d.file, d.line, d.message) for d in report.errors] == [
        (str(tmp_path / "in.materials"), 2, "0 <= poissonsRatio <= 0.5 required (type 2: 0.9)")]


def test_missing_include_is_an_error():
    assert errors(deck({11: "include in.nowhere"}))[0] == "in.bad:11:9: error: Cannot open input script 'in.nowhere'"


def test_unfix_removes_the_property_and_the_next_run_misses_it():
    text = deck(append="unfix m4\nrun 10\n")
    assert errors(text) == [
        "in.bad:15:1: error: Could not locate a fix/property storing value(s) for coefficientFriction as "
        "requested by tangential_model history."]


def test_misspelt_property_name_warns_and_the_missing_one_is_reported():
    text = deck({14: "fix m4 all property/global coefficientFricton peratomtypepair 2 0.5 0.3 0.3 0.4"})
    assert errors(text) == [
        "in.bad:14:28: warning: property 'coefficientFricton' is not used by any contact model — did you "
        "mean 'coefficientFriction'?",
        "in.bad:15:1: error: Could not locate a fix/property storing value(s) for coefficientFriction as "
        "requested by tangential_model history.",
    ]


def test_wall_may_use_its_own_model_and_its_properties_are_required():
    # the wall keeps its own contact law (here hooke, which needs characteristicVelocity)
    text = deck({18: "fix wall all wall/gran model hooke tangential history rolling_friction cdt "
                     "primitive type 2 zplane 0.0"})
    assert errors(text) == [
        "in.bad:18:1: error: Could not locate a fix/property storing value(s) for characteristicVelocity as "
        "requested by model hooke.",
        "in.bad:18:1: error: Could not locate a fix/property storing value(s) for coefficientRollingFriction "
        "as requested by rolling_model cdt.",
    ]


def test_clear_resets_the_box_and_materials():
    text = deck(append="clear\nunits si\nregion r block 0 1 0 1 0 1\ncreate_box 1 r\nrun 1\n")
    assert errors(text) == []
    text = deck(append="clear\nrun 1\n")
    assert errors(text) == ["in.bad:24:1: error: Run command before simulation box is defined"]


def test_problems_repeated_at_every_run_are_reported_once():
    text = deck({14: "# no friction"}, "run 10\nrun 20\n")
    assert len(errors(text)) == 1


@pytest.mark.parametrize("first, second", [("1 1", "2 2"), ("1* *", "2 2"), ("1 *", "2 2"), ("* *2", "2 2")])
def test_pair_coeff_coverage_from_ranges(first, second):
    text = deck({16: f"pair_coeff {first}", 17: f"pair_coeff {second}"})
    missing = errors(text)
    if first == "1 1":
        assert missing == ["in.bad:22:1: error: All pair coeffs are not set: no pair_coeff for types 1-2"]
    else:
        assert missing == []


def test_new_pair_style_needs_pair_coeff_again():
    # LIGGGHTS 3.8 does the same (checked with the binary: "All pair coeffs are not set" at the 2nd run)
    text = deck(append="pair_style gran model hertz tangential history limitForce on\nrun 10\n")
    assert errors(text) == ["in.bad:24:1: error: All pair coeffs are not set: add 'pair_coeff * *' after pair_style"]


def test_undefined_variable_inside_print_quotes_is_reported():
    # LIGGGHTS 3.8 aborts without any message here (user_pain_points #5)
    text = deck({17: 'print "dt = ${dtt}"'})
    assert errors(text) == ["in.bad:17:13: error: undefined variable 'dtt'"]
    assert errors(deck({17: 'print "units are ${u}"'}, ""), variables={"u": ["si"]}) == []


def test_variable_defined_in_an_if_branch_is_not_called_undefined():
    text = deck({17: 'if "1 > 0" then "variable dt equal 1e-6" else "variable dt equal 2e-6"'},
                "timestep ${dt}\n")
    assert errors(text) == []


def test_forgotten_units_si_is_pointed_out():
    assert errors(deck({1: "# units si"})) == [
        "in.bad:11:1: warning: units were never set (so they are lj) but youngsModulus looks like SI: did you "
        "forget 'units si'?"]


def test_a_group_count_before_the_box_is_the_run_s_error():
    # count(all) before the box is 0 in LIGGGHTS 3.8 [obs] and in the run: create_box 0 fails
    text = deck({3: "variable n equal count(all)", 8: "create_box ${n} reg"})
    assert errors(text)[0] == "in.bad:8:12: error: create_box needs at least one atom type"


def test_variable_of_an_if_branch_decided_while_running_is_not_called_undefined():
    # the condition needs the atoms after a run: neither branch is taken, ${dt} is unknown, not missing
    text = deck(append='variable z1 equal z[1]\nif "${z1} > 0" then "variable dt2 equal 1e-6" else '
                       '"variable dt2 equal 2e-6"\ntimestep ${dt2}\ntimestep ${nothere}\n')
    assert errors(text) == ["in.bad:26:10: error: undefined variable 'nothere'"]


def test_a_keyword_given_twice_on_a_wall_is_a_warning():
    text = deck({18: "fix wall all wall/gran model hertz tangential history limitForce on limitForce off "
                     "primitive type 2 zplane 0.0"})
    assert errors(text) == ["in.bad:18:69: warning: 'limitForce' is given twice; the last value (off) is used"]
