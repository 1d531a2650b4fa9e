"""LIGGGHTS 2.x and LAMMPS positional syntaxes give the same ContactSpec as LIGGGHTS 3.x.

The 2.x side is the seed's syntax (shared/seeds/000_df30945e38513cf8.txt); the mapping is
LIGGGHTS 3.8's model and option names.
"""

import itertools

import pytest

from pyliggghts.config.contact import NormalModel, TangentialModel
from pyliggghts.config.validate import contact_from_pair_style, positional_properties, wall_from_fix
from pyliggghts.deck.errors import DeckError
from pyliggghts.deck.parser import parse_line
from pyliggghts.deck.source import read_deck

# 2.x style → the 3.x selectors it stands for
STYLES = {
    "gran/hooke": "model hooke tangential no_history",
    "gran/hooke/history": "model hooke tangential history",
    "gran/hertz/history": "model hertz tangential history",
    "gran/hooke/history/stiffness": "model hooke/stiffness tangential history",
    "gran/hertz/history/stiffness": "model hertz/stiffness tangential history",
    "gran/hooke/stiffness": "model hooke/stiffness tangential no_history",
}
NORMAL = {style: words.split()[1] for style, words in STYLES.items()}

# 2.x keyword value → (3.x model selector text, 3.x on/off keyword text)
KEYWORDS = {
    ("rolling_friction", "cdt"): ("rolling_friction cdt", ""),
    ("rolling_friction", "epsd"): ("rolling_friction epsd", ""),
    ("rolling_friction", "epsd2"): ("rolling_friction epsd2", ""),
    ("rolling_friction", "off"): ("", ""),
    ("cohesion", "sjkr"): ("cohesion sjkr", ""),
    ("cohesion", "sjkr2"): ("cohesion sjkr2", ""),
    ("cohesion", "off"): ("", ""),
    ("tangential_damping", "on"): ("", "tangential_damping on"),
    ("tangential_damping", "off"): ("", "tangential_damping off"),
    ("viscous", "stokes"): ("", "viscous on"),
    ("viscous", "off"): ("", "viscous off"),
    ("absolute_damping", "on"): ("", "absolute_damping on"),
    ("absolute_damping", "off"): ("", "absolute_damping off"),
}
# which 3.x normal models accept the option keywords
ACCEPTS = {"viscous": ("hooke",), "absolute_damping": ("hooke/stiffness",)}


def command(text: str):
    return parse_line(read_deck("in.test", text + "\n")[0])


def pair(text: str):
    return contact_from_pair_style(command(text))


def three_x(style: str, selectors: list[str], options: list[str]) -> str:
    """The 3.x line: model/tangential from the style, then cohesion before rolling_friction."""
    order = {"cohesion": 0, "rolling_friction": 1}
    models = sorted((s for s in selectors if s), key=lambda s: order[s.split()[0]])
    return " ".join(["pair_style gran", STYLES[style], *models, *(o for o in options if o)])


def legal(style: str, keyword: str, value: str) -> bool:
    return keyword not in ACCEPTS or value == "off" or NORMAL[style] in ACCEPTS[keyword]


CASES = [(style, kw, value) for style in STYLES for (kw, value) in KEYWORDS]


@pytest.mark.parametrize("style, keyword, value", CASES, ids=[f"{s}-{k}-{v}" for s, k, v in CASES])
def test_legacy_keyword_equals_3x_syntax(style, keyword, value):
    selector, option = KEYWORDS[(keyword, value)]
    legacy = f"pair_style {style} {keyword} {value}"
    if not legal(style, keyword, value):
        with pytest.raises(DeckError) as info:
            pair(legacy)
        accepted = " or ".join(ACCEPTS[keyword])
        assert info.value.diagnostics[0].message == (
            f"'{keyword} {value}' needs model {accepted} in LIGGGHTS 3.8 (this style is model {NORMAL[style]})")
        return
    if keyword in ACCEPTS and NORMAL[style] not in ACCEPTS[keyword]:
        option = ""  # 2.x 'off' is the default; 3.8 rejects the keyword itself for this model
    assert pair(legacy) == pair(three_x(style, [selector], [option]))


@pytest.mark.parametrize("style", STYLES)
def test_legacy_style_alone_equals_3x_syntax(style):
    spec = pair(f"pair_style {style}")
    assert spec == pair(f"pair_style gran {STYLES[style]}")
    assert spec.tangential_damping is True and spec.viscous is False


def test_legacy_keywords_combine_in_any_order():
    combos = [("rolling_friction", "epsd2"), ("cohesion", "sjkr2"), ("tangential_damping", "off")]
    expected = pair("pair_style gran model hertz tangential history cohesion sjkr2 rolling_friction epsd2 "
                    "tangential_damping off")
    for order in itertools.permutations(combos):
        words = " ".join(f"{k} {v}" for k, v in order)
        assert pair(f"pair_style gran/hertz/history {words}") == expected


def test_legacy_hooke_viscous_stokes_is_3x_viscous_on():
    spec = pair("pair_style gran/hooke/history viscous stokes tangential_damping off")
    assert spec == pair("pair_style gran model hooke tangential history viscous on tangential_damping off")
    assert spec.viscous and not spec.tangential_damping


def test_legacy_absolute_damping_is_hooke_stiffness_option():
    spec = pair("pair_style gran/hooke/history/stiffness absolute_damping on")
    assert spec.normal == NormalModel.HOOKE_STIFFNESS and spec.absolute_damping


@pytest.mark.parametrize("style", [s.replace("gran/", "wall/gran/") for s in STYLES])
@pytest.mark.parametrize("extra", ["", "rolling_friction cdt", "cohesion sjkr tangential_damping off"])
def test_legacy_wall_equals_3x_wall(style, extra):
    models = STYLES[style.replace("wall/gran/", "gran/")]
    legacy = wall_from_fix(command(f"fix w all {style} primitive type 1 zplane 0.0 {extra}"), 2)
    selectors = " ".join(w for w in ("cohesion sjkr" if "cohesion" in extra else "",
                                     "rolling_friction cdt" if "rolling" in extra else "") if w)
    options = "tangential_damping off" if "tangential_damping" in extra else ""
    modern = wall_from_fix(command(f"fix w all wall/gran {models} {selectors} primitive type 1 zplane 0.0 "
                                   f"{options}"), 2)
    assert legacy == modern
    assert legacy.geometry == ("zplane", 0.0) and legacy.wall_type == 0


def test_positional_hertz_history_maps_to_hertz_stiffness_with_lammps_defaults():
    cmd = command("pair_style gran/hertz/history 266000.0 NULL 500.0 NULL 0.5 1")
    spec = contact_from_pair_style(cmd)
    assert spec == pair("pair_style gran model hertz/stiffness tangential history")
    values = positional_properties(cmd)
    assert values == {"kn": 266000.0, "kt": 266000.0 * 2.0 / 7.0, "gamman": 500.0, "gammat": 250.0,
                      "coefficientFriction": 0.5}


def test_positional_hooke_without_damping_flag_turns_tangential_damping_off():
    spec = pair("pair_style gran/hooke 2e5 1e5 50 20 0.3 0")
    assert spec.normal == NormalModel.HOOKE_STIFFNESS
    assert spec.tangential == TangentialModel.NO_HISTORY
    assert spec.tangential_damping is False
    assert positional_properties(command("pair_style gran/hooke 2e5 1e5 50 20 0.3 0"))["kt"] == 1e5


def test_positional_form_of_stiffness_style_is_rejected_with_reason():
    with pytest.raises(DeckError) as info:
        pair("pair_style gran/hertz/history/stiffness 2e5 NULL 50 NULL 0.3 1")
    assert info.value.diagnostics[0].message == (
        "'gran/hertz/history/stiffness' has no LAMMPS positional form; only gran/hooke, gran/hooke/history, "
        "gran/hertz/history take 'Kn Kt gamma_n gamma_t xmu dampflag'")


def test_legacy_keyword_given_twice_is_an_error():
    with pytest.raises(DeckError) as info:
        pair("pair_style gran/hertz/history cohesion sjkr rolling_friction cdt cohesion off")
    d = info.value.diagnostics[0]
    assert (d.message, d.column) == ("'cohesion' is given twice", 66)


def test_positional_wall_is_rejected_with_a_3x_rewrite_hint():
    with pytest.raises(DeckError) as info:
        wall_from_fix(command("fix zwalls all wall/gran 266000.0 NULL 500.0 NULL 0.5 1 zplane 0.0 0.15"), 1)
    d = info.value.diagnostics[0]
    assert d.message == "not supported yet: LAMMPS-style positional coefficients in fix wall/gran"
    assert d.hint.startswith("write it in 3.x form, e.g. fix w all wall/gran model hertz/stiffness")


def test_whole_2x_deck_checks_to_the_same_models_as_its_3x_form():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "deck"))
    from deck_helpers import deck
    from pyliggghts.checker import analyse

    extra = {21: "fix m5 all property/global coefficientRollingFriction peratomtypepair 2 0.1 0.1 0.1 0.1",
             22: "fix m6 all property/global characteristicVelocity scalar 1.0"}
    old = deck({**extra, 15: "pair_style gran/hertz/history rolling_friction cdt tangential_damping off",
                18: "fix wall all wall/gran/hooke/history primitive type 2 zplane 0.0 cohesion sjkr"},
               "fix m7 all property/global cohesionEnergyDensity peratomtypepair 2 1e5 1e5 1e5 1e5\n"
               "fix integr all nve/sphere\nrun 10\n")
    new = old.replace("pair_style gran/hertz/history rolling_friction cdt tangential_damping off",
                      "pair_style gran model hertz tangential history rolling_friction cdt tangential_damping off")
    new = new.replace("fix wall all wall/gran/hooke/history primitive type 2 zplane 0.0 cohesion sjkr",
                      "fix wall all wall/gran model hooke tangential history cohesion sjkr primitive type 2 zplane 0.0")
    assert new != old
    a, b = analyse("in.2x", text=old), analyse("in.3x", text=new)
    assert a.ok and b.ok, (a.diagnostics, b.diagnostics)
    assert a.summary[1] == "pair_style gran/hertz/history: model hertz tangential history rolling_friction cdt " \
                           "tangential_damping off"
    # the same wall law, material table and Rayleigh fraction; only the pair_style label differs
    assert a.summary[2:] == b.summary[2:]
    wall = a.summary.index("fix wall wall/gran (zplane 0, wall type 2): model hooke tangential history cohesion sjkr")
    assert a.summary[wall + 1:wall + 4] == ["  normal hooke", "  tangential history (history: shear_history x3)",
                                            "  cohesion sjkr"]
