"""What a run's setup does for the liquid-bridge cohesion models (easo/ and
washino/capillary/viscous): 3.8's checks, and the transport equation `liquidtransfer` with
its per-atom properties (engine/liquid.py), created once, at the first setup that needs it.
"""

from __future__ import annotations

import numpy as np

from pyliggghts.config.materials import MaterialTable
from pyliggghts.config.registry import chosen
from pyliggghts.deck.errors import Diagnostic
from pyliggghts.engine.fixes import WallGranFix
from pyliggghts.engine.property_atom import PropertyAtomFix
from pyliggghts.engine.liquid import TRANSPORT_ID, LiquidTransportFix, liquid_properties
from pyliggghts.physics.models.washino_capillary_viscous import limited_separation_ratio
from pyliggghts.physics.liquid_bridge import initial_content_default, separation_ratio_problem
from pyliggghts.physics.properties import scalar
from pyliggghts.walls.mesh_fixes import MeshWallFix


def _bridge_model(spec):
    model = chosen(spec)["cohesion"] if spec is not None else None
    return model if model is not None and model.bridge else None


def _limit_separation_ratio(sim) -> None:
    """`limitLiquidContent on`: 3.8 replaces maxSeparationDistanceRatio at every setup (from the
    smallest and largest radius of the atoms and of the particles fixes will insert) and says so."""
    s = sim.system
    radii = [float(r) for r in s.state.radius[: s.state.n]]
    for fix in s.fixes:
        radii += [float(r) for _, r in fix.particle_templates()] if hasattr(fix, "particle_templates") else []
    if not radii or (sim.dry is not None and sim.dry.atoms_unknown):
        return
    was = scalar(s.materials, "max_separation_ratio")
    ratio = limited_separation_ratio(s.materials, s.pair.options(), min(radii), max(radii))
    s.materials = MaterialTable(s.materials.n_types, {**s.materials.values, "max_separation_ratio": np.asarray(ratio)})
    if sim.dry is None:
        sim.out.both("Warning: maxLiquidContent was specified, resulting in maxSeparationDistanceRatio being "
                     "overwritten by %e (was %e)\n" % (ratio, was))


def liquid_setup(sim) -> list[Diagnostic]:
    """Problems of a liquid-bridge law at this run (none if the deck has none); adds the
    transport equation and its property/atom fixes at the end of the fix list."""
    s = sim.system
    span = sim.current_span
    problems = []
    for fix in s.fixes:
        if isinstance(fix, (WallGranFix, MeshWallFix)) and _bridge_model(fix.contact) is not None:
            problems.append(Diagnostic(span, f"not supported yet: cohesion {_bridge_model(fix.contact).keyword} in "
                                             f"fix {fix.id} (walls)"))
    model = _bridge_model(s.pair)
    if model is None or s.materials is None:
        return problems
    if s.pair.limit_liquid_content:
        _limit_separation_ratio(sim)
    message = separation_ratio_problem(s.materials, model.keyword) if model.keyword.startswith("easo") else None
    if message is not None:
        problems.append(Diagnostic(span, message))
    if problems or any(f.id == TRANSPORT_ID for f in s.fixes):
        return problems
    initial = initial_content_default(scalar(s.materials, "surface_liquid_content_initial"))
    s.fixes.append(LiquidTransportFix())
    known = {f.name for f in s.fixes if isinstance(f, PropertyAtomFix)}
    for fix in liquid_properties(initial):
        if fix.name not in known:  # 3.8 looks the properties up by name first
            s.fixes.append(fix)
            fix.attach(s.state)
    return problems
