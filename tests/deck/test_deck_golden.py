"""Golden tests: each bad deck gives exactly these diagnostics (file:line:col: message).

Every case is the valid BASE_DECK (tests/deck/deck_helpers.py) with one or a few lines
replaced, so the expected line numbers are those of BASE_DECK.
"""

import re
import shutil
import subprocess

import pytest

from deck_helpers import deck, errors

CASES = [
    pytest.param(
        {15: 'pair_stlye gran model hertz tangential history'},
        '',
        [
            "in.bad:15:1: error: unknown command 'pair_stlye' — did you mean 'pair_style'?",
        ],
        id='typo_command',
    ),
    pytest.param(
        {15: 'pair_style gran model herz tangential history'},
        '',
        [
            "in.bad:15:23: error: unknown normal model 'herz' — did you mean 'hertz'?",
        ],
        id='typo_normal_model',
    ),
    pytest.param(
        {15: 'pair_style gran model hertz tangential histroy'},
        '',
        [
            "in.bad:15:40: error: unknown tangential model 'histroy' — did you mean 'history'?",
        ],
        id='typo_tangential_model',
    ),
    pytest.param(
        {15: 'pair_style gran model hertz tangential history rolling_friction cdt cohesion sjkr'},
        '',
        [
            "in.bad:15:69: error: wrong keyword order: 'cohesion' must come earlier",
        ],
        id='order_cohesion_after_rolling',
    ),
    pytest.param(
        {15: 'pair_style gran tangential history model hertz'},
        '',
        [
            "in.bad:15:17: error: pair_style gran must start with 'model <normal model>', got 'tangential'",
        ],
        id='order_keyword_before_model',
    ),
    pytest.param(
        {15: 'pair_style gran model'},
        '',
        [
            "in.bad:15:17: error: 'model' needs a value",
        ],
        id='model_without_value',
    ),
    pytest.param(
        {15: 'pair_style gran model hooke tangential history viscous stokes'},
        '',
        [
            "in.bad:15:56: error: while parsing 'viscous' argument: expected on or off, got 'stokes'",
        ],
        id='viscous_stokes_3x',
    ),
    pytest.param(
        {15: 'pair_style gran model hertz tangential history viscous on'},
        '',
        [
            "in.bad:15:48: error: 'viscous' is only accepted with model hooke or hooke/hysteresis (this one uses model hertz)",
        ],
        id='viscous_on_hertz',
    ),
    pytest.param(
        {15: 'pair_style gran model hertz/stiffness tangential history absolute_damping on'},
        '',
        [
            "in.bad:15:58: error: 'absolute_damping' is only accepted with model hooke/stiffness (this one uses model hertz/stiffness)",
        ],
        id='absolute_damping_hertz_stiffness',
    ),
    pytest.param(
        {15: 'pair_style gran model hertz tangential history limitforce on'},
        '',
        [
            "in.bad:15:48: error: unknown keyword 'limitforce' — did you mean 'limitForce'?",
        ],
        id='keyword_case_typo',
    ),
    pytest.param(
        {15: 'pair_style gran model hertz tangential history tangential_damping maybe'},
        '',
        [
            "in.bad:15:67: error: while parsing 'tangential_damping' argument: expected on or off, got 'maybe'",
        ],
        id='keyword_bad_value',
    ),
    pytest.param(
        {15: 'pair_style gran model hertz tangential history tangential_reduce on'},
        '',
        [
            "in.bad:15:48: error: 'tangential_reduce' is only accepted with cohesion sjkr or sjkr2 or "
            "easo/capillary/viscous or washino/capillary/viscous (this one uses cohesion off)",
        ],
        id='tangential_reduce_without_cohesion',
    ),
    pytest.param(
        {15: 'pair_style gran model hertz tangential history limitForce on limitForce off'},
        '',
        [
            "in.bad:15:62: warning: 'limitForce' is given twice; the last value (off) is used",
        ],
        id='keyword_twice',
    ),
    pytest.param(
        {15: 'pair_style grann model hertz tangential history'},
        '',
        [
            "in.bad:15:12: error: unknown pair style 'grann' — did you mean 'gran'?",
        ],
        id='unknown_pair_style',
    ),
    pytest.param(
        {15: 'pair_style gran model luding tangential history'},
        '',
        [
            'in.bad:15:23: error: not supported yet: model luding',
        ],
        id='unsupported_normal_model',
    ),
    pytest.param(
        {15: 'pair_style gran/hertz/history viscous stokes'},
        '',
        [
            "in.bad:15:31: error: 'viscous stokes' needs model hooke in LIGGGHTS 3.8 (this style is model hertz)",
        ],
        id='legacy_viscous_on_hertz',
    ),
    pytest.param(
        {15: 'pair_style gran/hertz/history rolling_friction epsd3'},
        '',
        [
            "in.bad:15:48: error: while parsing 'rolling_friction' argument: expected cdt or epsd or epsd2 or off, got 'epsd3' — did you mean 'epsd'?",
        ],
        id='legacy_epsd3',
    ),
    pytest.param(
        {15: 'pair_style gran/hertz/history cohesionn sjkr'},
        '',
        [
            "in.bad:15:31: error: unknown keyword 'cohesionn' for pair_style gran/hertz/history — did you mean 'cohesion'?",
        ],
        id='legacy_unknown_keyword',
    ),
    pytest.param(
        {15: 'pair_style gran/hertz/history/stiffness absolute_damping on'},
        '',
        [
            "in.bad:15:41: error: 'absolute_damping on' needs model hooke/stiffness in LIGGGHTS 3.8 (this style is model hertz/stiffness)",
        ],
        id='legacy_absolute_damping_hertz',
    ),
    pytest.param(
        {15: 'pair_style gran/hertz/history 266000.0 NULL 500.0 NULL 0.5'},
        '',
        [
            'in.bad:15:59: error: pair_style gran/hertz/history with numbers needs exactly 6 of them (Kn Kt gamma_n gamma_t xmu dampflag), got 5',
        ],
        id='positional_count',
    ),
    pytest.param(
        {15: 'pair_style gran/hooke/history NULL NULL 500.0 NULL 0.5 1'},
        '',
        [
            'in.bad:15:31: error: Kn cannot be NULL (only Kt and gamma_t can)',
        ],
        id='positional_kn_null',
    ),
    pytest.param(
        {15: 'pair_style gran/hooke/history 2e5 NULL 500.0 NULL 0.5 2'},
        '',
        [
            'in.bad:15:55: error: dampflag must be 0 or 1, got 2',
        ],
        id='positional_dampflag',
    ),
    pytest.param(
        {14: '# no friction'},
        '',
        [
            'in.bad:15:1: error: Could not locate a fix/property storing value(s) for coefficientFriction as requested by tangential_model history.',
        ],
        id='missing_friction',
    ),
    pytest.param(
        {15: 'pair_style gran model hooke tangential history'},
        '',
        [
            'in.bad:15:1: error: Could not locate a fix/property storing value(s) for characteristicVelocity as requested by model hooke.',
        ],
        id='missing_characteristic_velocity',
    ),
    pytest.param(
        {15: 'pair_style gran model hertz tangential history cohesion sjkr'},
        '',
        [
            'in.bad:15:1: error: Could not locate a fix/property storing value(s) for cohesionEnergyDensity as requested by cohesion_model sjkr.',
        ],
        id='missing_cohesion_energy',
    ),
    pytest.param(
        {15: 'pair_style gran model hertz tangential history rolling_friction cdt'},
        '',
        [
            'in.bad:15:1: error: Could not locate a fix/property storing value(s) for coefficientRollingFriction as requested by rolling_model cdt.',
        ],
        id='missing_rolling_friction',
    ),
    pytest.param(
        {15: 'pair_style gran model hooke/stiffness tangential history'},
        '',
        [
            'in.bad:15:1: error: Could not locate a fix/property storing value(s) for kn as requested by model hooke/stiffness.',
            'in.bad:15:1: error: Could not locate a fix/property storing value(s) for kt as requested by model hooke/stiffness.',
            'in.bad:15:1: error: Could not locate a fix/property storing value(s) for gamman as requested by model hooke/stiffness.',
            'in.bad:15:1: error: Could not locate a fix/property storing value(s) for gammat as requested by model hooke/stiffness.',
        ],
        id='missing_stiffness',
    ),
    pytest.param(
        {12: 'fix m2 all property/global poissonsRatio scalar 0.45'},
        '',
        [
            'in.bad:12:42: error: Fix property/global (id m2): peratomtype style required for fix property/global variable poissonsRatio for usage with model hertz',
        ],
        id='wrong_style_scalar',
    ),
    pytest.param(
        {11: 'fix m1 all property/global youngsModulus peratomtype 5.e6'},
        '',
        [
            'in.bad:11:58: error: Fix property/global (id m1): Length not sufficient for variable youngsModulus for usage with model hertz (1 value for 2 atom types)',
        ],
        id='short_peratomtype',
    ),
    pytest.param(
        {13: 'fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5'},
        '',
        [
            'in.bad:13:67: error: Fix property/global (id m3): coefficientRestitution is given for 1 atom types, but create_box defines 2',
        ],
        id='pair_matrix_wrong_n',
    ),
    pytest.param(
        {13: 'fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.7 0.7'},
        '',
        [
            'in.bad:13:80: error: Fix property/global (id m3): coefficientRestitution needs 4 values (2x2 matrix), got 3',
        ],
        id='pair_matrix_short',
    ),
    pytest.param(
        {13: 'fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.6 0.7 0.9'},
        '',
        [
            'in.bad:13:77: error: Fix property/global (id m3): per-atomtype property matrix must be symmetric (coefficientRestitution: value for types 1-2 is 0.6, for types 2-1 it is 0.7)',
        ],
        id='pair_matrix_asymmetric',
    ),
    pytest.param(
        {11: 'fix m1 all property/global youngsModulus peratomtype 1e5 1.e7'},
        '',
        [
            "in.bad:11:54: error: youngsModulus >= 5e6 required for SI units (use command 'soft_particles yes' to override) (type 1: 1e5)",
        ],
        id='youngs_too_small',
    ),
    pytest.param(
        {11: 'fix m1 all property/global youngsModulus peratomtype 5.e6 2e9'},
        '',
        [
            "in.bad:11:59: error: youngsModulus <= 1e9 required for SI units (use command 'hard_particles yes' to override) (type 2: 2e9)",
        ],
        id='youngs_too_large',
    ),
    pytest.param(
        {12: 'fix m2 all property/global poissonsRatio peratomtype 0.45 0.6'},
        '',
        [
            'in.bad:12:59: error: 0 <= poissonsRatio <= 0.5 required (type 2: 0.6)',
        ],
        id='poisson_out_of_range',
    ),
    pytest.param(
        {13: 'fix m3 all property/global coefficientRestitution peratomtypepair 2 0.05 0.7 0.7 0.9'},
        '',
        [
            'in.bad:13:69: error: 0.05 < coefficientRestitution <= 1 required (types 1-1: 0.05)',
        ],
        id='restitution_too_small',
    ),
    pytest.param(
        {13: 'fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.7 0.7 1.2'},
        '',
        [
            'in.bad:13:81: error: 0.05 < coefficientRestitution <= 1 required (types 2-2: 1.2)',
        ],
        id='restitution_too_large',
    ),
    pytest.param(
        {11: 'fix m1 all property/global youngsModulus peratomtype 1e 1.e7'},
        '',
        [
            "in.bad:11:54: error: expected a number for youngsModulus, got '1e'",
        ],
        id='number_1e',
    ),
    pytest.param(
        {11: 'fix m1 all property/global youngsModulus peratomtype nan 1.e7'},
        '',
        [
            "in.bad:11:54: error: expected a number for youngsModulus, got 'nan'",
        ],
        id='number_nan',
    ),
    pytest.param(
        {1: 'units metal'},
        '',
        [
            "in.bad:1:7: error: Cannot use a non-consistent unit system with pair gran. Please use si,cgs or lj. (units metal)",
        ],
        id='units_metal',
    ),
    pytest.param(
        {11: 'fix m1 all property/global youngsModulus peratomtype 5.e6 1.e7 1e7'},
        '',
        [
            'in.bad:11:64: error: Fix property/global (id m1): Length not correct for variable youngsModulus, length should be equal to 2 (= number of atom types), got 3',
        ],
        id='long_peratomtype',
    ),
    pytest.param(
        {10: '# no neigh_modify'},
        '',
        [
            "in.bad:22:1: warning: It is heavily recommended to use 'neigh_modify delay 0' with granular pair styles",
        ],
        id='neigh_delay_warning',
    ),
    pytest.param(
        {10: 'neigh_modify delay 5 every 2'},
        '',
        [
            'in.bad:10:1: error: Neighbor delay must be 0 or multiple of every setting',
            "in.bad:10:1: warning: It is heavily recommended to use 'neigh_modify delay 0' with granular pair styles",
        ],
        id='neigh_delay_every',
    ),
    pytest.param(
        {16: 'pair_coeff 1 1'},
        '',
        [
            'in.bad:22:1: error: All pair coeffs are not set: no pair_coeff for types 1-2, 2-2',
        ],
        id='pair_coeff_partial',
    ),
    pytest.param(
        {21: 'dump d all custom 10 dump.txt id type x y z vxx fx c_1 f_a[2] v_b omegaz radius'},
        '',
        [
            "in.bad:21:45: error: Invalid attribute 'vxx' in dump custom command — did you mean 'vx'?",
        ],
        id='dump_column_typo',
    ),
    pytest.param(
        {17: 'print """triple quotes"""'},
        '',
        [
            'in.bad:17:9: error: Input line quote not followed by whitespace',
        ],
        id='triple_quotes',
    ),
    pytest.param(
        {17: 'thermo_style custom step atoms kee c_1 f_integ'},
        '',
        [
            "in.bad:17:32: error: Invalid keyword 'kee' in thermo_style custom command — did you mean 'ke'?",
            "in.bad:17:36: error: Could not find thermo custom compute ID '1'",
            "in.bad:17:40: error: Could not find thermo custom fix ID 'integ'",
        ],
        id='thermo_style_references',
    ),
    pytest.param(
        {21: 'fix g all gravity 9.81 vectr 0 0 -1'},
        '',
        [
            "in.bad:21:24: error: Illegal fix gravity command: unknown style 'vectr' — did you mean 'vector'?",
        ],
        id='gravity_style_typo',
    ),
    pytest.param(
        {21: 'fix g all gravity 9.81 vector 0 0'},
        '',
        [
            "in.bad:21:24: error: Illegal fix gravity command: 'vector' needs 3 numbers, got 2",
        ],
        id='gravity_short_vector',
    ),
    pytest.param(
        {1: 'units cgs'},
        '',
        [
            "in.bad:11:54: error: youngsModulus >= 5e7 required for CGS units (use command 'soft_particles yes' to override) (type 1: 5.e6)",
        ],
        id='cgs_youngs',
    ),
    pytest.param(
        {16: '# no pair_coeff'},
        '',
        [
            "in.bad:22:1: error: All pair coeffs are not set: add 'pair_coeff * *' after pair_style",
        ],
        id='missing_pair_coeff',
    ),
    pytest.param(
        {6: '# no communicate'},
        '',
        [
            "in.bad:22:1: error: Pair granular requires ghost atoms store velocity: add 'communicate single vel yes'",
        ],
        id='missing_comm_vel',
    ),
    pytest.param(
        {5: 'newton on'},
        '',
        [
            "in.bad:22:1: error: Pair granular with shear history requires newton pair off: add 'newton off'",
        ],
        id='newton_on',
    ),
    pytest.param(
        {18: 'fix wall all wall/gran model hertz tangential history primitive type 3 zplane 0.0'},
        '',
        [
            'in.bad:18:70: error: Fix wall/gran (id wall): 1 <= type <= max type as defined in create_box (2) required, got 3',
        ],
        id='wall_type_out_of_range',
    ),
    pytest.param(
        {18: 'fix wall all wall/gran model hertz tangential history primitive zplane 0.0'},
        '',
        [
            "in.bad:18:65: error: Fix wall/gran (id wall): expecting keyword 'type'",
        ],
        id='wall_missing_type',
    ),
    pytest.param(
        {18: 'fix wall all wall/gran model hertz tangential history primitive type 2 zplan 0.0'},
        '',
        [
            "in.bad:18:72: error: unknown primitive wall 'zplan' — did you mean 'zplane'?",
        ],
        id='wall_unknown_primitive',
    ),
    pytest.param(
        {18: 'fix wall all wall/gran model hertz tangential history primitive type 2 zplane 1e'},
        '',
        [
            "in.bad:18:79: error: expected a number for the plane position, got '1e'",
        ],
        id='wall_bad_position',
    ),
    pytest.param(
        {18: 'fix wall all wall/gran model hertz rolling_friction cdt tangential history primitive type 2 zplane 0.0'},
        '',
        [
            "in.bad:18:57: error: wrong keyword order: 'tangential' must come earlier",
        ],
        id='wall_keyword_order',
    ),
    pytest.param(
        {19: 'create_atoms 3 single 0 0 0.05 units box'},
        '',
        [
            'in.bad:19:14: error: Invalid atom type in create_atoms command (type 3; the box has 2 types)',
        ],
        id='atom_type_out_of_range',
    ),
    pytest.param(
        {17: 'print "dt is 1e-6'},
        '',
        [
            'in.bad:17:7: error: unterminated quote ": the argument that starts here has no closing " on this line',
        ],
        id='unterminated_quote',
    ),
    pytest.param(
        {},
        'print done &\n',
        [
            "in.bad:23:12: error: the last line ends with '&' but no line follows to continue it",
        ],
        id='dangling_ampersand',
    ),
    pytest.param(
        {17: 'timestep ${dt}'},
        '',
        [
            "in.bad:17:10: error: undefined variable 'dt'",
        ],
        id='undefined_variable',
    ),
    pytest.param(
        {21: 'fix integr all nve/spere'},
        '',
        [
            "in.bad:21:16: error: unknown fix style 'nve/spere' — did you mean 'nve/sphere'?",
        ],
        id='unknown_fix_style',
    ),
    pytest.param(
        {21: 'fix integr all pour 100 1 4767548'},
        '',
        [
            'in.bad:21:16: error: not supported yet: fix pour (use fix insert/pack, insert/rate/region or insert/stream)',
        ],
        id='unsupported_fix_style',
    ),
    pytest.param(
        {8: '# no box'},
        '',
        [
            'in.bad:11:1: error: Fix command before simulation box is defined',
            'in.bad:16:1: error: Pair_coeff command before simulation box is defined',
            'in.bad:19:1: error: Create_atoms command before simulation box is defined',
            'in.bad:20:1: error: Set command before simulation box is defined',
            'in.bad:22:1: error: Run command before simulation box is defined',
        ],
        id='run_before_box',
    ),
    pytest.param(
        {9: 'create_box 2 reg'},
        '',
        [
            'in.bad:9:1: error: Cannot create_box after simulation box is defined',
        ],
        id='create_box_twice',
    ),
    pytest.param(
        {21: 'unfix integ'},
        '',
        [
            "in.bad:21:7: error: Could not find fix ID to delete ('integ')",
        ],
        id='unfix_unknown',
    ),
    pytest.param(
        {17: 'timestep -1e-6'},
        '',
        [
            'in.bad:17:10: error: the time step must be > 0, got -1e-6',
        ],
        id='timestep_negative',
    ),
    pytest.param(
        {17: 'timestep 1e-6 $'},
        '',
        [
            "in.bad:17:15: error: a '$' must be followed by a variable name",
        ],
        id='dollar_at_end',
    ),
    pytest.param(
        {16: 'pair_coeff 1 3'},
        '',
        [
            'in.bad:16:14: error: pair_coeff atom type 3 is outside 1..2',
            "in.bad:22:1: error: All pair coeffs are not set: add 'pair_coeff * *' after pair_style",
        ],
        id='pair_coeff_type',
    ),
    pytest.param(
        {15: 'pair_style gran model hooke tangential history viscous on', 13: 'fix m3 all property/global MaximumRestitution peratomtypepair 2 0.9 0.9 0.9 1.5', 21: 'fix m5 all property/global characteristicVelocity scalar 1.0'},
        '',
        [
            'in.bad:15:1: error: Could not locate a fix/property storing value(s) for FluidViscosity as requested by model hooke viscous.',
            'in.bad:15:1: error: Could not locate a fix/property storing value(s) for CriticalStokes as requested by model hooke viscous.',
            'in.bad:13:77: error: 0 < MaximumRestitution <= 1 required (types 2-2: 1.5)',
            'in.bad:18:1: error: Could not locate a fix/property storing value(s) for coefficientRestitution as requested by model hertz.',
        ],
        id='viscous_missing_and_range',
    ),
    pytest.param(
        {15: 'pair_style gran model hertz tangential history rolling_friction epsd3', 19: 'fix m5 all property/global coefficientRollingFriction peratomtypepair 2 0.1 0.1 0.1 0.1', 20: 'fix m6 all property/global coefficientRollingViscousDamping peratomtypepair 2 0.1 0.1 0.1 0.1', 21: 'fix m7 all property/global rollingStiffness scalar 0.5'},
        '',
        [
            'in.bad:21:52: error: rollingStiffness >= 1 required for SI units (the value: 0.5)',
        ],
        id='rolling_stiffness_range',
    ),
    pytest.param(
        {15: 'pair_style gran model hooke tangential history', 21: 'fix m5 all property/global characteristicVelocity scalar 1e-3'},
        '',
        [
            'in.bad:21:58: error: characteristicVelocity >= 1e-2 required for SI units (the value: 1e-3)',
        ],
        id='characteristic_velocity_small',
    ),
]


def test_base_deck_is_valid():
    assert errors(deck()) == []


@pytest.mark.parametrize("replace, append, expected", CASES)
def test_bad_deck_reports_exact_messages(replace, append, expected):
    assert errors(deck(replace, append)) == expected


def test_there_are_at_least_forty_distinct_bad_decks():
    decks = {deck(p.values[0], p.values[1]) for p in CASES}
    assert len(decks) == len(CASES) >= 40


# cases whose first message carries LIGGGHTS 3.8's own text (our detail is appended)
LIGGGHTS_TEXT = ["missing_friction", "missing_characteristic_velocity", "missing_cohesion_energy",
                 "missing_rolling_friction", "missing_stiffness", "wrong_style_scalar", "short_peratomtype",
                 "long_peratomtype", "pair_matrix_asymmetric", "youngs_too_small", "youngs_too_large",
                 "poisson_out_of_range", "restitution_too_small", "restitution_too_large", "cgs_youngs",
                 "missing_pair_coeff", "pair_coeff_partial", "missing_comm_vel", "newton_on", "characteristic_velocity_small",
                 "wall_missing_type", "create_box_twice", "atom_type_out_of_range", "units_metal", "unfix_unknown", "triple_quotes",
                 "gravity_style_typo", "gravity_short_vector"]


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs Debian's liggghts binary")
@pytest.mark.parametrize("replace, append, expected", [p for p in CASES if p.id in LIGGGHTS_TEXT])
def test_liggghts_reports_the_same_error_text(replace, append, expected, tmp_path):
    (tmp_path / "in.bad").write_text(deck(replace, append))
    result = subprocess.run(["liggghts", "-in", "in.bad", "-log", "none"], cwd=tmp_path, capture_output=True,
                            timeout=300)
    output = (result.stdout + result.stderr).decode("utf-8", "replace")
    found = re.search(r"^ERROR: (.*?)(?: \(\./src/[^)]*\))?$", output, re.M)
    assert found, output[-2000:]
    liggghts = found.group(1).replace("Fix property/global: ", "").replace(" ( = ", " (= ")
    ours = expected[0].split(": error: ", 1)[1]
    assert ours.startswith(liggghts.rstrip(".")) or ours.replace("'", "").startswith(liggghts.replace("'", "")), \
        (liggghts, ours)
