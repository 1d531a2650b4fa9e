"""`read_restart` of a restart file written by LIGGGHTS 3.8 (io/liggghts_restart.py reads it).

The file sets, as LIGGGHTS's read_restart does: units (only where they differ, so an earlier
`timestep` stays), step, dimension, boundaries, atom style, box, type count, group names and
the atoms in the file's order with their masks. The deck defines the rest again; each fix
takes the state stored under its id and style when it is created (`claim_*`), with LIGGGHTS's
"Resetting ... state" lines: wall/gran's per-atom history, the pair's contact history (at the
first run), templates', distributions' and insertion fixes' generators and counters,
insert/stream's release data, mesh fixes (checked equal to their file). As in LIGGGHTS, the
state is gone after the first run's setup, and state no fix takes is ignored.
"""

from __future__ import annotations

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.state import Domain
from pyliggghts.insert.distribution import Distribution
from pyliggghts.insert.stream import RELEASE_WIDTH, InsertStream, release_array, rescale_release_steps
from pyliggghts.insert.templates import ParticleTemplate
from pyliggghts.interp.words import DEFAULT_DT, DEFAULT_SKIN
from pyliggghts.io import liggghts_restart as fmt
from pyliggghts.output.log import warning_line


def _resetting(sim, part: str, fix_id: str, style: str) -> None:
    sim.out.both(f"Resetting {part} state of Fix {fix_id} Style {style} from restart file info\n")


def read_liggghts(sim, path: str, span) -> None:
    try:
        data = fmt.read_liggghts_restart(path)
    except fmt.LiggghtsRestartError as exc:
        raise DeckError.at(span, str(exc)) from None
    if data.units not in DEFAULT_DT:
        raise DeckError.at(span, f"LIGGGHTS restart file {path}: unknown units '{data.units}'")
    sim.out.screen_only(f"Reading restart file ...\nversion {fmt.major_minor(data.version)}\n")
    for line in _header_warnings(sim, data):
        sim.out.both(line)
    s = sim.system
    if data.units != s.units:
        s.units = data.units
        if not sim.dt_set:
            s.dt = DEFAULT_DT[data.units]
        s.neighbor.skin = DEFAULT_SKIN[data.units]
    s.step, s.dimension, s.atom_style, s.n_types = data.step, data.dimension, data.atom_style, data.ntypes
    sim.boundary = data.boundary
    s.domain = Domain(data.lo.copy(), data.hi.copy(), data.boundary)
    s.groups = {name: bit for bit, name in enumerate(data.groups) if name is not None}
    sim.out.both("  orthogonal box = (%g %g %g) to (%g %g %g)\n" % (*data.lo, *data.hi))
    sim.out.both("  1 by 1 by 1 MPI processor grid\n")
    sl = s.state.append(data.natoms, exact=True)
    for name in ("x", "tag", "mask", "image", "v", "radius", "rmass", "density", "omega"):
        s.state.arrays[name][sl] = getattr(data, name)
    s.state.arrays["type"][sl] = data.type - 1
    sim.out.both("  %d atoms\n" % data.natoms)
    sim.foreign_restart = fmt.PendingRestart(data)


def _header_warnings(sim, data: fmt.LiggghtsRestart) -> list[str]:
    """LIGGGHTS's warnings while reading the header (one process reads; newton pair stays the
    deck's, the boundaries become the file's)."""
    where = "./src/read_restart.cpp"
    lines = []
    if data.nprocs != 1:
        lines.append(warning_line("Restart file used different # of processors", f"{where}:574"))
    newton_pair = 1 if sim.system.newton else 0
    if newton_pair != 1 and data.newton_pair != newton_pair:
        lines.append(warning_line("Restart file used different newton pair setting, using input script value",
                                  f"{where}:597"))
    if any(side != "p" for axis in sim.boundary for side in axis) and tuple(sim.boundary) != data.boundary:
        lines.append(warning_line("Restart file used different boundary settings, using restart file values",
                                  f"{where}:645"))
    return lines


def _property_atom(sim, fid: str, width: int, span) -> np.ndarray | None:
    """The per-atom rows of a fix property/atom the fix being created owns (LIGGGHTS checks
    its global state, the number of values, against the new fix)."""
    pending = sim.foreign_restart
    record = pending.take(fid, "property/atom", "global")
    bad = DeckError.at(span, f"Fix property/atom (id {fid}): restarted fix has incompatible data size")
    if record is not None:
        _resetting(sim, "global", fid, "property/atom")
        if record.values[:1].tolist() != [width]:
            raise bad
    peratom = pending.take(fid, "property/atom", "peratom")
    if peratom is None:
        return None
    _resetting(sim, "per-atom", fid, "property/atom")
    rows = fmt.fixed_width_rows(peratom, width)
    if rows is None:
        raise bad
    return rows


def claim_wall(sim, fix, history_size: int, span) -> None:
    """A primitive wall/gran with history: its history (fix property/atom history_<id>)."""
    if history_size:
        rows = _property_atom(sim, f"history_{fix.id}", history_size, span)
        if rows is not None:
            sim.system.run_state.wall_store[fix.id] = (sim.foreign_restart.data.tag.copy(), rows)


def claim_pair_history(sim, history_size: int) -> None:
    """At the first run's setup: the pair's contact history as the engine's tag-keyed store."""
    pending = sim.foreign_restart
    if sim.system.pair is None and pending.data.pair_style is not None:
        raise DeckError.at(sim.current_span, f"not supported yet: a run with the pair style restored from "
                                             f"{pending.data.path} (contact model hash {pending.data.pair_hash}); "
                                             f"give pair_style and pair_coeff again after read_restart")
    if history_size == 0 or sim.system.pair is None:
        return
    record = pending.take("contacthistory", "contacthistory", "global")
    if record is not None:
        _resetting(sim, "global", "contacthistory", "contacthistory")
        if record.values[:1].tolist() != [history_size]:
            raise DeckError.at(sim.current_span, "Fix contacthistory (id contacthistory): saved simulation state "
                                                 "used different contact history model - can not restart")
    peratom = pending.take("contacthistory", "contacthistory", "peratom")
    if peratom is not None:
        _resetting(sim, "per-atom", "contacthistory", "contacthistory")
        try:
            store = fmt.contact_history_store(pending.data, peratom, history_size)
        except fmt.LiggghtsRestartError as exc:
            raise DeckError.at(sim.current_span, str(exc)) from None
        sim.system.run_state.store, sim.system.run_state.list_tags = store, None


def claim_insertion(sim, obj) -> None:
    """Templates, distributions and insertion fixes: generators reset to the stored states (a
    cached Gaussian deviate dropped, as RanPark::reset does) and an inserter's counters."""
    style = ("particletemplate/sphere" if isinstance(obj, ParticleTemplate) else
             "particledistribution/discrete" if isinstance(obj, Distribution) else getattr(obj, "style", ""))
    record = sim.foreign_restart.take(obj.id, style, "global")
    if record is None:
        return
    _resetting(sim, "global", obj.id, style)
    state = fmt.insertion_state(style, record.values)
    if state is None:
        raise DeckError.at(sim.current_span, f"Fix {style} (id {obj.id}): its state in the LIGGGHTS restart file "
                                             f"does not fit (edited, or from another version?)")
    obj.rng.reset(state["seed"])
    if "n_inserted" in state:
        obj.n_inserted, obj.mass_inserted = state["n_inserted"], state["mass_inserted"]
        # a next step of 0 (the insertion was done) keeps the new fix's schedule: 3.8 inserts
        # again at its first step (the step after read_restart, or `start`)
        if isinstance(obj, InsertStream):
            obj.first_step = state["first_step"]
            if state["next_step"] != 0:
                obj.next_step = state["next_step"]
        elif state["next_step"] != 0:
            obj.first_step = state["first_step"]
    if isinstance(obj, InsertStream):
        rows = _property_atom(sim, "release_fix_insert_stream", RELEASE_WIDTH, sim.current_span)
        if rows is not None:
            st = sim.system.state
            hit, found = fmt.rows_for_tags(sim.foreign_restart.data.tag, rows, st.tag)
            release = release_array(st)
            release[: st.n][hit] = found
            rescale_release_steps(release[: st.n], st.x, sim.system.step, sim.system.dt)


def claim_mesh(sim, fid: str, style: str, file_name: str, nodes: np.ndarray, span) -> None:
    """LIGGGHTS reads the mesh file again and takes the triangles from the restart file;
    pyliggghts keeps those of the file after checking they are the stored ones bit for bit."""
    record = sim.foreign_restart.take(fid, style, "global")
    if record is None:
        return
    sim.out.both(f"INFO: mesh file ({file_name}) is required, but data will be taken from restart file "
                 f"(./src/fix_mesh.cpp:417)\n")
    _resetting(sim, "global", fid, style)
    stored = fmt.stored_triangles(record.values)
    if stored is None:
        raise DeckError.at(span, f"not supported yet: the state of fix {fid} ({style}) in the LIGGGHTS restart file "
                                 f"(its elements carry more than their nodes and ID)")
    if stored.shape != nodes.shape or not np.array_equal(stored, nodes):
        raise DeckError.at(span, f"not supported yet: fix {fid}'s triangles in the LIGGGHTS restart file differ "
                                 f"from those of {file_name} (a mesh moved or changed before the restart)")


def claim_mesh_wall(sim, fix, history_size: int, span) -> None:
    """A mesh wall with history: each mesh's listed triangles and contact slots, as the
    contact state a later run of the same wall would carry (matched to the atoms by tag)."""
    from pyliggghts.walls.mesh_fixes import MeshContactState

    pending = sim.foreign_restart
    for mid in fix.meshes:
        rows = _property_atom(sim, f"n_neighs_mesh_{mid}", 1, span)
        tracker_id = f"tracker_{mid}"
        record = pending.take(tracker_id, "contacthistory/mesh", "global")
        if record is not None:
            _resetting(sim, "global", tracker_id, "contacthistory/mesh")
            if record.values[:1].tolist() != [history_size]:
                raise DeckError.at(span, f"Fix contacthistory/mesh (id {tracker_id}): saved simulation state used "
                                         f"different contact history model - can not restart")
        tracker = pending.take(tracker_id, "contacthistory/mesh", "peratom")
        if tracker is None or rows is None or history_size == 0:
            continue
        _resetting(sim, "per-atom", tracker_id, "contacthistory/mesh")
        nneighs_fix = pending.data.peratom_fix(f"n_neighs_mesh_{mid}", "property/atom")
        slots = fmt.mesh_contact_slots(pending.data, nneighs_fix, tracker, history_size)
        if slots is None:
            raise DeckError.at(span, f"LIGGGHTS restart file {pending.data.path}: the contacts of mesh {mid} "
                                     f"do not fit {history_size} history values")
        state = MeshContactState(history_size)
        state.nneighs, state.partner, state.history = slots
        state.keep = np.zeros(state.partner.shape, np.uint8)
        state.tags = pending.data.tag.copy()
        sim.system.run_state.mesh_contacts[mid] = state


def refuse_unclaimed(sim, fid: str, style: str, span) -> None:
    """A fix the deck defines again whose stored state pyliggghts does not restore (move/mesh's
    clock, massflow/mesh's counters, ...): 3.8 would continue from it, so the run is refused."""
    pending = sim.foreign_restart
    for part in ("global", "peratom"):
        if (fid, style, part) not in pending.claimed and pending.take(fid, style, part) is not None:
            raise DeckError.at(span, f"not supported yet: fix {fid} ({style}) continuing from its state in the "
                                     f"LIGGGHTS restart file {pending.data.path}")
