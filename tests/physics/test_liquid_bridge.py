"""Liquid-bridge cohesion (easo/ and washino/capillary/viscous): the laws against the manual's
equations, the force of a stretched bridge against LIGGGHTS 3.8's dumps (reference_outputs/
wet_easo, wet_washino: the binary's force along the centre line at each separation), the
liquid a broken bridge hands back, and the `--check` messages of 3.8."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

from pyliggghts.checker.analyse import analyse
from pyliggghts.io.dump import read_dump
from pyliggghts.physics import liquid_bridge as lb
from pyliggghts.physics.models.easo_capillary_viscous import easo_capillary_force
from pyliggghts.physics.models.washino_capillary_viscous import washino_apart_force, washino_touching_force

ROOT = pathlib.Path(__file__).resolve().parents[2]
DT = 1e-6
# the pair of both reference decks: radius, density
SPHERES = ((0.005, 2500.0), (0.004, 2000.0))
GAMMA = 0.072
VISCOSITY = 0.05
CONTENT = 0.001
THETA = (30.0 * math.pi / 180.0, 50.0 * math.pi / 180.0)
THETA_EFF = (0.5 * THETA[0]) * THETA[1]


def _easo_bond(ri, rj, wi, wj):
    rs = ri + rj
    kept_i = lb.cap_volume(lb.film_volume(ri, wi), rj, rs)
    kept_j = lb.cap_volume(lb.film_volume(rj, wj), ri, rs)
    return kept_i + kept_j, kept_i, kept_j


def test_easo_touching_force_is_soulie_at_zero_gap():
    """F = −π γ √(R_i R_j)(e^B + C) with V* = V_bond/R₂³ (the manual's equations, d = 0)."""
    ri, rj = SPHERES[0][0], SPHERES[1][0]
    bond, _, _ = _easo_bond(ri, rj, CONTENT, CONTENT)
    v = bond * 0.001 / ri ** 3
    b = (-0.148 * math.log(v) - 0.96) * THETA_EFF ** 2 - 0.0082 * math.log(v) + 0.48
    c = 0.0018 * math.log(v) + 0.078
    expected = -math.pi * GAMMA * math.sqrt(ri * rj) * (math.exp(b) + c)
    assert easo_capillary_force(GAMMA, ri, rj, 0.0, bond, THETA_EFF, False) == pytest.approx(expected, rel=1e-14)
    assert expected == pytest.approx(-1.82593e-3, rel=1e-5)
    # the A·d/R₂ term weakens the bridge as it stretches
    stretched = easo_capillary_force(GAMMA, ri, rj, 2e-4, bond, THETA_EFF, True)
    assert 0.0 > stretched > expected


def test_washino_forces_are_rabinovich():
    """Touching: −2π R* γ cos θ* at d = 0; apart: the d_sp / α form, which falls off with d."""
    r_eff = lb.effective_radius(0.005, 0.004)
    bond = 0.05 * (lb.film_volume(0.005, CONTENT) + lb.film_volume(0.004, CONTENT))
    assert washino_touching_force(GAMMA, r_eff, 0.0, bond, THETA_EFF) == pytest.approx(
        -2 * math.pi * r_eff * GAMMA * math.cos(THETA_EFF), rel=1e-15)
    d = 1e-4
    k = -1 + math.sqrt(1 + 2 * bond / (math.pi * r_eff * 1000 * d * d))
    d_sp, alpha = 0.5 * d * k, math.sqrt(d / r_eff * k)
    expected = -2 * math.pi * r_eff * GAMMA * (math.cos(THETA_EFF) / (1 + d / (2 * d_sp))
                                               + math.sin(alpha) * math.sin(alpha + THETA_EFF))
    assert washino_apart_force(GAMMA, r_eff, d, bond, THETA_EFF) == pytest.approx(expected, rel=1e-14)
    assert washino_apart_force(GAMMA, r_eff, 2 * d, bond, THETA_EFF) > expected


def test_bridge_state_forms_lives_and_breaks():
    assert lb.bridge_state(1e-4, 2e-4, 3e-4, False) == 1  # forms (washino; easo only at contact)
    assert lb.bridge_state(2.5e-4, 2e-4, 3e-4, True) == 2  # beyond the rupture distance
    assert lb.bridge_state(3.5e-4, 5e-4, 3e-4, True) == 2  # beyond maxSeparationDistanceRatio
    assert lb.bridge_state(3.5e-4, 5e-4, 3e-4, False) == 0
    d = lb.rupture_distance(THETA_EFF, 5e-8)
    assert d == pytest.approx((1 + THETA_EFF / 2) * (5e-8) ** (1 / 3) * 0.1, rel=1e-15)


def _frames(case):
    return read_dump(ROOT / "reference_outputs" / case / f"dump.{case}")


def _normal_force_rows(case):
    """(gap, F·n of the binary, v_n at the force evaluation) for each frame with a stretched
    bridge (apart, force non-zero); v at the force is the dumped v less the half kick."""
    rows = []
    for frame in _frames(case):
        a = {name: frame.column(name) for name in frame.columns}
        idx = {int(t): k for k, t in enumerate(a["id"])}
        i, j = idx[1], idx[2]
        x = np.stack([a["x"], a["y"], a["z"]], axis=1)
        d = x[i] - x[j]
        r = math.sqrt(d @ d)
        gap = r - (SPHERES[0][0] + SPHERES[1][0])
        f = np.array([a["fx"][i], a["fy"][i], a["fz"][i]])
        if gap <= 0.0 or not f.any() or frame.timestep == 0:  # the setup's force has no half kick
            continue
        n = d / r
        mass = [rho * 4.0 / 3.0 * math.pi * rad ** 3 for rad, rho in SPHERES]
        vi = np.array([a["vx"][i], a["vy"][i], a["vz"][i]]) - 0.5 * DT * f / mass[0]
        vj = np.array([a["vx"][j], a["vy"][j], a["vz"][j]]) - 0.5 * DT * (-f) / mass[1]
        rows.append((gap, float(f @ n), vi, vj, n))
    return rows


@pytest.mark.parametrize("case", ["wet_easo", "wet_washino"])
def test_stretched_bridge_force_matches_the_binary(case):
    """Along the centre line the viscous tangential part vanishes: F·n = F_cap + F_vn. The
    binary's F·n at each dumped separation against the laws (the velocity at the force
    evaluation is rebuilt from the dump, so to ~1e-12)."""
    ri, rj = SPHERES[0][0], SPHERES[1][0]
    r_eff = lb.effective_radius(ri, rj)
    rows = _normal_force_rows(case)
    assert len(rows) >= 15
    for gap, f_n_binary, vi, vj, n in rows:
        if case == "wet_easo":
            bond = _easo_bond(ri, rj, CONTENT, CONTENT)[0]
            f_cap = easo_capillary_force(GAMMA, ri, rj, gap, bond, THETA_EFF, True)
        else:
            bond = 0.08 * (lb.film_volume(ri, CONTENT) + lb.film_volume(rj, CONTENT))
            f_cap = washino_apart_force(GAMMA, r_eff, gap, bond, THETA_EFF)
        s = max(1.01, gap / r_eff)
        v_n = float((vi - vj) @ n)
        f_vn = lb.stokes_prefactor(VISCOSITY, r_eff) * v_n / s
        assert f_n_binary == pytest.approx(f_cap + f_vn, rel=1e-9), gap


def test_broken_easo_bridge_shares_its_liquid_like_the_binary():
    """After the break each particle has w + (share·V_bond − kept)/(1333.333333 π R³): the
    binary's contents, bit for bit."""
    frame = _frames("wet_easo")[-1]
    last = {name: frame.column(name) for name in frame.columns}
    contents = dict(zip(last["id"].astype(int), last["f_surfaceLiquidContent"]))
    ri, rj = SPHERES[0][0], SPHERES[1][0]
    bond, kept_i, kept_j = _easo_bond(ri, rj, CONTENT, CONTENT)
    share = lb.volume_share(ri, rj)
    inv_dt = 1.0 / DT
    w_i = CONTENT + (lb.returned_flux(share, bond, kept_i, ri, inv_dt) + 0.0 * 1.0) * DT
    w_j = CONTENT + (lb.returned_flux(1.0 - share, bond, kept_j, rj, inv_dt) + 0.0 * 1.0) * DT
    assert (contents[1], contents[2]) == (w_i, w_j)
    assert contents[1] == 0.0010108913434403418 and contents[2] == 0.00097872784484308263
    # liquid is conserved: Σ w V before and after
    before = lb.film_volume(ri, CONTENT) + lb.film_volume(rj, CONTENT)
    assert lb.film_volume(ri, w_i) + lb.film_volume(rj, w_j) == pytest.approx(before, rel=1e-12)


# ---- --check: 3.8's refusals ---------------------------------------------------------------

DECK = (ROOT / "inputs" / "wet_easo" / "in.wet_easo").read_text()


def _errors(text):
    return [d.message for d in analyse("in.deck", text=text).errors]


@pytest.mark.parametrize("edit, message", [
    (("fix m7 all property/global fluidViscosity scalar 0.05\n", ""),
     "Could not locate a fix/property storing value(s) for fluidViscosity as requested by cohesion_model "
     "easo/capillary/viscous."),
    (("fix m5 all property/global surfaceLiquidContentInitial scalar 0.001\n", ""),
     "Could not locate a fix/property storing value(s) for surfaceLiquidContentInitial as requested by "
     "cohesion_model easo/capillary/viscous."),
    (("contactAngle peratomtype 30 50", "contactAngle peratomtype 30 200"), "0 <= contactAngle <= 180\u00b0 required"),
    (("maxSeparationDistanceRatio scalar 1.1", "maxSeparationDistanceRatio scalar 0.9"),
     "cohesion model easo/capillary/viscous requires maxSeparationDistanceRatio >= 1.0"),
    (("easo/capillary/viscous\n", "washino/capillary/viscous limitLiquidContent on\n"),
     "Could not locate a fix/property storing value(s) for maxLiquidContent as requested by cohesion_model "
     "washino/capillary/viscous."),
    (("easo/capillary/viscous\n", "washino/capillary/viscous modifyLbVolume on\n"),
     "Could not locate a fix/property storing value(s) for lbVolumeFraction as requested by cohesion_model "
     "washino/capillary/viscous."),
])
def test_check_reports_3_8s_message(edit, message):
    old, new = edit
    assert old in DECK
    errors = _errors(DECK.replace(old, new))
    assert any(message in e for e in errors), errors


def test_check_accepts_the_deck_and_the_liquid_properties_after_run_0():
    report = analyse("in.deck", text=DECK)
    assert report.ok, report.errors
    assert report.runs == 2


def test_check_refuses_a_bridge_on_a_wall():
    text = DECK.replace("fix integr all nve/sphere\n", "fix w all wall/gran model hertz tangential history cohesion "
                        "easo/capillary/viscous primitive type 1 zplane -0.02\nfix integr all nve/sphere\n")
    assert any("not supported yet: cohesion easo/capillary/viscous in fix w" in e for e in _errors(text))


def test_limit_liquid_content_replaces_the_separation_ratio_as_3_8_prints_it():
    """`limitLiquidContent on`: 1 + max_T ½ d_rupture,T/R_min; the binary's warning line in
    reference_outputs/wet_washino_limit/log.liggghts, and its dump: type 1 cut to 0.0008."""
    from pyliggghts.config.materials import MaterialTable
    from pyliggghts.physics.models.washino_capillary_viscous import limited_separation_ratio

    materials = MaterialTable(2, {"max_liquid_content": np.array([0.0008, 0.002]),
                                  "contact_angle": np.array([30.0, 50.0])})
    ratio = limited_separation_ratio(materials, {"limit_liquid_content": True}, 0.004, 0.005)
    log = (ROOT / "reference_outputs" / "wet_washino_limit" / "log.liggghts").read_text()
    assert f"overwritten by {ratio:e} (was 1.030000e+00)" in log
    assert f"{ratio:e}" == "1.070136e+00"
    frame = _frames("wet_washino_limit")[0]
    assert frame.column("f_surfaceLiquidContent").tolist() == [0.0008, 0.001]
