"""fix multisphere's rigid-body step against analytic facts: a torque-free asymmetric body keeps
its angular momentum exactly and its kinetic energy to a small drift over 10⁵ steps, and its
body-frame rate follows Euler's equations (torque-free precession)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pyliggghts.engine import multisphere_kernels as mk
from pyliggghts.physics import rigid_body

INERTIA = np.array([2.0e-6, 5.0e-6, 7.5e-6])  # an asymmetric body: I₁ < I₂ < I₃
DT = 1.0e-5
STEPS = 100_000


def free_body(omega0):
    """One body at rest in translation, principal axes from a tilted quaternion, spinning at
    omega0 (space frame). Returns the body arrays the kernels take."""
    q = np.array([[0.9, 0.3, -0.2, 0.25]])
    rigid_body.qnormalize(q[0])
    ex, ey, ez = np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3))
    rigid_body.q_to_exyz(q[0], ex[0], ey[0], ez[0])
    inertia = INERTIA.reshape(1, 3).copy()
    omega = np.array([omega0], dtype=np.float64)
    angmom = np.zeros((1, 3))
    rigid_body.omega_to_angmom(omega[0], ex[0], ey[0], ez[0], inertia[0], angmom[0])
    return dict(xcm=np.zeros((1, 3)), vcm=np.zeros((1, 3)), fcm=np.zeros((1, 3)), torque=np.zeros((1, 3)),
                angmom=angmom, omega=omega, quat=q, inertia=inertia, ex=ex, ey=ey, ez=ez,
                masstotal=np.array([1e-3]), fflag=np.ones((1, 3), np.bool_), tflag=np.ones((1, 3), np.bool_))


def advance(b, steps):
    for _ in range(steps):
        mk.bodies_initial(b["xcm"], b["vcm"], b["fcm"], b["torque"], b["angmom"], b["omega"], b["quat"],
                          b["inertia"], b["ex"], b["ey"], b["ez"], b["masstotal"], b["fflag"], b["tflag"], 1,
                          DT, 0.5 * DT, 0.5 * DT)
        mk.bodies_final(b["vcm"], b["fcm"], b["torque"], b["angmom"], b["omega"], b["inertia"], b["ex"], b["ey"],
                        b["ez"], b["masstotal"], b["fflag"], b["tflag"], 1, 0.5 * DT)


def body_rate(b):
    """ω in the body frame, (Pᵀ L)/I."""
    L = b["angmom"][0]
    return np.array([L @ b["ex"][0], L @ b["ey"][0], L @ b["ez"][0]]) / INERTIA


def rotational_energy(b):
    return 0.5 * mk.bodies_rotational_sum(b["quat"], b["angmom"], b["inertia"], 1)


def test_free_asymmetric_body_keeps_momentum_and_energy():
    b = free_body([3.0, -11.0, 6.0])  # near the intermediate axis: a strongly precessing spin
    L0 = b["angmom"].copy()
    e0 = rotational_energy(b)
    w0 = body_rate(b)
    advance(b, STEPS)
    # no torque: L is never touched
    assert np.array_equal(b["angmom"], L0)
    drift = abs(rotational_energy(b) / e0 - 1.0)
    assert drift < 1e-10, f"relative kinetic-energy drift {drift:.3e} over {STEPS} steps"
    # the quaternion stays a unit quaternion and the axes orthonormal
    q = b["quat"][0]
    assert abs(q @ q - 1.0) < 1e-14
    axes = np.array([b["ex"][0], b["ey"][0], b["ez"][0]])
    assert np.abs(axes @ axes.T - np.eye(3)).max() < 1e-13

    # Euler's equations I ω̇ = (I ω) × ω in the body frame, integrated independently
    def euler(_t, w):
        Iw = INERTIA * w
        return np.cross(Iw, w) / INERTIA

    exact = solve_ivp(euler, (0.0, STEPS * DT), w0, rtol=1e-12, atol=1e-12).y[:, -1]
    assert np.abs(body_rate(b) - exact).max() < 1e-6 * np.abs(exact).max()  # measured 6.2e-8


def test_energy_drift_is_reported_small_for_a_fast_spin():
    # 10 times faster (ω·dt ≈ 1.3e-3): the drift grows with (ω·dt)² (measured 6.7e-9)
    b = free_body([30.0, -110.0, 60.0])
    e0 = rotational_energy(b)
    advance(b, 20_000)
    assert abs(rotational_energy(b) / e0 - 1.0) < 1e-7


def test_rotational_energy_is_half_i_omega_squared():
    b = free_body([1.0, 2.0, -0.5])
    w = body_rate(b)
    assert rotational_energy(b) == pytest.approx(0.5 * float(INERTIA @ (w * w)), rel=1e-13)
    assert math.isfinite(rotational_energy(b))
