"""How each insertion style's object is made from its command. The interpreter's one fix-style
table (interp.fixes.FIX_STYLES) lists these styles; `build_fix` makes the object."""

from __future__ import annotations

from collections.abc import Mapping

from pyliggghts.deck.commands import Command
from pyliggghts.insert.distribution import DISTRIBUTION_STYLES, Distribution
from pyliggghts.insert.multisphere_template import MultisphereTemplate
from pyliggghts.insert.pack import InsertPack
from pyliggghts.insert.rate_region import InsertRateRegion
from pyliggghts.insert.stream import InsertStream
from pyliggghts.insert.templates import ParticleTemplate

CONSTRUCTORS = {
    "particletemplate/sphere": lambda cmd, ctx: ParticleTemplate.from_command(cmd),
    "particletemplate/multisphere": lambda cmd, ctx: MultisphereTemplate.from_command(cmd, ctx["path"]),
    **{style: (lambda cmd, ctx: Distribution.from_command(cmd, ctx["fixes"]))
       for style in DISTRIBUTION_STYLES},
    "insert/pack": lambda cmd, ctx: InsertPack.from_command(
        cmd, ctx["fixes"], ctx["regions"], step=ctx["step"], groups=ctx["groups"]),
    "insert/rate/region": lambda cmd, ctx: InsertRateRegion.from_command(
        cmd, ctx["fixes"], ctx["regions"], step=ctx["step"], groups=ctx["groups"], dt=ctx["dt"]),
    "insert/stream": lambda cmd, ctx: InsertStream.from_command(
        cmd, ctx["fixes"], ctx["meshes"], step=ctx["step"], groups=ctx["groups"], dt=ctx["dt"],
        mesh_fixes=ctx["fix_styles"]),
}


def build_fix(command: Command, *, fixes: Mapping[str, object], regions: Mapping[str, object],
              step: int = 0, groups: Mapping[str, int] | None = None, dt: float = 1.0,
              meshes: Mapping[str, object] | None = None, fix_styles: Mapping[str, str] | None = None,
              path=lambda name: name):
    """The insertion object of `fix ID group STYLE ...` (STYLE = command.args[2]), which must
    be one of CONSTRUCTORS. `fixes`/`regions` map ids to objects defined so far, `step` is the
    current timestep, `groups` maps group names to mask bits, `dt` the timestep size, `meshes`
    the mesh fix ids to their TriMesh, `fix_styles` every fix id to its style, `path` resolves a
    file name the command reads against the deck's folder."""
    style = command.args[2].text
    ctx = {"fixes": fixes, "regions": regions, "step": step, "groups": groups, "dt": dt,
           "meshes": meshes or {}, "fix_styles": fix_styles or {}, "path": path}
    return CONSTRUCTORS[style](command, ctx)
