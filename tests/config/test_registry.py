"""The contact vocabulary is derived from the sub-model declarations (physics/models)."""

from __future__ import annotations

import itertools

import pytest

from pyliggghts.config import registry
from pyliggghts.config.contact import (
    CohesionModel,
    ContactSpec,
    NormalModel,
    RollingModel,
    SurfaceModel,
    TangentialModel,
    option_keywords,
)
from pyliggghts.engine.plan import COEFFICIENT_FIELDS, decode, encode, make_plan
from pyliggghts.physics.models import SUBMODELS


def all_option_values(model):
    """Every on/off combination of the options `model` declares (as ContactSpec fields)."""
    for values in itertools.product((False, True), repeat=len(model.options)):
        yield dict(zip(model.options, values))


def spec_with(model, options):
    base = {"normal": "hertz"} if model.family != "normal" else {}
    return ContactSpec(**base, **{model.family: model.keyword}, **options)


@pytest.mark.parametrize("model", SUBMODELS, ids=lambda m: f"{m.family}-{m.keyword}")
def test_every_declared_property_is_required_under_some_options(model):
    required = set()
    for options in all_option_values(model):
        required |= {name for name, _ in registry.required_properties(spec_with(model, options))}
    for req in model.requirements:
        assert req.property.name in required
        assert registry.PROPERTIES[req.property.name] is req.property


@pytest.mark.parametrize("model", SUBMODELS, ids=lambda m: f"{m.family}-{m.keyword}")
def test_declared_options_are_the_keywords_accepted_by_the_model(model):
    accepted = {k.field for k in registry.KEYWORDS.values() if model.keyword in k.accepted_by
                and k.family == model.family}
    assert accepted == set(model.options)


def test_keyword_table_matches_liggghts_applicability():
    kw = registry.KEYWORDS
    assert kw["viscous"].accepted_by[0] == "hooke" and kw["viscous"].family == "normal"
    assert kw["absolute_damping"].accepted_by == ("hooke/stiffness",)
    assert kw["tangential_reduce"].accepted_by == ("sjkr", "sjkr2", "easo/capillary/viscous",
                                                   "washino/capillary/viscous")
    assert kw["limitLiquidContent"].accepted_by == kw["modifyLbVolume"].accepted_by == ("washino/capillary/viscous",)
    assert kw["torsionTorque"].accepted_by == ("cdt", "epsd", "epsd2", "epsd3")
    assert set(kw) == set(option_keywords())


def test_hooke_viscous_swaps_the_restitution_for_the_stokes_properties():
    plain = registry.required_properties(ContactSpec("hooke"))
    viscous = registry.required_properties(ContactSpec("hooke", viscous=True))
    assert plain == [("youngsModulus", "model hooke"), ("poissonsRatio", "model hooke"),
                     ("coefficientRestitution", "model hooke viscous"), ("characteristicVelocity", "model hooke")]
    assert [n for n, _ in viscous] == ["youngsModulus", "poissonsRatio", "characteristicVelocity",
                                       "FluidViscosity", "CriticalStokes", "MaximumRestitution"]


def test_required_properties_follow_liggghts_check_order():
    spec = ContactSpec("hertz", "history", "sjkr", "epsd3")
    assert registry.required_properties(spec) == [
        ("youngsModulus", "model hertz"), ("poissonsRatio", "model hertz"),
        ("coefficientRestitution", "model hertz"), ("cohesionEnergyDensity", "cohesion_model sjkr"),
        ("coefficientFriction", "tangential_model history"),
        ("coefficientRollingFriction", "rolling_model epsd3"),
        ("coefficientRollingViscousDamping", "rolling_model epsd3"), ("rollingStiffness", "rolling_model epsd3")]


def test_the_convenience_names_are_declared_models():
    for enum, family in ((NormalModel, "normal"), (TangentialModel, "tangential"), (CohesionModel, "cohesion"),
                         (RollingModel, "rolling"), (SurfaceModel, "surface")):
        assert {m.value for m in enum} <= set(registry.submodels(family))


def test_history_layout_comes_from_the_declared_columns():
    spec = ContactSpec("hertz", "history", rolling="epsd")
    assert registry.history_layout(spec) == {"shear_history": slice(0, 3), "rolling_history": slice(3, 6)}
    plan = make_plan(spec)
    assert plan.history_size == 6 and plan.history_signs == (-1.0,) * 6
    assert plan.history_columns == (("tangential", 0, 3), ("rolling", 3, 3))
    assert make_plan(ContactSpec("hertz")).history_size == 0


def test_packed_literal_round_trips_for_every_combination():
    families = {f: list(registry.submodels(f)) for f in ("normal", "tangential", "cohesion", "rolling")}
    codes = set()
    for normal, tangential, cohesion, rolling in itertools.product(*families.values()):
        spec = ContactSpec(normal, tangential, cohesion, rolling, limit_force=True, torsion_torque=True)
        models, options = decode(encode(spec))
        assert [m.keyword for m in models.values()] == ["default", normal, cohesion, tangential, rolling]
        assert options == spec.options()
        codes.add(encode(spec))
    assert len(codes) == len(list(itertools.product(*families.values())))


def test_undeclared_ident_does_not_decode():
    code = encode(ContactSpec("hertz"))
    normal_bits = 63 << (6 * 3 + len(option_keywords()))  # the normal family's field
    with pytest.raises(KeyError, match="no normal sub-model has the id 63"):
        decode(code | normal_bits)


def test_coefficient_tables_are_the_declared_ones():
    declared = {c.name for m in SUBMODELS for c in m.coefficients}
    assert set(COEFFICIENT_FIELDS) == declared
    assert COEFFICIENT_FIELDS["characteristic_velocity"] is True and COEFFICIENT_FIELDS["y_eff"] is False


def test_check_summary_names_sub_models_history_and_properties():
    lines = registry.describe_contact(ContactSpec("hertz", "history", rolling="cdt"), "pair_style gran: ")
    assert lines == [
        "pair_style gran: model hertz tangential history rolling_friction cdt",
        "  normal hertz",
        "  tangential history (history: shear_history x3)",
        "  rolling cdt",
        "  needs: youngsModulus (peratomtype), poissonsRatio (peratomtype), coefficientRestitution "
        "(peratomtypepair), coefficientFriction (peratomtypepair), coefficientRollingFriction (peratomtypepair)",
    ]


def test_unsupported_names_are_the_liggghts_ones_no_module_declares():
    for family, names in registry.LIGGGHTS_SUBMODELS.items():
        declared = set(registry.submodels(family))
        assert {k for k, s in registry.submodels(family).items() if not s.is_off} <= set(names)
        assert set(registry.UNSUPPORTED_SUBMODELS[family]) == set(names) - declared
    assert registry.UNSUPPORTED_SUBMODELS["rolling"] == ("luding",)
