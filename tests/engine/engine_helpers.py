"""Build small `System`s directly in Python for the engine tests (no deck, no interpreter)."""

from __future__ import annotations

import math

import numpy as np

from pyliggghts.config.contact import ContactSpec, NormalModel, TangentialModel
from pyliggghts.config.materials import MaterialTable
from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.engine.fixes import NveSphereFix
from pyliggghts.engine.system import NeighborSettings, SortSettings, System

HERTZ_HISTORY = ContactSpec(NormalModel.HERTZ, TangentialModel.HISTORY)
HERTZ_ELASTIC = ContactSpec(NormalModel.HERTZ)


def materials(restitution: float = 0.5, friction: float = 0.5, n_types: int = 1) -> MaterialTable:
    return MaterialTable.from_properties(n_types, {
        "youngsModulus": np.full(n_types, 5.0e6),
        "poissonsRatio": np.full(n_types, 0.45),
        "coefficientRestitution": np.full((n_types, n_types), restitution),
        "coefficientFriction": np.full((n_types, n_types), friction),
    })


def sphere_mass(radius: float, density: float) -> float:
    return (((4.0 * math.pi / 3.0) * radius) * radius) * radius * density


def make_system(x, radius, v=None, omega=None, *, lo=(-0.1, -0.1, -0.1), hi=(0.1, 0.1, 0.1),
                boundary=("f", "f", "f"), spec=HERTZ_HISTORY, mat=None, density=2500.0,
                skin=0.002, delay=0, every=1, check=True, sort_every=1000, dt=1e-6,
                integrate=True) -> System:
    x = np.asarray(x, float)
    n = len(x)
    radius = np.broadcast_to(np.asarray(radius, float), (n,))
    st = ParticleState()
    st.append(n, tag=np.arange(1, n + 1), type=0, mask=1, x=x,
              v=np.zeros((n, 3)) if v is None else np.asarray(v, float),
              omega=np.zeros((n, 3)) if omega is None else np.asarray(omega, float),
              radius=radius, rmass=[sphere_mass(r, density) for r in radius], density=density)
    dom = Domain(np.array(lo, float), np.array(hi, float),
                 tuple((b, b) if len(b) == 1 else (b[0], b[1]) for b in boundary))
    system = System(units="si", atom_style="granular", state=st, domain=dom, n_types=1,
                    pair=spec, materials=mat if mat is not None else materials(), dt=dt,
                    neighbor=NeighborSettings(skin=skin, delay=delay, every=every, check=check),
                    sort=SortSettings(every=sort_every))
    if integrate:
        system.fixes.append(NveSphereFix("integr", "all"))
    return system


def by_tag(system: System, name: str) -> np.ndarray:
    st = system.state
    order = np.argsort(st.tag)
    return getattr(st, name)[order].copy()


def random_gas(n: int, box: float, radius: float, speed: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Non-overlapping random positions in [-box/2, box/2)^3 and random velocities."""
    rng = np.random.default_rng(seed)
    pts: list[np.ndarray] = []
    while len(pts) < n:
        p = rng.uniform(-box / 2 + radius, box / 2 - radius, 3)
        if all(np.sum((p - q) ** 2) > (2.2 * radius) ** 2 for q in pts):
            pts.append(p)
    return np.array(pts), rng.normal(0.0, speed, (n, 3))
