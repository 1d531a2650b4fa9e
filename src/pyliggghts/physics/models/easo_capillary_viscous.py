"""`cohesion easo/capillary/viscous`: a liquid bridge that forms at contact, with the
capillary force of Soulié et al. (2006) and the viscous force of physics/liquid_bridge.py.

Bridge volume: each particle gives the part of its film inside the cone towards the other,
    V_bond1000 = ½V_Li(1 − √(1 − R_j²/(R_i+R_j)²)) + ½V_Lj(1 − √(1 − R_i²/(R_i+R_j)²)).
Capillary force, with R₂ = max(R_i, R_j), V* = V_bond1000·0.001/R₂³, L = ln V*, d the gap
(d = 0 while touching):
    A = −1.1 V*^−0.53,  B = (−0.148 L − 0.96) θ*² − 0.0082 L + 0.48,  C = 0.0018 L + 0.078,
    F_cap = −π γ √(R_i R_j) (exp(A d/R₂ + B) + C).
"""

from __future__ import annotations

import math

from pyliggghts.physics.jit import law, step_function
from pyliggghts.physics.liquid_bridge import (
    COEFFICIENTS,
    cap_volume,
    contact_distance_factor,
    film_volume,
    make_bridge_steps,
    requirements,
)
from pyliggghts.physics.submodel import History, SubModel

PI = math.pi


@law
def easo_scaled_volume(bond_volume, radius_i, radius_j):
    """(R₂, V*) with R₂ = max(R_i, R_j), V* = (((V_bond1000/R₂)·0.001)/R₂)/R₂ (as 1/R₂ products)."""
    big = radius_i if radius_i >= radius_j else radius_j
    inv = 1.0 / big
    return big, (((bond_volume * inv) * 0.001) * inv) * inv


@law
def easo_capillary_force(surface_tension, radius_i, radius_j, dist, bond_volume, contact_angle_eff, with_gap):
    """F_cap = −π γ √(R_i R_j)(exp(A d/R₂ + B) + C); `with_gap` False drops the A d/R₂ term
    (3.8's touching form)."""
    big, scaled = easo_scaled_volume(bond_volume, radius_i, radius_j)
    log_v = math.log(scaled)
    b = (((-0.148 * log_v) - 0.96) * contact_angle_eff) * contact_angle_eff - 0.0082 * log_v + 0.48
    c = 0.0018 * log_v + 0.078
    if with_gap:
        a = -1.1 * math.pow(scaled, -0.53)
        e = math.exp((a * dist) / big + b)
    else:
        e = math.exp(b)
    return ((-PI * surface_tension) * math.sqrt(radius_i * radius_j)) * (e + c)


def _make_step(options, wall):
    if wall:
        raise ValueError("cohesion easo/capillary/viscous is not supported yet for walls")

    @step_function
    def bond_volumes(p, radius_i, radius_j, liquid_i, liquid_j):
        radsum = radius_i + radius_j
        kept_i = cap_volume(film_volume(radius_i, liquid_i), radius_j, radsum)
        kept_j = cap_volume(film_volume(radius_j, liquid_j), radius_i, radsum)
        return kept_i + kept_j, kept_i, kept_j

    @step_function
    def touching(p, radius_i, radius_j, dist, bond, cae):
        return easo_capillary_force(p.surface_tension, radius_i, radius_j, dist, bond, cae, False)

    @step_function
    def close(p, radius_i, radius_j, dist, bond, cae):
        return easo_capillary_force(p.surface_tension, radius_i, radius_j, dist, bond, cae, True)

    return make_bridge_steps(bond_volumes, touching, close, False, options)


MODEL = SubModel(
    "cohesion", "easo/capillary/viscous", 3, "cohesion_model easo/capillary/viscous",
    options=("tangential_reduce",),
    requirements=requirements("cohesion_model easo/capillary/viscous"),
    coefficients=COEFFICIENTS,
    history=(History("contflag", 1, flips=False),),
    widens_cutoff=True,
    contact_distance=contact_distance_factor,
    bridge=True,
    make_step=_make_step,
)
