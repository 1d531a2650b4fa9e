"""`fix ID group insert/stream seed S distributiontemplate D nparticles N|mass M
particlerate R|massrate MR [general keywords] insertion_face F (extrude_length L | insert_every IE
[duration d]) [parallel yes|no] [ntry_mc n]`

Particles are born in the face F (a `fix mesh/surface` mesh, planar) extruded by L against
its normal n, the normal of triangle 0 turned to point along the insertion velocity. Until a
particle's centre reaches the face plane it is carried by formula, not integrated:
x = x_ins + v_n·((step − i_step)·dt), v = v_n = (v·n)·n, ω = f = τ = 0, set at the end of every
step; on its release step it gets the insertion velocity and spin.

One event at step s (pre_exchange of a forced rebuild), as LIGGGHTS 3.8 draws it:

    n = trunc(rate·IE·dt + u) (capped by what is left) ──▶ insertion fraction: the share of
    ntry_mc points of the extruded face inside the box (first event, and every event while the
    box can change) ──▶ split between templates (distribution draws) ──▶ positions: a face point
    (the mesh's generator, seeded 179424799, not the user's seed) plus a depth (insert draw),
    retried while outside the box (and, with the overlap check, near its border or overlapping
    an atom near the face or one placed before) ──▶ atoms with v = v_n ──▶ release data:
    x_ins, s, release step s + trunc(((p_ref − x)·n + 1e-14)/(|v_n|·dt)), v_n, v, ω.

IE = trunc((L + 1e-14)/(dt·|v_n|)) when L is given; else L = d·dt·|v_n| with d = IE by default.

Clumps (particletemplate/multisphere, `vel constant` only): the centre is drawn with the
bounding radius, members are tested one by one with the overlap check, the body starts with
v_n and no spin and waits for its centre of mass (fix multisphere drifts it, docs/multisphere.md §5).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from pyliggghts.deck.commands import Command
from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.insert.distribution import Distribution
from pyliggghts.insert.keywords import ArgReader
from pyliggghts.insert.pack import (
    GENERAL_KEYWORDS, InsertFixBase, InsertOptions, InsertReport, existing_partners,
    lookup_distribution, read_general_keywords,
)
from pyliggghts.insert.random import ParkMiller
from pyliggghts.insert.rate_region import RATE_KEYWORDS, _rate_keyword_readers

STREAM_KEYWORDS = ("insertion_face", "extrude_length", "duration", "duration_time", "parallel", "ntry_mc",
                   "save_template")
MESH_SEED = 179424799  # every mesh's own generator starts here
TINY = 1e-14  # added before truncating step counts
SUBDOMAIN_PAD = 1e-8  # a sub-box face on the box face is moved out by this much
RELEASE = "release_fix_insert_stream"  # per-atom release data: x_ins, i_step, r_step, v_n, v, ω
RELEASE_WIDTH = 14
WHERE = "./src/fix_insert.cpp"  # where 3.8 reports its insertion warnings from


@dataclass(frozen=True)
class StreamTarget:
    """The stream keywords: the face's mesh id; total particles (nparticles) or mass (mass),
    math.inf for INF; the rate per time unit in particles or mass; L (0 = from insert_every);
    duration in steps (0 = insert_every)."""

    face: str
    total: float
    total_is_mass: bool
    rate: float
    rate_is_mass: bool
    extrude_length: float = 0.0
    duration: int = 0
    parallel: bool = False
    ntry_mc: int = 100000


def mesh_generator(mesh) -> ParkMiller:
    """The face mesh's own generator (one per mesh, shared by every fix inserting on it)."""
    rng = getattr(mesh, "insertion_random", None)
    if rng is None:
        rng = ParkMiller(MESH_SEED)
        mesh.insertion_random = rng
    return rng


def is_planar(mesh) -> bool:
    """3.8's test: every listed edge neighbour has |n_i·n_j| > curvature."""
    normal = mesh.surface_norm
    for t, neighbours in enumerate(mesh.neigh_faces):
        for j in neighbours:
            if j < 0:
                continue
            a, b = normal[t], normal[j]
            if not abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) > mesh.curvature:
                return False
    return True


def _dot(a, b) -> float:
    return float(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


def _mag(a) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


class InsertStream(InsertFixBase):
    """`fix insert/stream`: a particle rate through a planar face, carried to the face by formula."""

    style = "insert/stream"

    def __init__(self, id, group, options: InsertOptions, target: StreamTarget, distribution: Distribution,
                 mesh, step_defined: int = 0, group_bits: Mapping[str, int] | None = None, dt: float = 1.0,
                 insert_every_given: bool = False) -> None:
        super().__init__(id, group, options, distribution, None, step_defined, group_bits)
        self.target = target
        self.mesh = mesh
        self.dt = dt
        self.insert_every_given = insert_every_given
        self.groupbit = np.int32(1 << (group_bits or {}).get(group, 0))
        self.next_step = self.first_step  # 0 once done
        self.most_recent = -1
        self.exact = options.exact
        self.fraction_pending = True  # the insertion fraction is measured at the first event
        self.fraction = 0.0
        self.integrator = True  # the first insert/stream fix moves every stream's atoms
        self.print_stats = True  # the per-event INFO lines (verbose no: off)
        self.gave_up = 0  # all_in draws of the last event that used up their 500 tries
        self.planar_face = False  # the face is a mesh/surface/planar (all_in needs one)

    @classmethod
    def from_command(cls, command: Command, fixes: Mapping[str, object], meshes: Mapping[str, object],
                     step: int = 0, groups: Mapping[str, int] | None = None, dt: float = 1.0,
                     mesh_fixes: Mapping[str, object] | None = None) -> "InsertStream":
        """From `fix ID group insert/stream ...`; `meshes` maps mesh fix ids to TriMesh objects,
        `mesh_fixes` (optional) all fix ids to their style, to tell a non-mesh fix apart."""
        words = command.args
        reader = ArgReader(command, 3, f"fix {words[0].text if words else '?'} insert/stream")
        rate_words: dict = {}
        options = read_general_keywords(reader, STREAM_KEYWORDS, _rate_keyword_readers(rate_words))
        if options.quat_random:
            word = next((w for w in words if w.text == "orientation"), words[2])
            raise DeckError.at(word.span, "not supported yet: insert/stream with 'orientation random'")
        every_given = "insert_every" in command.arg_texts()[:reader.pos]
        if every_given and options.insert_every == 0:
            raise reader.error("'insert_every' must be > 0", words[2])
        target = _read_stream_keywords(reader, rate_words, meshes, mesh_fixes or {}, dt)
        distribution = lookup_distribution(reader, fixes, options.distribution, clumps_ok=True)
        if distribution.has_clumps and options.vel_style != "constant":
            raise DeckError.at(command.span, f"Fix insert/stream (id {words[0].text}): Currently only fix "
                               "insert/stream with multisphere particles only supports constant velocity")
        if options.start is not None and options.start < step + 1:
            word = next(w for w in words if w.text == "start")
            raise reader.error("'start' step can not be before current step", word)
        fix = cls(words[0].text, words[1].text, options, target, distribution, meshes[target.face], step,
                  groups, dt, every_given)
        fix.span = words[0].span
        fix.planar_face = (mesh_fixes or {}).get(target.face) == "mesh/surface/planar"
        texts = command.arg_texts()
        fix.print_stats = not any(texts[k] == "verbose" and texts[k + 1] == "no" for k in range(len(texts) - 1))
        return fix

    # ---- restart -----------------------------------------------------------------------
    def get_state(self) -> dict:
        saved = super().get_state()
        saved.update(next_step=self.next_step, most_recent=self.most_recent, exact=self.exact,
                     fraction_pending=self.fraction_pending, fraction=self.fraction)
        return saved

    def set_state(self, saved: dict) -> None:
        super().set_state(saved)
        for key in ("next_step", "most_recent", "exact", "fraction_pending", "fraction"):
            setattr(self, key, saved[key])

    # ---- the fix hooks -----------------------------------------------------------------
    def setup(self, system, run) -> None:
        if self.distribution.has_clumps:
            from pyliggghts.engine.multisphere import find_clumps

            self.clumps = find_clumps(system)
            if self.clumps is None:
                raise DeckError.at(self.span, f"fix {self.id} {self.style}: Multi-sphere particle inserted: "
                                   "You have to use exactly one fix multisphere")
        release_array(system.state)
        self.dt = system.dt  # the release steps of later events use the current timestep
        first = [f for f in system.fixes if isinstance(f, InsertStream)]
        self.integrator = bool(first) and first[0] is self
        run.emit(self.prepare(system.domain, system.step))

    def forces_reneighbor(self, step: int) -> bool:
        return step == self.next_step

    def global_vector(self):
        """f_ID[1], f_ID[2]: particles and mass inserted so far."""
        return np.array([float(self.n_inserted), self.mass_inserted])

    def end_of_step(self, system, run) -> None:
        if not self.integrator:
            return
        from pyliggghts.insert.stream_kernels import move_unreleased  # numba: only while running

        st = system.state
        a = st.arrays
        if RELEASE not in a or st.n == 0:
            return
        body_row = self._body_rows(st)
        rows = np.full(st.n, -1, np.int64) if body_row is None else body_row
        move_unreleased(system.step, system.dt, self.groupbit, a["mask"], a[RELEASE], a["x"], a["v"], a["omega"],
                        a["f"], a["torque"], st.n, rows)
        if body_row is not None:
            # members on their release step release their body (the first one does it)
            rd = a[RELEASE][:st.n]
            due = (body_row >= 0) & ((a["mask"][:st.n] & self.groupbit) != 0) & (rd[:, 3] != 0.0) \
                & ~((rd[:, 3] < 1e-13) & (rd[:, 3] > -1e-13)) & ((rd[:, 4] + 1e-14).astype(np.int64) == system.step)
            for i in np.flatnonzero(due):
                self.clumps.release(int(body_row[i]), system.step, rd[i, 8:11].copy(), rd[i, 11:14].copy())

    def prescribed_atoms(self, system):
        """The group's atoms held on their insertion path this step (end_of_step sets their x, v,
        ω and clears f, τ until the release step), as move_unreleased decides."""
        st = system.state
        a = st.arrays
        if not self.integrator or RELEASE not in a or st.n == 0:
            return None
        rd = a[RELEASE][:st.n]
        inserted = (rd[:, 3] != 0.0) & ~((rd[:, 3] < 1e-13) & (rd[:, 3] > -1e-13))
        held = inserted & (system.step <= (rd[:, 4] + 1e-14).astype(np.int64))
        return held & ((a["mask"][:st.n] & self.groupbit) != 0)

    def reset_timestep(self, system, new_step: int, old_step: int) -> None:
        """`reset_timestep`: the event schedule shifts with the step (a finished one too), and
        every atom's release data restarts from its current position with its steps shifted by
        the same amount and this fix's v_n. 3.8 does this in every insert/stream fix, so with
        several the shifts add up and the last one's v_n stays."""
        self.next_step += new_step - old_step
        st = system.state
        rd = release_array(st)[:st.n]
        rd[:, 0:3] = st.x
        rd[:, 3] -= float(old_step - new_step)
        rd[:, 4] -= float(old_step - new_step)
        rd[:, 5:8] = self.v_normal if self._is_setup else 0.0

    # ---- setup -------------------------------------------------------------------------
    def prepare(self, domain: Domain, step: int) -> list:
        """First run setup: the insertion properties from the face, velocity and rate, and
        the INFO lines LIGGGHTS prints (the first as a (screen, log file) pair). Later setups
        do nothing."""
        if self._is_setup:
            return []
        self._is_setup = True
        self._insertion_properties()
        n_total, per_event, every = self.ninsert, self.ninsert_per, self.insert_every
        rate, mass_rate = self.particle_rate, self.mass_rate
        # the screen has two blanks before "(mass rate", the log file a comma and one blank
        screen = (f"INFO: Particle insertion {self.id}: {per_event:f} particles every {every} steps - particle rate "
                  f"{rate:f}  (mass rate {mass_rate:e})")
        head = (screen, screen.replace("  (mass rate", ", (mass rate"))
        if self.ninsert_exists:
            if n_total <= per_event:
                self.final_step = self.first_step
            else:
                self.final_step = int(self.first_step + int(float(n_total) / per_event) * float(every))
            return [head, f"      {n_total} particles (mass {self.mass_total:e}) within "
                          f"{self.final_step - self.first_step} steps"]
        return [head]

    def _error(self, message: str) -> DeckError:
        return DeckError.at(self.span, f"Fix {self.style} (id {self.id}): {message}")

    def _insertion_properties(self) -> None:
        """Normal, v_n, p_ref, insert_every / extrude length, counts and the extruded bounding box."""
        mesh, t, o = self.mesh, self.target, self.options
        if not is_planar(mesh):
            raise self._error("command requires a planar face for insertion")
        if o.all_in and not self.planar_face:
            raise self._error("using all_in yes requires you to use a fix mesh/surface/planar")
        v_insert = np.array(o.vel, dtype=np.float64)
        normal = np.array(mesh.surface_norm[0], dtype=np.float64)
        if _dot(v_insert, normal) < 0:
            normal = normal * -1.0
        dot = _dot(v_insert, normal)
        self.normal = normal
        self.v_normal = normal * dot
        self.v_normal_mag = _mag(self.v_normal)
        if self.v_normal_mag < 1.0e-3:
            raise self._error("insertion velocity projected on face normal is < 1e-3")
        self.p_ref = np.array(mesh.nodes[0, 0], dtype=np.float64)
        if _mag(v_insert) < 1e-5:
            raise self._error("insertion velocity too low")
        length = t.extrude_length
        if not self.insert_every_given and length == 0.0:
            raise self._error("must define either 'insert_every' or 'extrude_length'")
        if self.insert_every_given and length > 0.0:
            raise self._error("must not provide both 'insert_every' and 'extrude_length'")
        if length > 0.0 and t.duration > 0:
            raise self._error("must not provide both 'extrude_length' and 'duration'")
        dt = self.dt
        r_bound = self.distribution.max_radius
        if not self.insert_every_given:
            if length < 3.0 * r_bound and (o.all_in or o.overlapcheck):
                raise self._error("'extrude_length' is too small")
            every = int((length + TINY) / (dt * self.v_normal_mag))
            if every == 0:
                raise self._error("insertion velocity too high or extrude_length too low")
        else:
            every = o.insert_every
            duration = t.duration or every
            if duration > every:
                raise self._error("'duration' > 'insert_every' not allowed")
            length = float(duration) * dt * self.v_normal_mag
            if length < 2.0 * r_bound:
                raise self._error("'insert_every' or 'vel' is too small, or (bounding) radius of inserted "
                                  "particles too large")
        self.insert_every, self.extrude_length = every, length
        mass_expect = self.distribution.mass_expect
        self.ninsert_exists = not math.isinf(t.total)
        if not self.ninsert_exists:
            self.ninsert = 0
        elif t.total_is_mass:
            if t.total / mass_expect > 2.e9:
                raise self._error("you are attempting to insert more than 2e9 particles. Reduce the mass to be "
                                  "inserted or increase the particle diameter")
            self.ninsert = int((t.total + TINY) / mass_expect)
        else:
            self.ninsert = int(t.total)
        if t.rate_is_mass:
            self.particle_rate, self.mass_rate = t.rate / mass_expect, t.rate
        else:
            self.particle_rate, self.mass_rate = t.rate, t.rate * mass_expect
        self.ninsert_per = self.particle_rate * (float(every) * dt)
        self.mass_total = float(self.ninsert) * mass_expect if self.ninsert_exists else 0.0
        lo = mesh.nodes.reshape(-1, 3).min(axis=0)
        hi = mesh.nodes.reshape(-1, 3).max(axis=0)
        shift = normal * -length
        self.bbox_lo = np.minimum(lo, lo + shift)
        self.bbox_hi = np.maximum(hi, hi + shift)
        self.face_lo, self.face_hi = lo, hi
        self.ext_min, self.ext_max = 0.0, length

    # ---- one event ---------------------------------------------------------------------
    def _fraction(self, domain: Domain) -> float:
        """Share of the extruded face inside this (the only) sub-domain, by Monte Carlo on the
        mesh generator and the insert generator; with `parallel yes` also the depth range of
        the extrusion that the sub-box holds."""
        from pyliggghts.insert.stream_kernels import count_in_subdomain

        self.fraction_pending = False
        mesh_rng = mesh_generator(self.mesh)
        check_lo, check_hi = _subdomain_checks(domain)
        ntry = self.target.ntry_mc
        n_in, mesh_rng.seed, self.rng.seed = count_in_subdomain(
            np.int64(mesh_rng.seed), np.int64(self.rng.seed), ntry, self.mesh.area_acc, self.mesh.nodes,
            self.normal, self.extrude_length, check_lo, check_hi)
        mesh_rng.seed, self.rng.seed = int(mesh_rng.seed), int(self.rng.seed)
        self.fraction = float(n_in) / float(ntry)
        length = self.extrude_length
        if self.target.parallel:
            ext_min, ext_max = length, 0.0
            lo, hi = np.asarray(domain.lo, float), np.asarray(domain.hi, float)
            for ix in range(2):
                for iy in range(2):
                    for iz in range(2):
                        edge = ((lo[0] if ix == 0 else hi[0]) - self.p_ref[0],
                                (lo[1] if iy == 0 else hi[1]) - self.p_ref[1],
                                (lo[2] if iz == 0 else hi[2]) - self.p_ref[2])
                        d = -_dot(edge, self.normal)
                        if 0.0 < d < length:
                            ext_max, ext_min = max(ext_max, d), min(ext_min, d)
                        elif d < 0.0:
                            ext_min = 0.0
                        elif d >= length:
                            ext_max = length
            if ext_min == length:
                ext_min = 0.0
            if ext_max == 0.0:
                ext_max = length
            self.ext_min, self.ext_max = ext_min, ext_max
        if self.fraction < 0.9 or self.fraction > 1.1:
            raise self._error("insertion volume could not be distributed properly in parallel. Bad decomposition "
                              "or insertion face extrusion is too small or outside domain")
        return self.fraction

    def maybe_insert(self, step: int, state: ParticleState, domain: Domain) -> InsertReport | None:
        """Called in pre_exchange of every rebuild step; inserts on the scheduled step."""
        if step != self.next_step or self.most_recent == step:
            return None
        self.most_recent = step
        lines: list[str] = []
        if not (_in_domain(self.bbox_lo, domain) and _in_domain(self.bbox_hi, domain)):
            lines.append("WARNING: Fix insert/stream: Extruded insertion face extends outside domain, may not "
                         "insert all particles correctly (./src/fix_insert_stream.cpp:561)")
        n = int(self.ninsert_per + self.rng.uniform())
        if self.ninsert_exists and self.n_inserted + n > self.ninsert:
            n = self.ninsert - self.n_inserted
        if self.ninsert_exists and self.n_inserted + n >= self.ninsert:
            n = max(self.ninsert - self.n_inserted, 0)
            self.exact = True
        if self.fraction_pending or self.box_can_change(domain):
            self._fraction(domain)
        if self.exact:
            if self.fraction < 0.02:
                raise self._error("Internal error distributing particles to processes")
            n_local = int((self.fraction / self.fraction) * float(n))
        else:
            n_local = int(self.fraction * float(n) + self.rng.uniform())
        which, radius, density = self.distribution.generate(n_local, self.exact)
        wanted = len(which)
        if wanted == 0:
            lines.append("WARNING: Particle insertion: Inserting no particle - check particle insertion settings "
                         f"({WHERE}:703)")
            if not self.ninsert_exists or self.n_inserted < self.ninsert:
                self.next_step += self.insert_every
            return InsertReport(step, 0, 0, 0.0, self.n_inserted, self.mass_inserted, lines)
        extent = np.asarray(domain.hi, float) - np.asarray(domain.lo, float)
        dim = int(np.argmin(extent))
        if extent[dim] < 2.2 * self.distribution.max_radius:
            lines.append(f"WARNING: Particle insertion on proc 0: sub-domain is smaller than the bounding radius of "
                         f"insert particles to insert: \nMax. bounding sphere diameter is "
                         f"{2.0 * self.distribution.max_radius:f}, sub-domain extent in {'xyz'[dim]} direction is "
                         f"only {extent[dim]:f}  ({WHERE}:730)")
        if self.distribution.has_clumps and self.options.overlapcheck:
            positions, self.placed_axes = self._place_clumps(state, domain, which, radius,
                                                             wanted * self.options.maxattempt)
        else:
            positions, self.placed_axes = self._place(state, domain, radius, wanted * self.options.maxattempt), None
        lines += ["WARNING: 'All_in yes' did not succeed (./src/tri_mesh_planar_I.h:95)"] * self.gave_up
        placed = len(positions)
        which, radius, density = which[:placed], radius[:placed], density[:placed]
        velocity = np.broadcast_to(self.v_normal, (placed, 3))
        first = state.n
        if self.distribution.has_clumps:
            mass = self._append_clumps(state, which, positions)
        else:
            mass = self._append(state, which, positions, velocity, radius, density)
        self._release_data(state, first, step)
        self.events += 1
        self.n_inserted += placed
        self.mass_inserted += mass
        if self.print_stats:
            lines.append(f"INFO: Particle insertion {self.id}: inserted {placed} particle templates (mass {mass:e}) "
                         f"at step {step}")
            lines.append(f" - a total of {self.n_inserted} particle templates (mass {self.mass_inserted:e}) "
                         "inserted so far.")
        if placed < wanted:
            lines.append(f"WARNING: Particle insertion: Less insertions than requested ({WHERE}:814)")
        if not self.ninsert_exists or self.n_inserted < self.ninsert:
            self.next_step += self.insert_every
        else:
            self.next_step = 0
        return InsertReport(step, wanted, placed, mass, self.n_inserted, self.mass_inserted, lines)

    def _append(self, state, which, positions, velocity, radius, density) -> float:
        if len(which) == 0:
            return 0.0
        mass = self.append_atoms(state, which, positions, velocity, radius, density)
        state.arrays["omega"][state.n - len(which):state.n] = 0.0
        return mass

    def _append_clumps(self, state, which, positions) -> float:
        """Clumps (and spheres) at the placed centres, moving with v_n and no spin; the event's
        bodies go to fix multisphere at once."""
        from pyliggghts.insert.multisphere_template import MultisphereTemplate
        from pyliggghts.insert.pack import member_positions, rotated_axes

        mass = 0.0
        bodies: list = []
        zero = np.zeros(3)
        for k in range(len(which)):
            t = self.distribution.templates[which[k]]
            p = positions[k]
            start = state.n
            if isinstance(t, MultisphereTemplate):
                axes = self.placed_axes[k] if self.placed_axes is not None else rotated_axes(t.shape,
                                                                                              self.orientation())
                mass += self.append_clump(state, t, p, self.v_normal.copy(), member_positions(p, t.shape, axes),
                                          axes, bodies)
                bodies[-1] = bodies[-1][:4] + (zero, axes)
            else:
                mass += self.append_clump(state, t, p, self.v_normal.copy(), p.reshape(1, 3), None, bodies)
                state.arrays["omega"][start:state.n] = 0.0
        self.clumps.add_bodies(state, bodies)
        return mass

    def _place(self, state: ParticleState, domain: Domain, radius: np.ndarray, maxtry: int) -> np.ndarray:
        """Positions of the spheres that could be placed (a prefix of `radius`)."""
        from pyliggghts.insert.placement import PartnerGrid
        from pyliggghts.insert.stream_kernels import place_stream

        o = self.options
        mesh_rng = mesh_generator(self.mesh)
        check_lo, check_hi = _subdomain_checks(domain)
        sub_lo, sub_hi = np.asarray(domain.lo, float), np.asarray(domain.hi, float)
        if o.overlapcheck:
            x_old, r_old = self._partners(state, domain)
        else:
            x_old, r_old = np.zeros((0, 3)), np.zeros(0)
        lo, hi = self._overlap_box(domain)
        grid = PartnerGrid(x_old, r_old, len(radius), lo, hi, float(radius.max()))
        m = self.mesh
        near = planar_edge_lists(m) if o.all_in else (np.zeros(m.n), np.full((m.n, 6), -1), np.full((m.n, 6), -1))
        face = (m.area_acc, m.nodes, m.edge_vec, m.edge_len, m.edge_norm, *near)
        out, placed, mesh_seed, seed, gave_up = place_stream(
            np.int64(mesh_rng.seed), np.int64(self.rng.seed), np.ascontiguousarray(radius, np.float64), maxtry,
            o.overlapcheck, o.all_in, face, self.normal, self.ext_min, self.ext_max,
            check_lo, check_hi, sub_lo, sub_hi, grid.x, grid.radius, grid.count, grid.grid_lo, grid.inv_cell,
            grid.ncell, grid.head, grid.next_in_cell)
        mesh_rng.seed, self.rng.seed = int(mesh_seed), int(seed)
        self.gave_up = int(gave_up)
        return out[:placed].copy()

    def _place_clumps(self, state: ParticleState, domain: Domain, which, radius: np.ndarray, maxtry: int):
        """The overlap-checked candidate loop for clumps (and spheres): each particle's centre
        drawn with its bounding radius as for spheres, then every member x_j tested against the
        partners; an accepted particle's members join them. Returns (centres, turned axes)."""
        from pyliggghts.insert.multisphere_template import MultisphereTemplate
        from pyliggghts.insert.pack import member_positions, rotated_axes
        from pyliggghts.insert.placement import PartnerGrid, grid_overlaps
        from pyliggghts.insert.stream_kernels import candidate, dist_subbox_borders, in_subdomain

        o = self.options
        templates = self.distribution.templates
        mesh_rng = mesh_generator(self.mesh)
        check_lo, check_hi = _subdomain_checks(domain)
        sub_lo, sub_hi = np.asarray(domain.lo, float), np.asarray(domain.hi, float)
        x_old, r_old = self._partners(state, domain)
        lo, hi = self._overlap_box(domain)
        capacity = sum(len(templates[i].shape.radius) if isinstance(templates[i], MultisphereTemplate) else 1
                       for i in which)
        grid = PartnerGrid(x_old, r_old, capacity, lo, hi, self._max_member_radius())
        m = self.mesh
        near = planar_edge_lists(m) if o.all_in else (np.zeros(m.n), np.full((m.n, 6), -1), np.full((m.n, 6), -1))
        face = (m.area_acc, m.nodes, m.edge_vec, m.edge_len, m.edge_norm, *near)
        mesh_seed, seed = np.int64(mesh_rng.seed), np.int64(self.rng.seed)
        gave_up = np.zeros(1, dtype=np.int64)
        p = np.empty(3)
        centres, axes_list = [], []
        ntry = 0
        while ntry < maxtry and len(centres) < len(which):
            t = templates[which[len(centres)]]
            clump = isinstance(t, MultisphereTemplate)
            rad = float(radius[len(centres)])
            radii = t.shape.radius if clump else np.array([rad])
            found = None
            while found is None and ntry < maxtry:
                while True:
                    mesh_seed, seed = candidate(mesh_seed, seed, rad, True, o.all_in, face, self.normal,
                                                self.ext_min, self.ext_max, p, gave_up)
                    ntry += 1
                    if not (ntry < maxtry and (not in_subdomain(p, check_lo, check_hi)
                                               or dist_subbox_borders(p, sub_lo, sub_hi) < rad)):
                        break
                if ntry < maxtry:
                    axes = rotated_axes(t.shape, self.orientation()) if clump else None
                    members = member_positions(p, t.shape, axes) if clump else p.reshape(1, 3).copy()
                    if not any(grid_overlaps(members[j], radii[j], grid.x, grid.radius, grid.grid_lo, grid.inv_cell,
                                             grid.ncell, grid.head, grid.next_in_cell) for j in range(len(radii))):
                        found = (p.copy(), axes)
                        for j in range(len(radii)):
                            grid.add(members[j], radii[j])
            if found is not None:
                centres.append(found[0])
                axes_list.append(found[1])
        mesh_rng.seed, self.rng.seed = int(mesh_seed), int(seed)
        self.gave_up = int(gave_up[0])
        return np.array(centres).reshape(-1, 3), axes_list

    def _max_member_radius(self) -> float:
        """3.8's maxrad: the largest sphere of any template (a clump's largest member)."""
        return max(getattr(t, "max_sphere_radius", t.max_radius) for t in self.distribution.templates)

    def _overlap_box(self, domain: Domain) -> tuple[np.ndarray, np.ndarray]:
        """The box of the overlap partners: the face box extruded by −(L + 6·r_max) along n,
        cut to the sub-box, grown by 3·r_max + 2·r_bound."""
        r_max = self._max_member_radius()
        delta = -(self.extrude_length + 2.0 * (3.0 * r_max))
        lo = np.minimum(self.face_lo, self.face_lo + delta * self.normal)
        hi = np.maximum(self.face_hi, self.face_hi + delta * self.normal)
        lo = np.where(lo < domain.lo, domain.lo, lo)
        hi = np.where(hi > domain.hi, domain.hi, hi)
        grow = 3.0 * r_max + 2.0 * self.distribution.max_radius
        return lo - grow, hi + grow

    def _partners(self, state: ParticleState, domain: Domain) -> tuple[np.ndarray, np.ndarray]:
        """Atoms (and periodic images) the overlap test sees: in the partner box, at most
        r_max downstream of the face and at most L + 3·r_max upstream, over the face."""
        from pyliggghts.insert.stream_kernels import points_on_face

        x, r = existing_partners(state, domain, 2.0 * self.distribution.max_radius)
        if len(r) == 0:
            return x, r
        lo, hi = self._overlap_box(domain)
        r_max = self._max_member_radius()
        rel = x - self.p_ref
        d = rel[:, 0] * self.normal[0] + rel[:, 1] * self.normal[1] + rel[:, 2] * self.normal[2]
        near = ~(d > r_max) & ~(d < -(self.extrude_length + 3.0 * r_max))
        near &= np.all((x >= lo) & (x <= hi), axis=1)
        idx = np.flatnonzero(near)
        projected = x[idx] + self.normal * d[idx, None]
        on_face = points_on_face(np.ascontiguousarray(projected), self.mesh.nodes)
        keep = idx[on_face]
        return np.ascontiguousarray(x[keep]), np.ascontiguousarray(r[keep])

    def _body_rows(self, state) -> np.ndarray | None:
        """Per atom the row of its body in fix multisphere (−1: a free sphere), or None."""
        if self.clumps is None:
            return None
        rows, _ = self.clumps.members.rows_for(state.arrays["tag"][:state.n])
        return rows

    def _release_data(self, state: ParticleState, first: int, step: int) -> None:
        """x_ins, insertion step, release step, v_n, insertion velocity and spin of atoms first.. ."""
        n = state.n
        if n == first:
            return
        rd = release_array(state)
        x = state.arrays["x"]
        scale = self.v_normal_mag * self.dt
        body_row = self._body_rows(state)
        for i in range(first, n):
            if body_row is not None and body_row[i] >= 0:
                # a member waits for its body, whose centre of mass sets the release step
                n_steps = self.clumps.calc_n_steps(int(body_row[i]), step, self.dt, self.p_ref, self.normal,
                                                   self.v_normal_mag)
                self.clumps.set_v_integrate(int(body_row[i]), self.v_normal)
            else:
                rel = self.p_ref - x[i]
                dist = _dot(rel, self.normal)
                n_steps = int((dist + TINY) / scale)
            rd[i, 0:3] = x[i]
            rd[i, 3] = float(step)
            rd[i, 4] = float(step + n_steps)
            rd[i, 5:8] = self.v_normal
            rd[i, 8:11] = self.velocity()
            rd[i, 11:14] = self.options.omega


def _edge_point_distance(mesh, t: int, e: int, p) -> float:
    d = p - mesh.nodes[t, e]
    along = _dot(mesh.edge_vec[t, e], d)
    if along < 0:
        return _mag(d)
    if along > mesh.edge_len[t, e]:
        return _mag(p - mesh.nodes[t, (e + 1) % 3])
    return abs(_dot(mesh.edge_norm[t, e], d))


def planar_edge_lists(mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per triangle: up to 6 active edges kept for the all_in test, and the smallest of their
    distances (1e8 for an empty slot), as `mesh/surface/planar` builds them once.

    The distance of an active edge (u, f) from triangle t is that of node f of u from an edge
    of t. The 6 slots fill in (u, edge of t, f) order; after that each further pair replaces the
    slot with the largest distance, whether or not it is nearer (3.8 does so)."""
    cached = getattr(mesh, "planar_edges", None)
    if cached is not None:
        return cached
    n = mesh.n
    min_dist = np.zeros(n)
    near_tri = np.full((n, 6), -1, dtype=np.int64)
    near_edge = np.full((n, 6), -1, dtype=np.int64)
    active = mesh.edge_active
    for t in range(n):
        dist = [1e8] * 6
        filled = 0
        for u in range(n):
            if not active[u].any():
                continue
            for e in range(3):
                for f in range(3):
                    if not active[u, f]:
                        continue
                    d = _edge_point_distance(mesh, t, e, mesh.nodes[u, f])
                    if filled < 6:
                        slot = filled
                        filled += 1
                    else:
                        slot = max(range(6), key=lambda k: (dist[k], -k))  # first of the largest
                    near_tri[t, slot], near_edge[t, slot], dist[slot] = u, f, d
        min_dist[t] = min(dist)
    mesh.planar_edges = (min_dist, near_tri, near_edge)
    return mesh.planar_edges


def release_array(state: ParticleState) -> np.ndarray:
    """The per-atom release data (float64[capacity, 14]), created on first use; it follows
    the atoms through sorting, growth and restart files like the other per-atom arrays."""
    a = state.arrays
    if RELEASE not in a:
        a[RELEASE] = np.zeros((len(a["tag"]), RELEASE_WIDTH))
    return a[RELEASE]


def rescale_release_steps(release: np.ndarray, x: np.ndarray, step: int, dt: float) -> None:
    """After read_restart (3.8's recalc_release_restart, when insert/stream is created again):
    the remaining steps of every atom not yet released are rescaled by dt_old/dt, with dt_old
    = |x − x_ins| / (|v_n|·(step − i_step)) measured from its travel so far, and truncated;
    with the same dt the ratio is only nearly 1, so a release may come one step earlier."""
    for i in np.flatnonzero(release[:, 4] > float(step)):
        rd = release[i]
        d0, d1, d2 = x[i, 0] - rd[0], x[i, 1] - rd[1], x[i, 2] - rd[2]
        travelled = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        speed = math.sqrt(rd[5] * rd[5] + rd[6] * rd[6] + rd[7] * rd[7])
        elapsed = speed * (float(step) - rd[3])
        if elapsed == 0.0:
            continue  # 3.8 divides by zero here (an atom inserted at the restart step)
        ratio = (travelled / elapsed) / dt
        rd[4] = float(step) + float(int(ratio * (rd[4] - float(step))))


def forget_release_data(system) -> None:
    """After `unfix` of the last insert/stream fix the release data is gone (a later stream
    starts from zeros, so no atom is carried by stale data)."""
    if not any(isinstance(f, InsertStream) for f in system.fixes):
        system.state.arrays.pop(RELEASE, None)


def _subdomain_checks(domain: Domain) -> tuple[np.ndarray, np.ndarray]:
    """The bounds of 3.8's sub-domain test (lo ≤ x < hi), padded by 1e-8 where the sub-box
    face is the box face (always, on one process)."""
    lo, hi = np.asarray(domain.lo, float), np.asarray(domain.hi, float)
    return lo - SUBDOMAIN_PAD, hi + SUBDOMAIN_PAD


def _in_domain(p, domain: Domain) -> bool:
    return bool(np.all((p >= domain.lo) & (p <= domain.hi)))


def _read_stream_keywords(reader: ArgReader, rate_words: dict, meshes: Mapping[str, object],
                          mesh_fixes: Mapping[str, object], dt: float) -> StreamTarget:
    opts: dict = {}
    while reader.more():
        word = reader.next("keyword")
        key = word.text
        if key == "insertion_face":
            face = reader.next(key)
            if face.text not in meshes:
                if face.text in mesh_fixes:
                    raise reader.error("The fix belonging to the id you provided is not of type mesh", face)
                raise reader.error(f"Could not find fix mesh/surface id you provided ('{face.text}')", face)
            opts["face"] = face.text
        elif key == "extrude_length":
            vword = reader.args[reader.pos] if reader.more() else None
            opts["extrude_length"] = reader.float_(key)
            if opts["extrude_length"] < 0.0:
                raise reader.error("invalid extrude_length", vword)
        elif key in ("duration", "duration_time"):
            vword = reader.args[reader.pos] if reader.more() else None
            value = reader.float_(key)
            opts["duration"] = int(value / dt) if key == "duration_time" else int(value)
            if opts["duration"] < 1:
                raise reader.error("'duration' can not be < 1", vword)
        elif key == "parallel":
            opts["parallel"] = reader.yes_no(key)
        elif key == "ntry_mc":
            vword = reader.args[reader.pos] if reader.more() else None
            opts["ntry_mc"] = reader.int_(key)
            if opts["ntry_mc"] < 1000:
                raise reader.error("ntry_mc must be > 1000", vword)
        elif key == "save_template":
            reader.yes_no(key)
        elif key in GENERAL_KEYWORDS or key in RATE_KEYWORDS:
            raise reader.error(f"unknown keyword or wrong keyword order: '{key}' must come before the "
                               f"insert/stream keywords ({', '.join(STREAM_KEYWORDS[:5])}, ntry_mc)", word)
        else:
            raise reader.unknown(word, STREAM_KEYWORDS)
    where = reader.command.args[2]
    if "face" not in opts:
        raise reader.error("must define an insertion face", where)
    if "nparticles" in rate_words and "mass" in rate_words:
        raise reader.error("must not define both 'nparticles' and 'mass'", rate_words["mass"][1])
    if "particlerate" in rate_words and "massrate" in rate_words:
        raise reader.error("must not define both 'particlerate' and 'massrate'", rate_words["massrate"][1])
    if "nparticles" not in rate_words and "mass" not in rate_words:
        raise reader.error("must define either 'nparticles' or 'mass'", where)
    if "particlerate" not in rate_words and "massrate" not in rate_words:
        raise reader.error("must define either 'massrate' or 'particlerate'", where)
    total_is_mass = "mass" in rate_words
    rate_is_mass = "massrate" in rate_words
    total = rate_words["mass" if total_is_mass else "nparticles"][0]
    rate = rate_words["massrate" if rate_is_mass else "particlerate"][0]
    return StreamTarget(total=total, total_is_mass=total_is_mass, rate=rate, rate_is_mass=rate_is_mass, **opts)
