"""Time-step advisor: how the deck's dt compares with the Rayleigh and Hertz times, and whether
particles can cross half the neighbour skin between two rebuild checks.

    advise(dt, radius, density, atom_type, youngs, poisson, *, speed=..., skin=..., ...) -> Advice

One function for both `pyliggghts --check` (sizes from templates and `set`, speeds from the
deck's gravity and box) and the interpreter's `run` setup (the actual particles). Pure
Python/numpy, no numba, so `--check` stays light.

Formulas (physics/timescales.py, evaluated per particle, minimum taken):
    Rayleigh  t_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766),   G = Y / (2 (1 + nu))
    Hertz     t_H = 2.87 (m_eff^2 / (r_eff Y_eff^2 v))^(1/5)   for a particle hitting its twin:
              m_eff = m/2 (where `fix check/timestep/gran` puts m), r_eff = r/2,
              Y_eff = Y / (2 (1 - nu^2)), v = the impact velocity
    skin      a particle moves at most v_max dt per step; the list is checked every
              max(every, delay) steps at the earliest, and must be rebuilt before anyone has
              moved half the skin: ratio = (skin/2) / (v_max dt max(every, delay)) must be > 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pyliggghts.physics.timescales import rayleigh_time, twin_hertz_time

# dt above this fraction of the Rayleigh time is reported as a warning (DEM folklore: 10-20 %)
RAYLEIGH_WARN_FRACTION = 0.2
# and above this fraction of the Hertz time (a collision resolved by fewer than ~10 steps)
HERTZ_WARN_FRACTION = 0.1


@dataclass(frozen=True)
class Advice:
    """What the advisor found; times are None when they cannot be computed."""

    dt: float
    rayleigh_time: float | None = None
    rayleigh_atom: int | None = None  # index (into the arrays given) of the particle setting t_R
    hertz_time: float | None = None
    impact_speed: float = 0.0  # the velocity used for t_H
    max_speed: float = 0.0  # the largest particle speed used for the skin check
    skin_ratio: float | None = None  # (skin/2) / (v_max dt steps between checks); > 1 is safe
    unit: str = ""

    @property
    def rayleigh_fraction(self) -> float | None:
        return None if self.rayleigh_time is None else self.dt / self.rayleigh_time

    @property
    def hertz_fraction(self) -> float | None:
        return None if self.hertz_time is None else self.dt / self.hertz_time

    def line(self) -> str:
        """One line: 'time step 1e-06 s = 12.3 % of the Rayleigh time ..., 3 % of the Hertz time ...'."""
        u = self.unit
        parts = [f"time step {self.dt:g}{u}"]
        if self.rayleigh_time is not None:
            parts.append(f" = {100.0 * self.rayleigh_fraction:.3g} % of the Rayleigh time {self.rayleigh_time:.4g}{u}")
        else:
            parts.append(" (no Rayleigh time: particle sizes, densities or Young's modulus unknown)")
        if self.hertz_time is not None:
            parts.append(f", {100.0 * self.hertz_fraction:.3g} % of the Hertz time {self.hertz_time:.4g}{u} "
                         f"at impact speed {self.impact_speed:.3g}")
        if self.skin_ratio is not None:
            parts.append(f"; skin/2 over the distance moved between rebuild checks = {_ratio(self.skin_ratio)}")
        return "".join(parts)

    def warnings(self) -> list[str]:
        """The problems worth a WARNING line (empty when dt and skin look safe)."""
        out = []
        rf = self.rayleigh_fraction
        if rf is not None and rf > RAYLEIGH_WARN_FRACTION:
            out.append(f"time step {self.dt:g}{self.unit} is {100.0 * rf:.3g} % of the Rayleigh time "
                       f"{self.rayleigh_time:.4g}{self.unit} (keep it below {100 * RAYLEIGH_WARN_FRACTION:g} %: "
                       f"timestep {RAYLEIGH_WARN_FRACTION * 0.5 * self.rayleigh_time:.2g} is safe)")
        hf = self.hertz_fraction
        if hf is not None and hf > HERTZ_WARN_FRACTION:
            out.append(f"time step {self.dt:g}{self.unit} is {100.0 * hf:.3g} % of the Hertz time "
                       f"{self.hertz_time:.4g}{self.unit} at impact speed {self.impact_speed:.3g}: "
                       f"a collision lasts only {1.0 / hf:.3g} steps (resolve it with 10 or more)")
        if self.skin_ratio is not None and self.skin_ratio < 1.0:
            out.append(f"particles at speed {self.max_speed:.3g} can move more than half the neighbour skin "
                       f"between two rebuild checks (ratio {self.skin_ratio:.3g} < 1): contacts may be missed; "
                       f"use a larger skin, 'neigh_modify delay 0 every 1' or a smaller time step")
        return out


def _ratio(value: float) -> str:
    return "inf" if math.isinf(value) else f"{value:.3g}"


def rayleigh_times(radius, density, youngs, poisson) -> np.ndarray:
    """t_R per particle (arrays broadcast), physics/timescales.py's definition."""
    return np.asarray(rayleigh_time(np.asarray(radius, dtype=np.float64), np.asarray(density, dtype=np.float64),
                                    np.asarray(youngs, dtype=np.float64), np.asarray(poisson, dtype=np.float64)))


def hertz_times(radius, mass, youngs, poisson, speed: float) -> np.ndarray:
    """t_H per particle hitting its twin at `speed` (reduced mass m* = m/2, physics/timescales.py)."""
    return np.asarray(twin_hertz_time(np.asarray(radius, dtype=np.float64), np.asarray(mass, dtype=np.float64),
                                      np.asarray(youngs, dtype=np.float64), np.asarray(poisson, dtype=np.float64),
                                      speed))


def advise(dt: float, radius, density, atom_type, youngs, poisson, *, speed=None, gravity: float = 0.0,
           drop_height: float = 0.0, skin: float | None = None, every: int = 1, delay: int = 0,
           units: str = "si", mass=None) -> Advice:
    """Advice for one run.

    radius, density, atom_type (0-based) are per particle (or per template); youngs and poisson
    per atom type (None when the deck has no such property). `speed` is per particle |v| (or
    None); the impact speed for t_H is the largest of 2 max|v| (a head-on pair) and
    sqrt(2 g h) (a free fall over the box height along gravity, `gravity` and `drop_height`).
    The skin check uses max|v| and the same free-fall speed.
    """
    unit = " s" if units in ("si", "cgs") else ""
    radius = np.asarray(radius, dtype=np.float64).reshape(-1)
    density = np.asarray(density, dtype=np.float64).reshape(-1)
    atom_type = np.asarray(atom_type, dtype=np.int64).reshape(-1)
    v = np.zeros(0) if speed is None else np.asarray(speed, dtype=np.float64).reshape(-1)
    v = v[np.isfinite(v)]
    v_particles = float(v.max()) if len(v) else 0.0
    v_fall = math.sqrt(2.0 * abs(gravity) * abs(drop_height)) if gravity and drop_height else 0.0
    if not math.isfinite(v_fall):
        v_fall = 0.0
    v_max = max(v_particles, v_fall)
    impact = max(2.0 * v_particles, v_fall)
    skin_ratio = None
    if skin is not None and skin > 0.0 and dt > 0.0:
        travel = v_max * dt * max(int(every), int(delay), 1)
        skin_ratio = math.inf if travel == 0.0 else 0.5 * skin / travel
    base = dict(dt=float(dt), impact_speed=impact, max_speed=v_max, skin_ratio=skin_ratio, unit=unit)
    ok = (len(radius) and youngs is not None and poisson is not None and len(radius) == len(density)
          == len(atom_type))
    if not ok:
        return Advice(**base)
    youngs = np.asarray(youngs, dtype=np.float64).reshape(-1)
    poisson = np.asarray(poisson, dtype=np.float64).reshape(-1)
    known = (atom_type >= 0) & (atom_type < len(youngs)) & (radius > 0) & (density > 0)
    if not known.any():
        return Advice(**base)
    idx = np.nonzero(known)[0]
    t = atom_type[idx]
    y, nu = youngs[t], poisson[t]
    t_r = rayleigh_times(radius[idx], density[idx], y, nu)
    finite = np.isfinite(t_r) & (t_r > 0)
    if not finite.any():
        return Advice(**base)
    k = int(np.argmin(np.where(finite, t_r, np.inf)))
    rayleigh, atom = float(t_r[k]), int(idx[k])
    hertz = None
    if impact > 0.0:
        m = (np.asarray(mass, dtype=np.float64).reshape(-1)[idx] if mass is not None
             else 4.0 / 3.0 * math.pi * radius[idx] ** 3 * density[idx])
        t_h = hertz_times(radius[idx], m, y, nu, impact)
        t_h = t_h[np.isfinite(t_h) & (t_h > 0)]
        hertz = float(t_h.min()) if len(t_h) else None
    return Advice(rayleigh_time=rayleigh, rayleigh_atom=atom, hertz_time=hertz, **base)


def advise_system(system) -> Advice:
    """Advice for `system` (engine.system.System) as it stands at a `run`: its particles, the
    smallest sphere each insertion template can make, its gravity and box, dt and skin."""
    st = system.state
    table = system.materials
    radius, density, types = [st.radius[: st.n]], [st.density[: st.n]], [st.type[: st.n]]
    mass = [st.rmass[: st.n]]
    gravity, height = 0.0, 0.0
    for fix in system.fixes:
        for t in getattr(getattr(fix, "distribution", None), "templates", ()):
            try:
                r, rho = float(t.radius.min_value), float(t.density.min_value)
                ttype = int(t.atom_type) - 1
            except (AttributeError, TypeError, ValueError):
                continue
            radius.append(np.array([r]))
            density.append(np.array([rho]))
            types.append(np.array([ttype]))
            mass.append(np.array([4.0 / 3.0 * math.pi * r ** 3 * rho]))
        magnitude = getattr(fix, "magnitude", None)
        direction = getattr(fix, "direction", None)
        if magnitude is not None and direction is not None and system.domain is not None:
            d = np.asarray(direction, dtype=np.float64)
            norm = float(np.sqrt(d @ d))
            if norm > 0:
                extent = np.asarray(system.domain.hi, float) - np.asarray(system.domain.lo, float)
                gravity = max(gravity, abs(float(magnitude)))
                height = max(height, float(np.abs(extent @ (d / norm))))
    speed = np.sqrt((st.v[: st.n] ** 2).sum(axis=1)) if st.n else None
    youngs = table.get("youngs_modulus") if table is not None else None
    poisson = table.get("poisson_ratio") if table is not None else None
    nb = system.neighbor
    return advise(system.dt, np.concatenate(radius), np.concatenate(density), np.concatenate(types),
                  youngs, poisson, speed=speed, gravity=gravity, drop_height=height, skin=nb.skin,
                  every=nb.every, delay=nb.delay, units=system.units, mass=np.concatenate(mass))
