"""`fix massflow/mesh`: the mass and number of particles crossing a mesh face (a silo outlet).

As in LIGGGHTS 3.8: each step after the drift, every triangle of the face visits the atoms its
mesh neighbour list holds (the list of the last rebuild, in 3.8's order: triangles ascending,
then by neighbour bin and index). An atom's counter starts at −1 (not seen), becomes 0 or 1
for the side of the face it is first seen on, and an atom on the `vec_side` side whose centre
projects onto the inside of a triangle (barycentric region 7) is counted if its counter was 0;
then its counter is 1 (or 2 with `count once`: never again). An atom back on the other side
gets 0. With `point_at_outlet` the side is that of the contact direction seen from the point.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pyliggghts.engine.fix import Fix
from pyliggghts.engine.state import group_flags


@dataclass(eq=False)
class MassflowState:
    """What the fix has counted, its per-atom counters (by tag across runs) and its list."""

    mass: float = 0.0
    nparticles: float = 0.0
    mass_last: float = 0.0
    nparticles_last: float = 0.0
    t_count: float = 0.0
    delta_t: float = 0.0
    reset_t_count: bool = True
    counter: np.ndarray = field(default_factory=lambda: np.empty(0))
    tags: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    order: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))  # (triangle, atom) visits
    visit_tri: np.ndarray = field(default_factory=lambda: np.empty(0, np.int32))

    def follow(self, order: np.ndarray) -> None:
        if len(order) and order.max() >= len(self.counter):
            self._grow(int(order.max()) + 1)
        self.counter = self.counter[order]
        self.tags = self.tags[order]

    def _grow(self, n: int) -> None:
        extra = n - len(self.counter)
        if extra > 0:
            self.counter = np.concatenate([self.counter, np.full(extra, -1.0)])
            self.tags = np.concatenate([self.tags, np.full(extra, -1, np.int64)])

    def align_to(self, tag: np.ndarray) -> None:
        if len(self.tags) == len(tag) and np.array_equal(self.tags, tag):
            return
        counter = np.full(len(tag), -1.0)
        if len(self.tags):
            where = {int(t): k for k, t in enumerate(self.tags.tolist())}
            for i, t in enumerate(tag.tolist()):
                k = where.get(int(t))
                if k is not None:
                    counter[i] = self.counter[k]
        self.counter, self.tags = counter, tag.copy()

    def vector(self) -> list[float]:
        """f_ID[1..6]: mass and particles so far, their rates since the last read, deleted."""
        if self.reset_t_count:
            self.delta_t = self.t_count
            self.t_count = 0.0
            self.reset_t_count = False
        rate_m = 0.0 if self.delta_t == 0.0 else (self.mass - self.mass_last) / self.delta_t
        rate_n = 0.0 if self.delta_t == 0.0 else (self.nparticles - self.nparticles_last) / self.delta_t
        return [self.mass, self.nparticles, rate_m, rate_n, 0.0, 0.0]


@dataclass(frozen=True)
class MassflowMeshFix(Fix):
    id: str
    group: str
    mesh_id: str
    side: tuple[float, float, float]
    once: bool = False
    point_at_outlet: tuple[float, float, float] | None = None
    inside_out: bool = False
    file: object = field(default=None, compare=False)  # output.massflow.MassflowFile
    state: MassflowState = field(default_factory=MassflowState, compare=False)
    global_freq = 1

    def setup(self, system, run) -> None:
        self.state.align_to(system.state.tag)
        run.per_atom[self.id] = self.state

    def post_neighbor(self, system, run) -> None:
        from pyliggghts.walls.mesh_fixes import mesh_lists, triangle_visit_order

        st = system.state
        mesh = system.meshes[self.mesh_id]
        in_group = group_flags(st.mask, [system.group_bit(self.group)])
        first, index, bins = mesh_lists(mesh, system, in_group)
        atoms = np.repeat(np.arange(st.n), np.diff(first))
        order = triangle_visit_order(index, atoms, bins)
        self.state.order = atoms[order].astype(np.int64)
        self.state.visit_tri = index[order].astype(np.int32)
        self.state._grow(st.n)
        self.state.tags = st.tag.copy()

    def post_integrate(self, system, run) -> None:
        from pyliggghts.walls.mesh_contact import count_crossings

        st = system.state
        a = st.arrays
        mesh = system.meshes[self.mesh_id]
        state = self.state
        pref, nvec = reference_plane(mesh, self.side, self.point_at_outlet is not None)
        state.t_count += system.dt
        if not state.reset_t_count:
            state.nparticles_last = state.nparticles
            state.mass_last = state.mass
            state.reset_t_count = True
        in_group = group_flags(st.mask, [system.group_bit(self.group)])
        outlet = np.asarray(self.point_at_outlet if self.point_at_outlet is not None else (0.0, 0.0, 0.0), float)
        counted = np.empty(len(state.order), np.int64)
        mass_this, n_this, ncounted = count_crossings(
            state.order, state.visit_tri, a["x"], a["radius"], a["rmass"], in_group, state.counter,
            mesh.nodes, mesh.edge_vec, mesh.edge_len, mesh.surface_norm, mesh.rbound, mesh.obtuse, mesh.edge_active,
            mesh.corner_active, float(mesh.precision), pref, nvec, self.point_at_outlet is not None, outlet,
            self.inside_out, self.once, counted)
        state.mass += mass_this
        state.nparticles += n_this
        if self.file is not None and ncounted:
            self.file.write_crossings(st, counted[:ncounted], system.step, system.dt)

    def global_vector(self):
        return self.state.vector()


def reference_plane(mesh, side, outlet: bool) -> tuple[np.ndarray, np.ndarray]:
    """Node 0 of triangle 0 and the normal of triangle 0, turned towards `side`."""
    pref = mesh.nodes[0, 0].copy()
    nvec = mesh.surface_norm[0].copy()
    dot = nvec[0] * side[0] + nvec[1] * side[1] + nvec[2] * side[2]
    if dot < 0.0 and not (abs(dot) < 1e-6 and not outlet):
        nvec = nvec * -1.0
    return pref, nvec
