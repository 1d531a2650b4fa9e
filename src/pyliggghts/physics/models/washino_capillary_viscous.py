"""`cohesion washino/capillary/viscous`: a liquid bridge that forms (and breaks) at the
rupture distance, with the capillary force of Rabinovich et al. (2005) and the viscous force
of physics/liquid_bridge.py.

Bridge volume V_bond1000 = φ (V_Li + V_Lj), φ = lbVolumeFraction (`modifyLbVolume on`, else
0.05). Capillary force, R* the effective radius, d the gap (< 0 while touching):
    touching  F_cap = −2π R* γ cos θ* (1 − d √(1000π R*/(2 V_bond1000)))
    apart     k = −1 + √(1 + 2 V_bond1000/(1000π R* d²)),  d_sp = ½ d k,  α = √(d k/R*),
              F_cap = −2π R* γ (cos θ*/(1 + d/(2 d_sp)) + sin α sin(α + θ*)).
`limitLiquidContent on`: every contact first lowers each particle's content to its type's
maxLiquidContent (kept so), and maxSeparationDistanceRatio is replaced by the ratio that lets
the largest bridge reach its rupture distance (`limited_separation_ratio`).
"""

from __future__ import annotations

import math

import numpy as np

from pyliggghts.physics.jit import law, step_function
from pyliggghts.physics.liquid_bridge import (
    COEFFICIENTS,
    LB_VOLUME_FRACTION,
    MAX_LIQUID_CONTENT,
    contact_distance_factor,
    effective_radius,
    film_volume,
    make_bridge_steps,
    requirements,
)
from pyliggghts.physics.properties import scalar
from pyliggghts.physics.submodel import Coefficient, History, Requirement, SubModel

PI = math.pi
CALLER = "cohesion_model washino/capillary/viscous"


@law
def washino_touching_force(surface_tension, r_eff, dist, bond_volume, contact_angle_eff):
    """F_cap = −2π R* γ cos θ* (1 − d √((1000π R*)/(2 V_bond1000)))."""
    root = math.sqrt(((1000.0 * PI) * r_eff) / (2.0 * bond_volume))
    return ((((-2.0 * PI) * r_eff) * surface_tension) * math.cos(contact_angle_eff)) * (1.0 - dist * root)


@law
def washino_apart_force(surface_tension, r_eff, dist, bond_volume, contact_angle_eff):
    """F_cap = −2π R* γ (cos θ*/(1 + d/(2 d_sp)) + sin α sin(α + θ*)), k, d_sp, α as above."""
    k = -1.0 + math.sqrt(1.0 + (2.0 * bond_volume) / ((((PI * r_eff) * 1000.0) * dist) * dist))
    d_sp = (0.5 * dist) * k
    alpha = math.sqrt((dist / r_eff) * k)
    return (((-2.0 * PI) * r_eff) * surface_tension) * (
        math.cos(contact_angle_eff) / (1.0 + dist / (2.0 * d_sp)) + math.sin(alpha) * math.sin(alpha + contact_angle_eff))


def _volume_fraction(materials, options):
    return scalar(materials, "lb_volume_fraction") if options.get("modify_lb_volume") else 0.05


def _max_content(side):
    """maxLiquidContent of the i (side 0) or j (side 1) type of each type pair: float64[n, n]."""
    def gather(materials, options):
        n = materials.n_types
        out = np.zeros((n, n))
        values = materials.get("max_liquid_content")
        if options.get("limit_liquid_content") and values is not None:
            values = np.broadcast_to(np.asarray(values, dtype=np.float64), (n,))
            for i in range(n):
                for j in range(n):
                    out[i, j] = values[i] if side == 0 else values[j]
        return out
    return gather


def limited_separation_ratio(materials, options, r_min: float, r_max: float) -> float:
    """The maxSeparationDistanceRatio 3.8 uses with `limitLiquidContent on`: 1 + the largest
    over types T of ½ d_rupture,T / R_min, d_rupture,T the rupture distance of a bridge of two
    R_max particles at maxLiquidContent_T: V = φ·2666.666666 π R_max³ w_T, θ*_T = 0.5 θ_T²."""
    n = materials.n_types
    contents = np.broadcast_to(np.asarray(materials.get("max_liquid_content"), dtype=np.float64), (n,))
    angles = np.broadcast_to(np.asarray(materials.get("contact_angle"), dtype=np.float64), (n,))
    fraction = _volume_fraction(materials, options)
    ratio = 0.0
    for t in range(n):
        volume = ((((2666.666666 * PI) * r_max) * r_max) * r_max) * float(contents[t])
        theta = (float(angles[t]) * PI) / 180.0
        d_max = ((1.0 + 0.5 * ((0.5 * theta) * theta)) * float(np.cbrt(volume * fraction))) * 0.1
        ratio = max((0.5 * d_max) / r_min, ratio)
    return 1.0 + ratio


def _make_step(options, wall):
    if wall:
        raise ValueError("cohesion washino/capillary/viscous is not supported yet for walls")

    @step_function
    def bond_volumes(p, radius_i, radius_j, liquid_i, liquid_j):
        film_i = film_volume(radius_i, liquid_i)
        film_j = film_volume(radius_j, liquid_j)
        fraction = p.lb_volume_fraction
        return (film_i + film_j) * fraction, fraction * film_i, fraction * film_j

    @step_function
    def touching(p, radius_i, radius_j, dist, bond, cae):
        return washino_touching_force(p.surface_tension, effective_radius(radius_i, radius_j), dist, bond, cae)

    @step_function
    def close(p, radius_i, radius_j, dist, bond, cae):
        return washino_apart_force(p.surface_tension, effective_radius(radius_i, radius_j), dist, bond, cae)

    return make_bridge_steps(bond_volumes, touching, close, True, options, options["limit_liquid_content"])


MODEL = SubModel(
    "cohesion", "washino/capillary/viscous", 4, CALLER,
    options=("tangential_reduce", "limit_liquid_content", "modify_lb_volume"),
    requirements=requirements(CALLER) + (Requirement(MAX_LIQUID_CONTENT, only_if="limit_liquid_content"),
                                         Requirement(LB_VOLUME_FRACTION, only_if="modify_lb_volume")),
    coefficients=COEFFICIENTS + (Coefficient("lb_volume_fraction", _volume_fraction, scalar=True),
                                 Coefficient("max_liquid_i", _max_content(0)),
                                 Coefficient("max_liquid_j", _max_content(1))),
    history=(History("contflag", 1, flips=False),),
    widens_cutoff=True,
    contact_distance=contact_distance_factor,
    bridge=True,
    make_step=_make_step,
)
