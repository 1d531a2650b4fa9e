"""`tangential history`: a linear spring on the shear displacement ξ with a Coulomb cap.

ξ += vtr dt, ξ −= (ξ·n) n; F_el = −k_t ξ; sliding (k_t|ξ| > μ|F_n|): F_t = F_el μ|F_n|/(k_t|ξ|)
and ξ = −F_t/k_t; sticking: F_t = F_el − γ_t vtr.
"""

from __future__ import annotations

import math

from pyliggghts.physics.jit import law, sqrt, step_function
from pyliggghts.physics.properties import FRICTION, table
from pyliggghts.physics.submodel import Coefficient, History, Requirement, SubModel


@law
def advance_shear_history(shear, vtr, normal, dt):
    """ξ += vtr·dt, then drop the normal part: ξ −= (ξ·n) n (no rescaling to keep |ξ|)."""
    s_x = shear[0] + vtr[0] * dt
    s_y = shear[1] + vtr[1] * dt
    s_z = shear[2] + vtr[2] * dt
    rho = (s_x * normal[0] + s_y * normal[1]) + s_z * normal[2]
    return s_x - rho * normal[0], s_y - rho * normal[1], s_z - rho * normal[2]


@law
def history_tangential_force(shear, vtr, k_t, gamma_t, f_n, mu):
    """Shear-history friction. Returns (F_t, capped): capped is True when the Coulomb cap
    scaled a non-zero spring force (then the caller resets ξ).

    F_el = −k_t ξ. Sliding when k_t|ξ| > μ|F_n|: F_t = F_el·(μ|F_n|/(k_t|ξ|)), no damping
    (F_t = 0 if |ξ| = 0). Sticking: F_t = F_el − γ_t vtr (the damping is not capped).
    """
    shear_mag = sqrt((shear[0] * shear[0] + shear[1] * shear[1]) + shear[2] * shear[2])
    fel_x = -(k_t * shear[0])
    fel_y = -(k_t * shear[1])
    fel_z = -(k_t * shear[2])
    f_shear = k_t * shear_mag
    f_max = mu * math.fabs(f_n)
    if f_shear > f_max:
        if shear_mag != 0.0:
            ratio = f_max / f_shear
            return (fel_x * ratio, fel_y * ratio, fel_z * ratio), True
        return (0.0, 0.0, 0.0), False
    return (fel_x - gamma_t * vtr[0], fel_y - gamma_t * vtr[1], fel_z - gamma_t * vtr[2]), False


@law
def sliding_shear_history(f_t, k_t):
    """While sliding, the spring is reset to the capped force: ξ = −F_t/k_t."""
    return -f_t[0] / k_t, -f_t[1] / k_t, -f_t[2] / k_t


def make_step(options, wall):
    @step_function
    def step(p, normal, vtr, k_t, gamma_t, f_n, history, dt, update_history):
        shear = history
        if update_history:
            shear = advance_shear_history(shear, vtr, normal, dt)
        f_t, capped = history_tangential_force(shear, vtr, k_t, gamma_t, f_n, p.friction)
        if update_history and capped:
            shear = sliding_shear_history(f_t, k_t)
        return f_t, shear

    return step


MODEL = SubModel(
    "tangential", "history", 2, "tangential_model history",
    requirements=(Requirement(FRICTION),),
    coefficients=(Coefficient("friction", lambda m, o: table(m, "friction")),),
    history=(History("shear_history", 3),),
    make_step=make_step,
)
