"""`read_restart` of a restart file written by LIGGGHTS 3.8 (io/liggghts_restart.py reads it).

What the file sets, as LIGGGHTS's read_restart does: units (only if they differ from the deck's,
so a `timestep` before stays), the step, dimension, boundaries, atom style, the box, the atom
types, group names with each atom's mask, and the atoms in the file's order (x, id, type, image
flags, v, radius, rmass, density, ω). Kept from the deck as in 3.8: newton pair, timestep,
neighbour settings, comm settings.

Everything else the deck defines again after read_restart; each fix takes the state the file
holds under its id and style when it is created (`claim_*`), printing LIGGGHTS's "Resetting
global/per-atom state" lines:

- `fix wall/gran` with history: its per-atom history (fix property/atom history_<id>);
- the pair style's contact history (fix contacthistory): at the first run's setup;
- insertion fixes (insert/stream, insert/pack, insert/rate/region), particle templates and
  distributions: their random-generator states and counters (insert/objects.restore_liggghts).

As in LIGGGHTS the stored state is dropped after the first run's setup: a fix defined later
starts afresh. State of fixes the deck does not define again is ignored, as LIGGGHTS does.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.state import Domain
from pyliggghts.insert.distribution import Distribution
from pyliggghts.insert.stream import RELEASE_WIDTH, InsertStream, release_array
from pyliggghts.insert.templates import ParticleTemplate
from pyliggghts.interp.words import DEFAULT_DT, DEFAULT_SKIN
from pyliggghts.io.liggghts_restart import LiggghtsRestart, LiggghtsRestartError, read_liggghts_restart


@dataclass
class PendingRestart:
    """A LIGGGHTS restart file read by read_restart, until the first run's setup."""

    data: LiggghtsRestart
    claimed: set = field(default_factory=set)  # (fix id, style) already handed to a fix

    def take_global(self, fix_id: str, style: str):
        if (fix_id, style, "global") in self.claimed:
            return None
        record = self.data.global_fix(fix_id, style)
        if record is not None:
            self.claimed.add((fix_id, style, "global"))
        return record

    def take_peratom(self, fix_id: str, style: str):
        if (fix_id, style, "peratom") in self.claimed:
            return None
        record = self.data.peratom_fix(fix_id, style)
        if record is not None:
            self.claimed.add((fix_id, style, "peratom"))
        return record


def _global_line(fix_id: str, style: str) -> str:
    return f"Resetting global state of Fix {fix_id} Style {style} from restart file info\n"


def _peratom_line(fix_id: str, style: str) -> str:
    return f"Resetting per-atom state of Fix {fix_id} Style {style} from restart file info\n"


def read_liggghts(sim, path: str, span) -> None:
    """The box, groups and atoms of a LIGGGHTS restart file; the rest waits in
    `sim.foreign_restart` for the fixes the deck defines."""
    try:
        data = read_liggghts_restart(path)
    except LiggghtsRestartError as exc:
        raise DeckError.at(span, str(exc)) from None
    s = sim.system
    if data.units not in DEFAULT_DT:
        raise DeckError.at(span, f"LIGGGHTS restart file {path}: unknown units '{data.units}'")
    if data.atom_style not in ("granular", "sphere"):
        raise DeckError.at(span, f"LIGGGHTS restart file {path}: atom style '{data.atom_style}' "
                                 f"(pyliggghts reads granular and sphere)")
    if data.dimension != 3:
        raise DeckError.at(span, f"LIGGGHTS restart file {path}: a {data.dimension}d simulation "
                                 f"(pyliggghts runs 3d)")
    if any(name is not None and name != "all" for name in data.groups[:1]):
        raise DeckError.at(span, f"LIGGGHTS restart file {path}: group slot 0 is not 'all'")
    sim.out.screen_only("Reading restart file ...\n")
    sim.out.screen_only(f"version {_major_minor(data.version)}\n")
    if data.units != s.units:  # LIGGGHTS resets the unit style only when it differs
        s.units = data.units
        if not sim.dt_set:
            s.dt = DEFAULT_DT[data.units]
        s.neighbor.skin = DEFAULT_SKIN[data.units]
    s.step = data.step
    s.dimension = data.dimension
    s.atom_style = data.atom_style
    sim.boundary = data.boundary
    s.domain = Domain(data.lo.copy(), data.hi.copy(), data.boundary)
    s.n_types = data.ntypes
    s.groups = {name: bit for bit, name in enumerate(data.groups) if name is not None}
    sim.out.both("  orthogonal box = (%g %g %g) to (%g %g %g)\n" % (*data.lo, *data.hi))
    sim.out.both("  1 by 1 by 1 MPI processor grid\n")
    # one process owns [lo, hi) of the box: an atom outside is not assigned
    with np.errstate(invalid="ignore"):
        inside = ((data.x >= data.lo) & (data.x < data.hi)).all(axis=1)
    if not inside.all():
        raise DeckError.at(span, f"Did not assign all atoms correctly ({int((~inside).sum())} atoms of "
                                 f"{path} lie outside its box)")
    ids, counts = np.unique(data.tag, return_counts=True)
    if len(ids) and counts.max() > 1:  # the contact histories are keyed by atom ID
        raise DeckError.at(span, f"LIGGGHTS restart file {path}: atom ID {int(ids[counts > 1][0])} appears "
                                 f"{int(counts.max())} times")
    _append_atoms(s.state, data)
    sim.out.both("  %d atoms\n" % data.natoms)
    sim.foreign_restart = PendingRestart(data)


def _major_minor(version: str) -> str:
    """"Version LIGGGHTS-PUBLIC 3.8.0, ..." -> "3 8" (what LIGGGHTS prints while reading)."""
    words = version.split(" ")
    parts = words[2].split(".") if len(words) > 2 else []
    if len(parts) >= 3 and parts[0].isdigit() and parts[1].isdigit():
        return f"{int(parts[0])} {int(parts[1])}"
    return "0 0"


def _append_atoms(state, data: LiggghtsRestart) -> None:
    n = data.natoms
    sl = state.append(n, exact=True)
    a = {k: v[sl] for k, v in state.arrays.items()}
    a["x"][:] = data.x
    a["tag"][:] = data.tag
    a["type"][:] = data.type - 1
    a["mask"][:] = data.mask
    a["image"][:] = data.image
    a["v"][:] = data.v
    a["radius"][:] = data.radius
    a["rmass"][:] = data.rmass
    a["density"][:] = data.density
    a["omega"][:] = data.omega


def claim_wall(sim, fix, history_size: int, span) -> None:
    """A primitive `fix wall/gran` with history takes its per-atom history (LIGGGHTS keeps it
    in fix property/atom history_<id>, whose global state is its number of values)."""
    pending = sim.foreign_restart
    if pending is None or history_size == 0:
        return
    fid = f"history_{fix.id}"
    record = pending.take_global(fid, "property/atom")
    if record is not None:
        sim.out.both(_global_line(fid, "property/atom"))
        values = record.values
        if len(values) < 1 or values[0] != history_size:
            raise DeckError.at(span, f"Fix property/atom (id {fid}): restarted fix has incompatible data size")
    peratom = pending.take_peratom(fid, "property/atom")
    if peratom is None:
        return
    sim.out.both(_peratom_line(fid, "property/atom"))
    rows = _fixed_width(peratom, history_size, fid, span)
    sim.system.run_state.wall_store[fix.id] = (pending.data.tag.copy(), rows)


def _fixed_width(peratom, width: int, fid: str, span) -> np.ndarray:
    if not np.all(np.diff(peratom.start) == width):
        raise DeckError.at(span, f"Fix property/atom (id {fid}): restarted fix has incompatible data size")
    return peratom.values.reshape(-1, width).copy()


def claim_pair_history(sim, history_size: int) -> None:
    """At the first run's setup: the pair's contact history (fix contacthistory) as the engine's
    tag-keyed store, each atom's partners in the file's order."""
    pending = sim.foreign_restart
    if pending is None or history_size == 0 or sim.system.pair is None:
        return
    span = sim.current_span
    record = pending.take_global("contacthistory", "contacthistory")
    if record is not None:
        sim.out.both(_global_line("contacthistory", "contacthistory"))
        values = record.values
        if len(values) < 1 or values[0] != history_size:
            raise DeckError.at(span, "Fix contacthistory (id contacthistory): saved simulation state used different "
                                     "contact history model - can not restart")
    peratom = pending.take_peratom("contacthistory", "contacthistory")
    if peratom is None:
        return
    sim.out.both(_peratom_line("contacthistory", "contacthistory"))
    sim.system.run_state.store = _pair_store(pending.data, peratom, history_size, span)
    sim.system.run_state.list_tags = None


def _pair_store(data: LiggghtsRestart, peratom, width: int, span):
    """(row_start over tags, partner tags, values) of engine/history.save_pair_history from each
    atom's record: npartner, then per partner its tag and `width` values."""
    tags = data.tag
    max_tag = int(tags.max()) if len(tags) else 0
    counts = np.zeros(max_tag + 2, np.int64)
    parts = []
    for k in range(len(tags)):
        rec = peratom.of_atom(k)
        npartner = int(rec[:1].view(np.int64)[0]) if len(rec) else -1
        if npartner < 0 or len(rec) != 1 + npartner * (width + 1):
            raise DeckError.at(span, f"LIGGGHTS restart file {data.path}: atom {int(tags[k])}'s contact history "
                                     f"does not fit {width} values per contact")
        block = rec[1:].reshape(npartner, width + 1)
        parts.append((int(tags[k]), block[:, 0].view(np.int64), block[:, 1:]))
        counts[int(tags[k]) + 1] += npartner
    row_start = np.cumsum(counts)
    fill = row_start[:-1].copy()
    total = int(row_start[-1])
    partner = np.empty(total, np.int64)
    values = np.empty((total, width))
    for tag, partners, rows in parts:
        m = fill[tag]
        partner[m: m + len(partners)] = partners
        values[m: m + len(partners)] = rows
        fill[tag] += len(partners)
    return row_start, partner, values


def release(sim) -> None:
    """After the first run's setup the file's state is gone, as LIGGGHTS deletes it then."""
    sim.foreign_restart = None


def claim_insertion(sim, obj) -> None:
    """Particle templates, distributions and insertion fixes take their generator states and
    counters, as their LIGGGHTS restart() does (each generator reset to the stored state,
    dropping a cached Gaussian deviate)."""
    pending = sim.foreign_restart
    if pending is None:
        return
    style = _insertion_style(obj)
    record = pending.take_global(obj.id, style) if style else None
    if record is None:
        return
    sim.out.both(_global_line(obj.id, style))
    values = record.values
    span = sim.current_span
    if isinstance(obj, ParticleTemplate):
        nprocs = int(values[0]) if len(values) else 0
        if nprocs < 1 or len(values) != nprocs + 2:
            raise _bad_state(span, obj.id, style)
        obj.rng.reset(_seed(values[1], span, obj.id, style))  # process 0's insertion generator
    elif isinstance(obj, Distribution):
        if len(values) != 1:
            raise _bad_state(span, obj.id, style)
        obj.rng.reset(_seed(values[0], span, obj.id, style))
    else:
        if len(values) != 5:
            raise _bad_state(span, obj.id, style)
        obj.rng.reset(_seed(values[0], span, obj.id, style))
        obj.n_inserted = int(values[1])
        obj.first_step = int(values[2])
        if int(values[3]) != 0 and isinstance(obj, InsertStream):  # 0: the insertion was done
            obj.next_step = int(values[3])
        obj.mass_inserted = float(values[4])
    if isinstance(obj, InsertStream):
        _claim_release_data(sim, pending, span)


def _insertion_style(obj) -> str | None:
    if isinstance(obj, ParticleTemplate):
        return "particletemplate/sphere"
    if isinstance(obj, Distribution):
        return "particledistribution/discrete"
    return getattr(obj, "style", None)


def _seed(value: float, span, fid: str, style: str) -> int:
    if not (np.isfinite(value) and 1 <= value < 2147483647 and value == int(value)):
        raise _bad_state(span, fid, style)
    return int(value)


def _bad_state(span, fid: str, style: str) -> DeckError:
    return DeckError.at(span, f"Fix {style} (id {fid}): its state in the LIGGGHTS restart file does not fit "
                              f"(edited or from another LIGGGHTS version?)")


def _claim_release_data(sim, pending: PendingRestart, span) -> None:
    """insert/stream's per-atom release data (fix property/atom release_fix_insert_stream,
    RELEASE_WIDTH values: insertion point, insertion and release steps, v_n, v, ω)."""
    fid = "release_fix_insert_stream"
    record = pending.take_global(fid, "property/atom")
    if record is not None:
        sim.out.both(_global_line(fid, "property/atom"))
        if len(record.values) < 1 or record.values[0] != RELEASE_WIDTH:
            raise DeckError.at(span, f"Fix property/atom (id {fid}): restarted fix has incompatible data size")
    peratom = pending.take_peratom(fid, "property/atom")
    if peratom is None:
        return
    sim.out.both(_peratom_line(fid, "property/atom"))
    rows = _fixed_width(peratom, RELEASE_WIDTH, fid, span)
    st = sim.system.state
    order = np.argsort(pending.data.tag, kind="stable")
    pos = np.minimum(np.searchsorted(pending.data.tag, st.tag, sorter=order), max(len(order) - 1, 0))
    release = release_array(st)
    if len(order):
        hit = pending.data.tag[order[pos]] == st.tag
        release[: st.n][hit] = rows[order[pos[hit]]]


def claim_mesh(sim, fid: str, style: str, file_name: str, nodes: np.ndarray, span) -> None:
    """A mesh fix with state in the file: LIGGGHTS reads the mesh file again, then takes the
    triangles from the restart file. pyliggghts keeps the triangles of the mesh file, after
    checking they are the stored ones bit for bit (a mesh moved or changed before the
    restart is refused)."""
    pending = sim.foreign_restart
    record = pending.data.global_fix(fid, style) if pending is not None else None
    if record is None:
        return
    sim.out.both(f"INFO: mesh file ({file_name}) is required, but data will be taken from restart file "
                 f"(./src/fix_mesh.cpp:417)\n")
    pending.take_global(fid, style)
    sim.out.both(_global_line(fid, style))
    stored = _stored_triangles(record.values)
    if stored is None or stored.shape != nodes.shape or not np.array_equal(stored, nodes):
        raise DeckError.at(span, f"not supported yet: fix {fid}'s triangles in the LIGGGHTS restart file differ "
                                 f"from those of {file_name} (a mesh moved or changed before the restart)")


def _stored_triangles(values: np.ndarray) -> np.ndarray | None:
    """float64[n, 3, 3] of a mesh's restart record (element count, element and mesh record
    sizes, then per element its size and its three nodes first), None if it does not parse."""
    if len(values) < 3:
        return None
    n, size = int(values[0]), int(values[1])
    if n < 0 or size < 9 or n * (size + 1) + 3 > len(values):
        return None
    out = np.empty((n, 3, 3))
    m = 3
    for e in range(n):
        count = values[m]
        if count != size + 1:
            return None
        out[e] = values[m + 1: m + 10].reshape(3, 3)
        m += size + 1
    return out
