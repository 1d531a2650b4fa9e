"""Heat conduction between touching spheres and walls (fix heat/gran/conduction of 3.8).

Pure scalar laws, marked `@law` (numba once the heat engine loads, physics/jit.py). Each keeps
LIGGGHTS 3.8's operation order (parenthesised as it evaluates), so the temperatures are
bit-identical. Symbols: r the centre distance, R_i, R_j the radii, k_i, k_j the thermal
conductivities of the two materials, A the contact area, h the conductance, T the temperature,
c the thermal capacity (per mass), m the mass, Q̇ the heat flux into a particle (W).
"""

from __future__ import annotations

import math

from pyliggghts.physics.jit import law

# a conductivity below this means "insulating": no conduction through the contact
SMALL_CONDUCTIVITY = 1.0e-6
# a thermal capacity of magnitude below this leaves the temperature unchanged
SMALL_CAPACITY = 1.0e-8
# a wall or particle conductivity of magnitude below this: no conduction to the wall
SMALL_WALL_CONDUCTIVITY = 1.0e-12


@law
def overlap_contact_area(r, radius_i, radius_j):
    """Area of the circle in which two overlapping spheres intersect:

        A = −π/4 · (r − R_i − R_j)(r + R_i − R_j)(r − R_i + R_j)(r + R_i + R_j) / r²,

    and A = π·min(R_i, R_j)² when one centre lies inside the other sphere (r < max(R_i, R_j))."""
    if r < max(radius_i, radius_j):
        smaller = min(radius_i, radius_j)
        return smaller * (smaller * math.pi)
    product = (((r - radius_i - radius_j) * (r + radius_i - radius_j)) * (r - radius_i + radius_j)) \
        * (r + radius_i + radius_j)
    return ((-math.pi) / 4.0 * product) / (r * r)


@law
def corrected_distance(r, radius_sum, overlap_ratio):
    """Area correction: the overlap δ = R_i + R_j − r scaled by (Y*/Y*_orig)^(1/a) (a the
    stress–strain exponent, 3/2 for Hertz), the distance taken back: r' = R_i + R_j − δ·ratio."""
    overlap = (radius_sum - r) * overlap_ratio
    return radius_sum - overlap


@law
def projection_contact_area(radius_i, radius_j):
    """`contact_area projection`: A = π·max(R_i, R_j)²."""
    larger = max(radius_i, radius_j)
    return math.pi * larger * larger


@law
def contact_conductance(k_i, k_j, area):
    """h = 4·k_i·k_j/(k_i + k_j)·√A (twice the harmonic mean of the conductivities times the
    contact radius scale √A); h = 0 when either conductivity is below 1e-6."""
    if k_i < SMALL_CONDUCTIVITY or k_j < SMALL_CONDUCTIVITY:
        return 0.0
    return 4.0 * k_i * k_j / (k_i + k_j) * math.sqrt(area)


@law
def wall_contact_area(radius, overlap):
    """Sphere on a wall: A = (R² − (R − δ)²)·π, the circle the wall cuts from the sphere."""
    r = radius - overlap
    return (radius * radius - r * r) * math.pi


@law
def wall_conductance(k_particle, k_wall, area):
    """h as for two particles, with |k| < 1e-12 counting as insulating (3.8's wall test)."""
    if abs(k_particle) < SMALL_WALL_CONDUCTIVITY or abs(k_wall) < SMALL_WALL_CONDUCTIVITY:
        return 0.0
    return 4.0 * k_particle * k_wall / (k_particle + k_wall) * math.sqrt(area)


@law
def temperature_step(temperature, flux, source, dt, mass, capacity):
    """Explicit Euler step of m·c·dT/dt = Q̇ + Q̇_source:  T + (Q̇ + Q̇_s)·dt/(m·c); T unchanged
    when |c| < 1e-8."""
    if abs(capacity) <= SMALL_CAPACITY:
        return temperature
    return temperature + (flux + source * 1.0) * dt / (mass * capacity)


def overlap_ratio_table(youngs, poisson, youngs_original, exponent: float):
    """ratio[i][j] = (Y*_ij / Y*orig_ij)^(1/exponent), Y*_ij = 1/((1−ν_i²)/Y_i + (1−ν_j²)/Y_j):
    the overlap of a contact with the simulation's (softened) moduli, scaled to the overlap the
    original moduli would give (plain Python, once per run)."""
    n = len(youngs)
    table = [[0.0] * n for _ in range(n)]
    expo = 1.0 / exponent
    for i in range(n):
        for j in range(n):
            a = 1.0 - math.pow(poisson[i], 2.0)
            b = 1.0 - math.pow(poisson[j], 2.0)
            y_eff = 1.0 / (a / youngs[i] + b / youngs[j])
            y_orig = 1.0 / (a / youngs_original[i] + b / youngs_original[j])
            table[i][j] = math.pow(y_eff / y_orig, expo)
    return table
