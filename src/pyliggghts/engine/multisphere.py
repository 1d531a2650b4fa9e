"""fix multisphere: the rigid clumps of a deck and their integration (docs/multisphere.md §3).

The clumps' state is `BodyState` (one row per body, insertion order = 3.8's body order);
which atoms belong to which body is `Members` (keyed by atom tag, so sorting and insertion of
other atoms cannot disturb it). Each rebuild the fix derives `body_row` (atom → body row, −1 for
a free sphere) and the members' body-frame offsets in the current atom order.

The hooks, in 3.8's order: initial_integrate (bodies: half kick, drift, Richardson rotation;
members placed from their body), the neighbour list without pairs inside one body
(`exclude_pairs`), post_force in the setup only (the body forces the first step starts from),
final_integrate (member forces and torques summed in atom order plus M·g, half kick, member
velocities). Fix gravity leaves member atoms alone (`free_mask`). Importing this module loads
no numba; the loops are in engine/multisphere_kernels.py, loaded at the first run.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pyliggghts.engine.errors import RunError
from pyliggghts.engine.fix import Fix


_KERNELS = None


def _kernels():
    """engine/multisphere_kernels (numba), imported at the first use."""
    global _KERNELS
    if _KERNELS is None:
        from pyliggghts.engine import multisphere_kernels

        _KERNELS = multisphere_kernels
    return _KERNELS


def _rows(k: int, width: int | None = None, dtype=np.float64) -> np.ndarray:
    return np.zeros((k,) if width is None else (k, width), dtype=dtype)


@dataclass
class BodyState:
    """Per body: tag (1-based id), clump type, centre of mass xcm, vcm, fcm, torque, angular
    momentum angmom, angular velocity omega (space frame), quat (w, i, j, k), principal moments
    inertia, principal axes ex, ey, ez (space frame), masstotal, density, volume, r_bound,
    xcm_to_xbound (body frame), nrigid (member count), fflag/tflag (integrated components);
    for a body from insert/stream its release step start_step (−1: free) and the velocity
    v_integrate it drifts with until then."""

    tag: np.ndarray = field(default_factory=lambda: _rows(0, dtype=np.int64))
    clump_type: np.ndarray = field(default_factory=lambda: _rows(0, dtype=np.int32))
    xcm: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    vcm: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    fcm: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    torque: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    angmom: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    omega: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    quat: np.ndarray = field(default_factory=lambda: _rows(0, 4))
    inertia: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    ex: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    ey: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    ez: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    masstotal: np.ndarray = field(default_factory=lambda: _rows(0))
    density: np.ndarray = field(default_factory=lambda: _rows(0))
    volume: np.ndarray = field(default_factory=lambda: _rows(0))
    r_bound: np.ndarray = field(default_factory=lambda: _rows(0))
    xcm_to_xbound: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    nrigid: np.ndarray = field(default_factory=lambda: _rows(0, dtype=np.int64))
    fflag: np.ndarray = field(default_factory=lambda: _rows(0, 3, np.bool_))
    tflag: np.ndarray = field(default_factory=lambda: _rows(0, 3, np.bool_))
    start_step: np.ndarray = field(default_factory=lambda: _rows(0, dtype=np.int64))
    v_integrate: np.ndarray = field(default_factory=lambda: _rows(0, 3))

    @property
    def n(self) -> int:
        return len(self.tag)

    def extend(self, rows: dict) -> None:
        """New bodies: `rows` maps every field to a list of rows (one per body)."""
        for name in self.__dataclass_fields__:
            current = getattr(self, name)
            new = np.asarray(rows[name], dtype=current.dtype).reshape((-1, *current.shape[1:]))
            setattr(self, name, np.concatenate([current, new]))


@dataclass
class Members:
    """Member atoms in insertion order: atom tag (ascending), body row, body-frame offset
    (3.8's displace), volume weight."""

    tag: np.ndarray = field(default_factory=lambda: _rows(0, dtype=np.int64))
    body: np.ndarray = field(default_factory=lambda: _rows(0, dtype=np.int64))
    displace: np.ndarray = field(default_factory=lambda: _rows(0, 3))
    volume_weight: np.ndarray = field(default_factory=lambda: _rows(0))

    def extend(self, tags, body, displace, weights) -> None:
        self.tag = np.concatenate([self.tag, np.asarray(tags, np.int64)])
        self.body = np.concatenate([self.body, np.asarray(body, np.int64)])
        self.displace = np.concatenate([self.displace, np.asarray(displace, np.float64).reshape(-1, 3)])
        self.volume_weight = np.concatenate([self.volume_weight, np.asarray(weights, np.float64)])

    def rows_for(self, atom_tags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(body row int64[n] (−1: free sphere), displace float64[n,3]) in the given atom order."""
        n = len(atom_tags)
        body_row = np.full(n, -1, np.int64)
        displace = np.zeros((n, 3))
        if len(self.tag) and n:
            pos = np.minimum(np.searchsorted(self.tag, atom_tags), len(self.tag) - 1)
            hit = self.tag[pos] == atom_tags
            body_row[hit] = self.body[pos[hit]]
            displace[hit] = self.displace[pos[hit]]
        return body_row, displace


class FixMultisphere(Fix):
    """`fix ID group multisphere`: owns the bodies (kept across runs) and integrates them."""

    style = "multisphere"

    def __init__(self, id: str, group: str) -> None:
        self.id = id
        self.group = group
        self.bodies = BodyState()
        self.members = Members()
        self.body_row = np.empty(0, np.int64)  # per atom, current order (refreshed each rebuild)
        self.displace = np.empty((0, 3))
        self.free_mask_rows = np.empty(0, np.int32)
        self._tags_seen: np.ndarray | None = None
        self.gravity = (0.0, 0.0, 0.0)  # fix gravity's acceleration (set at each run setup)

    def __eq__(self, other) -> bool:  # one object per deck line: identity
        return self is other

    __hash__ = object.__hash__

    # ---- per-atom views ------------------------------------------------------------------
    def refresh_rows(self, state, force: bool = False) -> None:
        """body_row, displace and the gravity mask in the current atom order. The order changes
        only when the list is rebuilt (sort, insertion, lost atoms): the hooks there force the
        refresh, the per-step hooks use the rows as they are, and anything else (thermo between
        runs) compares the tags first."""
        tags = state.arrays["tag"][: state.n]
        if not force and self._tags_seen is not None and len(self._tags_seen) == len(tags) \
                and np.array_equal(self._tags_seen, tags):
            return
        self.body_row, self.displace = self.members.rows_for(tags)
        self.free_mask_rows = np.where(self.body_row >= 0, 0, state.arrays["mask"][: state.n]).astype(np.int32)
        # the `mol` column: the body id of a member, −1 for a free sphere (3.8's atom->molecule);
        # kept among the state's arrays so that sorting and growth carry it
        molecule = np.full(len(state.arrays["tag"]), -1, np.int64)
        if self.bodies.n:
            member = self.body_row >= 0
            molecule[: state.n][member] = self.bodies.tag[self.body_row[member]]
        state.arrays["molecule"] = molecule
        self._tags_seen = tags.copy()

    def free_mask(self, state) -> np.ndarray:
        """The atoms' group masks with member atoms cleared (what fix gravity and the sphere
        sums of compute ke / erotate/sphere use)."""
        self.refresh_rows(state)
        return self.free_mask_rows

    # ---- bodies from an insertion ------------------------------------------------------
    def add_bodies(self, state, entries) -> None:
        """Bodies of one insertion event, `entries` = [(first_atom, template, position, velocity,
        omega, axes)] in insertion order: template an insert.multisphere_template.MultisphereTemplate
        whose N members were appended at atoms first_atom .. first_atom + N − 1; axes its turned
        principal axes (ex, ey, ez) or None for the template's. Ids continue from the largest;
        quat = exyz_to_q(axes), L = P·(I·(Pᵀω)); the members get x, v, ω from their body (set_xv)."""
        from pyliggghts.physics import rigid_body

        if not entries:
            return
        names = tuple(BodyState.__dataclass_fields__)
        rows: dict = {name: [] for name in names}
        tags, member_rows, displace, weights = [], [], [], []
        next_tag = int(self.bodies.tag.max()) + 1 if self.bodies.n else 1
        for k, (first_atom, template, position, velocity, omega, axes) in enumerate(entries):
            s = template.shape
            ex, ey, ez = (np.asarray(a, np.float64) for a in (axes if axes is not None else (s.ex, s.ey, s.ez)))
            q = np.zeros(4)
            rigid_body.exyz_to_q(ex, ey, ez, q)
            w = np.asarray(omega, np.float64)
            angmom = np.zeros(3)
            rigid_body.omega_to_angmom(w, ex, ey, ez, s.inertia, angmom)
            body = dict(tag=next_tag + k, clump_type=template.clump_type, xcm=position, vcm=velocity,
                        fcm=np.zeros(3), torque=np.zeros(3), angmom=angmom, omega=w, quat=q, inertia=s.inertia,
                        ex=ex, ey=ey, ez=ez, masstotal=s.mass, density=s.density, volume=s.volume,
                        r_bound=s.r_bound, xcm_to_xbound=s.xcm_to_xbound, nrigid=len(s.radius),
                        fflag=template.fflag, tflag=template.tflag, start_step=-1, v_integrate=np.zeros(3))
            for name in names:
                rows[name].append(body[name])
            n_members = len(s.radius)
            tags.append(state.arrays["tag"][first_atom:first_atom + n_members])
            member_rows.append(np.full(n_members, self.bodies.n + k, np.int64))
            displace.append(s.displace)
            weights.append(s.volume_weight)
        self.bodies.extend(rows)
        self.members.extend(np.concatenate(tags), np.concatenate(member_rows), np.concatenate(displace),
                            np.concatenate(weights))
        # the event's atoms (free spheres among them keep their values): x, v, ω from the bodies
        start = entries[0][0]
        a = state.arrays
        sl = slice(start, state.n)
        body_row, offsets = self.members.rows_for(a["tag"][sl])
        b = self.bodies
        _kernels().set_members(a["x"][sl], a["v"][sl], a["omega"][sl], body_row, offsets, b.xcm, b.vcm, b.omega,
                               b.ex, b.ey, b.ez, state.n - start, True)
        self._tags_seen = None

    # ---- the hooks ---------------------------------------------------------------------
    def setup(self, system, run) -> None:
        if system.domain is not None and system.domain.periodic.any():
            raise RunError(system.step, "not supported yet: fix multisphere in a periodic box")
        if system.newton:
            raise RunError(system.step, f"Fix multisphere (id {self.id}): requires newton 'off'")
        run.clumps = self
        self.gravity = self._gravity(system)

    def exclude_pairs(self, system, run, first, neighbors, n):
        """The half list without pairs inside one body (3.8's `neigh_modify exclude molecule`)."""
        mk = _kernels()
        self.refresh_rows(system.state, force=True)
        if not self.bodies.n:
            return first, neighbors
        size = max(len(first) - 1, int(neighbors.max()) + 1 if len(neighbors) else 0)
        body_tag = np.full(size, -1, np.int64)  # ghosts (periodic images) would stay −1: refused in setup
        body_tag[:n] = np.where(self.body_row >= 0, self.bodies.tag[np.maximum(self.body_row, 0)], -1)
        return mk.drop_same_body_pairs(first, neighbors, body_tag, n)

    def post_neighbor(self, system, run) -> None:
        self.refresh_rows(system.state, force=True)
        counts = np.bincount(self.body_row[self.body_row >= 0], minlength=self.bodies.n)
        if self.bodies.n and np.any(counts != self.bodies.nrigid):
            lost = self.bodies.tag[counts != self.bodies.nrigid]
            raise RunError(system.step, "not supported yet: a multisphere body lost member atoms (body ids "
                           f"{', '.join(str(t) for t in lost[:5])})")

    def initial_integrate(self, system, run) -> None:
        mk = _kernels()
        b = self.bodies
        if not b.n:
            return
        dt = system.dt
        held = self._held(system)
        kept = self._keep(held, ("vcm", "xcm", "angmom", "omega", "quat", "ex", "ey", "ez"))
        mk.bodies_initial(b.xcm, b.vcm, b.fcm, b.torque, b.angmom, b.omega, b.quat, b.inertia, b.ex, b.ey, b.ez,
                          b.masstotal, b.fflag, b.tflag, b.n, dt, 0.5 * dt, 0.5 * dt)
        if kept:
            self._restore(held, kept)
            # a body not yet released by its stream only drifts with v_integrate
            b.vcm[held] = b.v_integrate[held]
            b.xcm[held] = b.xcm[held] + dt * b.vcm[held]
        self._place_members(system, positions=True)

    def post_force(self, system, run) -> None:
        if run.in_setup:  # 3.8's setup sums the setup forces; during steps final_integrate does
            self._gather(system)

    def final_integrate(self, system, run) -> None:
        mk = _kernels()
        b = self.bodies
        if not b.n:
            return
        self._gather(system)
        held = self._held(system)
        kept = self._keep(held, ("vcm", "angmom", "omega"))
        mk.bodies_final(b.vcm, b.fcm, b.torque, b.angmom, b.omega, b.inertia, b.ex, b.ey, b.ez, b.masstotal,
                        b.fflag, b.tflag, b.n, 0.5 * system.dt)
        if kept:
            self._restore(held, kept)
        self._place_members(system, positions=False)

    # ---- insert/stream: bodies carried to the face, then released ------------------------
    def calc_n_steps(self, row: int, step: int, dt: float, p_ref, normal, v_normal_mag: float) -> int:
        """Steps until body `row` reaches the face: its start step if it has one, else
        trunc(((p_ref − xcm)·n)/(|v_n|·dt)) (no tiny added, unlike a sphere's), which becomes its
        start step; the body then drifts with v_n."""
        b = self.bodies
        if b.start_step[row] >= 0:
            return int(b.start_step[row]) - step
        rel = (p_ref[0] - b.xcm[row, 0], p_ref[1] - b.xcm[row, 1], p_ref[2] - b.xcm[row, 2])
        dist = rel[0] * normal[0] + rel[1] * normal[1] + rel[2] * normal[2]
        n_steps = int(dist / (v_normal_mag * dt))
        b.start_step[row] = n_steps + step
        return n_steps

    def set_v_integrate(self, row: int, v_normal) -> None:
        self.bodies.v_integrate[row] = v_normal

    def release(self, row: int, step: int, v, omega) -> None:
        """The stream's release of body `row`: vcm and ω set (L stays), integrated from now on."""
        b = self.bodies
        if b.start_step[row] >= 0 and step >= b.start_step[row]:
            b.vcm[row] = v
            b.omega[row] = omega
            b.start_step[row] = -1

    def _held(self, system) -> np.ndarray | None:
        b = self.bodies
        if not any(getattr(f, "style", "") == "insert/stream" for f in system.fixes):
            return None
        held = system.step < b.start_step
        return held if held.any() else None

    def _keep(self, held, names) -> dict | None:
        if held is None:
            return None
        return {name: getattr(self.bodies, name)[held].copy() for name in names}

    def _restore(self, held, kept: dict) -> None:
        for name, rows in kept.items():
            getattr(self.bodies, name)[held] = rows

    # ---- helpers -----------------------------------------------------------------------
    @staticmethod
    def _gravity(system) -> tuple[float, float, float]:
        from pyliggghts.engine.fixes import GravityFix

        for fix in system.fixes:
            if isinstance(fix, GravityFix):
                return fix.acceleration
        return (0.0, 0.0, 0.0)

    def _gather(self, system) -> None:
        mk = _kernels()
        b = self.bodies
        if not b.n:
            return
        st = system.state
        a = st.arrays
        gx, gy, gz = self.gravity
        mk.gather_forces(a["f"], a["torque"], a["x"], self.body_row, st.n, b.xcm, b.masstotal, b.fcm, b.torque,
                         b.n, gx, gy, gz)

    def _place_members(self, system, positions: bool) -> None:
        mk = _kernels()
        st = system.state
        a = st.arrays
        b = self.bodies
        mk.set_members(a["x"], a["v"], a["omega"], self.body_row, self.displace, b.xcm, b.vcm, b.omega, b.ex, b.ey,
                       b.ez, st.n, positions)

    # ---- energies (thermo ke, compute ke/multisphere, erotate/multisphere) --------------
    def kinetic_energy(self, mvv2e: float = 1.0) -> float:
        """½·mvv2e·Σ M·|vcm|², body order."""
        mk = _kernels()
        b = self.bodies
        return 0.5 * mvv2e * float(mk.bodies_kinetic_sum(b.vcm, b.masstotal, b.n)) if b.n else 0.0


    def rotational_energy(self) -> float:
        """½·Σ I_k·ω_k² with ω_body = (R(q)ᵀL)/I, body order (3.8's extract_rke)."""
        b = self.bodies
        return 0.5 * float(_kernels().bodies_rotational_sum(b.quat, b.angmom, b.inertia, b.n)) if b.n else 0.0

    def angular_momentum(self) -> np.ndarray:
        """Σ L over the bodies (space frame, about each centre of mass)."""
        return self.bodies.angmom.sum(axis=0) if self.bodies.n else np.zeros(3)


def find_clumps(system) -> FixMultisphere | None:
    """The deck's fix multisphere (3.8 allows one), or None."""
    for fix in system.fixes:
        if isinstance(fix, FixMultisphere):
            return fix
    return None
