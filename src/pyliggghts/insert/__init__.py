"""Particle insertion as in LIGGGHTS 3.8: templates, discrete distributions, `fix insert/pack`,
`fix insert/rate/region` and `fix insert/stream` (through a mesh face), driven by the same Park–Miller generators and draw order as the
real program, so a deck inserts the same particles.

The interpreter builds the objects from their commands, through `build_fix(cmd, fixes=...,
regions=..., step=..., groups=..., dt=...)` (styles in CONSTRUCTORS) or directly:
    ParticleTemplate.from_command(cmd)
    Distribution.from_command(cmd, fixes)
    InsertPack.from_command(cmd, fixes, regions, step=system.step, groups=system.groups)
    InsertRateRegion.from_command(cmd, fixes, regions, step=..., groups=..., dt=system.dt)
    InsertStream.from_command(cmd, fixes, meshes, step=..., groups=..., dt=system.dt)
The inserters are fixes (engine/fix.py): the run loop calls `prepare(domain, step)` at each
run setup and `maybe_insert(step, state, domain)` in pre_exchange of every rebuild step (after
initial_integrate), printing the report's lines.
"""

from pyliggghts.insert.build import CONSTRUCTORS, build_fix
from pyliggghts.insert.distribution import Distribution
from pyliggghts.insert.pack import InsertOptions, InsertPack, InsertReport, PackTarget, mc_region_volume
from pyliggghts.insert.random import ParkMiller
from pyliggghts.insert.rate_region import InsertRateRegion
from pyliggghts.insert.stream import InsertStream
from pyliggghts.insert.templates import ParticleTemplate, sphere_mass, sphere_volume

__all__ = [
    "CONSTRUCTORS", "build_fix", "Distribution", "InsertOptions", "InsertPack", "InsertRateRegion", "InsertReport",
    "InsertStream", "PackTarget", "ParkMiller", "ParticleTemplate", "mc_region_volume", "sphere_mass",
    "sphere_volume",
]
