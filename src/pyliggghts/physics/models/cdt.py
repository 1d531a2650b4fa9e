"""`rolling_friction cdt`: constant directional torque, T = μ_r k_n δ R* Ω/|Ω| (elastic force only).

Pair: T = ((μ_r k_n δ R*)/|Ω|) Ω; wall: T_k = ((μ_r (δ k_n) Ω_k)/|Ω|) R. Without torsionTorque
the part of T along n is removed.
"""

from __future__ import annotations

from pyliggghts.physics.jit import law, step_function
from pyliggghts.physics.rolling import FRICTION_COEFFICIENT, FRICTION_REQUIREMENT, magnitude, remove_normal_part
from pyliggghts.physics.submodel import SubModel


@law
def cdt_pair_torque(omega_rel, mu_r, k_n, overlap, r_eff):
    """cdt, pair: T = ((μ_r k_n δ R*)/|Ω|) Ω (elastic force only; 0 if Ω = 0)."""
    omega_mag = magnitude(omega_rel)
    if omega_mag > 0.0:
        sigma = (((mu_r * k_n) * overlap) * r_eff) / omega_mag
        return sigma * omega_rel[0], sigma * omega_rel[1], sigma * omega_rel[2]
    return 0.0, 0.0, 0.0


@law
def cdt_wall_torque(omega_rel, mu_r, k_n, overlap, radius):
    """cdt, wall: T_k = ((μ_r (δ k_n) Ω_k)/|Ω|) R (lever arm R, not the contact radius)."""
    omega_mag = magnitude(omega_rel)
    if omega_mag > 0.0:
        force = overlap * k_n
        return (
            (((mu_r * force) * omega_rel[0]) / omega_mag) * radius,
            (((mu_r * force) * omega_rel[1]) / omega_mag) * radius,
            (((mu_r * force) * omega_rel[2]) / omega_mag) * radius,
        )
    return 0.0, 0.0, 0.0


def make_step(options, wall):
    TORSION = options["torsion_torque"]
    if wall:
        @step_function
        def torque(omega_rel, mu_r, k_n, overlap, r_eff, radius_i):
            return cdt_wall_torque(omega_rel, mu_r, k_n, overlap, radius_i)
    else:
        @step_function
        def torque(omega_rel, mu_r, k_n, overlap, r_eff, radius_i):
            return cdt_pair_torque(omega_rel, mu_r, k_n, overlap, r_eff)

    @step_function
    def step(p, normal, omega_rel, k_n, k_t, f_n, overlap, r_eff, radius_i, mass_i, radius_j, mass_j,
             history, dt, update_history):
        tr = torque(omega_rel, p.rolling_friction, k_n, overlap, r_eff, radius_i)
        if not TORSION:
            tr = remove_normal_part(tr, normal)
        return tr, history

    return step


MODEL = SubModel(
    "rolling", "cdt", 1, "rolling_model cdt",
    options=("torsion_torque",),
    requirements=(FRICTION_REQUIREMENT,),
    coefficients=(FRICTION_COEFFICIENT,),
    make_step=make_step,
)
