"""`fix mesh/surface` and `fix wall/gran ... mesh`: triangle-mesh walls in the run loop.

The triangles themselves are `system.meshes[mesh id]` (geometry/mesh.py), moved in place by
`fix move/mesh`. Each mesh has one contact state (`run.mesh_contacts[mesh id]`, kept across
runs as 3.8 keeps a mesh's contact history): per atom its contact slots and histories, and
the mesh neighbour list of the last rebuild. The kernels (walls/mesh_contact.py) are
imported only when a run has a mesh wall.

Step order, as 3.8: a moving mesh is moved in initial_integrate (fix move/mesh); on a
neighbour rebuild the mesh refreshes its geometry from the nodes, then each wall rebuilds the
lists of its meshes and re-pages the contact slots (post_neighbor here, pre_force in 3.8: no
force is computed in between); the contacts are computed in post_force, in deck order with
the other force fixes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pyliggghts.config.contact import ContactSpec
from pyliggghts.engine.errors import RunError
from pyliggghts.engine.fix import Fix
from pyliggghts.engine.mesh_motion import LEFT_DOMAIN, left_the_box
from pyliggghts.engine.state import group_flags
from pyliggghts.geometry.mesh import TriMesh, refresh_geometry

# the contact slots of all atoms may not take more memory than this
MAX_SLOT_BYTES = 4 << 30


@dataclass(eq=False)
class MeshLoads:
    """What `fix mesh/surface/stress` measures on its mesh: the force of each triangle on the
    particles' side (−ΔF of every contact), the total force and torque about the reference
    point, normal and shear stress per triangle, and Finnie wear. `f_ID[1..9]` reads
    (force, torque, reference point); between a step's forces and its end the previous step's
    totals are shown, as in 3.8."""

    n: int
    reference_point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    stress: bool = True
    wear: bool = False
    k_finnie: np.ndarray | None = None  # [wall type, particle type] (wear finnie)
    force: np.ndarray = field(init=False)
    sigma_n: np.ndarray = field(init=False)
    sigma_t: np.ndarray = field(init=False)
    wear_total: np.ndarray = field(init=False)
    wear_step: np.ndarray = field(init=False)
    total_force: np.ndarray = field(init=False)
    total_torque: np.ndarray = field(init=False)
    old_force: np.ndarray = field(init=False)
    old_torque: np.ndarray = field(init=False)
    updated: bool = False

    def __post_init__(self):
        self.force = np.zeros((self.n, 3))
        self.sigma_n = np.zeros(self.n)
        self.sigma_t = np.zeros(self.n)
        self.wear_total = np.zeros(self.n)
        self.wear_step = np.zeros(self.n)
        self.total_force = np.zeros(3)
        self.total_torque = np.zeros(3)
        self.old_force = np.zeros(3)
        self.old_torque = np.zeros(3)

    def vector(self) -> list[float]:
        f, t = (self.total_force, self.total_torque) if self.updated else (self.old_force, self.old_torque)
        return [*f.tolist(), *t.tolist(), *self.reference_point]

    def start_step(self) -> None:
        """Before a step's forces: the totals so far become the shown ones, then restart."""
        if self.stress:
            self.old_force[:] = self.total_force
            self.old_torque[:] = self.total_torque
            self.total_force[:] = 0.0
            self.total_torque[:] = 0.0
            self.updated = False

    def finish_step(self, mesh: TriMesh) -> None:
        """After a step's forces: wear adds up, stresses from the triangle forces."""
        if self.wear:
            self.wear_total += self.wear_step
            self.wear_step[:] = 0.0
        if self.stress:
            self.updated = True
            sn = mesh.surface_norm
            f = self.force
            normal = f[:, 0] * sn[:, 0] + f[:, 1] * sn[:, 1] + f[:, 2] * sn[:, 2]
            shear = f - sn * normal[:, None]
            tangential = np.sqrt(shear[:, 0] * shear[:, 0] + shear[:, 1] * shear[:, 1] + shear[:, 2] * shear[:, 2])
            inv_area = 1.0 / mesh.area
            # 3.8's abs is `a < 0 ? −a : a`, which keeps −0 (the dumps show it)
            self.sigma_n = np.where(normal < 0.0, -normal, normal) * inv_area
            self.sigma_t = np.where(tangential < 0.0, -tangential, tangential) * inv_area


@dataclass(frozen=True)
class MeshSurfaceFix(Fix):
    """A triangle mesh of material type `wall_type` (0-based); its triangles are
    `system.meshes[id]`. `surface_velocity` / `surface_rotation`: a moving surface (a conveyor
    belt, a turning roller) whose node velocities, set when the mesh is made, the contact law
    sees; the nodes stay where they are. `loads`: the measurements of
    `mesh/surface/stress` (None for a plain mesh)."""

    id: str
    group: str
    wall_type: int
    surface_velocity: tuple[float, float, float] | None = None
    loads: MeshLoads | None = field(default=None, compare=False)
    style: str = "mesh/surface"
    surface_rotation: tuple | None = None  # (origin, axis, omega) of surface_ang_vel
    # the step a moving mesh asks a rebuild for (it moved more than half the skin)
    rebuild_step: list = field(default_factory=lambda: [-1], compare=False, repr=False)
    global_freq = 1

    def setup(self, system, run) -> None:
        mesh = system.meshes[self.id]
        refresh_geometry(mesh)  # 3.8 recomputes every run setup (rotations were applied to the vectors)
        mesh.moving = any(getattr(f, "moves_mesh", False) and f.mesh_id == self.id for f in system.fixes)
        mesh.nodes_at_build = mesh.nodes.copy()
        self.rebuild_step[0] = -1
        if self.loads is not None:
            self.loads.force[:] = 0.0  # the setup clears the triangle forces, not the totals

    def post_neighbor(self, system, run) -> None:
        if run.continuing:  # `pre no`: 3.8 neither refreshes the mesh nor resets its drift reference
            return
        mesh = system.meshes[self.id]
        if mesh.moving and not run.in_setup:
            if left_the_box(mesh, system.domain):
                raise RunError(system.step, LEFT_DOMAIN.format(self.id))
            refresh_geometry(mesh)
        mesh.nodes_at_build = mesh.nodes.copy()
        mesh.built_step = system.step

    def pre_force(self, system, run) -> None:
        if run.in_setup:
            return
        mesh = system.meshes[self.id]
        if mesh.moving and mesh.built_step != system.step:
            d = mesh.nodes - mesh.nodes_at_build
            dist_sq = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] + d[..., 2] * d[..., 2]
            skin = system.neighbor.skin
            if (dist_sq > 0.25 * skin * skin).any():
                self.rebuild_step[0] = system.step + 1
        if self.loads is not None:
            self.loads.force[:] = 0.0
            self.loads.start_step()

    def final_integrate(self, system, run) -> None:
        if self.loads is not None:
            self.loads.finish_step(system.meshes[self.id])

    def forces_reneighbor(self, step: int) -> bool:
        return self.rebuild_step[0] == step

    def global_vector(self):
        return self.loads.vector() if self.loads is not None else None


@dataclass
class MeshContactState:
    """A mesh's contacts (3.8's per-mesh contact history): per atom, `nneighs` slots of which
    `partner[i, s]` is the triangle of slot s (−1: free), its history `history[i, s]`; the
    triangles listing each atom (`tri_first`, `tri_index`); the atoms' tags, so that a later run
    finds each atom's slots again."""

    history_size: int
    tags: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    nneighs: np.ndarray = field(default_factory=lambda: np.empty(0, np.int32))
    partner: np.ndarray = field(default_factory=lambda: np.full((0, 1), -1, np.int32))
    history: np.ndarray = field(default_factory=lambda: np.zeros((0, 1, 0)))
    keep: np.ndarray = field(default_factory=lambda: np.zeros((0, 1), np.uint8))
    tri_first: np.ndarray = field(default_factory=lambda: np.zeros(1, np.int64))
    tri_index: np.ndarray = field(default_factory=lambda: np.empty(0, np.int32))
    atom_bins: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.int64))
    records: Any = None  # walls.mesh_contact.ContactRecords of a mesh that measures its loads

    def follow(self, order: np.ndarray) -> None:
        """The atoms were reordered (or selected): new atom k is old atom order[k]; atoms
        appended since the last rebuild (insertion) get free slots."""
        rows = len(self.nneighs)
        if len(order) and order.max() >= rows:
            self._grow(int(order.max()) + 1)
        self.nneighs = self.nneighs[order]
        self.partner = self.partner[order]
        self.history = self.history[order]
        if len(self.tags):  # the same length as the rows (grown with them)
            self.tags = self.tags[order]

    def _grow(self, n: int) -> None:
        extra = n - len(self.nneighs)
        if extra <= 0:
            return
        c = self.partner.shape[1]
        self.nneighs = np.concatenate([self.nneighs, np.zeros(extra, np.int32)])
        self.partner = np.concatenate([self.partner, np.full((extra, c), -1, np.int32)])
        self.history = np.concatenate([self.history, np.zeros((extra, c, self.history_size))])
        if len(self.tags):
            self.tags = np.concatenate([self.tags, np.full(extra, -1, np.int64)])

    def align_to(self, tag: np.ndarray) -> None:
        """Match the rows to the atoms of a new run by tag (atoms may have been created or
        deleted between runs); unknown atoms get free slots."""
        if len(self.tags) == len(tag) and np.array_equal(self.tags, tag):
            return
        n = len(tag)
        c = self.partner.shape[1]
        partner = np.full((n, c), -1, np.int32)
        history = np.zeros((n, c, self.history_size))
        nneighs = np.zeros(n, np.int32)
        if len(self.tags):
            where = {int(t): k for k, t in enumerate(self.tags.tolist())}
            for i, t in enumerate(tag.tolist()):
                k = where.get(int(t))
                if k is not None:
                    partner[i], history[i], nneighs[i] = self.partner[k], self.history[k], self.nneighs[k]
        self.partner, self.history, self.nneighs = partner, history, nneighs
        self.tags = np.asarray(tag, np.int64).copy()

    def rebuild(self, mesh: TriMesh, system, in_group: np.ndarray, step: int) -> None:
        """3.8's rebuild of one mesh: new lists, then the slots re-paged to them."""
        from pyliggghts.walls.mesh_contact import repage_contacts

        st = system.state
        n = st.n
        self._grow(n)
        self.tri_first, self.tri_index, self.atom_bins = mesh_lists(mesh, system, in_group)
        counts = np.diff(self.tri_first)
        capacity = max(1, int(counts.max()) if n else 1)
        if n * capacity * (self.history_size + 1) * 8 > MAX_SLOT_BYTES:
            raise RunError(step, f"mesh contact slots need {capacity} per atom for {n} atoms: too much memory "
                                 "(triangles much smaller than the particles?)")
        partner, history, nneighs, ok = repage_contacts(self.partner[:n], self.history[:n], self.nneighs[:n],
                                                        self.tri_first, self.tri_index, capacity, self.history_size)
        if not ok:
            raise RunError(step, "mesh contact history: more contacts than listed triangles (internal error)")
        self.partner, self.history, self.nneighs = partner, history, nneighs
        self.keep = np.zeros(partner.shape, np.uint8)
        self.tags = st.tag.copy()


# without a pair list (no bins) every atom is in bin 0
_NO_GRID = (np.full(3, -1e300), np.full(3, 1e300), np.ones(3, np.int64), np.zeros(3))


def mesh_lists(mesh: TriMesh, system, in_group: np.ndarray) -> tuple:
    """(tri_first, tri_index, atom_bins) of a mesh neighbour list at a rebuild, with 3.8's
    reach: R + skin/2 around a fixed mesh (candidates in the bins of its boxes grown by
    cutneighmax − r_max), R + skin around a moving one (grown by cutneighmax), + skin/(70π)."""
    from pyliggghts.walls.mesh_contact import atom_bins, build_mesh_lists

    st = system.state
    n = st.n
    a = st.arrays
    run = system.run_state
    skin = system.neighbor.skin
    cut = run.cutneighmax
    small = skin / (70.0 * math.pi)
    if mesh.moving:
        skin_m, distmax = skin, cut + small
    else:
        skin_m, distmax = 0.5 * skin, cut - 0.5 * (cut - skin) + small
    lo, hi, nbin, bininv = run.bin_grid if run.bin_grid is not None else _NO_GRID
    bins = atom_bins(a["x"], n, lo, hi, nbin, bininv)
    first, index = build_mesh_lists(mesh.nodes, mesh.center, mesh.surface_norm, mesh.edge_norm, a["x"], a["radius"],
                                    in_group, n, float(skin_m), float(distmax), bins, lo, hi, nbin, bininv)
    return first, index, bins


@dataclass(frozen=True)
class MeshWallFix(Fix):
    """`fix wall/gran <model> mesh n_meshes N meshes ID...`: the meshes as walls of the group,
    each triangle of the mesh's own material type, with this fix's contact law; force_store:
    with `store_force yes`, the property/atom fix force_<ID> receiving each atom's force from
    these meshes."""

    id: str
    group: str
    contact: ContactSpec
    meshes: tuple[str, ...]
    force_store: Fix | None = None

    def companions(self) -> list[Fix]:
        return [] if self.force_store is None else [self.force_store]

    def make_kernel(self, materials):
        from pyliggghts.walls.mesh_contact import MeshKernel  # numba: only when a run needs it

        return MeshKernel(self.contact, materials)

    def setup(self, system, run) -> None:
        old = run.mesh_kernels.get(self.id)
        if old is None or old[0] is not system.materials:
            run.mesh_kernels[self.id] = (system.materials, self.make_kernel(system.materials))
        kernel = run.mesh_kernels[self.id][1]
        for mid in self.meshes:
            contacts = run.mesh_contacts.get(mid)
            if contacts is None or contacts.history_size != kernel.history_size:
                contacts = MeshContactState(kernel.history_size)
                contacts.history = np.zeros((0, 1, kernel.history_size))
                run.mesh_contacts[mid] = contacts
            contacts.align_to(system.state.tag)

    def post_neighbor(self, system, run) -> None:
        if run.continuing:  # `pre no` keeps the lists and slots of the last rebuild
            return
        st = system.state
        in_group = group_flags(st.mask, [system.group_bit(self.group)])
        for mid in self.meshes:
            run.mesh_contacts[mid].rebuild(system.meshes[mid], system, in_group, system.step)

    def post_force(self, system, run) -> None:
        kernel = run.mesh_kernels[self.id][1]
        x, v, omega, radius, rmass, type_, f, torque = run.owned_arrays(system.state)
        stored = None
        if self.force_store is not None:
            stored = self.force_store.values(system.state)
            stored[:] = 0.0
        for mid in self.meshes:
            mesh = system.meshes[mid]
            contacts = run.mesh_contacts[mid]
            surface = mesh_fix(system, mid)
            records = None
            if surface.loads is not None or stored is not None:
                from pyliggghts.walls.mesh_contact import ContactRecords

                if contacts.records is None or len(contacts.records.tri) < len(contacts.tri_index):
                    contacts.records = ContactRecords(len(contacts.tri_index))
                records = contacts.records
            status = kernel.compute(mesh, surface.wall_type, contacts, x, v, omega, radius, rmass, type_,
                                    system.state.n, system.dt, not run.in_setup, f, torque, records,
                                    threaded=run.ops.threaded)
            if status >= 0:
                raise RunError(system.step, "mesh contact history: an atom touches more triangles than list it "
                                            "(internal error)", [system.state.tag[status]])
            if records is not None and records.count:
                if surface.loads is not None:
                    _add_loads(system, surface, mesh, contacts, records)
                if stored is not None:
                    # 3.8 adds each contact's f − f_before as it visits them: triangle by triangle
                    m = records.count
                    order = triangle_visit_order(records.tri[:m], records.atom[:m], contacts.atom_bins)
                    np.add.at(stored, records.atom[:m][order], records.force[:m][order])


def triangle_visit_order(triangles: np.ndarray, atoms: np.ndarray, atom_bins: np.ndarray) -> np.ndarray:
    """The order 3.8 visits (triangle, atom) pairs in its per-triangle lists: by triangle, then
    by the atom's bin (its three bin coordinates in turn), then by atom index."""
    bins = atom_bins[atoms]
    return np.lexsort((atoms, bins[:, 2], bins[:, 1], bins[:, 0], triangles)).astype(np.int64)


def _add_loads(system, surface: MeshSurfaceFix, mesh: TriMesh, contacts: MeshContactState, records) -> None:
    from pyliggghts.walls.mesh_contact import add_loads

    m = records.count
    order = triangle_visit_order(records.tri[:m], records.atom[:m], contacts.atom_bins)
    loads = surface.loads
    st = system.state
    a = st.arrays
    in_group = group_flags(st.mask, [system.group_bit(surface.group)])
    k_finnie = loads.k_finnie if loads.wear else np.zeros((1, 1))
    add_loads(order, records.tri, records.atom, records.force, records.delta, records.wall_velocity,
              a["x"], a["v"], a["type"], in_group, mesh.surface_norm, mesh.area,
              np.asarray(loads.reference_point, float), int(surface.wall_type), k_finnie, loads.stress, loads.wear,
              float(system.dt), loads.force, loads.total_force, loads.total_torque, loads.wear_step)


def mesh_fix(system, mesh_id: str) -> MeshSurfaceFix:
    for fix in system.fixes:
        if isinstance(fix, MeshSurfaceFix) and fix.id == mesh_id:
            return fix
    raise KeyError(mesh_id)
