"""What every normal model shares: the spring-dashpot sum F_n = (−γ_n v_n) + k_n δ.

The normal models themselves are modules of `pyliggghts.physics.models` (hooke, hertz, ...).
"""

from __future__ import annotations

from pyliggghts.physics.jit import law


@law
def normal_force(k_n, gamma_n, overlap, v_n):
    """F_n = (−γ_n v_n) + k_n δ (damping term first)."""
    return (-gamma_n) * v_n + k_n * overlap


@law
def limit_attraction(f_n):
    """`limitForce on`: a dashpot that would pull the spheres together gives F_n = 0 instead."""
    if f_n < 0.0:
        return 0.0
    return f_n
