"""`pair_style`, `pair_coeff`, the material table built at each run from the `fix
property/global` commands, and what LIGGGHTS 3.8 requires of a granular pair style when a run
starts (units, all pair coefficients set, ghost velocities, newton off with shear history).
"""

from __future__ import annotations

import re

from pyliggghts.config import validate
from pyliggghts.config.contact import TangentialModel
from pyliggghts.deck.errors import DeckError, Diagnostic
from pyliggghts.engine.fixes import WallGranFix
from pyliggghts.walls.mesh_fixes import MeshWallFix
from pyliggghts.interp import whitelist
from pyliggghts.interp.dryrun import warn
from pyliggghts.interp.words import _box, _need, handler

# unit systems pair gran refuses in LIGGGHTS 3.8 [obs: si, cgs, lj, micro, nano, electron run]
NON_GRANULAR_UNITS = ("real", "metal")


@handler("pair_style")
def do_pair_style(sim, cmd):
    warnings: list[Diagnostic] = []
    sim.system.pair = validate.contact_from_pair_style(cmd, warnings=warnings)
    for warning in warnings:
        warn(sim, warning)
    sim.pair_command = cmd
    sim.pair_coeffs = set()  # a new pair style needs its coefficients again (as in 3.8)
    if len(cmd.args) > 1 and cmd.args[1].text == "model":  # 2.x style names never warn
        whitelist_warning(sim, sim.system.pair)


def whitelist_warning(sim, spec) -> None:
    if not whitelist.is_compiled(spec):
        sim.out.both(whitelist.WARNING_TEXT)


def _type_range(word, n_types: int) -> range:
    """The 1-based types of a pair_coeff index: 'n', '*', 'n*', '*n', 'm*n'."""
    m = re.fullmatch(r"(\d*)\*(\d*)", word.text)
    if m:
        lo = int(m.group(1)) if m.group(1) else 1
        hi = int(m.group(2)) if m.group(2) else n_types
    else:
        lo = hi = validate.parse_int(word, "an atom type in pair_coeff")
    if not 1 <= lo <= hi <= n_types:
        raise DeckError.at(word.span, f"pair_coeff type range {word.text} is outside 1..{n_types}" if m else
                           f"pair_coeff atom type {word.text} is outside 1..{n_types}")
    return range(lo, hi + 1)


@handler("pair_coeff")
def do_pair_coeff(sim, cmd):
    _box(sim, cmd)
    if sim.system.pair is None:
        raise DeckError.at(cmd.span, "pair_coeff command before pair_style is defined", "define pair_style first")
    _need(cmd, 2, "two atom types (granular styles: pair_coeff * *)")
    rows, columns = (_type_range(word, sim.system.n_types) for word in cmd.args[:2])
    if len(cmd.args) > 2:
        raise DeckError.at(cmd.args[2].span, "granular pair styles take no pair_coeff coefficients: "
                                             "write 'pair_coeff * *'")
    sim.pair_coeffs.update((min(i, j), max(i, j)) for i in rows for j in columns)


def build_materials(sim):
    specs, origins = [], []
    if sim.system.pair is not None:
        specs.append(sim.system.pair)
        origins.append(sim.pair_command.span if sim.pair_command is not None else None)
    for f in sim.system.fixes:
        if isinstance(f, (WallGranFix, MeshWallFix)):
            specs.append(f.contact)
            origins.append(sim.wall_spans.get(f.id))
    if not specs:
        return None
    implied = validate.positional_properties(sim.pair_command) if sim.pair_command is not None else {}
    return validate.material_table(sim.properties, specs, sim.system.n_types, sim.system.units,
                                   sim.soft_particles, sim.hard_particles, origins=origins, implied=implied)


def pair_setup_problems(sim, span) -> list[Diagnostic]:
    """What LIGGGHTS 3.8's pair and neighbour init refuse at a run (`span`: the run line)."""
    s = sim.system
    problems: list[Diagnostic] = []
    nb = s.neighbor
    if nb.every > 0 and nb.delay % nb.every:
        problems.append(Diagnostic(sim.neigh_modify_span or span,
                                   "Neighbor delay must be 0 or multiple of every setting"))
    if s.pair is None:
        return problems
    if s.units in NON_GRANULAR_UNITS:
        problems.append(Diagnostic(sim.units_span or span, "Cannot use a non-consistent unit system with pair "
                                   f"gran. Please use si,cgs or lj. (units {s.units})"))
    n = s.n_types
    missing = [(i, j) for i in range(1, n + 1) for j in range(i, n + 1) if (i, j) not in sim.pair_coeffs]
    if missing and not sim.pair_coeffs:
        problems.append(Diagnostic(span, "All pair coeffs are not set: add 'pair_coeff * *' after pair_style",
                                   hint="granular styles take their coefficients from fix property/global; "
                                        "pair_coeff * * is still required"))
    elif missing:
        shown = ", ".join(f"{i}-{j}" for i, j in missing[:6]) + (", ..." if len(missing) > 6 else "")
        problems.append(Diagnostic(span, f"All pair coeffs are not set: no pair_coeff for types {shown}",
                                   hint="granular styles normally use 'pair_coeff * *'"))
    if not s.comm_vel:
        problems.append(Diagnostic(span, "Pair granular requires ghost atoms store velocity: add "
                                         "'communicate single vel yes'"))
    if s.newton and s.pair.tangential == TangentialModel.HISTORY:
        problems.append(Diagnostic(span, "Pair granular with shear history requires newton pair off: "
                                         "add 'newton off'"))
    return problems
