"""`model hooke/hysteresis`: hooke's spring with plastic unloading and linear adhesion (Walton-Braun
type hysteresis, LIGGGHTS 3.8).

k_n, k_t = k_n and the damping are hooke's (v_c, ln e or `viscous on`), except γ_n is written
γ_n = √(4 m* k_n / (1 + (π/L)²)). With k₂,max = k_n·coefficientMaxElasticStiffness,
k_c = k_n·coefficientAdhesionStiffness, φ_f = coefficientPlasticityDepth and the largest overlap
so far δ_max (the history, updated to δ whenever δ exceeds it):

    δ_lim = (k₂,max/(k₂,max − k_n)) φ_f 2R*
    δ_max ≥ δ_lim:  k₂ = k₂,max,  F = k₂(δ − δ_lim) + k_n δ_lim        (un-/reloading)
    δ_max < δ_lim:  k₂ = k_n + (k₂,max − k_n) δ_max/δ_lim,
                    F = k₂(δ − δ_max) + k_n δ_max, capped by the loading branch k_n δ
    F < −k_c δ:     F = −k_c δ (adhesion), and δ_max moves to
                    ½(δ + √(δ² + 4 (k_n + k_c) δ δ_lim/(k₂,max − k_n)))
    F_n = F − γ_n v_n

`limitForce` and `ktToKnUser` are accepted, as by hooke, and have no effect (3.8's law ignores
them). The δ_max update on loading happens even in a force evaluation that does not advance
the history (a run's setup), the adhesion one only when it does, as in LIGGGHTS.
"""

from __future__ import annotations

import dataclasses
import math

from pyliggghts.physics.jit import law, sqrt, step_function
from pyliggghts.physics.models import hooke
from pyliggghts.physics.properties import table
from pyliggghts.physics.submodel import Coefficient, History, Property, Requirement, SubModel

PI = math.pi

MAX_ELASTIC_STIFFNESS = Property("coefficientMaxElasticStiffness", "max_elastic_stiffness", "peratomtypepair",
                                 "1", 2.0)
ADHESION_STIFFNESS = Property("coefficientAdhesionStiffness", "adhesion_stiffness", "peratomtypepair", "1", 0.2)
PLASTICITY_DEPTH = Property("coefficientPlasticityDepth", "plasticity_depth", "peratomtypepair", "1", 0.05)


@law
def hysteresis_damping(k_n, m_eff, log_restitution):
    """γ_n = √(4 m* k_n / (1 + (π/L)²)), L = ln e (hooke's γ_n, in this model's own form)."""
    ratio = PI / log_restitution
    return sqrt(((4.0 * m_eff) * k_n) / (1.0 + ratio * ratio))


@law
def adhesion_max_overlap(overlap, k_n, k_c, k2_max, overlap_limit):
    """δ_max after an adhesive step: ½(δ + √(δ² + 4 (k_n + k_c) δ δ_lim / (k₂,max − k_n)))."""
    root = sqrt(overlap * overlap + 4.0 * ((((k_n + k_c) * overlap) * overlap_limit) / (k2_max - k_n)))
    return 0.5 * (overlap + root)


@law
def hysteresis_force(k_n, k2_max, k_c, plasticity_depth, r_eff, overlap, max_overlap):
    """The elastic-plastic-adhesive force F of the module docstring: (F, adhesive, δ_max the
    adhesion branch moves to (0.0 when not adhesive))."""
    overlap_limit = (((k2_max / (k2_max - k_n)) * plasticity_depth) * 2.0) * r_eff
    adhesion = (-k_c) * overlap
    if max_overlap >= overlap_limit:
        f_tmp = k2_max * (overlap - overlap_limit) + k_n * overlap_limit
        if f_tmp >= adhesion:
            return f_tmp, False, 0.0
    else:
        k2 = k_n + ((k2_max - k_n) * max_overlap) / overlap_limit
        f_tmp = k2 * (overlap - max_overlap) + k_n * max_overlap
        if f_tmp >= k_n * overlap:
            return k_n * overlap, False, 0.0
        if f_tmp > adhesion:
            return f_tmp, False, 0.0
    return adhesion, True, adhesion_max_overlap(overlap, k_n, k_c, k2_max, overlap_limit)


def make_step(options, wall):
    DAMP_T = options["tangential_damping"]
    VISCOUS = options["viscous"]

    @step_function
    def step(p, r_eff, m_eff, overlap, v_n, history, update_history):
        if VISCOUS:
            log_e = hooke.viscous_log_restitution(m_eff, v_n, r_eff, p.fluid_viscosity, p.critical_stokes,
                                                  p.log_max_restitution)
        else:
            log_e = p.log_restitution
        k_n = hooke.hooke_stiffness(p.y_eff, r_eff, m_eff, p.characteristic_velocity)
        k_t = k_n
        gamma_n = hysteresis_damping(k_n, m_eff, log_e)
        gamma_t = gamma_n
        if not DAMP_T:
            gamma_t = 0.0
        max_overlap = history[0]
        if overlap > max_overlap:
            max_overlap = overlap
        k2_max = k_n * p.max_elastic_stiffness
        k_c = k_n * p.adhesion_stiffness
        f_hys, adhesive, adhesive_max = hysteresis_force(k_n, k2_max, k_c, p.plasticity_depth, r_eff, overlap,
                                                         max_overlap)
        if update_history and adhesive:
            max_overlap = adhesive_max
        f_n = f_hys + (-gamma_n) * v_n
        return f_n, k_n, k_t, gamma_n, gamma_t, (max_overlap,)

    return step


def _inherited(requirement: Requirement) -> Requirement:
    # LIGGGHTS asks for hooke's properties through hooke's own code: "as requested by model hooke"
    return dataclasses.replace(requirement, caller=requirement.caller or "model hooke")


MODEL = SubModel(
    "normal", "hooke/hysteresis", 4, "model hooke/hysteresis",
    options=("tangential_damping", "limit_force", "kt_to_kn_user", "viscous"),
    requirements=tuple(_inherited(r) for r in hooke.REQUIREMENTS) + (
        Requirement(MAX_ELASTIC_STIFFNESS), Requirement(ADHESION_STIFFNESS), Requirement(PLASTICITY_DEPTH)),
    coefficients=hooke.COEFFICIENTS + (
        Coefficient("max_elastic_stiffness", lambda m, o: table(m, "max_elastic_stiffness")),
        Coefficient("adhesion_stiffness", lambda m, o: table(m, "adhesion_stiffness")),
        Coefficient("plasticity_depth", lambda m, o: table(m, "plasticity_depth"))),
    history=(History("max_overlap", 1, flips=False),),
    whitelist={"no_history": "off/off off/cdt off/epsd off/epsd2 sjkr/off sjkr/cdt sjkr2/off",
               "history": "off/off off/cdt off/epsd sjkr/off sjkr2/off"},
    make_step=make_step,
)
