"""Rigid-body arithmetic of LIGGGHTS 3.8's multisphere clumps, in its operation order.

Quaternions are q = (w, i, j, k); ex, ey, ez are the space-frame principal axes (the columns
of the rotation matrix P); inertia is the diagonal body-frame tensor (principal moments).
Every function works in place on float64 arrays (out-arguments last), so the same code runs
as plain Python (template set-up, `--check`) and compiled (the integration kernels, after
`compile_physics()`).
"""

from __future__ import annotations

import math

from pyliggghts.physics.jit import law

MAX_JACOBI_SWEEPS = 50


@law
def jacobi_rotate(a, i, j, k, l, s, tau):
    """One plane rotation of two entries: g = a_ij, h = a_kl;
    a_ij ← g − s·(h + g·τ), a_kl ← h + s·(g − h·τ)."""
    g = a[i, j]
    h = a[k, l]
    a[i, j] = g - s * (h + g * tau)
    a[k, l] = h + s * (g - h * tau)


@law
def jacobi(matrix, evalues, evectors):
    """Cyclic Jacobi eigen-solver of a symmetric 3×3 matrix (its upper triangle is consumed).

    Sweep: σ = Σ_{i<j}|a_ij| (0 → done); threshold 0.2·σ/9 in sweeps 1–3, else 0; for each
    pair with |a_ij| > threshold: h = λ_j − λ_i, t = a_ij/h if |h| + 100|a_ij| == |h|, else
    θ = h/(2a_ij), t = sgn θ/(|θ| + √(1 + θ²)); c = 1/√(1 + t²), s = t·c, τ = s/(1 + c),
    λ_i −= t·a_ij, λ_j += t·a_ij; after a sweep λ = b + z (the accumulated shifts).
    Returns 0 on convergence, 1 after MAX_JACOBI_SWEEPS sweeps.
    """
    b = [0.0, 0.0, 0.0]
    z = [0.0, 0.0, 0.0]
    for i in range(3):
        for j in range(3):
            evectors[i, j] = 0.0
        evectors[i, i] = 1.0
    for i in range(3):
        evalues[i] = matrix[i, i]
        b[i] = matrix[i, i]
        z[i] = 0.0
    for sweep in range(1, MAX_JACOBI_SWEEPS + 1):
        sm = 0.0
        for i in range(2):
            for j in range(i + 1, 3):
                sm += abs(matrix[i, j])
        if sm == 0.0:
            return 0
        tresh = 0.2 * sm / 9.0 if sweep < 4 else 0.0
        for i in range(2):
            for j in range(i + 1, 3):
                g = 100.0 * abs(matrix[i, j])
                if sweep > 4 and abs(evalues[i]) + g == abs(evalues[i]) \
                        and abs(evalues[j]) + g == abs(evalues[j]):
                    matrix[i, j] = 0.0
                elif abs(matrix[i, j]) > tresh:
                    h = evalues[j] - evalues[i]
                    if abs(h) + g == abs(h):
                        t = matrix[i, j] / h
                    else:
                        theta = 0.5 * h / matrix[i, j]
                        t = 1.0 / (abs(theta) + math.sqrt(1.0 + theta * theta))
                        if theta < 0.0:
                            t = -t
                    c = 1.0 / math.sqrt(1.0 + t * t)
                    s = t * c
                    tau = s / (1.0 + c)
                    h = t * matrix[i, j]
                    z[i] -= h
                    z[j] += h
                    evalues[i] -= h
                    evalues[j] += h
                    matrix[i, j] = 0.0
                    for k in range(0, i):
                        jacobi_rotate(matrix, k, i, k, j, s, tau)
                    for k in range(i + 1, j):
                        jacobi_rotate(matrix, i, k, k, j, s, tau)
                    for k in range(j + 1, 3):
                        jacobi_rotate(matrix, i, k, j, k, s, tau)
                    for k in range(3):
                        jacobi_rotate(evectors, k, i, k, j, s, tau)
        for i in range(3):
            b[i] += z[i]
            evalues[i] = b[i]
            z[i] = 0.0
    return 1


@law
def qnormalize(q):
    """q ← q·(1/√(((w² + i²) + j²) + k²))."""
    norm = 1.0 / math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    q[0] *= norm
    q[1] *= norm
    q[2] *= norm
    q[3] *= norm


@law
def exyz_to_q(ex, ey, ez, q):
    """Unit quaternion of the frame (ex, ey, ez): the largest of w², i², j², k² (first ≥ 1/4)
    gives its component by a square root, the others from the off-diagonal sums; normalised."""
    q0sq = 0.25 * (ex[0] + ey[1] + ez[2] + 1.0)
    q1sq = q0sq - 0.5 * (ey[1] + ez[2])
    q2sq = q0sq - 0.5 * (ex[0] + ez[2])
    q3sq = q0sq - 0.5 * (ex[0] + ey[1])
    if q0sq >= 0.25:
        q[0] = math.sqrt(q0sq)
        q[1] = (ey[2] - ez[1]) / (4.0 * q[0])
        q[2] = (ez[0] - ex[2]) / (4.0 * q[0])
        q[3] = (ex[1] - ey[0]) / (4.0 * q[0])
    elif q1sq >= 0.25:
        q[1] = math.sqrt(q1sq)
        q[0] = (ey[2] - ez[1]) / (4.0 * q[1])
        q[2] = (ey[0] + ex[1]) / (4.0 * q[1])
        q[3] = (ex[2] + ez[0]) / (4.0 * q[1])
    elif q2sq >= 0.25:
        q[2] = math.sqrt(q2sq)
        q[0] = (ez[0] - ex[2]) / (4.0 * q[2])
        q[1] = (ey[0] + ex[1]) / (4.0 * q[2])
        q[3] = (ez[1] + ey[2]) / (4.0 * q[2])
    elif q3sq >= 0.25:
        q[3] = math.sqrt(q3sq)
        q[0] = (ex[1] - ey[0]) / (4.0 * q[3])
        q[1] = (ez[0] + ex[2]) / (4.0 * q[3])
        q[2] = (ez[1] + ey[2]) / (4.0 * q[3])
    qnormalize(q)


@law
def q_to_exyz(q, ex, ey, ez):
    """Principal axes of q: ex = q (1,0,0) q*, ey, ez likewise."""
    ex[0] = q[0] * q[0] + q[1] * q[1] - q[2] * q[2] - q[3] * q[3]
    ex[1] = 2.0 * (q[1] * q[2] + q[0] * q[3])
    ex[2] = 2.0 * (q[1] * q[3] - q[0] * q[2])
    ey[0] = 2.0 * (q[1] * q[2] - q[0] * q[3])
    ey[1] = q[0] * q[0] - q[1] * q[1] + q[2] * q[2] - q[3] * q[3]
    ey[2] = 2.0 * (q[2] * q[3] + q[0] * q[1])
    ez[0] = 2.0 * (q[1] * q[3] + q[0] * q[2])
    ez[1] = 2.0 * (q[2] * q[3] - q[0] * q[1])
    ez[2] = q[0] * q[0] - q[1] * q[1] - q[2] * q[2] + q[3] * q[3]


@law
def vecquat(a, b, c):
    """c = (0, a)·b, the product of a vector (as a pure quaternion) and a quaternion."""
    c[0] = -a[0] * b[1] - a[1] * b[2] - a[2] * b[3]
    c[1] = b[0] * a[0] + a[1] * b[3] - a[2] * b[2]
    c[2] = b[0] * a[1] + a[2] * b[1] - a[0] * b[3]
    c[3] = b[0] * a[2] + a[0] * b[2] - a[1] * b[1]


@law
def angmom_to_omega(m, ex, ey, ez, idiag, w):
    """ω = P·(Pᵀm / I) (a zero moment gives a zero body-frame rate)."""
    w0 = 0.0 if idiag[0] == 0.0 else (m[0] * ex[0] + m[1] * ex[1] + m[2] * ex[2]) / idiag[0]
    w1 = 0.0 if idiag[1] == 0.0 else (m[0] * ey[0] + m[1] * ey[1] + m[2] * ey[2]) / idiag[1]
    w2 = 0.0 if idiag[2] == 0.0 else (m[0] * ez[0] + m[1] * ez[1] + m[2] * ez[2]) / idiag[2]
    w[0] = w0 * ex[0] + w1 * ey[0] + w2 * ez[0]
    w[1] = w0 * ex[1] + w1 * ey[1] + w2 * ez[1]
    w[2] = w0 * ex[2] + w1 * ey[2] + w2 * ez[2]


@law
def omega_to_angmom(w, ex, ey, ez, idiag, m):
    """L = P·(I·(Pᵀω))."""
    m0 = (w[0] * ex[0] + w[1] * ex[1] + w[2] * ex[2]) * idiag[0]
    m1 = (w[0] * ey[0] + w[1] * ey[1] + w[2] * ey[2]) * idiag[1]
    m2 = (w[0] * ez[0] + w[1] * ez[1] + w[2] * ez[2]) * idiag[2]
    m[0] = m0 * ex[0] + m1 * ey[0] + m2 * ez[0]
    m[1] = m0 * ex[1] + m1 * ey[1] + m2 * ez[1]
    m[2] = m0 * ex[2] + m1 * ey[2] + m2 * ez[2]


@law
def rotation_matrix(q):
    """R(q) of a unit quaternion (w, i, j, k), row by row (3.8's quat_to_mat)."""
    w2 = q[0] * q[0]
    i2 = q[1] * q[1]
    j2 = q[2] * q[2]
    k2 = q[3] * q[3]
    twoij = 2.0 * q[1] * q[2]
    twoik = 2.0 * q[1] * q[3]
    twojk = 2.0 * q[2] * q[3]
    twoiw = 2.0 * q[1] * q[0]
    twojw = 2.0 * q[2] * q[0]
    twokw = 2.0 * q[3] * q[0]
    r00 = w2 + i2 - j2 - k2
    r01 = twoij - twokw
    r02 = twojw + twoik
    r10 = twoij + twokw
    r11 = w2 - i2 + j2 - k2
    r12 = twojk - twoiw
    r20 = twoik - twojw
    r21 = twojk + twoiw
    r22 = w2 - i2 - j2 + k2
    return r00, r01, r02, r10, r11, r12, r20, r21, r22


@law
def mq_to_omega(m, q, moments, w):
    """ω from L and q through the rotation matrix R(q): ω = R·((Rᵀ L)/I)."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation_matrix(q)
    b0 = r00 * m[0] + r10 * m[1] + r20 * m[2]
    b1 = r01 * m[0] + r11 * m[1] + r21 * m[2]
    b2 = r02 * m[0] + r12 * m[1] + r22 * m[2]
    b0 = 0.0 if moments[0] == 0.0 else b0 / moments[0]
    b1 = 0.0 if moments[1] == 0.0 else b1 / moments[1]
    b2 = 0.0 if moments[2] == 0.0 else b2 / moments[2]
    w[0] = r00 * b0 + r01 * b1 + r02 * b2
    w[1] = r10 * b0 + r11 * b1 + r12 * b2
    w[2] = r20 * b0 + r21 * b1 + r22 * b2


@law
def richardson(q, m, w, moments, dtq):
    """Full-step quaternion update from dq/dt = ½ω·q by Richardson extrapolation.

    q_full = N(q + dtq·ωq); q_half = N(q + ½dtq·ωq); ω ← ω(L, q_half); q_half ← N(q_half +
    ½dtq·ω q_half); q ← N(2·q_half − q_full) (N = normalise). ω returns the half-step rate.
    """
    wq = [0.0, 0.0, 0.0, 0.0]
    c = [0.0, 0.0, 0.0, 0.0]
    vecquat(w, q, c)
    for k in range(4):
        wq[k] = c[k]
    qfull = [q[0] + dtq * wq[0], q[1] + dtq * wq[1], q[2] + dtq * wq[2], q[3] + dtq * wq[3]]
    _normalize_list(qfull)
    half = 0.5 * dtq
    qhalf = [q[0] + half * wq[0], q[1] + half * wq[1], q[2] + half * wq[2], q[3] + half * wq[3]]
    _normalize_list(qhalf)
    mq_to_omega(m, qhalf, moments, w)
    vecquat(w, qhalf, c)
    for k in range(4):
        qhalf[k] += half * c[k]
    _normalize_list(qhalf)
    for k in range(4):
        q[k] = 2.0 * qhalf[k] - qfull[k]
    qnormalize(q)


@law
def _normalize_list(q):
    norm = 1.0 / math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    q[0] *= norm
    q[1] *= norm
    q[2] *= norm
    q[3] *= norm
