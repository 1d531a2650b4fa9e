"""What the liquid-bridge cohesion models share (`cohesion easo/capillary/viscous`,
`cohesion washino/capillary/viscous`): the liquid film, the bridge's life cycle, the viscous
force, the liquid handed back when a bridge breaks.

Each particle carries a surface liquid content w (per-atom property `surfaceLiquidContent`,
in % of its solid volume V = 4/3 π R³); LIGGGHTS 3.8 works with "1000 × volume"
quantities, kept here: V_L1000 = 1333.333333 π R³ w. A bridge exists between touching
particles and survives separation up to its rupture distance
    d_rupture = (1 + θ*/2) ∛V_bond1000 · 0.1          (Lian et al. 1993)
capped at (maxSeparationDistanceRatio − 1)(R_i + R_j); θ* = 0.5 θ_i θ_j (3.8's product,
not the manual's mean; contactAngle is given in degrees, 0 to 180). Its state is one history value per contact, 1 while a bridge exists.
The neighbour list reaches 1.1·maxSeparationDistanceRatio·(R_i + R_j), so pairs between
touching and that distance are visited by the models' "close" step.

The viscous force (Nase et al. 2001, after Shi & McCarthy 2008), with μ_f the fluid viscosity,
R* = R_i R_j/(R_i + R_j) and s = max(minSeparationDistanceRatio, d/R*) (touching: s = the
minimum ratio):
    F_vn = −6π μ_f R* v_n / s,   F_vt = −6π μ_f R* (8/15 ln(1/s) + 0.9588) v_t.

When a bridge breaks its liquid is shared in proportion to the particles' volumes; the change
enters the per-atom `liquidFlux` (% of the solid volume per second) which the transport equation
(engine/liquid.py) integrates at the end of the step.
"""

from __future__ import annotations

import math

import numpy as np

from pyliggghts.physics.jit import law
from pyliggghts.physics.properties import scalar, table
from pyliggghts.physics.submodel import Coefficient, Property, Requirement

PI = math.pi
VOLUME_1000 = 1333.333333 * PI  # 4/3·1000·π as 3.8 spells it


SURFACE_LIQUID_CONTENT_INITIAL = Property("surfaceLiquidContentInitial", "surface_liquid_content_initial",
                                          "scalar", "% of solid volume", 0.01)
SURFACE_TENSION = Property("surfaceTension", "surface_tension", "scalar", "N/m", 0.072)
FLUID_VISCOSITY_BRIDGE = Property("fluidViscosity", "bridge_fluid_viscosity", "scalar", "Pa s", 0.001)
def _contact_angle(v, units, soft, hard):
    return "0 <= contactAngle <= 180\u00b0 required" if v < 0.0 or v > 180.0 else None


CONTACT_ANGLE = Property("contactAngle", "contact_angle", "peratomtype", "degrees", 30.0, _contact_angle)
MIN_SEPARATION_RATIO = Property("minSeparationDistanceRatio", "min_separation_ratio", "scalar", "1", 1.01)
MAX_SEPARATION_RATIO = Property("maxSeparationDistanceRatio", "max_separation_ratio", "scalar", "1", 1.1)


def _fraction(name):
    def check(v, units, soft, hard):
        return f"{name} requires values between 0 and 1" if v < 0.0 or v > 1.0 else None
    return check


MAX_LIQUID_CONTENT = Property("maxLiquidContent", "max_liquid_content", "peratomtype", "% of solid volume", 0.02,
                              _fraction("maxLiquidContent"))
LB_VOLUME_FRACTION = Property("lbVolumeFraction", "lb_volume_fraction", "scalar", "1", 0.05,
                              _fraction("lbVolumeFraction"))

# LIGGGHTS 3.8's connect order (its "Could not locate ..." names the first one missing)
BRIDGE_PROPERTIES = (SURFACE_LIQUID_CONTENT_INITIAL, SURFACE_TENSION, FLUID_VISCOSITY_BRIDGE, CONTACT_ANGLE,
                     MIN_SEPARATION_RATIO, MAX_SEPARATION_RATIO)


def requirements(caller: str) -> tuple[Requirement, ...]:
    return tuple(Requirement(p, caller) for p in BRIDGE_PROPERTIES)


def effective_contact_angle(materials, options):
    """θ*_ij = (0.5 θ_i) θ_j: float64[n, n], θ = (θ_deg·π)/180 (the deck gives degrees)."""
    theta = materials.get("contact_angle")
    n = materials.n_types
    out = np.zeros((n, n))
    if theta is not None:
        theta = [(float(t) * PI) / 180.0 for t in np.broadcast_to(theta, (n,))]
        for i in range(n):
            for j in range(n):
                out[i, j] = (0.5 * theta[i]) * theta[j]
    return out


COEFFICIENTS = (
    Coefficient("contact_angle_eff", effective_contact_angle),
    Coefficient("surface_tension", lambda m, o: scalar(m, "surface_tension"), scalar=True),
    Coefficient("bridge_viscosity", lambda m, o: scalar(m, "bridge_fluid_viscosity"), scalar=True),
    Coefficient("min_separation_ratio", lambda m, o: scalar(m, "min_separation_ratio"), scalar=True),
    Coefficient("max_separation_ratio", lambda m, o: scalar(m, "max_separation_ratio"), scalar=True),
    Coefficient("ln_inv_min_separation",
                lambda m, o: math.log(1.0 / scalar(m, "min_separation_ratio"))
                if scalar(m, "min_separation_ratio") > 0.0 else 0.0, scalar=True),
)


def contact_distance_factor(materials, options) -> float:
    """The neighbour reach the models ask for: 1.1 · maxSeparationDistanceRatio."""
    return scalar(materials, "max_separation_ratio") * 1.1


def separation_ratio_problem(materials, keyword: str) -> str | None:
    """3.8's refusal of maxSeparationDistanceRatio < 1."""
    if scalar(materials, "max_separation_ratio") < 1.0:
        return (f"cohesion model {keyword} requires maxSeparationDistanceRatio >= 1.0. Please increase "
                "this value.")
    return None


def initial_content_default(value: float) -> float:
    """The default 3.8 gives surfaceLiquidContent: the initial value printed with %e and read back."""
    return float("%e" % value)


# ---- laws --------------------------------------------------------------------------------

@law
def film_volume(radius, content):
    """V_L1000 = 1333.333333 π R³ w: 1000 × the liquid volume on a particle."""
    return (((VOLUME_1000 * radius) * radius) * radius) * content


@law
def cap_volume(film, radius_other, radsum):
    """The part of a film inside the bridge (easo): ½ V_L1000 (1 − √(1 − R_o²/(R_i+R_j)²))."""
    return (0.5 * film) * (1.0 - math.sqrt(1.0 - (radius_other * radius_other) / (radsum * radsum)))


@law
def rupture_distance(contact_angle_eff, bond_volume):
    """d_rupture = ((1 + θ*/2) ∛V_bond1000) · 0.1."""
    return ((1.0 + 0.5 * contact_angle_eff) * np.cbrt(bond_volume)) * 0.1


@law
def effective_radius(radius_i, radius_j):
    """R* = (R_i R_j)/(R_i + R_j)."""
    return (radius_i * radius_j) / (radius_i + radius_j)


@law
def stokes_prefactor(viscosity, r_eff):
    """−6π μ_f R*."""
    return ((-6.0 * PI) * viscosity) * r_eff


@law
def viscous_tangential_factor(ln_inv_s, prefactor):
    """F_vt/v_t = (0.5333333 ln(1/s) + 0.9588) · (−6π μ_f R*)."""
    return (0.5333333 * ln_inv_s + 0.9588) * prefactor


@law
def bridge_state(dist, d_rupture, max_gap, bridged):
    """What a close pair's bridge does this step: 1 exists, 2 breaks now, 0 none.

    Beyond max_gap = (maxSeparationDistanceRatio − 1)(R_i + R_j) an existing bridge always
    breaks; below both d_rupture and max_gap it exists (it forms there if the model allows it);
    otherwise an existing bridge breaks."""
    if dist > max_gap and bridged:
        return 2
    if dist < d_rupture and dist < max_gap:
        return 1
    if bridged:
        return 2
    return 0


@law
def returned_flux(share, bond_volume, kept_volume, radius, inv_dt):
    """The flux (% of the solid volume per second) one particle gets when its bridge breaks:
    (1/dt)(share·V_bond1000 − kept) / (1333.333333 π R³)."""
    return (inv_dt * ((share * bond_volume) - kept_volume)) / (((VOLUME_1000 * radius) * radius) * radius)


@law
def volume_share(radius_i, radius_j):
    """i's share of a broken bridge: 1/(1 + (R_j/R_i)³)."""
    ratio = radius_j / radius_i
    return 1.0 / (1.0 + (ratio * ratio) * ratio)


# ---- the steps (built by the models' make_step; compiled into the pair kernel) --------------

def make_bridge_steps(bond_volumes, touching_capillary, close_capillary, forms_apart: bool, options,
                      limits_content: bool = False):
    """(touching step, close step) of a liquid-bridge model from its laws:

    bond_volumes(p, R_i, R_j, w_i, w_j) → (V_bond1000, kept_i, kept_j) (kept: what each particle
    would keep of the bridge's liquid, subtracted from its share when it breaks);
    touching_capillary(p, R_i, R_j, d, V_bond1000, θ*), close_capillary(...) → F_cap (< 0);
    forms_apart: a bridge forms when a pair comes within its rupture distance (washino), else
    only at contact (easo); limits_content: each step first lowers w_i, w_j to the types'
    maxLiquidContent (p.max_liquid_i, p.max_liquid_j), which the kernel stores back.

    touching: (p, f_n, r, R_i, R_j, n, v_n, vtr, c_i, c_j, w_i, w_j, history)
              → (ΔF, Δτ_i, Δτ_j, F_n seen by friction, history, w_i, w_j);
    close:    (p, d, r², R_i, R_j, v_rel, ω_i, ω_j, w_i, w_j, history, dt)
              → (has force, ΔF, Δτ_i, Δτ_j, history, flux_i, flux_j, w_i, w_j).
    """
    from pyliggghts.physics.jit import step_function
    from pyliggghts.physics.geometry import contact_point_velocity, pair_rotation_term
    from pyliggghts.physics.tangential import tangential_torque

    REDUCE = options["tangential_reduce"]
    FORMS_APART = forms_apart
    LIMIT = limits_content
    ZERO = (0.0, 0.0, 0.0)

    @step_function
    def limited(p, liquid_i, liquid_j):
        if LIMIT:
            if liquid_i > p.max_liquid_i:
                liquid_i = p.max_liquid_i
            if liquid_j > p.max_liquid_j:
                liquid_j = p.max_liquid_j
        return liquid_i, liquid_j

    @step_function
    def touching(p, f_n, r, radius_i, radius_j, normal, v_n, vtr, contact_radius_i, contact_radius_j,
                 liquid_i, liquid_j, history):
        liquid_i, liquid_j = limited(p, liquid_i, liquid_j)
        bond, kept_i, kept_j = bond_volumes(p, radius_i, radius_j, liquid_i, liquid_j)
        if bond < 1e-14:
            return ZERO, ZERO, ZERO, f_n, (1.0,), liquid_i, liquid_j
        r_eff = effective_radius(radius_i, radius_j)
        dist = r - (radius_i + radius_j)
        f_cap = touching_capillary(p, radius_i, radius_j, dist, bond, p.contact_angle_eff)
        prefactor = stokes_prefactor(p.bridge_viscosity, r_eff)
        f_vn = (prefactor * v_n) / p.min_separation_ratio
        per_vt = viscous_tangential_factor(p.ln_inv_min_separation, prefactor)
        f_t = (per_vt * vtr[0], per_vt * vtr[1], per_vt * vtr[2])
        t = tangential_torque(normal, f_t)
        f_normal = f_cap + f_vn
        if REDUCE:
            f_n = f_n + f_normal
        df = (f_normal * normal[0] + f_t[0], f_normal * normal[1] + f_t[1], f_normal * normal[2] + f_t[2])
        dti = (-contact_radius_i * t[0], -contact_radius_i * t[1], -contact_radius_i * t[2])
        dtj = (-contact_radius_j * t[0], -contact_radius_j * t[1], -contact_radius_j * t[2])
        return df, dti, dtj, f_n, (1.0,), liquid_i, liquid_j

    @step_function
    def close(p, d, rsq, radius_i, radius_j, v_rel, omega_i, omega_j, liquid_i, liquid_j, history, dt):
        bridged = history[0] == 1.0
        if not FORMS_APART and not bridged:
            return False, ZERO, ZERO, ZERO, history, 0.0, 0.0, liquid_i, liquid_j
        liquid_i, liquid_j = limited(p, liquid_i, liquid_j)
        r = math.sqrt(rsq)
        dist = r - (radius_i + radius_j)
        bond, kept_i, kept_j = bond_volumes(p, radius_i, radius_j, liquid_i, liquid_j)
        cae = p.contact_angle_eff
        state = bridge_state(dist, rupture_distance(cae, bond),
                             (p.max_separation_ratio - 1.0) * (radius_i + radius_j), bridged)
        if state == 0:
            return False, ZERO, ZERO, ZERO, history, 0.0, 0.0, liquid_i, liquid_j
        if state == 2:
            share = volume_share(radius_i, radius_j)
            inv_dt = 1.0 / dt
            flux_i = returned_flux(share, bond, kept_i, radius_i, inv_dt)
            flux_j = returned_flux(1.0 - share, bond, kept_j, radius_j, inv_dt)
            return False, ZERO, ZERO, ZERO, (0.0,), flux_i, flux_j, liquid_i, liquid_j
        if bond < 1e-14:
            return False, ZERO, ZERO, ZERO, (1.0,), 0.0, 0.0, liquid_i, liquid_j
        r_eff = effective_radius(radius_i, radius_j)
        f_cap = close_capillary(p, radius_i, radius_j, dist, bond, cae)
        rinv = 1.0 / r
        normal = (d[0] * rinv, d[1] * rinv, d[2] * rinv)
        v_n = (v_rel[0] * normal[0] + v_rel[1] * normal[1]) + v_rel[2] * normal[2]
        w = pair_rotation_term(radius_i, omega_i, radius_j, omega_j, rinv)
        vtr = contact_point_velocity(v_rel, normal, v_n, d, w)
        ratio = dist / r_eff
        s = ratio if p.min_separation_ratio < ratio else p.min_separation_ratio
        prefactor = stokes_prefactor(p.bridge_viscosity, r_eff)
        f_vn = (prefactor * v_n) / s
        per_vt = viscous_tangential_factor(math.log(1.0 / s), prefactor)
        f_t = (per_vt * vtr[0], per_vt * vtr[1], per_vt * vtr[2])
        t = tangential_torque(normal, f_t)
        f_normal = f_cap + f_vn
        df = (f_normal * normal[0] + f_t[0], f_normal * normal[1] + f_t[1], f_normal * normal[2] + f_t[2])
        dti = (-radius_i * t[0], -radius_i * t[1], -radius_i * t[2])
        dtj = (-radius_j * t[0], -radius_j * t[1], -radius_j * t[2])
        return True, df, dti, dtj, (1.0,), 0.0, 0.0, liquid_i, liquid_j

    return touching, close
