"""Rolling-friction laws (spec contact_models.md §3).

Ω is the relative rotation: ω_i − ω_j for a pair, (c·ω_i)/r for a wall. The returned
torque T is applied as τ_i −= T, τ_j += T. Vectors are 3-tuples.
"""

from __future__ import annotations

import math

from numba import njit

JIT = dict(cache=True, error_model="numpy")


@njit(**JIT)
def magnitude(a):
    return math.sqrt((a[0] * a[0] + a[1] * a[1]) + a[2] * a[2])


@njit(**JIT)
def remove_normal_part(a, normal):
    """a − (a·n) n."""
    dot = (a[0] * normal[0] + a[1] * normal[1]) + a[2] * normal[2]
    return a[0] - dot * normal[0], a[1] - dot * normal[1], a[2] - dot * normal[2]


@njit(**JIT)
def cdt_pair_torque(omega_rel, mu_r, k_n, overlap, r_eff):
    """cdt, pair: T = ((μ_r k_n δ R*)/|Ω|) Ω (elastic force only; 0 if Ω = 0)."""
    omega_mag = magnitude(omega_rel)
    if omega_mag > 0.0:
        sigma = (((mu_r * k_n) * overlap) * r_eff) / omega_mag
        return sigma * omega_rel[0], sigma * omega_rel[1], sigma * omega_rel[2]
    return 0.0, 0.0, 0.0


@njit(**JIT)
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


@njit(**JIT)
def epsd_rolling_stiffness(k_n, mu_r, r_eff):
    """epsd: k_r = 2.25 k_n μ_r² R*²."""
    return ((((2.25 * k_n) * mu_r) * mu_r) * r_eff) * r_eff


@njit(**JIT)
def epsd2_rolling_stiffness(k_t, r_eff):
    """epsd2: k_r = k_t R*²."""
    return (k_t * r_eff) * r_eff


@njit(**JIT)
def epsd3_rolling_stiffness(k_rs, k_n, mu_r, r_eff):
    """epsd3: k_r = k_rs k_n μ_r² R*²."""
    return ((((k_rs * k_n) * mu_r) * mu_r) * r_eff) * r_eff


@njit(**JIT)
def pair_rolling_inertia(mass_i, radius_i, mass_j, radius_j):
    """I_r = 1.4 a b/(a+b), a = m_i R_i², b = m_j R_j² (3-D)."""
    a = (mass_i * radius_i) * radius_i
    b = (mass_j * radius_j) * radius_j
    return ((1.4 * a) * b) / (a + b)


@njit(**JIT)
def wall_rolling_inertia(mass, radius):
    """I_r = 1.4 m R² (3-D)."""
    return ((1.4 * mass) * radius) * radius


@njit(**JIT)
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
    t_mag = math.sqrt((t_x * t_x + t_y * t_y) + t_z * t_z)
    if t_mag > t_max:
        ratio = t_max / t_mag
        return (t_x * ratio, t_y * ratio, t_z * ratio), True
    return (t_x, t_y, t_z), False


@njit(**JIT)
def epsd_damping_coefficient(eta, inertia, k_r):
    """Rolling dashpot C = 2 η √(I_r k_r)."""
    return (eta * 2.0) * math.sqrt(inertia * k_r)
