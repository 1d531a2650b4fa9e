"""The Rayleigh and Hertz times: the one definition `fix check/timestep/gran` and the advisor use.

    Rayleigh  t_R = π r √(ρ/G) / (0.1631 ν + 0.8766),   G = Y / (2 (1 + ν))
    Hertz     t_H = 2.87 (m² / (r_eff Y*² v))^(1/5),    Y* = Y / (2 (1 − ν²)), r_eff = r/2

for a sphere of radius r hitting its twin at relative speed v. Which m goes into t_H is the one
difference between the two users:

- `liggghts_hertz_time` is what LIGGGHTS 3.8's `fix check/timestep/gran` prints (its
  "% of hertz time" warnings and f_ID[2]): m is the particle's own mass.
- `twin_hertz_time` is the contact duration of the twin collision itself, with the reduced
  mass m* = m/2 (shorter by 2^(2/5) ≈ 1.32): the time-step advisor reports this one.

Plain arithmetic, so it takes floats or numpy arrays alike (for floats, the operation order
is the one LIGGGHTS uses; its printed fractions are compared digit by digit).
"""

from __future__ import annotations

import math

import numpy as np


def rayleigh_time(radius, density, youngs, poisson):
    """t_R = π r √(ρ/G) / (0.1631 ν + 0.8766) with G = Y / (2 (ν + 1))."""
    shear_modulus = youngs / (2.0 * (poisson + 1.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        return math.pi * radius * np.sqrt(density / shear_modulus) / (0.1631 * poisson + 0.8766)


def hertz_time(mass, r_eff, youngs, poisson, speed):
    """t_H = 2.87 (m² / (r_eff Y*² v))^0.2, Y* = Y / (2 (1 − ν²)); inf where the denominator is 0."""
    y_eff = youngs / (2.0 * (1.0 - poisson * poisson))
    denominator = r_eff * y_eff * y_eff * speed
    if np.ndim(denominator) == 0:
        if denominator == 0.0:
            return math.inf
        return 2.87 * (mass * mass / denominator) ** 0.2
    with np.errstate(divide="ignore", invalid="ignore"):
        return 2.87 * (mass * mass / denominator) ** 0.2


def liggghts_hertz_time(radius, mass, youngs, poisson, speed):
    """LIGGGHTS 3.8's check/timestep/gran: the particle mass m, r_eff = r/2, and Y* as 3.8's
    material table has it, 1/((1 − ν²)/Y + (1 − ν²)/Y) (not Y/(2(1 − ν²)): the last bits differ)."""
    y_eff = 1.0 / ((1.0 - poisson * poisson) / youngs + (1.0 - poisson * poisson) / youngs)
    denominator = 0.5 * radius * y_eff * y_eff * speed
    if np.ndim(denominator) == 0:
        if denominator == 0.0:
            return math.inf
        return 2.87 * (mass * mass / denominator) ** 0.2
    with np.errstate(divide="ignore", invalid="ignore"):
        return 2.87 * (mass * mass / denominator) ** 0.2


def twin_hertz_time(radius, mass, youngs, poisson, speed):
    """Two equal spheres colliding: m* = m/2, r_eff = r/2."""
    return hertz_time(0.5 * mass, 0.5 * radius, youngs, poisson, speed)
