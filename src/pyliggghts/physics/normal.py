"""Normal contact laws (spec contact_models.md §1.2-§1.3).

Each model gives (k_n, k_t, gamma_n, gamma_t) for one contact; `normal_force` turns them
into the scalar normal force. Operation order is LIGGGHTS 3.8's, evaluated left to right.
"""

from __future__ import annotations

import math

from numba import njit

JIT = dict(cache=True, error_model="numpy")

# sqrt(5/6) as the literal LIGGGHTS uses (equal to the double math.sqrt(5/6)).
C56 = 0.91287092917527685576
# `ktToKnUser on`: k_t = k_n·0.285714286 (a decimal literal, not exactly 2/7).
KT_TO_KN_USER = 0.285714286
PI = math.pi


@njit(**JIT)
def hertz_coefficients(y_eff, g_eff, beta, r_eff, m_eff, overlap):
    """Hertz: s = √(R*δ), S_n = 2Y*s, S_t = 8G*s,
    k_n = (4/3)Y* s, k_t = S_t, γ_n = −2√(5/6) β √(S_n m*), γ_t = −2√(5/6) β √(S_t m*)."""
    s = math.sqrt(r_eff * overlap)
    s_n = (2.0 * y_eff) * s
    s_t = (8.0 * g_eff) * s
    k_n = ((4.0 / 3.0) * y_eff) * s
    gamma_n = ((-2.0 * C56) * beta) * math.sqrt(s_n * m_eff)
    gamma_t = ((-2.0 * C56) * beta) * math.sqrt(s_t * m_eff)
    return k_n, s_t, gamma_n, gamma_t


@njit(**JIT)
def hooke_stiffness(y_eff, r_eff, m_eff, v_char):
    """Hooke: k_n = (16/15)√R* Y* · ((15 m* v_c²)/(16 √R* Y*))^(1/5) (no δ dependence)."""
    s = math.sqrt(r_eff)
    return (((16.0 / 15.0) * s) * y_eff) * math.pow((((15.0 * m_eff) * v_char) * v_char) / ((16.0 * s) * y_eff), 0.2)


@njit(**JIT)
def hooke_damping(k_n, m_eff, log_restitution):
    """γ_n = √(4 m* k_n L² / (L² + π²)), L = ln e."""
    l_sq = log_restitution * log_restitution
    return math.sqrt((((4.0 * m_eff) * k_n) * l_sq) / (l_sq + PI * PI))


@njit(**JIT)
def viscous_log_restitution(m_eff, v_n, r_eff, fluid_viscosity, critical_stokes, log_max_restitution):
    """`viscous on`: St = m* v_n / (6π μ_f R*²) with the SIGNED v_n, L = ln e_max + St_c/St.
    At v_n = 0 this is inf and the damping becomes NaN, as in LIGGGHTS."""
    stokes = (m_eff * v_n) / ((((6.0 * PI) * fluid_viscosity) * r_eff) * r_eff)
    return log_max_restitution + critical_stokes / stokes


@njit(**JIT)
def hertz_stiffness_coefficients(kn, kt, gamman, gammat, r_eff, m_eff, overlap):
    """hertz/stiffness: p = √(R*δ), k_n = p kn, k_t = p kt, γ_n = p m* gamman, γ_t = p m* gammat."""
    p = math.sqrt(r_eff * overlap)
    return p * kn, p * kt, (p * m_eff) * gamman, (p * m_eff) * gammat


@njit(**JIT)
def normal_force(k_n, gamma_n, overlap, v_n):
    """F_n = (−γ_n v_n) + k_n δ (damping term first)."""
    return (-gamma_n) * v_n + k_n * overlap
