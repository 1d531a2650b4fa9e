"""`fix`, `unfix`, `compute`, `uncompute` and the values of computes and fixes in formulas
(pair_style, pair_coeff and the material table are in interp/pair.py).
"""

from __future__ import annotations

import numpy as np

from pyliggghts.config.legacy import LEGACY_WALL_STYLES
from pyliggghts.deck.errors import DeckError, did_you_mean
from pyliggghts.engine import fixes as enginefix
from pyliggghts.engine.fix import Fix
from pyliggghts.insert import CONSTRUCTORS as INSERT_CONSTRUCTORS
from pyliggghts.insert import build_fix
from pyliggghts.insert.stream import InsertStream, forget_release_data
from pyliggghts.interp.check_timestep import make_fix as make_check_timestep
from pyliggghts.motion.styles import STYLES as MOTION_STYLES
from pyliggghts.interp.move_mesh import fix_move_mesh, unfix_checks as move_mesh_unfix_checks
from pyliggghts.interp.state import Compute
from pyliggghts.variables import VariableError
from pyliggghts.io import data as datafile
from pyliggghts.output import displacement
from pyliggghts.output import log as logout
from pyliggghts.output import dump as dumpmod
from pyliggghts.output import thermo as thermomod

from pyliggghts.config.registry import history_size
from pyliggghts.engine.property_atom import PropertyAtomFix
from pyliggghts.interp import heat
from pyliggghts.interp import local
from pyliggghts.interp.dryrun import warn
from pyliggghts.interp.liggghts_restart import claim_insertion, claim_mesh_wall, claim_wall, refuse_unclaimed
from pyliggghts.interp.mesh import MESH_STYLES, fix_massflow_mesh, fix_mesh_surface
from pyliggghts.interp.pair import whitelist_warning
from pyliggghts.interp.vocabulary import style_problem
from pyliggghts.interp.words import _box, _choice, _float, _group, _int, _need, _type_range, _word, _yes_no, handler


# ---- fixes and computes -----------------------------------------------------------------


def _fix_id_unique(sim, fid: str) -> None:
    sim.system.fixes[:] = [f for f in sim.system.fixes if f.id != fid]  # redefining replaces


@handler("fix")
def do_fix(sim, cmd):
    _need(cmd, 3, "fix ID group style args")
    fid = cmd.args[0].text
    _box(sim, cmd)
    group = _group(sim, cmd.args[1])
    style = cmd.args[2].text
    maker = FIX_STYLES.get(style)
    if maker is None:
        raise style_problem("fix", style, cmd.args[2].span, FIX_STYLES)
    fix = maker(sim, cmd, fid, group)
    if sim.foreign_restart is not None:
        refuse_unclaimed(sim, fid, style, cmd.span)
    old = [k for k, f in enumerate(sim.system.fixes) if f.id == fid]
    if old:
        sim.system.fixes[old[0]] = fix
    else:
        sim.system.fixes.append(fix)
    if hasattr(fix, "companions"):  # fixes it creates right after itself (heat/gran's properties)
        sim.system.fixes.extend(fix.companions())


def _fix_nve_sphere(sim, cmd, fid, group):
    return enginefix.NveSphereFix(fid, group)


GRAVITY_STYLES = ("vector", "chute", "spherical", "gradient")  # LIGGGHTS 3.8's; pyliggghts has vector


def _fix_gravity(sim, cmd, fid, group):
    words, usage = cmd.args[3:], "e.g. fix g all gravity 9.81 vector 0.0 0.0 -1.0"
    if not words:
        raise DeckError.at(cmd.args[2].span, "Illegal fix gravity command: needs a magnitude and a style", usage)
    magnitude = _float(sim, words[0], "gravity magnitude")
    if len(words) < 2 or words[1].text not in GRAVITY_STYLES:
        got = f" '{words[1].text}'{did_you_mean(words[1].text, GRAVITY_STYLES)}" if len(words) > 1 else ""
        raise DeckError.at(words[min(1, len(words) - 1)].span, f"Illegal fix gravity command: unknown style{got}",
                           usage)
    if words[1].text != "vector":
        raise DeckError.at(words[1].span, f"not supported yet: fix gravity {words[1].text}")
    if len(words) != 5:
        raise DeckError.at(words[1].span, "Illegal fix gravity command: 'vector' needs 3 numbers, "
                                          f"got {len(words) - 2}")
    direction = tuple(_float(sim, words[2 + d], "gravity direction") for d in range(3))
    if direction == (0.0, 0.0, 0.0):
        raise DeckError.at(words[1].span, "Illegal fix gravity command: the direction vector is zero")
    return enginefix.GravityFix(fid, group, magnitude, direction)


def _fix_freeze(sim, cmd, fid, group):
    return enginefix.FreezeFix(fid, group)


def _fix_wall_reflect(sim, cmd, fid, group):
    dom = _box(sim, cmd)
    faces = []
    rest = cmd.args[3:]
    k = 0
    while k < len(rest):
        face = rest[k].text
        if face == "units":
            k += 2
            continue
        if face not in ("xlo", "xhi", "ylo", "yhi", "zlo", "zhi"):
            raise DeckError.at(rest[k].span, f"unknown wall/reflect face '{face}' (xlo, xhi, ylo, yhi, zlo, zhi)")
        if k + 1 >= len(rest):
            raise DeckError.at(rest[k].span, f"wall/reflect {face} needs a position or EDGE")
        axis = "xyz".index(face[0])
        side = face[1:]
        pos = rest[k + 1]
        value = float(dom.lo[axis] if side == "lo" else dom.hi[axis]) if pos.text == "EDGE" else _float(sim, pos, "wall position")
        if dom.periodic[axis]:
            raise DeckError.at(rest[k].span, "Cannot use fix wall/reflect in periodic dimension")
        faces.append((axis, side, value))
        k += 2
    if not faces:
        raise DeckError.at(cmd.span, "fix wall/reflect needs at least one face")
    return enginefix.WallReflectFix(fid, group, tuple(faces))


def _fix_wall_gran(sim, cmd, fid, group):
    from pyliggghts.config import validate

    _box(sim, cmd)
    warnings = []
    wall = validate.wall_from_fix(cmd, sim.system.n_types, warnings=warnings)
    for warning in warnings:
        warn(sim, warning)
    sim.wall_spans[fid] = cmd.span
    if len(cmd.args) > 3 and cmd.args[3].text == "model":
        whitelist_warning(sim, wall.contact)
    if wall.geometry[0] == "mesh":
        return _mesh_wall(sim, cmd, wall)
    fix = enginefix.WallGranFix(wall.id, wall.group, wall.contact, wall.geometry, wall.wall_type, wall.shear,
                                wall.temperature, _force_store(sim, wall))
    if sim.foreign_restart is not None:
        claim_wall(sim, fix, history_size(wall.contact), cmd.span)
    return fix


def _force_store(sim, wall):
    """`store_force yes`: 3.8 creates `fix force_<ID> all property/atom force_<ID> vector no no
    no 0 0 0` right after the wall, which the wall fills with each atom's force from it."""
    if not wall.store_force:
        return None
    name = f"force_{wall.id}"
    store = PropertyAtomFix(name, "all", name, True, (0.0, 0.0, 0.0), False, False, False)
    sim.system.fixes[:] = [f for f in sim.system.fixes if f.id != name]
    store.attach(sim.system.state)
    return store


def _mesh_wall(sim, cmd, wall):
    from pyliggghts.walls.mesh_fixes import MeshWallFix

    ids = wall.geometry[1:]
    words = {w.text: w for w in cmd.args}
    fix_ids = {f.id for f in sim.system.fixes}
    for mid in ids:
        span = words[mid].span
        if mid not in fix_ids:
            raise DeckError.at(span, f"Fix wall/gran (id {wall.id}): could not find fix mesh id you provided "
                                     f"('{mid}'){did_you_mean(mid, [k for k in sim.system.meshes])}")
        if mid not in sim.system.meshes:
            raise DeckError.at(span, f"Fix wall/gran (id {wall.id}): the fix belonging to the id you provided is "
                                     f"not of type mesh ('{mid}')")
    fix = MeshWallFix(wall.id, wall.group, wall.contact, tuple(ids), _force_store(sim, wall))
    if sim.foreign_restart is not None:
        claim_mesh_wall(sim, fix, history_size(wall.contact), cmd.span)
    return fix


def _fix_property_global(sim, cmd, fid, group):
    _need(cmd, 5, "fix ID group property/global name style values")
    sim.properties[cmd.args[3].text] = cmd
    sim.property_fix_ids[fid] = cmd.args[3].text
    return enginefix.InertFix(fid, group, "property/global", tuple(a.text for a in cmd.args[3:]))


def _fix_insertion(sim, cmd, fid, group):
    """Templates, distributions and insert/pack|rate/region|stream (pyliggghts.insert). Inserters are
    fixes of their own (the engine calls their hooks); templates and distributions are looked
    up by id and stand in the fix list as inert fixes."""
    s = sim.system
    styles = {f.id: getattr(f, "style", "") for f in s.fixes}
    obj = build_fix(cmd, fixes=sim.insert_objects, regions=sim.regions, step=s.step, groups=s.groups, dt=s.dt,
                    meshes=s.meshes, fix_styles=styles, path=sim._path)
    sim.insert_objects[fid] = obj
    if sim.foreign_restart is not None:
        claim_insertion(sim, obj)
    if isinstance(obj, Fix):
        return obj
    return enginefix.InertFix(fid, group, cmd.args[2].text, tuple(a.text for a in cmd.args[3:]))


class FixAdapt(Fix):
    """`fix ID group adapt N atom diameter v_name [scale yes|no] [reset yes|no]`.

    Its pre_force acts at the setup of every run and on steps n with n % N == 0 (N = 0:
    setup only), after the neighbour decision and before the forces. For
    each group atom in index order: ρ = m/((4π/3)·r·r·r) with the old radius, r = 0.5·d,
    m = (4π/3)·r·r·r·ρ (left to right, 4π/3 first); `scale yes` uses d = value·(2r).
    The per-atom density array is left alone; `reset` does not apply to atom attributes.
    """

    varies_radius = True

    def __init__(self, sim, fid: str, group: str, every: int, variable: str, scale: bool):
        self.sim, self.id, self.group = sim, fid, group
        self.every, self.variable, self.scale = every, variable, scale

    def pre_force(self, system, run) -> None:
        if not run.in_setup and (self.every == 0 or system.step % self.every):
            return
        var = self.sim.variables.variables.get(self.variable)
        if var is None:
            raise DeckError.at(self.sim.current_span, f"Variable name '{self.variable}' for fix adapt does not exist")
        try:
            value = self.sim.variables.evaluate(self.variable, self.sim, per_atom=var.style == "atom")
        except VariableError as exc:  # reported at the run line that evaluated it
            raise DeckError.at(self.sim.current_span, f"fix {self.id} adapt: {exc}") from None
        state = system.state
        d = np.broadcast_to(np.asarray(value, dtype=np.float64), (state.n,)).tolist()
        radius, rmass = state.radius, state.rmass
        for i in np.nonzero(system.group_mask(self.group))[0].tolist():
            diameter = d[i] * (2.0 * radius[i]) if self.scale else d[i]
            density = datafile.sphere_density(radius[i], rmass[i])
            radius[i] = 0.5 * diameter
            rmass[i] = datafile.sphere_mass(radius[i], density)


def _fix_adapt(sim, cmd, fid, group):
    _need(cmd, 6, "fix ID group adapt N atom diameter v_name")
    every = _int(cmd.args[3], "adapt interval")
    if every < 0:
        raise DeckError.at(cmd.args[3].span, "Illegal fix adapt command: N must be >= 0")
    rest = cmd.args[4:]
    variable, scale, k = None, False, 0
    while k < len(rest):
        key = rest[k].text
        if key == "atom":
            _need(cmd, 4 + k + 3, "atom diameter v_name")
            _choice(rest[k + 1], ("diameter",), "fix adapt atom attribute")
            ref = rest[k + 2]
            if not ref.text.startswith("v_"):
                raise DeckError.at(ref.span, "fix adapt atom diameter needs a variable, v_name")
            if ref.text[2:] not in sim.variables:
                raise DeckError.at(ref.span, f"Variable name '{ref.text[2:]}' for fix adapt does not exist")
            variable = ref.text[2:]
            k += 3
        elif key == "pair":
            raise DeckError.at(rest[k].span, "fix adapt pair is not supported (only atom diameter)")
        elif key in ("scale", "reset"):
            _need(cmd, 4 + k + 2, f"{key} yes|no")
            flag = _yes_no(rest[k + 1], key)
            scale = flag if key == "scale" else scale
            k += 2
        else:
            raise DeckError.at(rest[k].span, f"unknown fix adapt keyword '{key}' (atom, scale, reset)")
    if variable is None:
        raise DeckError.at(cmd.span, "fix adapt needs 'atom diameter v_name'")
    return FixAdapt(sim, fid, group, every, variable, scale)


def _fix_multisphere(sim, cmd, fid, group):
    """`fix ID group multisphere`: one per deck; 3.8's keywords (allow_group_and_set,
    allow_heatsource, CAddRhoFluid) concern coupling and are not supported."""
    from pyliggghts.engine.multisphere import FixMultisphere, find_clumps

    if len(cmd.args) > 3:
        raise DeckError.at(cmd.args[3].span, f"not supported yet: fix multisphere keyword '{cmd.args[3].text}'")
    if find_clumps(sim.system) is not None:
        raise DeckError.at(cmd.args[2].span, "Fix multisphere: only one fix multisphere is supported")
    return FixMultisphere(fid, group)


# The one fix-style table: style → builder(sim, cmd, fid, group) -> Fix (engine/fix.py). A new
# fix is its class plus one line here.
FIX_STYLES = {
    "adapt": _fix_adapt,
    "nve/sphere": _fix_nve_sphere,
    "gravity": _fix_gravity,
    "freeze": _fix_freeze,
    "wall/reflect": _fix_wall_reflect,
    "wall/gran": _fix_wall_gran,
    **{style: fix_mesh_surface for style in MESH_STYLES},
    "massflow/mesh": fix_massflow_mesh,
    "property/global": _fix_property_global,
    "property/atom": heat.fix_property_atom,
    "heat/gran": heat.fix_heat_gran,
    "heat/gran/conduction": heat.fix_heat_gran,
    "check/timestep/gran": make_check_timestep,
    "move/mesh": fix_move_mesh,
    # addforce, setforce, aveforce, lineforce, planeforce, viscous, spring, spring/self, buoyancy,
    # momentum, nve/limit, nve/noforce, move (motion/styles.py)
    **MOTION_STYLES,
    "multisphere": _fix_multisphere,
    # particle templates, distributions, insert/pack, insert/rate/region, insert/stream (pyliggghts.insert)
    **{style: _fix_insertion for style in INSERT_CONSTRUCTORS},
    # LIGGGHTS 2.x wall styles (wall/gran/hertz/history, ...): config.validate translates them
    **{style: _fix_wall_gran for style in LEGACY_WALL_STYLES},
}


@handler("unfix")
def do_unfix(sim, cmd):
    fid = _word(cmd, 0, "unfix ID").text
    ids = [f.id for f in sim.system.fixes]
    if fid not in ids:
        raise DeckError.at(cmd.args[0].span, f"Could not find fix ID to delete ('{fid}'){did_you_mean(fid, ids)}")
    if fid in sim.system.meshes and any(fid in getattr(d, "mesh_ids", ()) for d in sim.dumps.values()):
        style = next(f.style for f in sim.system.fixes if f.id == fid)
        raise DeckError.at(cmd.args[0].span, f"Fix {style} (id {fid}): can not unfix while dump "
                                             "command is active on mesh")
    # 3.8 checks the dumps first, then the movers (FixMeshSurface::pre_delete, FixMesh::pre_delete)
    move_mesh_unfix_checks(sim, fid, cmd.span)
    if any(f.id == fid and getattr(f, "style", "") == "multisphere" for f in sim.system.fixes):
        raise DeckError.at(cmd.args[0].span, f"Fix multisphere (id {fid}): this fix may not be unfixed as it holds "
                                             "all the internal data for multi-spheres")
    for f in sim.system.fixes:
        if f.id == fid and hasattr(f, "detach"):  # its per-atom arrays go with it
            f.detach(sim.system.state)
    sim.system.fixes[:] = [f for f in sim.system.fixes if f.id != fid]
    sim.system.meshes.pop(fid, None)
    if isinstance(sim.insert_objects.get(fid), InsertStream):
        forget_release_data(sim.system)
    sim.insert_objects.pop(fid, None)
    name = sim.property_fix_ids.pop(fid, None)
    if name is not None:
        sim.properties.pop(name, None)


REDUCE_INPUTS = ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz")
COMPUTE_STYLES = ("com", "contact/atom", "contact/atom/gran", "coord/atom", "displace/atom", "erotate/multisphere", "erotate/sphere", "erotate/sphere/atom", "ke",
                  "ke/atom", "ke/multisphere", "msd", "pair/gran/local", "property/atom", "property/local", "reduce",
                  "stress/atom", "temp", "wall/gran/local")
PER_ATOM_COMPUTES = ("contact/atom", "contact/atom/gran", "coord/atom", "displace/atom", "erotate/sphere/atom", "ke/atom", "property/atom",
                     "stress/atom", *local.LOCAL_COMPUTES)
VECTOR_LENGTH = {"temp": 6, "com": 3, "msd": 4}  # computes with a global vector, its length
CLUMP_COMPUTES = ("erotate/multisphere", "ke/multisphere")  # need a fix multisphere, take no arguments
PROPERTY_ATOM = ("id", "type", "mass", "x", "y", "z", "xu", "yu", "zu", "vx", "vy", "vz", "fx", "fy", "fz",
                 "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz", "radius", "diameter", "density",
                 "ix", "iy", "iz", "angmomx", "angmomy", "angmomz")


@handler("compute")
def do_compute(sim, cmd):
    _need(cmd, 3, "compute ID group style args")
    cid = cmd.args[0].text
    group = _group(sim, cmd.args[1])
    style = cmd.args[2].text
    if style not in COMPUTE_STYLES:
        raise style_problem("compute", style, cmd.args[2].span, COMPUTE_STYLES)
    args = tuple(a.text for a in cmd.args[3:])
    if cid in sim.computes:
        raise DeckError.at(cmd.args[0].span, f"Reuse of compute ID '{cid}'")
    if style == "temp" and args and args[0] == "update_on_run_end":
        if len(args) < 2:
            raise DeckError.at(cmd.args[3].span, "Not enough arguments for keyword 'update_on_run_end'")
        _choice(cmd.args[4], ("yes", "no"), "update_on_run_end value")
        args = args[2:]
    if style == "temp" and args:
        raise DeckError.at(cmd.args[len(cmd.args) - len(args)].span, "Illegal compute temp command "
                                                                     "(compute ID group temp takes no arguments)")
    if style in ("ke/atom", "erotate/sphere/atom", "com", "displace/atom") and args:
        raise DeckError.at(cmd.args[3].span, f"Illegal compute {style} command (it takes no arguments)")
    if style == "msd":
        _msd_options(cmd)
    if style in ("contact/atom", "contact/atom/gran"):
        _contact_skin(cmd)
    options = _coord_options(sim, cmd) if style == "coord/atom" else None
    if style in ("pair/gran/local", "wall/gran/local"):
        options = local.pair_local_keywords(sim, cmd)
    elif style == "stress/atom":
        options = local.stress_flags(cmd)
    elif style == "property/local":
        options = local.property_local_kind(cmd)
    if style in CLUMP_COMPUTES:
        from pyliggghts.engine.multisphere import find_clumps

        if args:
            raise DeckError.at(cmd.args[3].span, f"Compute {style} (id {cid}): takes no arguments")
        if find_clumps(sim.system) is None:
            raise DeckError.at(cmd.args[2].span, f"Compute {style} (id {cid}): fix multisphere does not exist")
    if style == "property/atom":
        if not args:
            raise DeckError.at(cmd.span, "compute property/atom needs at least one attribute")
        for w in cmd.args[3:]:
            _choice(w, PROPERTY_ATOM, "property/atom attribute")
    if style == "reduce":
        if len(args) < 2:
            raise DeckError.at(cmd.span, "compute reduce needs a mode and at least one input")
        if cmd.args[3].text in ("sumsq", "avesq"):  # later LAMMPS modes: "Illegal compute reduce command" [obs]
            raise DeckError.at(cmd.args[3].span, f"Illegal compute reduce command: LIGGGHTS 3.8 has no "
                                                 f"'{cmd.args[3].text}' mode (sum, min, max or ave)")
        _choice(cmd.args[3], ("sum", "min", "max", "ave"), "reduce mode")
        for w in cmd.args[4:]:
            if not w.text.startswith(("c_", "f_", "v_")):
                _choice(w, REDUCE_INPUTS, "compute reduce input")
    comp = Compute(cid, group, style, args, cmd.span, options=options)
    if style in ("displace/atom", "msd"):
        _store_reference(sim, comp)
    sim.computes[cid] = comp


def _msd_options(cmd) -> None:
    rest = cmd.args[3:]
    for k in range(0, len(rest), 2):
        if rest[k].text != "com":
            raise DeckError.at(rest[k].span, "Illegal compute msd command (the only keyword is 'com yes|no')")
        if k + 1 >= len(rest):
            raise DeckError.at(rest[k].span, "Illegal compute msd command ('com' needs yes or no)")
        _choice(rest[k + 1], ("yes", "no"), "compute msd com value")


def _contact_skin(cmd) -> float:
    """contact/atom's optional `skin value` (0 without it)."""
    rest = cmd.args[3:]
    if not rest:
        return 0.0
    if rest[0].text != "skin":
        raise DeckError.at(rest[0].span, "Illegal compute contact/atom command, expecting keyword 'skin'")
    if len(rest) != 2:
        raise DeckError.at(rest[0].span, "Illegal compute contact/atom command (skin takes one value)")
    return _float(None, rest[1], "contact/atom skin")


def _coord_options(sim, cmd) -> tuple[float, list[tuple[int, int]], bool]:
    """coord/atom's `cutoff [mix yes|no | typerange ...]`: (cutoff, type ranges, mix)."""
    rest = cmd.args[3:]
    if not rest:
        raise DeckError.at(cmd.span, "Illegal compute coord/atom command (it needs a cutoff)")
    cutoff = _float(sim, rest[0], "coord/atom cutoff")
    n_types = sim.system.n_types
    if len(rest) == 1:
        return cutoff, [(1, n_types)], False
    if len(rest) == 3 and rest[1].text == "mix":
        return cutoff, [(1, n_types)], _choice(rest[2], ("yes", "no"), "coord/atom mix value") == "yes"
    ranges = []
    for w in rest[1:]:
        lo, hi = _type_range(w, n_types)
        if lo < 1 or hi > n_types or lo > hi:
            raise DeckError.at(w.span, "Illegal compute coord/atom command (type range out of bounds)")
        ranges.append((lo, hi))
    return cutoff, ranges, False


def _reference_name(comp) -> str:
    return comp.id + "_COMPUTE_STORE"


def _store_reference(sim, comp) -> None:
    """The group's unwrapped positions now (0 for the others), kept per atom so they follow
    the atoms as LIGGGHTS's fix STORE does; msd with `com yes` keeps them relative to the
    centre of mass."""
    s = sim.system
    if s.domain is None:
        raise DeckError.at(comp.span, f"Compute {comp.style} command before simulation box is defined")
    state = s.state
    chosen = s.group_mask(comp.group)
    prd = s.domain.hi - s.domain.lo
    reference = np.where(chosen[:, None], displacement.unwrapped(state.x, state.image, prd), 0.0)
    if comp.style == "msd" and _msd_com(comp):
        cm = displacement.centre_of_mass(state.x, state.image, prd, state.rmass, chosen,
                                         displacement.group_mass(state.rmass, chosen))
        reference[chosen] -= cm
    name = _reference_name(comp)
    state.add_property(name, np.zeros(3))
    state.arrays[name][: state.n] = reference


def _msd_com(comp) -> bool:
    com = False
    for k in range(0, len(comp.args), 2):
        com = comp.args[k + 1] == "yes"
    return com


@handler("uncompute")
def do_uncompute(sim, cmd):
    cid = _word(cmd, 0, "uncompute ID").text
    if cid not in sim.computes:
        raise DeckError.at(cmd.args[0].span, f"Could not find compute ID '{cid}' to delete")
    comp = sim.computes.pop(cid)
    if comp.style in ("displace/atom", "msd"):
        sim.system.state.drop_property(_reference_name(comp))


def during_run(sim) -> bool:
    """True inside a run (LIGGGHTS's whichflag), thermo rows included: the setup row clears
    in_run for its cpu cell, but a thermo row is always part of a run."""
    return sim.in_run or sim.in_thermo_row


def temperature_dof(sim, comp) -> float:
    """dimension·N − (extra + fix dof) of a compute temp: N the group's atom count at the last
    run setup, or now when `dynamic yes` (no pyliggghts fix removes degrees of freedom)."""
    s = sim.system
    natoms = comp.natoms if comp.natoms is not None and not comp.dynamic else \
        int(s.group_mask(comp.group).sum())
    extra = s.dimension if comp.extra_dof is None else comp.extra_dof
    return float(s.dimension * natoms) - float(extra)


def compute_init_warnings(sim) -> list[str]:
    """The warnings of the computes' init at a run: each contact/atom warns when there are
    several (3.8 counts the style by name, so contact/atom/gran is not counted)."""
    lines = []
    for style, where in (("contact/atom", "./src/compute_contact_atom.cpp:120"),
                         ("coord/atom", "./src/compute_coord_atom.cpp:166")):
        count = sum(comp.style == style for comp in sim.computes.values())
        if count > 1:
            lines += [logout.warning_line(f"More than one compute {style}", where)] * count
    return lines


def setup_computes(sim) -> None:
    """What a run's setup does to the computes: temp and msd count their group's atoms, com
    and msd weigh them."""
    for comp in sim.computes.values():
        if comp.style in ("temp", "msd"):
            comp.natoms = int(sim.system.group_mask(comp.group).sum())
        if comp.style in ("com", "msd"):
            comp.masstotal = displacement.group_mass(sim.system.state.rmass, sim.system.group_mask(comp.group))


def compute_vector(sim, comp) -> tuple[np.ndarray, bool]:
    """The global vector of a compute with one besides its scalar (temp: the kinetic energy
    tensor Σ m·v_a·v_b · mvv2e, extensive); kept per step as scalars are."""
    key = comp.id + "[]"
    step = sim.system.step
    kept = sim.compute_invoked.get(key)
    if not during_run(sim) and kept is not None and kept[0] is comp and kept[1] == step:
        return kept[2], kept[3]
    state = sim.system.state
    if comp.style == "temp":
        value = thermomod.group_ke_tensor(state.v, state.rmass, state.mask, 1 << sim.system.groups[comp.group],
                                          sim.system.units)
        extensive = True
    else:
        value, extensive = _motion_vector(sim, comp), False
    if during_run(sim):
        sim.compute_invoked[key] = (comp, step, value, extensive)
    return value, extensive


def _motion_vector(sim, comp) -> np.ndarray:
    """com: the group's centre of mass, unwrapped; msd: its mean squared displacement from the
    reference (less the centre of mass with `com yes`). Intensive, as in 3.8."""
    s = sim.system
    state = s.state
    chosen = s.group_mask(comp.group)
    prd = s.domain.hi - s.domain.lo
    masstotal = comp.masstotal if comp.masstotal is not None else displacement.group_mass(state.rmass, chosen)
    if comp.style == "com":
        return displacement.centre_of_mass(state.x, state.image, prd, state.rmass, chosen, masstotal)
    cm = displacement.centre_of_mass(state.x, state.image, prd, state.rmass, chosen, masstotal) \
        if _msd_com(comp) else np.zeros(3)
    count = comp.natoms if comp.natoms is not None else int(chosen.sum())
    reference = getattr(state, _reference_name(comp))
    return displacement.mean_squared_displacement(state.x, state.image, prd, reference, chosen, cm, count)


def has_vector(comp) -> bool:
    """Does c_ID[i] index the compute's own global vector (not a reduce list)?"""
    return comp.style in VECTOR_LENGTH


def compute_scalar_or_vector(sim, comp, per_atom: bool):
    """(value, extensive): a float, a 1-d vector, or per-atom array[n] / array[n, k].

    A global value computed in a run is kept with its step: between runs LIGGGHTS reads the
    compute's stored result, so after `velocity set` a formula still sees the last run's value
    [obs]. Not current (another step, never invoked), 3.8 stops with "Compute used in variable
    between runs is not current" unless `compute_modify ID update_on_run_end yes`; that flag is
    not kept by the compute_modify handler, so such a value is computed now instead.
    """
    step = sim.system.step
    if not during_run(sim):
        kept = sim.compute_invoked.get(comp.id)
        if kept is not None and kept[0] is comp and kept[1] == step:
            return kept[2], kept[3]
        return _compute_now(sim, comp, per_atom)
    value, extensive = _compute_now(sim, comp, per_atom)
    if comp.style not in PER_ATOM_COMPUTES:  # per-atom arrays are not kept (atoms may come and go)
        sim.compute_invoked[comp.id] = (comp, step, value, extensive)
    return value, extensive


def _compute_now(sim, comp, per_atom: bool):
    from pyliggghts.output.reductions import ordered_sum, spin_sum_masked  # numba: only when computed

    from pyliggghts.engine.multisphere import find_clumps

    state = sim.system.state
    mask = sim.system.group_mask(comp.group)
    clumps = find_clumps(sim.system)
    # clump members are not spheres of their own to compute ke and erotate/sphere
    atom_mask = state.mask if clumps is None else clumps.free_mask(state)
    if comp.style == "ke/multisphere":  # ½·mvv2e·Σ M|vcm|² over every body (the group plays no part)
        return clumps.kinetic_energy(thermomod.MVV2E.get(sim.system.units, 1.0)), True
    if comp.style == "erotate/multisphere":  # ½·Σ I·ω_body², no unit factor (as 3.8)
        return clumps.rotational_energy(), True
    if comp.style == "erotate/sphere":
        groupbit = np.int32(1 << sim.system.groups[comp.group])
        total = spin_sum_masked(np.ascontiguousarray(state.omega, dtype=np.float64),
                                np.ascontiguousarray(state.radius, dtype=np.float64),
                                np.ascontiguousarray(state.rmass, dtype=np.float64),
                                np.ascontiguousarray(atom_mask, dtype=np.int32), groupbit)
        return total * (0.5 * thermomod.MVV2E.get(sim.system.units, 1.0) * 0.4), True
    if comp.style == "temp":  # intensive
        return thermomod.group_temperature(state.v, state.rmass, state.mask, 1 << sim.system.groups[comp.group],
                                           temperature_dof(sim, comp), sim.system.units), False
    if comp.style == "ke":  # the thermo ke sum over the group's atoms, local order (numba)
        groupbit = 1 << sim.system.groups[comp.group]
        ke = thermomod.group_ke(state.v, state.rmass, atom_mask, groupbit, sim.system.units)
        if clumps is not None:  # every body, whatever the group (3.8's compute ke)
            ke += clumps.kinetic_energy(thermomod.MVV2E.get(sim.system.units, 1.0))
        return ke, True
    if comp.style in ("ke/atom", "erotate/sphere/atom"):
        return _energy_per_atom(sim, comp, atom_mask), False
    if comp.style == "displace/atom":
        prd = sim.system.domain.hi - sim.system.domain.lo
        return displacement.displacement_rows(state.x, state.image, prd, getattr(state, _reference_name(comp)),
                                              mask), False
    if comp.style in ("contact/atom", "contact/atom/gran"):
        if sim.system.pair is None:
            raise DeckError.at(comp.span, "Compute contact/atom requires a pair style be defined")
        d = sim.system.domain
        skin = float(comp.args[1]) if comp.args else 0.0
        touching_too = comp.style == "contact/atom/gran" and history_size(sim.system.pair) > 0
        rs = sim.system.run_state
        if rs.first is not None and len(rs.first) == state.n + 1:  # the run's list (and touch flags)
            ntotal = state.n + len(rs.ghost_owner)
            return displacement.listed_contact_counts(state.arrays["x"][:ntotal], state.arrays["radius"][:ntotal],
                                                      state.n, rs.first, rs.neighbors, mask, skin,
                                                      rs.touch if touching_too else None), False
        return displacement.contact_counts(state.x, state.radius, mask, d.hi - d.lo, d.periodic, skin,
                                           touching_too), False
    if comp.style == "coord/atom":
        return _coordination(sim, comp, mask), False
    if comp.style == "stress/atom":
        return local.stress_value(sim, comp), False
    if comp.style in local.LOCAL_COMPUTES:
        return local.local_value(sim, comp), False
    if comp.style in VECTOR_LENGTH:  # c_ID without an index names no scalar
        raise DeckError.at(sim.current_span, f"Compute {comp.id} ({comp.style}) computes a global vector: "
                                             f"use c_{comp.id}[1..{VECTOR_LENGTH[comp.style]}]")
    if comp.style == "property/atom":
        cols = []
        for name in comp.args:
            col = np.asarray(dumpmod.atom_column(state, sim.system.domain, name), dtype=np.float64)
            cols.append(np.where(mask, col, 0.0))
        return (cols[0] if len(cols) == 1 else np.stack(cols, axis=1)), False
    # reduce
    mode = comp.args[0]
    values = []
    for ref in comp.args[1:]:
        values.append(_reduce_input(sim, ref)[mask])
    out = []
    for vals in values:
        if mode in ("sum", "ave"):
            acc = ordered_sum(np.ascontiguousarray(vals, dtype=np.float64))
            if mode == "ave":
                acc = acc / len(vals) if len(vals) else 0.0
            out.append(acc)
        elif mode == "min":
            out.append(float(vals.min()) if len(vals) else 1e20)
        else:
            out.append(float(vals.max()) if len(vals) else -1e20)
    extensive = mode == "sum"
    return (out[0] if len(out) == 1 else np.array(out)), extensive


def _coordination(sim, comp, mask) -> np.ndarray:
    s = sim.system
    if s.pair is None:
        raise DeckError.at(comp.span, "Compute coord/atom requires a pair style be defined")
    cutoff, ranges, mix = comp.options
    reach = s.run_state.cutneighmax
    if reach > 0.0 and cutoff > reach:
        raise DeckError.at(comp.span, "Compute coord/atom cutoff is longer than neigh cutoff")
    state = s.state
    counts = displacement.coordination_counts(state.x, state.type + 1, mask, s.domain.hi - s.domain.lo,
                                              s.domain.periodic, cutoff * cutoff, ranges, mix)
    return counts[:, 0] if len(ranges) == 1 else counts


def _energy_per_atom(sim, comp, atom_mask) -> np.ndarray:
    """ke/atom: ½·mvv2e·m·|v|²; erotate/sphere/atom: |ω|²·r·r·m·(½·mvv2e·0.4), in 3.8's
    operation order; 0 outside the group and for clump members."""
    state = sim.system.state
    n = state.n
    chosen = (atom_mask[:n] & np.int32(1 << sim.system.groups[comp.group])) != 0
    mvv2e = thermomod.MVV2E.get(sim.system.units, 1.0)
    m = state.rmass[:n]
    if comp.style == "ke/atom":
        v = state.v[:n]
        value = 0.5 * mvv2e * m * (v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2])
    else:
        w, r = state.omega[:n], state.radius[:n]
        value = (w[:, 0] * w[:, 0] + w[:, 1] * w[:, 1] + w[:, 2] * w[:, 2]) * r * r * m
        value *= 0.5 * mvv2e * 0.4
    return np.where(chosen, value, 0.0)


def _reduce_input(sim, ref: str) -> np.ndarray:
    state = sim.system.state
    base, index = ref, None
    if "[" in ref and ref.endswith("]"):
        base, index = ref[:-1].split("[", 1)
        index = int(index)
    if base.startswith("f_"):  # a per-atom fix with values every N steps (fix ave/atom) only then
        fix = next((f for f in sim.system.fixes if f.id == base[2:]), None)
        freq = getattr(fix, "peratom_freq", 1)
        if freq > 1 and sim.system.step % freq:
            raise DeckError.at(sim.current_span, f"Fix used in compute reduce not computed at compatible time "
                                                 f"(fix {fix.id} every {freq} steps, now step {sim.system.step})")
    if base.startswith(("c_", "v_", "f_")):
        return np.asarray(reference_value(sim, base, index, True), dtype=np.float64)
    col = dumpmod.atom_column(state, sim.system.domain, ref)
    if col is None:
        raise DeckError.at(sim.current_span, f"compute reduce: unknown input '{ref}'")
    return np.asarray(col, dtype=np.float64)


def reference_value(sim, ref: str, index: int | None, per_atom: bool):
    """Value of c_ID[/index], f_ID or v_name for formulas, thermo and dumps."""
    kind, name = ref[:2], ref[2:]
    if kind == "v_":
        return sim.variables.evaluate(name, sim, per_atom=per_atom)
    if isinstance(index, tuple):
        return _array_element(sim, kind, name, index)
    if kind == "f_":
        fix = next((f for f in sim.system.fixes if f.id == name), None)
        if hasattr(fix, "per_atom"):
            if not per_atom:
                raise VariableError(f"fix '{name}' computes per-atom values: reduce them with compute reduce")
            try:
                return fix.per_atom(sim.system.state, index)
            except ValueError as exc:
                raise VariableError(str(exc)) from None
        if index is None and hasattr(fix, "state_scalar"):
            try:
                return fix.state_scalar(sim.system)
            except ValueError as exc:
                raise VariableError(str(exc)) from None
        scalar = getattr(fix, "global_scalar", None)
        if index is None and scalar is not None and scalar() is not None:
            return scalar()
        vector = fix.global_vector() if fix is not None else None
        if vector is None:
            raise VariableError(f"fix reference '{ref}' is not supported (no fix provides a value)")
        if index is None or not 1 <= index <= len(vector):
            raise VariableError(f"fix '{name}' computes a {len(vector)}-vector: use f_{name}[1..{len(vector)}]")
        return float(vector[index - 1])
    comp = sim.computes.get(name)
    if comp is None:
        raise VariableError(f"Could not find compute ID '{name}'")
    if index is not None and has_vector(comp):
        vector, _ = compute_vector(sim, comp)
        if not 1 <= index <= len(vector):
            raise VariableError(f"Variable formula compute vector is accessed out-of-range ('c_{name}[{index}]')")
        return float(vector[index - 1])
    value, _ = compute_scalar_or_vector(sim, comp, per_atom)
    value = np.asarray(value) if not isinstance(value, float) else value
    if index is not None:
        if isinstance(value, float):
            raise VariableError(f"compute '{name}' has no vector to index")
        if value.ndim == 2:
            return value[:, index - 1]
        return float(value[index - 1]) if value.ndim == 1 and comp.style == "reduce" else value
    return value


def _array_element(sim, kind: str, name: str, index: tuple[int, int]) -> float:
    """c_ID[i][j] / f_ID[i][j]: element (i, j) of a fix's global array (fix ave/spatial,
    ave/histo); 3.8 checks the row against the array's rows, the column against its columns."""
    i, j = index
    fix = next((f for f in sim.system.fixes if f.id == name), None) if kind == "f_" else None
    rows_cols = getattr(fix, "global_array_size", None)
    if rows_cols is None:
        what = "compute" if kind == "c_" else "fix"
        if kind == "c_" and name not in sim.computes or kind == "f_" and fix is None:
            raise VariableError(f"Invalid {what} ID '{name}' in variable formula")
        raise VariableError(f"Mismatched {what} in variable formula ('{kind}{name}[{i}][{j}]': it has no global "
                            "array)")
    rows, cols = rows_cols()
    if not 1 <= i <= rows or not 1 <= j <= cols:
        raise VariableError(f"Variable formula fix array is accessed out-of-range ('f_{name}[{i}][{j}]')")
    return float(fix.global_array(i, j))
