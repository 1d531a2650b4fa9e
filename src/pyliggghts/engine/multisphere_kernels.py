"""The compiled loops of fix multisphere (numba), loaded only by decks with clumps.

Bodies are rows of the BodyState arrays; `body_row[i]` is atom i's body row (−1: a free
sphere). Every loop follows LIGGGHTS 3.8's FixMultisphere in operation order
(docs/multisphere.md, section 3).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pyliggghts.physics import jit, rigid_body

jit.compile_physics()  # the rigid-body laws as numba dispatchers before the loops below use them
_angmom_to_omega = rigid_body.angmom_to_omega
_richardson = rigid_body.richardson
_q_to_exyz = rigid_body.q_to_exyz
_rotation_matrix = rigid_body.rotation_matrix

_OPTS = dict(cache=True, error_model="numpy")


@njit(**_OPTS)
def bodies_initial(xcm, vcm, fcm, torque, angmom, omega, quat, inertia, ex, ey, ez, masstotal, fflag, tflag,
                   nbody, dtv, dtf, dtq):
    """Half kick of vcm and L, full drift of xcm, ω(L) and the Richardson quaternion step."""
    for b in range(nbody):
        dtfm = dtf / (masstotal[b] * 1.0)
        for k in range(3):
            if fflag[b, k]:
                vcm[b, k] += dtfm * fcm[b, k]
        for k in range(3):
            xcm[b, k] += dtv * vcm[b, k]
        for k in range(3):
            if tflag[b, k]:
                angmom[b, k] += dtf * torque[b, k]
        _angmom_to_omega(angmom[b], ex[b], ey[b], ez[b], inertia[b], omega[b])
        _richardson(quat[b], angmom[b], omega[b], inertia[b], dtq)
        _q_to_exyz(quat[b], ex[b], ey[b], ez[b])


@njit(**_OPTS)
def bodies_final(vcm, fcm, torque, angmom, omega, inertia, ex, ey, ez, masstotal, fflag, tflag, nbody, dtf):
    """Second half kick of vcm and L, then ω(L)."""
    for b in range(nbody):
        dtfm = dtf / (masstotal[b] * 1.0)
        for k in range(3):
            if fflag[b, k]:
                vcm[b, k] += dtfm * fcm[b, k]
        for k in range(3):
            if tflag[b, k]:
                angmom[b, k] += dtf * torque[b, k]
        _angmom_to_omega(angmom[b], ex[b], ey[b], ez[b], inertia[b], omega[b])


@njit(**_OPTS)
def set_members(x, v, omega_atom, body_row, displace, xcm, vcm, omega, ex, ey, ez, n, positions):
    """Member atoms from their body: δ = ex·d₀ + ey·d₁ + ez·d₂ (per component, summed in that
    order), v = ω × δ + vcm, ω_atom = ω; with `positions` also x = δ + xcm."""
    for i in range(n):
        b = body_row[i]
        if b < 0:
            continue
        d0 = displace[i, 0]
        d1 = displace[i, 1]
        d2 = displace[i, 2]
        dx = ex[b, 0] * d0 + ey[b, 0] * d1 + ez[b, 0] * d2
        dy = ex[b, 1] * d0 + ey[b, 1] * d1 + ez[b, 1] * d2
        dz = ex[b, 2] * d0 + ey[b, 2] * d1 + ez[b, 2] * d2
        w0 = omega[b, 0]
        w1 = omega[b, 1]
        w2 = omega[b, 2]
        v[i, 0] = w1 * dz - w2 * dy + vcm[b, 0]
        v[i, 1] = w2 * dx - w0 * dz + vcm[b, 1]
        v[i, 2] = w0 * dy - w1 * dx + vcm[b, 2]
        if positions:
            x[i, 0] = dx + xcm[b, 0]
            x[i, 1] = dy + xcm[b, 1]
            x[i, 2] = dz + xcm[b, 2]
        omega_atom[i, 0] = w0
        omega_atom[i, 1] = w1
        omega_atom[i, 2] = w2


@njit(**_OPTS)
def gather_forces(f, torque_atom, x, body_row, n, xcm, masstotal, fcm, torquecm, nbody, gx, gy, gz):
    """fcm = Σ f_i, torque = Σ (d × f_i + τ_i), d = x_i − xcm, members in atom order; then
    fcm += M·g (3.8 applies gravity to the body, not to its members)."""
    for b in range(nbody):
        for k in range(3):
            fcm[b, k] = 0.0
            torquecm[b, k] = 0.0
    for i in range(n):
        b = body_row[i]
        if b < 0:
            continue
        f0 = f[i, 0]
        f1 = f[i, 1]
        f2 = f[i, 2]
        fcm[b, 0] += f0
        fcm[b, 1] += f1
        fcm[b, 2] += f2
        dx = x[i, 0] - xcm[b, 0]
        dy = x[i, 1] - xcm[b, 1]
        dz = x[i, 2] - xcm[b, 2]
        torquecm[b, 0] += dy * f2 - dz * f1 + torque_atom[i, 0]
        torquecm[b, 1] += dz * f0 - dx * f2 + torque_atom[i, 1]
        torquecm[b, 2] += dx * f1 - dy * f0 + torque_atom[i, 2]
    for b in range(nbody):
        fcm[b, 0] += masstotal[b] * gx
        fcm[b, 1] += masstotal[b] * gy
        fcm[b, 2] += masstotal[b] * gz


@njit(**_OPTS)
def drop_same_body_pairs(first, neighbors, body_tag, n):
    """The half list without pairs of two members of one body (both tags ≥ 0 and equal), the
    other pairs in their order (3.8 excludes them while building the list)."""
    keep = np.empty(len(neighbors), dtype=neighbors.dtype)
    new_first = np.empty(len(first), dtype=first.dtype)
    m = 0
    for i in range(n):
        new_first[i] = m
        bi = body_tag[i]
        for q in range(first[i], first[i + 1]):
            j = neighbors[q]
            if bi >= 0 and body_tag[j] == bi:
                continue
            keep[m] = j
            m += 1
    new_first[n] = m
    for i in range(n + 1, len(first)):
        new_first[i] = m
    return new_first, keep[:m].copy()


@njit(**_OPTS)
def bodies_kinetic_sum(vcm, masstotal, nbody):
    """Σ M·((v_x² + v_y²) + v_z²) in body order."""
    total = 0.0
    for b in range(nbody):
        total += masstotal[b] * (vcm[b, 0] * vcm[b, 0] + vcm[b, 1] * vcm[b, 1] + vcm[b, 2] * vcm[b, 2])
    return total


@njit(**_OPTS)
def bodies_rotational_sum(quat, angmom, inertia, nbody):
    """Σ ((I₀ω₀)ω₀ + (I₁ω₁)ω₁) + (I₂ω₂)ω₂, ω = (R(q)ᵀ L)/I (0 where I = 0), body order."""
    total = 0.0
    for b in range(nbody):
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rotation_matrix(quat[b])
        m = angmom[b]
        w0 = r00 * m[0] + r10 * m[1] + r20 * m[2]
        w1 = r01 * m[0] + r11 * m[1] + r21 * m[2]
        wz = r02 * m[0] + r12 * m[1] + r22 * m[2]
        I = inertia[b]
        w0 = 0.0 if I[0] == 0.0 else w0 / I[0]
        w1 = 0.0 if I[1] == 0.0 else w1 / I[1]
        wz = 0.0 if I[2] == 0.0 else wz / I[2]
        total += I[0] * w0 * w0 + I[1] * w1 * w1 + I[2] * wz * wz
    return total
