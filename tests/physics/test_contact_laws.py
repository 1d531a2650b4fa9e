"""Closed-form checks of the contact laws through the real kernels and a tiny
velocity-Verlet driver (tests/physics/driver.py), at dt = t_c/100 unless stated."""

from __future__ import annotations

import math

import numpy as np
import pytest


from pyliggghts.engine.kernels import PairKernel, WallKernel
from pyliggghts.physics.models.hooke import hooke_stiffness

from .common import HERTZ_CDT, HERTZ_EPSD2, HERTZ_HISTORY, HERTZ_SJKR, HERTZ_SJKR2, HOOKE_HISTORY, Y_EFF, materials
from .driver import Bodies, Gravity, Simulation, sphere_mass

RADIUS = 0.005
DENSITY = 2500.0
MASS = sphere_mass(RADIUS, DENSITY)


def hertz_contact_time(m_eff, r_eff, y_eff, v):
    """t_c = 2.868 (m*² / (R* Y*² v))^(1/5) of an elastic Hertz impact at speed v."""
    return 2.868 * (m_eff**2 / (r_eff * y_eff**2 * v)) ** 0.2


def head_on(kernel, speed, dt, steps):
    """Two equal spheres approaching at relative speed `speed`, initially 1 % of the
    collision time apart. Returns (simulation, gap history [steps+1], v history)."""
    gap0 = 0.0  # contact starts exactly at a step: only the separation falls inside one
    bodies = Bodies.spheres([(0.0, 0.0, 0.0), (2 * RADIUS + gap0, 0.0, 0.0)],
                            [(0.5 * speed, 0.0, 0.0), (-0.5 * speed, 0.0, 0.0)], np.zeros((2, 3)),
                            2 * RADIUS, DENSITY, 0)
    sim = Simulation(bodies, dt, pair=kernel)
    gaps, rel_v = [], []

    def record(s):
        b = s.bodies
        gaps.append((b.x[1, 0] - b.x[0, 0]) - (b.radius[0] + b.radius[1]))
        rel_v.append(b.v[1, 0] - b.v[0, 0])

    sim.run(steps, 1, record)
    return sim, np.array(gaps), np.array(rel_v)


def crossing_times(gaps, dt):
    """Times where the gap changes sign, linearly interpolated between steps."""
    times = []
    for k in range(len(gaps) - 1):
        if (gaps[k] >= 0.0) != (gaps[k + 1] >= 0.0):
            times.append(dt * (k + gaps[k] / (gaps[k] - gaps[k + 1])))
    return times


@pytest.fixture(scope="module")
def elastic():
    return materials(restitution=1.0, friction=0.0)


@pytest.fixture(scope="module")
def y_eff():
    return Y_EFF


def test_elastic_hertz_contact_duration_matches_closed_form(elastic, y_eff):
    speed = 0.5
    t_c = hertz_contact_time(0.5 * MASS, 0.5 * RADIUS, y_eff, speed)
    dt = t_c / 100
    _, gaps, _ = head_on(PairKernel(HERTZ_HISTORY, elastic), speed, dt, 130)
    start, end = crossing_times(gaps, dt)
    assert abs((end - start) / t_c - 1.0) < 0.005


def hooke_contact_time(restitution, m_eff, r_eff, y_eff, v_char=1.0):
    """π/ω_d of the hooke spring-dashpot: ω_0 = √(k_n/m*), ζ = |ln e|/√(ln²e + π²)."""
    k_n = hooke_stiffness(y_eff, r_eff, m_eff, v_char)
    log_e = math.log(restitution)
    zeta = math.sqrt(log_e**2 / (log_e**2 + math.pi**2))
    return math.pi / (math.sqrt(k_n / m_eff) * math.sqrt(1.0 - zeta**2))


@pytest.mark.parametrize("spec", [HERTZ_HISTORY, HOOKE_HISTORY], ids=["hertz", "hooke"])
@pytest.mark.parametrize("restitution", [0.1, 0.5, 0.9])
def test_restitution_matches_coefficient_for_head_on_collision(spec, restitution, y_eff):
    """Both damping laws reproduce e (hooke exactly in continuous time, hertz through its
    √(5/6) β law). The contact ends with a jump of the damping force (−γ_n v_n ≠ 0 at
    δ = 0), which velocity Verlet resolves only to first order in dt: at dt = t_c/100 the
    achieved e is off by up to 2 % (e = 0.1), so this check runs at dt = t_c/1000."""
    speed = 0.5
    if spec is HERTZ_HISTORY:
        t_c = hertz_contact_time(0.5 * MASS, 0.5 * RADIUS, y_eff, speed)
    else:
        t_c = hooke_contact_time(restitution, 0.5 * MASS, 0.5 * RADIUS, y_eff)
    dt = t_c / 1000
    _, gaps, rel_v = head_on(PairKernel(spec, materials(restitution=restitution)), speed, dt, 1700)
    assert gaps[-1] > 0.0
    achieved = rel_v[-1] / speed
    assert abs(achieved / restitution - 1.0) < 0.005


@pytest.mark.parametrize("spec", [HERTZ_HISTORY, HOOKE_HISTORY], ids=["hertz", "hooke"])
def test_restitution_error_is_first_order_in_dt(spec, y_eff):
    """At e = 0.1 and dt = t_c/100 the achieved e is ≈ 2 % low; at t_c/1000 ≈ 0.2 %: the
    error is the O(dt) separation-step effect, not the damping law."""
    speed, restitution = 0.5, 0.1
    if spec is HERTZ_HISTORY:
        t_c = hertz_contact_time(0.5 * MASS, 0.5 * RADIUS, y_eff, speed)
    else:
        t_c = hooke_contact_time(restitution, 0.5 * MASS, 0.5 * RADIUS, y_eff)
    kernel = PairKernel(spec, materials(restitution=restitution))
    errors = []
    for steps in (100, 1000):
        _, _, rel_v = head_on(kernel, speed, t_c / steps, int(1.7 * steps))
        errors.append(abs(rel_v[-1] / speed / restitution - 1.0))
    assert 0.005 < errors[0] < 0.03
    assert 6.0 < errors[0] / errors[1] < 14.0


def wall_sim(spec, mat, x, v, omega, dt, gravity=True):
    bodies = Bodies.spheres([x], [v], [omega], 2 * RADIUS, DENSITY, 0)
    wall = WallKernel(spec, mat, ("zplane", 0.0), 0)
    fixes = [Gravity(9.81, (0.0, 0.0, -1.0))] if gravity else []
    return Simulation(bodies, dt, fixes=fixes + [wall])


def wall_contact_time(y_eff_wall, speed):
    return hertz_contact_time(MASS, RADIUS, y_eff_wall, speed)


def test_coulomb_limit_holds_while_sliding():
    mu = 0.3
    mat = materials(restitution=0.5, friction=mu)
    y_wall = Y_EFF
    dt = wall_contact_time(y_wall, 0.5) / 100
    sim = wall_sim(HERTZ_HISTORY, mat, (0.0, 0.0, RADIUS + 1e-5), (2.0, 0.0, -0.5), (0.0, 0.0, 0.0), dt,
                   gravity=False)
    ratios = []

    def record(s):
        f = s.bodies.f[0]
        if f[2] != 0.0:
            ratios.append(math.hypot(f[0], f[1]) / abs(f[2]))

    sim.run(200, 1, record)
    ratios = np.array(ratios)
    assert len(ratios) > 50
    # At contact onset and at the last contact step the spring k_t|ξ| is still below the cap
    # and the (uncapped) dashpot γ_t·vtr dominates: sticking branch.
    sticking = np.flatnonzero(ratios > mu * (1.0 + 1e-12))
    assert set(sticking) <= {0, 1, len(ratios) - 1}
    sliding = np.delete(ratios, sticking)
    # in between the contact slides, with |F_t| = μ|F_n| up to rounding and never above it
    assert sliding.max() <= mu * (1.0 + 1e-12)
    assert sliding.min() >= mu * (1.0 - 1e-9)


def resting_overlap(y_wall):
    """Static Hertz overlap under gravity: m g = (4/3) Y* √R δ^(3/2)."""
    return (MASS * 9.81 / ((4.0 / 3.0) * y_wall * math.sqrt(RADIUS))) ** (2.0 / 3.0)


def test_sliding_sphere_reaches_rolling_at_five_sevenths_of_initial_speed():
    mu, v0 = 0.5, 0.1
    mat = materials(restitution=0.1, friction=mu)
    y_wall = Y_EFF
    dt = wall_contact_time(y_wall, v0) / 100
    z0 = RADIUS - resting_overlap(y_wall)
    sim = wall_sim(HERTZ_HISTORY, mat, (0.0, 0.0, z0), (v0, 0.0, 0.0), (0.0, 0.0, 0.0), dt)
    slide_time = 2.0 * v0 / (7.0 * mu * 9.81)
    sim.run(int(2.0 * slide_time / dt))
    b = sim.bodies
    assert abs(b.v[0, 0] / (5.0 / 7.0 * v0) - 1.0) < 0.005
    # and it rolls: ω_y R ≈ v_x
    assert abs(b.omega[0, 1] * RADIUS / b.v[0, 0] - 1.0) < 0.005


@pytest.mark.parametrize("spec", [HERTZ_CDT, HERTZ_EPSD2], ids=["cdt", "epsd2_plastic"])
def test_rolling_resistance_decelerates_at_the_rate_of_its_torque(spec):
    """cdt applies T = μ_r (k_n δ) R against the spin; epsd2 reaches its plastic limit
    T_max = μ_r |F_n| R within a few steps and then applies the same torque."""
    mu_r, v0 = 0.2, 0.05
    mat = materials(restitution=0.1, friction=0.5, rolling_friction=mu_r)
    y_wall = Y_EFF
    dt = wall_contact_time(y_wall, v0) / 100
    z0 = RADIUS - resting_overlap(y_wall)
    sim = wall_sim(spec, mat, (0.0, 0.0, z0), (v0, 0.0, 0.0), (0.0, v0 / RADIUS, 0.0), dt)
    times, speeds = [], []

    def record(s):
        times.append(s.step * dt)
        speeds.append(s.bodies.v[0, 0])

    stop_time = v0 / (mu_r * 9.81 / 1.4)
    sim.run(int(0.8 * stop_time / dt), 1, record)
    times, speeds = np.array(times[100:]), np.array(speeds[100:])  # after settling
    deceleration = -np.polyfit(times, speeds, 1)[0]
    # T = μ_r (k_n δ) R ≈ μ_r m g R; rolling: a = T R / (I + m R²) = μ_r g / 1.4
    assert abs(deceleration / (mu_r * 9.81 / 1.4) - 1.0) < 0.01


def static_pair(kernel, distance, radius_j=RADIUS):
    bodies = Bodies.spheres([(0.0, 0.0, 0.0), (distance, 0.0, 0.0)], np.zeros((2, 3)), np.zeros((2, 3)),
                            [2 * RADIUS, 2 * radius_j], DENSITY, 0)
    sim = Simulation(bodies, 1e-6, pair=kernel)
    sim.forces(update_history=False)
    return bodies.f[1, 0]  # along +x, i.e. along the normal from 0 to 1


@pytest.mark.parametrize("spec", [HERTZ_SJKR, HERTZ_SJKR2], ids=["sjkr", "sjkr2"])
def test_pair_cohesion_force_is_energy_density_times_area(spec, y_eff):
    k_coh = 3e5
    radius_j = 0.004
    r = RADIUS + radius_j - 2e-4
    overlap = RADIUS + radius_j - r
    r_eff = RADIUS * radius_j / (RADIUS + radius_j)
    y_pair = Y_EFF
    elastic = (4.0 / 3.0) * y_pair * math.sqrt(r_eff) * overlap**1.5
    if spec is HERTZ_SJKR:
        # circle of intersection of the two spheres: radius a with a² from the lens geometry
        a_sq = (4 * r**2 * RADIUS**2 - (r**2 - radius_j**2 + RADIUS**2) ** 2) / (4 * r**2)
        area = math.pi * a_sq
    else:
        area = 4.0 * math.pi * r_eff * overlap
    force = static_pair(PairKernel(spec, materials(cohesion=k_coh)), r, radius_j)
    assert abs((force - elastic) / (-k_coh * area) - 1.0) < 1e-9


@pytest.mark.parametrize("spec", [HERTZ_SJKR, HERTZ_SJKR2], ids=["sjkr", "sjkr2"])
def test_wall_cohesion_force_is_energy_density_times_area(spec):
    k_coh = 3e5
    overlap = 1e-4
    wall = WallKernel(spec, materials(cohesion=k_coh), ("zplane", 0.0), 0)
    bodies = Bodies.spheres([(0.0, 0.0, RADIUS - overlap)], np.zeros((1, 3)), np.zeros((1, 3)), 2 * RADIUS,
                            DENSITY, 0)
    history = np.zeros((1, wall.history_size))
    wall.compute(bodies.x, bodies.v, bodies.omega, bodies.radius, bodies.rmass, bodies.type_,
                 np.ones(1, np.uint8), 1, history, 1e-6, False, bodies.f, bodies.torque)
    y_wall = Y_EFF
    elastic = (4.0 / 3.0) * y_wall * math.sqrt(RADIUS) * overlap**1.5
    r = RADIUS - overlap
    area = math.pi * (RADIUS**2 - r**2) if spec is HERTZ_SJKR else 2.0 * math.pi * RADIUS * overlap
    assert abs((bodies.f[0, 2] - elastic) / (-k_coh * area) - 1.0) < 1e-9


def kinetic_energy(b):
    inertia = 0.4 * b.rmass * b.radius**2
    return 0.5 * np.sum(b.rmass * np.sum(b.v**2, axis=1)) + 0.5 * np.sum(inertia * np.sum(b.omega**2, axis=1))


def collision_energy_error(kernel, t_c, dt_fraction, offset):
    """|ΔE_kin/E_kin| of an e = 1, μ = 0 collision, averaged over 8 phases of the contact
    start inside a time step (the error depends on where separation falls in a step)."""
    speed = 0.5
    dt = t_c * dt_fraction
    errors = []
    for phase in np.linspace(0.0, 1.0, 8, endpoint=False):
        bodies = Bodies.spheres([(0.0, 0.0, 0.0), (2 * RADIUS + phase * dt * speed, offset * RADIUS, 0.0)],
                                [(0.5 * speed, 0.0, 0.0), (-0.5 * speed, 0.0, 0.0)],
                                [(0.0, 0.0, 30.0), (0.0, 0.0, -10.0)], 2 * RADIUS, DENSITY, 0)
        sim = Simulation(bodies, dt, pair=kernel)
        before = kinetic_energy(bodies)
        sim.run(int(1.5 / dt_fraction))
        assert sim.touch[0] == 1 and bodies.f[0, 0] == 0.0  # collided and separated again
        errors.append(abs(kinetic_energy(bodies) / before - 1.0))
    return float(np.mean(errors))


def test_elastic_frictionless_collision_conserves_energy_and_converges(elastic, y_eff):
    """Velocity Verlet is second order, but the Hertz force ∝ δ^(3/2) is not smooth at
    δ = 0, so the collision error falls like dt^2.5 (measured ≈ 5.8x per halving) and
    is ≈ 8e-6 at dt = t_c/100; the 1e-6 bound therefore holds from dt = t_c/400."""
    kernel = PairKernel(HERTZ_HISTORY, elastic)
    t_c = hertz_contact_time(0.5 * MASS, 0.5 * RADIUS, y_eff, 0.5)
    coarse = collision_energy_error(kernel, t_c, 1 / 200, 0.0)
    fine = collision_energy_error(kernel, t_c, 1 / 400, 0.0)
    assert fine < 1e-6
    assert 3.5 < coarse / fine < 7.0
    assert collision_energy_error(kernel, t_c, 1 / 400, 0.3) < 1e-6  # oblique, spinning
