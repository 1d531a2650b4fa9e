"""Per-contact and per-atom stress outputs: `compute pair/gran/local`, `compute stress/atom`,
`compute property/local` (3.8's granular pairs never allow its pair kinds) and `dump local`:
their deck words, their checks in 3.8's order and their values at the current step.
"""

from __future__ import annotations

import numpy as np

from pyliggghts.config.registry import history_size
from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.plan import has_bridge
from pyliggghts.output import local as localmod
from pyliggghts.output import log as logout

LOCAL_COMPUTES = ("pair/gran/local", "property/local", "wall/gran/local")  # computes with local rows (dump local reads them)
NOT_YET = ("ms_id",)  # pair/gran/local keywords pyliggghts does not compute
STRESS_KEYWORDS = ("ke", "pair", "bond", "angle", "dihedral", "improper", "kspace", "fix", "virial")
# compute property/local attributes by kind (3.8's compute_property_local.cpp)
PROPERTY_KINDS = {
    "natom1": "neigh", "natom2": "neigh", "ntype1": "neigh", "ntype2": "neigh",
    "patom1": "pair", "patom2": "pair", "ptype1": "pair", "ptype2": "pair",
    "batom1": "bond", "batom2": "bond", "btype": "bond",
    "aatom1": "angle", "aatom2": "angle", "aatom3": "angle", "atype": "angle",
    "datom1": "dihedral", "datom2": "dihedral", "datom3": "dihedral", "datom4": "dihedral", "dtype": "dihedral",
    "iatom1": "improper", "iatom2": "improper", "iatom3": "improper", "iatom4": "improper", "itype": "improper",
}
# nktv2p (pressure·volume per energy) of each unit style, as LAMMPS's update.cpp sets it
NKTV2P = {"lj": 1.0, "real": 68568.415, "metal": 1.6021765e6, "si": 1.0, "cgs": 1.0, "electron": 2.94210108e13,
          "micro": 1.0, "nano": 1.0}


# ---- compute pair/gran/local --------------------------------------------------------------

def pair_local_keywords(sim, cmd) -> tuple[str, ...]:
    """The chosen keywords (3.8's defaults without any), checked as 3.8's constructor and
    post_create do: a keyword it does not know, a second pair/gran/local, no pair style, a
    history the pair law does not keep, a compute defined after the first run."""
    style, cid = cmd.args[2].text, cmd.args[0].text
    words = cmd.args[3:]
    chosen = []
    for w in words:
        if w.text == "verbose":
            continue
        if w.text == "extraSurfDistance":
            raise DeckError.at(w.span, "this keyword is deprecated; neighbor->contactDistanceFactor is now used "
                                       "directly")
        if w.text not in localmod.PAIR_LOCAL_KEYWORDS:
            raise DeckError.at(w.span, f"Compute {style} (id {cid}): illegal/unrecognized keyword")
        if w.text in NOT_YET:
            raise DeckError.at(w.span, f"not supported yet: compute {style} keyword '{w.text}'")
        chosen.append(w.text)
    keywords = tuple(chosen) if words else localmod.DEFAULT_KEYWORDS
    if sim.system.step > 0:
        raise DeckError.at(cmd.span, f"Compute {style} (id {cid}): Need to define this compute before first run")
    if style == "wall/gran/local":
        wall = mesh_wall_fix(sim, warn=True)
        if wall is None:
            raise DeckError.at(cmd.span, "Compute wall/gran/local requires a fix of type wall/gran using one or more "
                                         "mesh walls. This fix has to come before the compute in the script")
        if any(c.style == "wall/gran/local" for c in sim.computes.values()):
            raise DeckError.at(cmd.span, f"Fix wall/gran (id {wall.id}): Fix wall/gran allows only one compute of type "
                                         "wall/gran/local")
        if "contactPoint" in keywords:  # 3.8 leaves those columns of a wall row unwritten
            raise DeckError.at(cmd.span, "not supported yet: compute wall/gran/local keyword 'contactPoint'")
        if "heatFlux" in keywords:
            raise DeckError.at(cmd.span, "not supported yet: compute wall/gran/local keyword 'heatFlux'")
        hsize = history_size(wall.contact)
    else:
        if sim.system.pair is None:
            raise DeckError.at(cmd.span, "No pair style is defined for compute pair/gran/local")
        if any(c.style == "pair/gran/local" for c in sim.computes.values()):
            raise DeckError.at(cmd.span, "Pair gran allows only one compute of type pair/local")
        hsize = history_size(sim.system.pair)
        if "heatFlux" in keywords:
            heat = heat_fix(sim)
            if heat is None:
                raise DeckError.at(cmd.span, "Compute pair/gran/local can not calculate heat flux values since no "
                                             "fix heat/gran/conduction not compute them")
            if heat.group != cmd.args[1].text:
                raise DeckError.at(cmd.span, "Compute pair/gran/local group and fix heat/gran/conduction group "
                                             "cannot be different")
    if "history" in keywords and hsize == 0:
        raise DeckError.at(cmd.span, "Compute pair/gran/local or wall/gran/local can not calculate history values "
                                     "since pair or wall style does not compute them")
    return keywords


def heat_fix(sim):
    """The last fix heat/gran[/conduction] (3.8 takes the last one)."""
    from pyliggghts.engine.heat import HeatGranFix

    found = None
    for fix in sim.system.fixes:
        if isinstance(fix, HeatGranFix):
            found = fix
    return found


def _heat_flux(sim, chosen, arrays, owner) -> np.ndarray:
    """The conduction flux of each selected contact (fix heat/gran/conduction's law)."""
    from pyliggghts.engine.contact_pass import contact_heat_flux
    from pyliggghts.engine.heat import TEMPERATURE

    heat = heat_fix(sim)
    tables = heat.tables
    n = sim.system.state.n
    temperature = sim.system.state.arrays[TEMPERATURE][owner]
    # a ghost keeps the temperature of its last communication (the last conduction step's),
    # 0 before the first one, as 3.8's ghost copies do
    kept = heat.ghost_temperature
    if kept is None:
        temperature[n:] = 0.0
    elif len(kept[1]) == len(owner) - n:
        temperature[n:] = kept[1]
    flux = np.empty(len(chosen.i))
    contact_heat_flux(arrays[0], arrays[3], arrays[5], np.ascontiguousarray(temperature), chosen.i, chosen.j,
                      tables.conductivity, tables.overlap_ratio, int(heat.area_mode), float(heat.fixed_area),
                      bool(heat.area_correction), flux)
    return flux


def mesh_wall_fix(sim, warn: bool = False):
    """The wall fix a wall/gran/local reports: 3.8 takes the last fix wall/gran with meshes
    (and warns once if there are primitive ones)."""
    from pyliggghts.engine.fixes import WallGranFix
    from pyliggghts.walls.mesh_fixes import MeshWallFix

    found, primitive = None, False
    for fix in sim.system.fixes:
        if isinstance(fix, MeshWallFix):
            found = fix
        elif isinstance(fix, WallGranFix):
            primitive = True
    if warn and primitive:
        sim.out.both(logout.warning_line("Compute wall/gran/local detected primitive wall, output will only happen "
                                         "for mesh wall - particle pairs", "./src/compute_pair_gran_local.cpp:263"))
    return found


def local_columns(sim, comp) -> int:
    """size_local_cols of a local compute (0: a local vector)."""
    if comp.style == "pair/gran/local":
        return localmod.local_width(comp.options, history_size(sim.system.pair) if sim.system.pair else 0)
    if comp.style == "wall/gran/local":
        wall = mesh_wall_fix(sim)
        return localmod.local_width(comp.options, history_size(wall.contact) if wall is not None else 0)
    return 0 if len(comp.args) == 1 else len(comp.args)


def wall_local_value(sim, comp) -> np.ndarray:
    """float64[rows, cols]: the mesh contacts of the wall fix re-evaluated now, mesh by mesh
    in the fix's order, each in 3.8's triangle-major order."""
    s = sim.system
    rs = s.run_state
    state = s.state
    ncols = local_columns(sim, comp)
    wall = mesh_wall_fix(sim)
    if wall is None or wall.id not in rs.mesh_kernels:
        return np.zeros((0, ncols))
    from pyliggghts.walls.mesh_fixes import mesh_fix, triangle_visit_order
    from pyliggghts.walls.mesh_local import mesh_rows  # numba: only when computed

    kernel = rs.mesh_kernels[wall.id][1]
    n = state.n
    a = state.arrays
    x, v, omega, radius, rmass, type_ = (a[k][:n] for k in ("x", "v", "omega", "radius", "rmass", "type"))
    in_group = s.group_mask(comp.group)[:n]
    blocks = [np.zeros((0, ncols))]
    for index, mid in enumerate(wall.meshes):
        contacts = rs.mesh_contacts.get(mid)
        if contacts is None or len(contacts.tri_first) != n + 1:
            continue
        try:
            rows = mesh_rows(kernel, s.meshes[mid], mesh_fix(s, mid).wall_type, contacts, x, v, omega, radius, rmass,
                             type_, n, s.dt)
        except ValueError as exc:
            raise DeckError.at(sim.current_span, f"compute {comp.id}: {exc}") from None
        order = triangle_visit_order(rows["tri"], rows["atom"], contacts.atom_bins)
        order = order[in_group[rows["atom"][order]]]
        rows = {k: arr[order] for k, arr in rows.items()}
        blocks.append(localmod.wall_local_array(rows, index, comp.options, x, v, radius, state.tag))
    return np.concatenate(blocks, axis=0)


def pair_local_value(sim, comp) -> np.ndarray:
    """float64[rows, cols]: the contacts of the run's list re-evaluated now (histories not
    advanced), in list order, as 3.8's compute_pgl and add_pair give them."""
    s = sim.system
    rs = s.run_state
    state = s.state
    ncols = local_columns(sim, comp)
    if s.pair is None or rs.pair_kernel is None or rs.first is None or len(rs.first) != state.n + 1:
        return np.zeros((0, ncols))
    from pyliggghts.engine.contact_pass import pair_contacts  # numba: only when computed

    n = state.n
    ntotal = n + rs.nghost
    a = state.arrays
    arrays = (a["x"][:ntotal], a["v"][:ntotal], a["omega"][:ntotal], a["radius"][:ntotal], a["rmass"][:ntotal],
              a["type"][:ntotal], rs.frozen[:ntotal])
    rows, force, torque, hist = pair_contacts(rs.pair_kernel, arrays, n, rs.first, rs.neighbors, rs.history, s.dt)
    owner = np.concatenate([np.arange(n), rs.ghost_owner]).astype(np.int64)
    listed_i = np.repeat(np.arange(n), np.diff(rs.first[: n + 1]))
    contacts = localmod.PairContacts(listed_i[rows], rs.neighbors[rows].astype(np.int64), force, torque, hist)
    tag = state.tag[owner]
    in_group = s.group_mask(comp.group)[owner]
    chosen = localmod.select_pairs(contacts, in_group, tag, n)
    if "heatFlux" in comp.options:
        chosen.heat_flux = _heat_flux(sim, chosen, arrays, owner)
    return localmod.pair_local_array(chosen, comp.options, a["x"][:ntotal], a["v"][:ntotal], a["radius"][:ntotal],
                                     tag, n, s.domain)


# ---- compute property/local ---------------------------------------------------------------

def property_local_kind(cmd) -> str:
    """The attributes' kind (neigh, pair, bond, ...); 3.8's constructor errors."""
    if len(cmd.args) < 4:
        raise DeckError.at(cmd.span, "Illegal compute property/local command")
    kind = None
    for w in cmd.args[3:]:
        this = PROPERTY_KINDS.get(w.text)
        if this is None:
            raise DeckError.at(w.span, "Invalid keyword in compute property/local command")
        if kind is not None and this != kind:
            raise DeckError.at(w.span, "Compute property/local cannot use these inputs together")
        kind = this
    if kind in ("bond", "angle", "dihedral", "improper"):  # atom_style granular/sphere has no topology
        raise DeckError.at(cmd.span, "Compute property/local for property that isn't allocated")
    return kind


def property_local_init_problem(sim, comp) -> str | None:
    """3.8's init of a neigh/pair property/local: a granular pair has no single() to offer."""
    if sim.system.pair is None:
        return "No pair style is defined for compute property/local"
    return "Pair style does not support compute property/local"


def local_init_problems(sim) -> None:
    """The computes' init at a run: a property/local stops it (its kinds left are neigh and
    pair, which need a pair style with single()); a wall/gran/local looks for its wall again
    (with its warning)."""
    wet = sim.system.pair is not None and has_bridge(sim.system.pair)
    for comp in sim.computes.values():
        if wet and comp.style in ("pair/gran/local", "stress/atom"):
            # their contact pass re-evaluates touching pairs only: a liquid bridge acts apart too
            raise DeckError.at(comp.span, f"compute {comp.style} with a liquid-bridge cohesion model is not "
                                          "supported yet")
        if comp.style == "property/local":
            raise DeckError.at(comp.span, property_local_init_problem(sim, comp))
        if comp.style == "wall/gran/local" and mesh_wall_fix(sim, warn=True) is None:
            raise DeckError.at(comp.span, "Compute wall/gran/local requires a fix of type wall/gran using one or "
                                          "more mesh walls. This fix has to come before the compute in the script")


# ---- compute stress/atom ------------------------------------------------------------------

def stress_flags(cmd) -> tuple[bool, bool, bool]:
    """(ke, pair, fix) of `compute ID group stress/atom [keywords]` (all without keywords)."""
    words = cmd.args[3:]
    if not words:
        return True, True, True
    ke = pair = fix = False
    for w in words:
        if w.text not in STRESS_KEYWORDS:
            raise DeckError.at(w.span, "Illegal compute stress/atom command")
        ke |= w.text == "ke"
        pair |= w.text in ("pair", "virial")
        fix |= w.text in ("fix", "virial")
    return ke, pair, fix


def stress_value(sim, comp) -> np.ndarray:
    """float64[n, 6]: −(pair virial + m·v_a·v_b) per atom of the group (xx, yy, zz, xy, xz,
    yz), in 3.8's order: virial sum, group zeroing, kinetic term, then × −nktv2p. No 3.8
    granular fix tallies a virial."""
    s = sim.system
    state = s.state
    n = state.n
    ke, pair, _ = comp.options
    stress = np.zeros((n, 6))
    if pair and s.pair is not None:
        tally = s.run_state.pair_virial
        if tally is None or tally[0] != s.step or len(tally[1]) != n:
            raise DeckError.at(sim.current_span, "Per-atom virial was not tallied on needed timestep")
        stress += tally[1]
    chosen = s.group_mask(comp.group)[:n]
    stress[~chosen] = 0.0
    if ke:
        mvv2e = _mvv2e(s.units)
        m = mvv2e * state.rmass[:n]
        v = state.v[:n]
        kinetic = np.stack([m * v[:, 0] * v[:, 0], m * v[:, 1] * v[:, 1], m * v[:, 2] * v[:, 2],
                            m * v[:, 0] * v[:, 1], m * v[:, 0] * v[:, 2], m * v[:, 1] * v[:, 2]], axis=1)
        stress[chosen] += kinetic[chosen]
    stress[chosen] *= -NKTV2P.get(s.units, 1.0)
    return stress


def _mvv2e(units: str) -> float:
    from pyliggghts.output import thermo as thermomod

    return thermomod.MVV2E.get(units, 1.0)


def virial_schedule(sim, end: int):
    """The steps a run tallies the per-atom virial on when a stress/atom compute exists: every
    step with output (a dump or thermo due, the run's last step), else None."""
    if not any(c.style == "stress/atom" for c in sim.computes.values()):
        return None
    every = sim.thermo_style.every

    def due(step: int) -> bool:
        if step == end or (every > 0 and step % every == 0):
            return True
        return any(d.due(step) or (d.first and d.last_step is None) for d in sim.dumps.values())
    return due


# ---- dump local ---------------------------------------------------------------------------

def dump_local(sim, cmd, did: str, group: str, every: int):
    """`dump ID group local N file index|c_ID|c_ID[k] ...`, checked as 3.8's parse_fields."""
    if len(cmd.args) == 5:
        raise DeckError.at(cmd.span, "No dump local arguments specified")
    some = False
    for w in cmd.args[5:]:
        text = w.text
        if text == "index":
            continue
        if text.startswith(("c_", "f_")):
            some = True
            kind = "compute" if text[0] == "c" else "fix"
            name, index = text[2:], 0
            if "[" in name:
                if not name.endswith("]"):
                    raise DeckError.at(w.span, "Invalid attribute in dump local command")
                name, idx = name[:-1].split("[", 1)
                try:
                    index = int(idx)
                except ValueError:
                    index = 0
            if kind == "fix":
                exists = any(f.id == name for f in sim.system.fixes)
                raise DeckError.at(w.span, "Dump local fix does not compute local info" if exists
                                   else "Could not find dump local fix ID")
            comp = sim.computes.get(name)
            if comp is None:
                raise DeckError.at(w.span, "Could not find dump local compute ID")
            if comp.style not in LOCAL_COMPUTES:
                raise DeckError.at(w.span, "Dump local compute does not compute local info")
            cols = local_columns(sim, comp)
            if index == 0 and cols > 0:
                raise DeckError.at(w.span, "Dump local compute does not calculate local vector")
            if index > 0 and cols == 0:
                raise DeckError.at(w.span, "Dump local compute does not calculate local array")
            if index > cols:
                raise DeckError.at(w.span, "Dump local compute vector is accessed out-of-range")
            continue
        raise DeckError.at(w.span, "Invalid attribute in dump local command")
    if not some:
        raise DeckError.at(cmd.span, "Dump local attributes contain no compute or fix")
    return localmod.DumpLocal(did, group, every, sim._path(cmd.args[4].text), tuple(w.text for w in cmd.args[5:]))


def local_value(sim, comp) -> np.ndarray:
    """The rows of a local compute now, evaluated once per step (every column of a dump reads
    the same rows, as 3.8's invoked flag does)."""
    if comp.style == "property/local":
        raise DeckError.at(comp.span, property_local_init_problem(sim, comp))
    key, step = comp.id + "[local]", sim.system.step
    kept = sim.compute_invoked.get(key)
    if sim.in_run and kept is not None and kept[0] is comp and kept[1] == step and kept[3] == sim.run_count:
        return kept[2]
    value = pair_local_value(sim, comp) if comp.style == "pair/gran/local" else wall_local_value(sim, comp)
    if sim.in_run:  # (compute, step, rows, run): a run's setup at the same step evaluates again
        sim.compute_invoked[key] = (comp, step, value, sim.run_count)
    return value

