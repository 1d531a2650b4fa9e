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

from dataclasses import dataclass, field

import numpy as np

from pyliggghts.config.contact import ContactSpec
from pyliggghts.engine.errors import RunError
from pyliggghts.engine.fix import Fix
from pyliggghts.engine.state import group_flags
from pyliggghts.geometry.mesh import TriMesh, refresh_geometry

# the contact slots of all atoms may not take more memory than this
MAX_SLOT_BYTES = 4 << 30


@dataclass(frozen=True)
class MeshSurfaceFix(Fix):
    """A triangle mesh of material type `wall_type` (0-based); its triangles are
    `system.meshes[id]`. `surface_velocity`: the constant velocity of its surface (a conveyor
    belt), given to the contact law but not moving the nodes."""

    id: str
    group: str
    wall_type: int
    surface_velocity: tuple[float, float, float] | None = None

    def setup(self, system, run) -> None:
        mesh = system.meshes[self.id]
        refresh_geometry(mesh)  # 3.8 recomputes every run setup (rotations were applied to the vectors)
        if self.surface_velocity is not None:
            mesh.node_velocity[:] = self.surface_velocity
            mesh.has_velocity = True
        mesh.nodes_at_build = mesh.nodes.copy()

    def post_neighbor(self, system, run) -> None:
        if run.continuing:  # `pre no`: 3.8 neither refreshes the mesh nor resets its drift reference
            return
        mesh = system.meshes[self.id]
        if mesh.moving:
            refresh_geometry(mesh)
        mesh.nodes_at_build = mesh.nodes.copy()

    def forces_reneighbor(self, step: int) -> bool:
        return False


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

    def follow(self, order: np.ndarray) -> None:
        """The atoms were reordered (or selected): new atom k is old atom order[k]; atoms
        appended since the last rebuild (insertion) get free slots."""
        rows = len(self.nneighs)
        if len(order) and order.max() >= rows:
            self._grow(int(order.max()) + 1)
        self.nneighs = self.nneighs[order]
        self.partner = self.partner[order]
        self.history = self.history[order]
        self.tags = self.tags[order] if len(self.tags) >= rows and len(self.tags) else self.tags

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

    def rebuild(self, mesh: TriMesh, system, in_group: np.ndarray, skin_m: float, step: int) -> None:
        """3.8's rebuild of one mesh: new lists, then the slots re-paged to them."""
        from pyliggghts.walls.mesh_contact import build_mesh_lists, repage_contacts

        st = system.state
        n = st.n
        self._grow(n)
        a = st.arrays
        self.tri_first, self.tri_index = build_mesh_lists(mesh.nodes, mesh.center, mesh.surface_norm, mesh.edge_norm,
                                                          a["x"], a["radius"], in_group, n, float(skin_m))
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


@dataclass(frozen=True)
class MeshWallFix(Fix):
    """`fix wall/gran <model> mesh n_meshes N meshes ID...`: the meshes as walls of the group,
    each triangle of the mesh's own material type, with this fix's contact law."""

    id: str
    group: str
    contact: ContactSpec
    meshes: tuple[str, ...]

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
        skin = system.neighbor.skin
        for mid in self.meshes:
            mesh = system.meshes[mid]
            skin_m = skin if mesh.moving else 0.5 * skin
            run.mesh_contacts[mid].rebuild(mesh, system, in_group, skin_m, system.step)

    def post_force(self, system, run) -> None:
        kernel = run.mesh_kernels[self.id][1]
        x, v, omega, radius, rmass, type_, f, torque = run.owned_arrays(system.state)
        for mid in self.meshes:
            mesh = system.meshes[mid]
            contacts = run.mesh_contacts[mid]
            wall_type = system_mesh_type(system, mid)
            status = kernel.compute(mesh, wall_type, contacts, x, v, omega, radius, rmass, type_, system.state.n,
                                    system.dt, not run.in_setup, f, torque)
            if status >= 0:
                raise RunError(system.step, "mesh contact history: an atom touches more triangles than list it "
                                            "(internal error)", [system.state.tag[status]])


def system_mesh_type(system, mesh_id: str) -> int:
    for fix in system.fixes:
        if isinstance(fix, MeshSurfaceFix) and fix.id == mesh_id:
            return fix.wall_type
    raise KeyError(mesh_id)
