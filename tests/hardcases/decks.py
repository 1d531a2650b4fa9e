"""Deck text and in-process runs shared by the hard-case tests (one engine, no subprocess)."""

from __future__ import annotations

import numpy as np

from pyliggghts.engine import loop
from pyliggghts.interp.interpreter import run_text


def head(*, youngs="5e6", poisson="0.45", restitution="0.9", friction="0.5", pair="hertz tangential history",
         box=(-0.05, 0.05, -0.05, 0.05, -0.05, 0.05), boundary="f f f", skin="0.002", dt="1e-5",
         extra="", rolling=None) -> str:
    """A one-type si deck up to `fix nve/sphere` (no atoms yet); `extra` goes before pair_style."""
    lines = [
        "units si", "atom_style granular", "atom_modify map array", f"boundary {boundary}", "newton off",
        "communicate single vel yes",
        "region reg block %g %g %g %g %g %g units box" % box, "create_box 1 reg",
        f"neighbor {skin} bin", "neigh_modify delay 0",
        f"fix m1 all property/global youngsModulus peratomtype {youngs}",
        f"fix m2 all property/global poissonsRatio peratomtype {poisson}",
        f"fix m3 all property/global coefficientRestitution peratomtypepair 1 {restitution}",
        f"fix m4 all property/global coefficientFriction peratomtypepair 1 {friction}",
    ]
    if rolling is not None:
        lines += ["fix m10 all property/global coefficientRollingFriction peratomtypepair 1 0.05",
                  "fix m11 all property/global coefficientRollingViscousDamping peratomtypepair 1 0.3",
                  "fix m12 all property/global rollingStiffness scalar 3.0"]
        pair += f" rolling_friction {rolling}"
    if extra:
        lines.append(extra)
    lines += [f"pair_style gran model {pair}", "pair_coeff * *", f"timestep {dt}"]
    return "\n".join(lines) + "\n"


def atoms(rows) -> str:
    """`create_atoms 1 single` + `set atom` lines for rows (x, y, z, diameter, density, vx, vy, vz)."""
    out = []
    for k, (x, y, z, d, rho, vx, vy, vz) in enumerate(rows, start=1):
        out.append(f"create_atoms 1 single {x!r} {y!r} {z!r} units box")
        out.append(f"set atom {k} diameter {d!r} density {rho!r} vx {vx!r} vy {vy!r} vz {vz!r}")
    return "\n".join(out) + "\n"


def prepare(text: str, **kw):
    """Run the deck text (it should end with `run 0`) in-process and return the Simulation."""
    return run_text(text, **kw)


def advance(sim, nsteps: int, every: int = 0, probe=None):
    """engine.loop.run for `nsteps`; `probe(system)` is called every `every` steps (0: never),
    not at the setup (its state is the end of the previous call)."""
    system = sim.system
    start = system.step

    def on_step(step):
        if every and step != start and step % every == 0:
            probe(system)

    return loop.run(system, nsteps, pre=True, on_step=on_step if probe else None)


def kinetic_energy(system) -> float:
    """Translational + rotational kinetic energy (solid spheres, I = 2/5 m r^2)."""
    st = system.state
    n = st.n
    m, v, w, r = st.rmass[:n], st.v[:n], st.omega[:n], st.radius[:n]
    return float(0.5 * (m * (v * v).sum(axis=1)).sum() + 0.5 * (0.4 * m * r * r * (w * w).sum(axis=1)).sum())


def max_overlap_ratio(system) -> float:
    """Largest pair overlap divided by the smaller radius (0 when nothing touches)."""
    st = system.state
    x, r = st.x[: st.n], st.radius[: st.n]
    worst = 0.0
    for i in range(st.n - 1):
        d = np.sqrt(((x[i + 1:] - x[i]) ** 2).sum(axis=1))
        delta = r[i] + r[i + 1:] - d
        if len(delta):
            worst = max(worst, float((delta / np.minimum(r[i], r[i + 1:])).max()))
    return worst
