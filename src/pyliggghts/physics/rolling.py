"""What the rolling-friction models share: the elastic-plastic spring-dashpot of the epsd family.

The rolling models themselves (cdt, epsd, epsd2, epsd3) are modules of
`pyliggghts.physics.models`. Ω is the relative rotation: ω_i − ω_j for a pair, (c·ω_i)/r for a
wall. The returned torque T is applied as τ_i −= T, τ_j += T. Vectors are 3-tuples.
"""

from __future__ import annotations

import math

from pyliggghts.physics.jit import law, sqrt, step_function
from pyliggghts.physics.properties import ROLLING_FRICTION, ROLLING_VISCOUS_DAMPING, table
from pyliggghts.physics.submodel import Coefficient, History, Requirement


@law
def magnitude(a):
    return sqrt((a[0] * a[0] + a[1] * a[1]) + a[2] * a[2])


@law
def remove_normal_part(a, normal):
    """a − (a·n) n."""
    dot = (a[0] * normal[0] + a[1] * normal[1]) + a[2] * normal[2]
    return a[0] - dot * normal[0], a[1] - dot * normal[1], a[2] - dot * normal[2]


@law
def pair_rolling_inertia(mass_i, radius_i, mass_j, radius_j):
    """I_r = 1.4 a b/(a+b), a = m_i R_i², b = m_j R_j² (3-D)."""
    a = (mass_i * radius_i) * radius_i
    b = (mass_j * radius_j) * radius_j
    return ((1.4 * a) * b) / (a + b)


@law
def wall_rolling_inertia(mass, radius):
    """I_r = 1.4 m R² (3-D)."""
    return ((1.4 * mass) * radius) * radius


@law
def epsd_spring_torque(torque_history, omega_t, k_r, dt, f_n, r_eff, mu_r):
    """Elastic-plastic rolling spring. Returns (T, limited).

    T = T_h + dt k_r Ω_t, scaled back to T_max = |F_n| R* μ_r when it exceeds it. The
    caller stores T (un-damped) as the new T_h and adds the dashpot only if not limited.
    """
    dtk = dt * k_r
    t_x = torque_history[0] + dtk * omega_t[0]
    t_y = torque_history[1] + dtk * omega_t[1]
    t_z = torque_history[2] + dtk * omega_t[2]
    t_max = (math.fabs(f_n) * r_eff) * mu_r
    t_mag = sqrt((t_x * t_x + t_y * t_y) + t_z * t_z)
    if t_mag > t_max:
        ratio = t_max / t_mag
        return (t_x * ratio, t_y * ratio, t_z * ratio), True
    return (t_x, t_y, t_z), False


@law
def epsd_damping_coefficient(eta, inertia, k_r):
    """Rolling dashpot C = 2 η √(I_r k_r)."""
    return (eta * 2.0) * sqrt(inertia * k_r)


FRICTION_REQUIREMENT = Requirement(ROLLING_FRICTION)
DAMPING_REQUIREMENT = Requirement(ROLLING_VISCOUS_DAMPING)
FRICTION_COEFFICIENT = Coefficient("rolling_friction", lambda m, o: table(m, "rolling_friction"))
DAMPING_COEFFICIENT = Coefficient("rolling_viscous_damping", lambda m, o: table(m, "rolling_viscous_damping"))
SPRING_HISTORY = (History("rolling_history", 3),)


def make_epsd_step(rolling_stiffness, damped, options, wall):
    """The step of an epsd-family model: its stiffness law `rolling_stiffness(p, k_n, k_t, μ_r,
    R*)` → k_r, and whether the dashpot acts (below the plastic limit only). The spring torque
    T_h (without the dashpot) is the history; `torsionTorque on` keeps Ω's normal part."""
    TORSION = options["torsion_torque"]
    DAMPED = damped
    if wall:
        @step_function
        def inertia_of(mass_i, radius_i, mass_j, radius_j):
            return wall_rolling_inertia(mass_i, radius_i)
    else:
        @step_function
        def inertia_of(mass_i, radius_i, mass_j, radius_j):
            return pair_rolling_inertia(mass_i, radius_i, mass_j, radius_j)

    @step_function
    def step(p, normal, omega_rel, k_n, k_t, f_n, overlap, r_eff, radius_i, mass_i, radius_j, mass_j,
             history, dt, update_history):
        mu_r = p.rolling_friction
        if TORSION:
            omega_t = omega_rel
        else:
            omega_t = remove_normal_part(omega_rel, normal)
        k_r = rolling_stiffness(p, k_n, k_t, mu_r, r_eff)
        tr, limited = epsd_spring_torque(history, omega_t, k_r, dt, f_n, r_eff, mu_r)
        if update_history:
            history = tr  # stored without the dashpot
        if DAMPED:
            if not limited:  # the dashpot acts only below the plastic limit
                inertia = inertia_of(mass_i, radius_i, mass_j, radius_j)
                damping = epsd_damping_coefficient(p.rolling_viscous_damping, inertia, k_r)
                tr = (tr[0] + damping * omega_t[0], tr[1] + damping * omega_t[1], tr[2] + damping * omega_t[2])
        return tr, history

    return step
