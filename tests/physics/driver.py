"""A tiny test-only driver: a few spheres, a brute-force pair list, plane/cylinder walls,
gravity and the fix nve/sphere velocity-Verlet of LIGGGHTS 3.8. The real run-time is
engine/loop.py; this one exists so the physics tests depend only on the kernels.

Step order: setup forces (no history update) → per step: v += (dtf/m) f; x += dt v;
ω += (dtfrot/(R² m)) τ; zero f, τ; pair forces; gravity; walls (in the given order);
v += (dtf/m) f; ω += (dtfrot/(R² m)) τ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

FOUR_THIRDS_PI = 4.0 * math.pi / 3.0


def sphere_mass(radius: float, density: float) -> float:
    """m = (((4π/3)·R)·R)·R·ρ, the order of LIGGGHTS's `set density`."""
    return (((FOUR_THIRDS_PI * radius) * radius) * radius) * density


@dataclass
class Bodies:
    x: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    radius: np.ndarray
    rmass: np.ndarray
    type_: np.ndarray
    f: np.ndarray = None
    torque: np.ndarray = None

    @classmethod
    def spheres(cls, x, v, omega, diameter, density, type_):
        x = np.array(x, dtype=np.float64).reshape(-1, 3)
        n = len(x)
        radius = np.array([0.5 * d for d in np.broadcast_to(diameter, n)], dtype=np.float64)
        rmass = np.array([sphere_mass(r, rho) for r, rho in zip(radius, np.broadcast_to(density, n))])
        return cls(
            x=x,
            v=np.array(v, dtype=np.float64).reshape(n, 3),
            omega=np.array(omega, dtype=np.float64).reshape(n, 3),
            radius=radius,
            rmass=rmass,
            type_=np.array(np.broadcast_to(type_, n), dtype=np.int32),
            f=np.zeros((n, 3)),
            torque=np.zeros((n, 3)),
        )

    @property
    def n(self) -> int:
        return len(self.x)


@dataclass
class Gravity:
    magnitude: float
    direction: tuple[float, float, float]

    def apply(self, bodies: Bodies) -> None:
        dx, dy, dz = self.direction
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        unit = (dx / length, dy / length, dz / length)
        for i in range(bodies.n):
            for a in range(3):
                bodies.f[i, a] += bodies.rmass[i] * (self.magnitude * unit[a])


@dataclass
class Simulation:
    bodies: Bodies
    dt: float
    pair: object = None  # PairKernel
    fixes: list = field(default_factory=list)  # Gravity or WallKernel, in deck order
    integrate: np.ndarray | None = None  # bool[n]: atoms in the nve/sphere group

    def __post_init__(self) -> None:
        n = self.bodies.n
        self.first = np.zeros(n + 1, dtype=np.int64)
        pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
        for i, _ in pairs:
            self.first[i + 1 :] += 1
        self.neighbors = np.array([j for _, j in pairs], dtype=np.int64)
        size = self.pair.history_size if self.pair is not None else 0
        self.pair_history = np.zeros((len(pairs), size))
        self.touch = np.zeros(len(pairs), dtype=np.uint8)
        self.frozen = np.zeros(n, dtype=np.uint8)
        self.wall_history = [np.zeros((n, w.history_size)) for w in self.fixes if hasattr(w, "history_size")]
        self.in_group = np.ones(n, dtype=np.uint8)
        if self.integrate is None:
            self.integrate = np.ones(n, dtype=bool)
        self.step = 0

    def forces(self, update_history: bool) -> None:
        b = self.bodies
        b.f[:] = 0.0
        b.torque[:] = 0.0
        if self.pair is not None:
            self.pair.compute(b.x, b.v, b.omega, b.radius, b.rmass, b.type_, self.frozen, b.n, self.first,
                              self.neighbors, self.pair_history, self.touch, self.dt, update_history,
                              b.f, b.torque)
        walls = iter(self.wall_history)
        for fix in self.fixes:
            if isinstance(fix, Gravity):
                fix.apply(b)
            else:
                fix.compute(b.x, b.v, b.omega, b.radius, b.rmass, b.type_, self.in_group, b.n, next(walls),
                            self.dt, update_history, b.f, b.torque)

    def setup(self) -> None:
        """Run setup: histories of non-overlapping pairs are dropped (full neighbour build),
        forces computed without advancing any history."""
        b = self.bodies
        for i in range(b.n):
            for k in range(self.first[i], self.first[i + 1]):
                j = self.neighbors[k]
                d = b.x[i] - b.x[j]
                rsq = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]
                if not rsq < (b.radius[i] + b.radius[j]) ** 2:
                    self.pair_history[k] = 0.0
        self.forces(update_history=False)

    def kick(self) -> None:
        b = self.bodies
        dtf = 0.5 * self.dt
        dtfrot = dtf / 0.4
        for i in np.flatnonzero(self.integrate):
            dtfm = dtf / b.rmass[i]
            dtirotate = dtfrot / ((b.radius[i] * b.radius[i]) * b.rmass[i])
            for a in range(3):
                b.v[i, a] += dtfm * b.f[i, a]
                b.omega[i, a] += dtirotate * b.torque[i, a]

    def advance(self) -> None:
        """One velocity-Verlet step."""
        b = self.bodies
        dtf = 0.5 * self.dt
        dtfrot = dtf / 0.4
        for i in np.flatnonzero(self.integrate):
            dtfm = dtf / b.rmass[i]
            for a in range(3):
                b.v[i, a] += dtfm * b.f[i, a]
                b.x[i, a] += self.dt * b.v[i, a]
            dtirotate = dtfrot / ((b.radius[i] * b.radius[i]) * b.rmass[i])
            for a in range(3):
                b.omega[i, a] += dtirotate * b.torque[i, a]
        self.forces(update_history=True)
        self.kick()
        self.step += 1

    def run(self, nsteps: int, every: int = 0, record=None) -> None:
        """`run nsteps` with setup; calls record(self) at setup and every `every` steps."""
        self.setup()
        if record is not None and every:
            record(self)
        for _ in range(nsteps):
            self.advance()
            if record is not None and every and self.step % every == 0:
                record(self)
