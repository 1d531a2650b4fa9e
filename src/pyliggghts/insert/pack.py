"""`fix ID group insert/pack seed S distributiontemplate D [general keywords] [pack keywords]`

Fills a region up to a target (particle count, volume fraction or mass) at insertion events.
Data flow of one event at step s (pre_exchange, after the drift):

    atoms in region ──▶ N (+1 insert draw in volume/mass modes) ──▶ MC volume redo if the box
    can change (region draws) ──▶ split between templates (distribution draws) ──▶ radii and
    densities (template draws) ──▶ candidate positions (region draws) and velocities (insert
    draws) with the overlap test ──▶ atoms appended, ids max+1, ...

Three generators are involved: the region's (reset to seed + 12 at the first setup), the
insert fix's (`seed`) and the distribution's; the templates own a fourth kind.
The same event core serves `insert/rate/region` (rate_region.py).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from pyliggghts.deck.commands import Command
from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.fix import Fix
from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.insert.distribution import Distribution
from pyliggghts.insert.keywords import ArgReader
from pyliggghts.insert.random import ParkMiller
from pyliggghts.insert.templates import sphere_mass

if TYPE_CHECKING:  # numba module: imported where an event places its spheres
    from pyliggghts.insert.placement import CandidateStream, PartnerGrid

REGION_SEED_OFFSET = 12  # the region generator restarts from insert seed + 12
FOUR_THIRDS_PI = 4.0 * math.pi / 3.0

GENERAL_KEYWORDS = (
    "seed", "distributiontemplate", "verbose", "maxattempt", "insert_every", "start",
    "overlapcheck", "all_in", "random_distribute", "compress_tags", "vel", "omega", "orientation",
)
PACK_KEYWORDS = (
    "region", "volumefraction_region", "particles_in_region", "mass_in_region",
    "check_dist_from_subdomain_border", "ntry_mc",
)


# ---- configuration ---------------------------------------------------------------------


@dataclass(frozen=True)
class InsertOptions:
    """The keywords every insertion fix shares (LIGGGHTS defaults)."""

    seed: int
    distribution: str
    maxattempt: int = 50
    insert_every: int = 0  # 0 = once
    start: int | None = None  # first event step; None = the step after the definition
    overlapcheck: bool = True
    all_in: bool = False
    exact: bool = True  # random_distribute exact | uncorrelated
    compress_tags: bool = False
    verbose: bool = False
    vel_style: str = "constant"  # constant | uniform | gaussian
    vel: tuple[float, float, float] = (0.0, 0.0, 0.0)
    vel_spread: tuple[float, float, float] = (0.0, 0.0, 0.0)
    omega: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat_random: bool = False  # orientation random: a unit quaternion per try (3 insertion draws)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)  # orientation constant / template


@dataclass(frozen=True)
class PackTarget:
    """What insert/pack fills the region to: mode is 'particles' | 'volumefraction' | 'mass'."""

    region: str
    mode: str
    value: float
    ntry_mc: int = 100000
    check_dist_from_subdomain_border: bool = True


@dataclass
class InsertReport:
    """What one insertion event did, with the log lines LIGGGHTS would print."""

    step: int
    requested: int
    inserted: int
    mass: float
    total_inserted: int
    total_mass: float
    lines: list[str] = field(default_factory=list)

    @property
    def complete(self) -> bool:
        return self.inserted >= self.requested


def read_general_keywords(reader: ArgReader, stop: tuple[str, ...],
                          extra: Mapping[str, Callable] | None = None) -> InsertOptions:
    """Generic insert keywords up to the first one in `stop` (the style's own keywords).
    `extra` maps further keywords of this section to readers `f(reader, word)`."""
    opts: dict = {}
    extra = extra or {}
    while reader.more() and reader.peek() not in stop:
        word = reader.next("keyword")
        key = word.text
        if key in extra:
            extra[key](reader, word)
        elif key == "seed":
            opts["seed"] = reader.seed("seed")
        elif key == "distributiontemplate":
            opts["distribution"] = reader.next(key).text
        elif key == "maxattempt":
            opts["maxattempt"] = reader.int_(key, minimum=1)
        elif key == "insert_every":
            if reader.peek() == "once":
                reader.next(key)
                opts["insert_every"] = 0
            else:
                opts["insert_every"] = reader.int_(key, minimum=1)
        elif key == "start":
            opts["start"] = reader.int_(key, minimum=0)
        elif key in ("overlapcheck", "all_in", "compress_tags", "verbose"):
            opts[key] = reader.yes_no(key)
            if key == "compress_tags" and opts[key]:
                raise reader.error("'compress_tags yes' (renumbering all atom ids after each "
                                   "insertion) is not supported", word)
        elif key == "random_distribute":
            opts["exact"] = reader.choice(key, ("exact", "uncorrelated")) == "exact"
        elif key == "vel":
            style = reader.choice(key, ("constant", "uniform", "gaussian"))
            opts["vel_style"] = style
            opts["vel"] = tuple(reader.float_(f"vel {style}") for _ in range(3))
            if style != "constant":
                opts["vel_spread"] = tuple(reader.float_(f"vel {style}") for _ in range(3))
        elif key == "omega":
            reader.choice(key, ("constant",))
            opts["omega"] = tuple(reader.float_("omega constant") for _ in range(3))
        elif key == "orientation":
            style = reader.choice(key, ("random", "template", "constant"))
            opts["quat_random"] = style == "random"
            if style == "constant":
                qword = reader.args[reader.pos] if reader.more() else None
                q = tuple(reader.float_("orientation constant") for _ in range(4))
                if abs(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] - 1.0) > 1e-10:
                    raise reader.error("quaternion not valid", qword)
                opts["quat"] = q
        else:
            raise reader.unknown(word, GENERAL_KEYWORDS + tuple(extra) + stop)
    for needed in ("seed", "distribution"):
        if needed not in opts:
            name = "distributiontemplate" if needed == "distribution" else needed
            raise reader.error(f"missing required keyword '{name}'", reader.command.args[2])
    return InsertOptions(**opts)


def lookup_distribution(reader: ArgReader, fixes: Mapping[str, object], fix_id: str,
                        clumps_ok: bool = False) -> Distribution:
    found = fixes.get(fix_id)
    if not isinstance(found, Distribution):
        word = next((w for w in reader.args if w.text == fix_id), None)
        kind = "is not a particledistribution/discrete" if found is not None else "does not exist"
        raise reader.error(f"distributiontemplate '{fix_id}' {kind}", word)
    if found.has_clumps and not clumps_ok:
        word = next((w for w in reader.args if w.text == fix_id), None)
        raise DeckError.at(word.span if word is not None else reader.command.span,
                           f"not supported yet: inserting multisphere clumps with {reader.command.args[2].text} "
                           f"(distribution '{fix_id}' holds a particletemplate/multisphere; insert/pack, "
                           "insert/rate/region and insert/stream can)")
    return found


def lookup_region(reader: ArgReader, regions: Mapping[str, object], region_id: str):
    found = regions.get(region_id)
    if found is None:
        word = next((w for w in reader.args if w.text == region_id), None)
        raise reader.error(f"region '{region_id}' does not exist", word)
    if type(getattr(found, "shape", None)).__name__ == "TetMesh":
        # 3.8 draws positions tetrahedron by tetrahedron (by volume) and has its own region volume
        word = next((w for w in reader.args if w.text == region_id), None)
        raise reader.error(f"region '{region_id}' is a mesh/tet region: insertion into mesh/tet regions is not "
                           f"supported yet", word)
    return found


# ---- region access ---------------------------------------------------------------------


class RegionView:
    """The region protocol of docs/architecture.md, with a fallback for region objects that
    offer only `extent()`/`contains()` and a Block/Cylinder `shape`."""

    def __init__(self, region) -> None:
        self.region = region
        self.id = getattr(region, "id", "?")

    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        if hasattr(self.region, "bounding_box"):
            lo, hi = self.region.bounding_box()
        else:
            lo, hi = self.region.extent()
        return np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)

    def inside(self, x: np.ndarray) -> np.ndarray:
        if hasattr(self.region, "inside"):
            return np.asarray(self.region.inside(x), dtype=bool)
        return np.asarray(self.region.contains(x), dtype=bool)

    def near_surface(self, x: np.ndarray, cut) -> np.ndarray:
        """Inside and closer than `cut` (scalar or per point) to the surface."""
        if hasattr(self.region, "near_surface"):
            return np.asarray(self.region.near_surface(x, cut), dtype=bool)
        return _near_surface_of_shape(self.region, x, cut) & self.inside(x)



class UnsupportedRegion(Exception):
    """A region shape or side whose all_in surface test pyliggghts does not have."""

def _near_surface_of_shape(region, x: np.ndarray, cut) -> np.ndarray:
    shape = getattr(region, "shape", None)
    if not getattr(region, "side_in", True) or shape is None:
        raise UnsupportedRegion(f"region {getattr(region, 'id', '?')}: no near_surface test")
    kind = type(shape).__name__
    if kind == "Block":
        lo, hi = np.asarray(shape.lo, float), np.asarray(shape.hi, float)
        near = np.zeros(len(x), dtype=bool)
        for k in range(3):
            near |= (x[:, k] - lo[k] < cut) | (hi[k] - x[:, k] < cut)
        return near
    if kind == "Cylinder":
        a, b = [k for k in range(3) if k != shape.axis]
        d1 = x[:, a] - shape.c1
        d2 = x[:, b] - shape.c2
        rho = np.sqrt(d1 * d1 + d2 * d2)
        along = x[:, shape.axis]
        near = (rho > 0.0) & (shape.radius - rho < cut)
        return near | (along - shape.lo < cut) | (shape.hi - along < cut)
    if kind == "Sphere":
        d = x - np.asarray(shape.centre, float)
        rho = np.sqrt((d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) + d[:, 2] * d[:, 2])
        return shape.radius - rho < cut
    raise UnsupportedRegion(f"region {region.id}: no near_surface test for {kind}")


def mc_region_volume(region: RegionView, rng: ParkMiller, ntry: int, box_lo, box_hi,
                     cut: float, all_in: bool) -> tuple[float, float]:
    """Monte-Carlo region volume, consuming 3·ntry region draws.

    p = lo + u·(hi − lo) per axis over the region's bounding box; points outside the box
    (inclusive bounds) are skipped; V_reg = (n_in/ntry)·V_bb with V_bb = (Δx·Δy)·Δz.
    V_loc counts only points not within `cut` of the surface (all_in), then is rescaled so
    that V_loc ← V_loc·(V_reg/V_loc). Returns (V_reg, V_loc).
    """
    lo, hi = region.bounding_box()
    u = rng.uniforms(3 * ntry).reshape(ntry, 3)
    p = lo + u * (hi - lo)
    in_box = np.all((p >= box_lo) & (p <= box_hi), axis=1)
    p = p[in_box]
    inside = region.inside(p)
    n_global = int(np.count_nonzero(inside))
    if all_in:
        n_local = int(np.count_nonzero(inside & ~region.near_surface(p, cut)))
    else:
        n_local = n_global
    ext = hi - lo
    v_bb = ext[0] * ext[1] * ext[2]
    v_reg = (n_global / ntry) * v_bb
    v_loc = (n_local / ntry) * v_bb
    if v_loc > 0.0:
        v_loc = v_loc * (v_reg / v_loc)
    return v_reg, v_loc


# ---- the event core --------------------------------------------------------------------


class InsertFixBase(Fix):
    """What insert/pack and insert/rate/region share: generators, schedule, the candidate
    loop and appending atoms. As a fix (engine/fix.py): `prepare` at every run setup, an
    insertion (`maybe_insert`) in pre_exchange of each rebuild step, and a forced rebuild on
    its event steps."""

    style = "insert"

    def __init__(self, id: str, group: str, options: InsertOptions, distribution: Distribution,
                 region, step_defined: int = 0, group_bits: Mapping[str, int] | None = None) -> None:
        self.id = id
        self.group = group
        self.options = options
        self.distribution = distribution
        self.region = RegionView(region)
        self.step_defined = step_defined
        self.first_step = options.start if options.start is not None else step_defined + 1
        self.rng = ParkMiller(options.seed)
        self.region_rng = ParkMiller(options.seed + REGION_SEED_OFFSET)
        self.volume_region = 0.0
        self.volume_local = 0.0
        self.n_inserted = 0
        self.mass_inserted = 0.0
        self.events = 0
        self.finished = False  # a total reached: no further events, no forced rebuilds
        self.exact_number = options.exact  # the final event of a total is split exactly
        self._is_setup = False
        self.span = None  # where the fix was defined (set by from_command), for messages
        self.group_bits = dict(group_bits or {"all": 0})
        self.mask = self._mask(self.group_bits)
        self.clumps = None  # the deck's fix multisphere when the distribution holds clumps (setup)

    def template_mask(self, template) -> np.int32:
        """What 3.8 gives a particle of `template`: all | the insert fix's, the distribution's and
        this template's groups (not the other templates')."""
        bits = 0
        for name in {"all", self.group, self.distribution.group, template.group}:
            if name in self.group_bits:
                bits |= 1 << self.group_bits[name]
        return np.int32(bits)

    def _mask(self, group_bits: Mapping[str, int]) -> np.int32:
        names = {"all", self.group, self.distribution.group,
                 *(t.group for t in self.distribution.templates)}
        bits = 0
        for name in names:
            if name in group_bits:
                bits |= 1 << group_bits[name]
        return np.int32(bits)

    # ---- restart -----------------------------------------------------------------------
    def get_state(self) -> dict:
        """Everything a continued run needs: generator states, counters, region volume.
        (The distribution's and templates' generators are saved with their own fixes.)"""
        return {
            "rng": self.rng.get_state(), "region_rng": self.region_rng.get_state(),
            "volume_region": self.volume_region, "volume_local": self.volume_local,
            "n_inserted": self.n_inserted, "mass_inserted": self.mass_inserted,
            "events": self.events, "is_setup": self._is_setup, "first_step": self.first_step,
            "finished": self.finished, "exact_number": self.exact_number,
        }

    def set_state(self, saved: dict) -> None:
        self.rng.set_state(saved["rng"])
        self.region_rng.set_state(saved["region_rng"])
        self.volume_region, self.volume_local = saved["volume_region"], saved["volume_local"]
        self.n_inserted, self.mass_inserted = saved["n_inserted"], saved["mass_inserted"]
        self.events, self._is_setup = saved["events"], saved["is_setup"]
        self.first_step = saved["first_step"]
        self.finished = bool(saved.get("finished", False))
        self.exact_number = bool(saved.get("exact_number", self.options.exact))

    # ---- schedule ----------------------------------------------------------------------
    def is_event(self, step: int) -> bool:
        if step < self.first_step or self.finished:
            return False
        if self.options.insert_every == 0:
            return step == self.first_step
        return (step - self.first_step) % self.options.insert_every == 0

    def next_event_step(self, step: int) -> int | None:
        """The first event step >= `step` (None if no event is left)."""
        if self.finished:
            return None
        if step <= self.first_step:
            return self.first_step
        every = self.options.insert_every
        if every == 0:
            return None
        return self.first_step + -(-(step - self.first_step) // every) * every

    @property
    def ntry_mc(self) -> int:
        return self.target.ntry_mc

    @property
    def check_border(self) -> bool:
        return self.target.check_dist_from_subdomain_border

    def box_can_change(self, domain: Domain) -> bool:
        return bool(domain.shrink_wrapped) or bool(getattr(domain, "box_change", False))

    def compute_volume(self, domain: Domain) -> None:
        """Region volume by Monte Carlo in the current box (region draws)."""
        self.volume_region, self.volume_local = mc_region_volume(
            self.region, self.region_rng, self.ntry_mc, np.asarray(domain.lo, float),
            np.asarray(domain.hi, float), self.distribution.max_radius, self.options.all_in)

    # ---- the fix hooks ------------------------------------------------------------------
    def setup(self, system, run) -> None:
        if self.distribution.has_clumps:
            from pyliggghts.engine.multisphere import find_clumps

            self.clumps = find_clumps(system)
            if self.clumps is None:
                raise DeckError.at(self.span, f"fix {self.id} {self.style}: Multi-sphere particle inserted: "
                                   "You have to use exactly one fix multisphere")
        run.emit(self.prepare(system.domain, system.step))

    def pre_exchange(self, system, run) -> None:
        report = self.maybe_insert(system.step, system.state, system.domain)
        if report is not None:
            run.emit(report.lines)

    def forces_reneighbor(self, step: int) -> bool:
        return self.is_event(step)

    def next_reneighbor_step(self, step: int) -> int | None:
        return self.next_event_step(step)

    def reset_timestep(self, system, new_step: int, old_step: int) -> None:
        """`reset_timestep`: the event schedule moves with the step (3.8 shifts its next
        insertion step by the same amount)."""
        self.first_step += new_step - old_step

    def particle_templates(self) -> list[tuple[int, float]]:
        # the neighbour cutoff sees a clump's largest member, not its bounding sphere (3.8's max_rad)
        return [(t.type, getattr(t, "max_sphere_radius", t.max_radius)) for t in self.distribution.templates]

    def prepare(self, domain: Domain, step: int) -> list[str]:
        """Run setup. The first time: reset the region generator to seed + 12 and measure the
        region volume (3·ntry_mc draws). Returns the INFO lines LIGGGHTS prints."""
        if self._is_setup:  # later runs: nothing is reset or redrawn, nothing printed
            return []
        if getattr(self.region.region, "side_in", True) is False:
            raise DeckError.at(self.span, f"fix {self.id} {self.style}: inserting into the 'side out' "
                               f"region '{self.region.id}' is not supported")
        self.check_region_in_box(domain)
        if self.options.all_in:
            try:
                self.region.near_surface(np.zeros((1, 3)), 0.0)
            except UnsupportedRegion as exc:
                raise DeckError.at(self.span, f"fix {self.id} {self.style}: 'all_in yes' is not "
                                   f"supported for this region ({exc})") from None
        self.region_rng.reset(self.options.seed + REGION_SEED_OFFSET)
        self.compute_volume(domain)
        self._is_setup = True
        return [f"INFO: Resetting random generator for region {self.region.id}",
                f"INFO: Particle insertion {self.id}: inserting every "
                f"{self.options.insert_every} steps"]

    def check_region_in_box(self, domain: Domain) -> None:
        """A region sticking out of the box through a fixed ('f') face is an error: the
        part outside could never hold atoms (LIGGGHTS refuses it too)."""
        lo, hi = self.region.bounding_box()
        for k in range(3):
            for side, outside in ((0, lo[k] < domain.lo[k]), (1, hi[k] > domain.hi[k])):
                if outside and domain.boundary[k][side] == "f":
                    raise DeckError.at(
                        self.span,
                        f"fix {self.id} {self.style}: insertion region '{self.region.id}' extends "
                        f"outside the simulation box through the fixed {'xyz'[k]}{('lo', 'hi')[side]} "
                        "boundary",
                        hint="use a non-fixed boundary (m or s) there, or shrink the region")

    # ---- one event ---------------------------------------------------------------------
    def atoms_in_region(self, state: ParticleState) -> tuple[int, float, float]:
        """(count, Σ((4π/3)·r)·r·r, Σm) of atoms whose centre is inside the region, in atom
        order, summed left to right."""
        if state.n == 0:
            return 0, 0.0, 0.0
        inside = self.region.inside(np.ascontiguousarray(state.x))
        bodies = None
        if self.clumps is not None:  # members count through their body, by its centre of mass
            inside &= self.clumps.free_mask(state) != 0
            bodies = self.clumps.bodies
        r = state.radius[inside]
        volume = np.cumsum(FOUR_THIRDS_PI * r * r * r)[-1] if len(r) else 0.0
        mass = np.cumsum(state.rmass[inside])[-1] if len(r) else 0.0
        count = int(np.count_nonzero(inside))
        if bodies is not None and bodies.n:
            held = self.region.inside(np.ascontiguousarray(bodies.xcm))
            for b in np.flatnonzero(held):
                volume += bodies.volume[b]
                mass += bodies.masstotal[b]
                count += 1
        return count, float(volume), float(mass)

    def velocity(self) -> np.ndarray:
        """Insertion velocity; uniform: v₀ + (Δv·2)·(u − 0.5), gaussian: v₀ + Δv·g (x, y, z)."""
        o = self.options
        if o.vel_style == "constant":
            return np.array(o.vel)
        if o.vel_style == "uniform":
            return np.array([o.vel[k] + (o.vel_spread[k] * 2.0) * (self.rng.uniform() - 0.5)
                             for k in range(3)])
        return np.array([o.vel[k] + o.vel_spread[k] * self.rng.gaussian() for k in range(3)])

    def orientation(self) -> tuple[float, float, float, float]:
        """The try's orientation: random_unit_quat from the insertion generator, after the
        velocity: h₁ = √(1 − u₁), h₂ = √u₁, q = (h₁ sin 2πu₂, h₁ cos 2πu₂, h₂ sin 2πu₃, h₂ cos 2πu₃)."""
        if not self.options.quat_random:
            return self.options.quat
        u1, u2, u3 = self.rng.uniform(), self.rng.uniform(), self.rng.uniform()
        h1, h2 = math.sqrt(1.0 - u1), math.sqrt(u1)
        return (h1 * math.sin(2.0 * math.pi * u2), h1 * math.cos(2.0 * math.pi * u2),
                h2 * math.sin(2.0 * math.pi * u3), h2 * math.cos(2.0 * math.pi * u3))

    def place_one(self, r, stream: CandidateStream, grid: PartnerGrid, box_lo, box_hi,
                  tries: int, maxtry: int):
        """((position, velocity) or None, tries) for one sphere of radius r.

        Per try: one region-generator call (its internal redraws included); with the overlap
        check, another call while the point is closer than r to a box face. Then the velocity
        draws, then the overlap test ((dx·dx + dy·dy) + dz·dz) ≤ (r + r_o)² against every
        partner. When the tries run out, the candidate drawn on the last one is discarded.
        """
        from pyliggghts.insert.placement import EXHAUSTED, REFILL, scan_candidates  # numba: at insertion only

        o = self.options
        border = o.overlapcheck and self.check_border
        n_velocity = 0
        while True:
            status, last, n_v, tries = scan_candidates(
                stream.points, stream.ok(r), stream.pos, r, box_lo, box_hi, border,
                o.overlapcheck, tries, maxtry, grid.x, grid.radius, grid.grid_lo, grid.inv_cell,
                grid.ncell, grid.head, grid.next_in_cell)
            n_velocity += n_v
            stream.pos = last + 1
            if status != REFILL:
                break
            stream.refill()
        v = None
        for _ in range(n_velocity):
            v = self.velocity()
            self.orientation()
        if status == EXHAUSTED:
            return None, tries
        return (stream.points[last].copy(), v), tries

    def insert(self, step: int, state: ParticleState, domain: Domain, n: int, maxtry: int,
               reason: str) -> InsertReport | None:
        """Steps 3–6 of an event with n particles wanted and at most maxtry tries."""
        from pyliggghts.insert.placement import CandidateStream, PartnerGrid

        o = self.options
        if self.box_can_change(domain):
            self.compute_volume(domain)
        if not self.exact_number and self.volume_region > 0.0:
            n = int((self.volume_local / self.volume_region) * n + self.rng.uniform())
        which, radius, density = self.distribution.generate(n, self.exact_number)
        wanted = len(which)
        if wanted == 0:
            return None
        self.events += 1
        if self.distribution.has_clumps:
            return self.insert_clumps(step, state, domain, which, maxtry, reason)

        box_lo, box_hi = np.asarray(domain.lo, float), np.asarray(domain.hi, float)
        reg_lo, reg_hi = self.region.bounding_box()
        lo, hi = np.maximum(reg_lo, box_lo), np.minimum(reg_hi, box_hi)
        # partners for the overlap test: existing atoms (with their periodic images), then
        # this event's spheres
        x_old, r_old = existing_partners(state, domain, 2.0 * self.distribution.max_radius)
        grid = PartnerGrid(x_old, r_old, wanted, lo, hi, float(radius.max()))
        stream = CandidateStream(self.region, self.region_rng, lo, hi, o.all_in)
        positions = np.empty((wanted, 3))
        velocities = np.empty((wanted, 3))
        placed = 0
        tries = 0
        for k in range(wanted):
            found, tries = self.place_one(radius[k], stream, grid, box_lo, box_hi, tries, maxtry)
            if found is None:
                break
            positions[placed], velocities[placed] = found
            grid.add(found[0], radius[k])
            placed += 1
        stream.rewind()

        mass = self.append_atoms(state, which[:placed], positions[:placed], velocities[:placed],
                                 radius[:placed], density[:placed])
        self.n_inserted += placed
        self.mass_inserted += mass
        report = InsertReport(step, wanted, placed, mass, self.n_inserted, self.mass_inserted)
        report.lines.append(f"INFO: Particle insertion {self.id}: inserted {placed} particle "
                            f"templates (mass {mass:e}) at step {step}")
        report.lines.append(f" - a total of {self.n_inserted} particle templates (mass "
                            f"{self.mass_inserted:e}) inserted so far.")
        if placed < wanted:
            report.lines.append(
                "WARNING: Particle insertion: Less insertions than requested "
                f"({placed} of {wanted}: all {maxtry} tries (maxattempt {o.maxattempt}) used; "
                f"{reason})")
        return report

    def insert_clumps(self, step: int, state: ParticleState, domain: Domain, which, maxtry: int,
                      reason: str) -> InsertReport:
        """An event of clumps (and spheres) from the distribution's list `which`.

        Per try as for spheres, with the bounding radius for the box-border test and all_in;
        then the velocity draws; then every member x_j = p + (d₀·ex + d₁·ey + d₂·ez) against
        the partners (existing atoms, then the members placed so far). Accepted clumps append
        their members (rmass = the body's mass) and a body to fix multisphere.
        """
        from pyliggghts.insert.multisphere_template import MultisphereTemplate
        from pyliggghts.insert.placement import EXHAUSTED, FOUND, CandidateStream, PartnerGrid, grid_overlaps, \
            scan_candidates

        o = self.options
        templates = self.distribution.templates
        wanted = len(which)
        box_lo, box_hi = np.asarray(domain.lo, float), np.asarray(domain.hi, float)
        reg_lo, reg_hi = self.region.bounding_box()
        lo, hi = np.maximum(reg_lo, box_lo), np.minimum(reg_hi, box_hi)
        reach = self.distribution.max_radius
        sphere_max = max(t.max_sphere_radius if isinstance(t, MultisphereTemplate) else t.max_radius
                         for t in templates)
        capacity = sum(t.nspheres if isinstance(t, MultisphereTemplate) else 1 for t in (templates[i] for i in which))
        x_old, r_old = existing_partners(state, domain, 2.0 * reach)
        grid = PartnerGrid(x_old, r_old, capacity, lo - reach, hi + reach, sphere_max)
        stream = CandidateStream(self.region, self.region_rng, lo, hi, o.all_in)
        border = o.overlapcheck and self.check_border
        accepted = []
        tries = 0
        for k in range(wanted):
            t = templates[which[k]]
            clump = isinstance(t, MultisphereTemplate)
            rb = t.shape.r_bound if clump else t.max_radius
            radii = t.shape.radius if clump else np.array([t.radius.a])
            found = None
            while found is None:
                status, last, n_v, tries = scan_candidates(
                    stream.points, stream.ok(rb), stream.pos, rb, box_lo, box_hi, border, False, tries, maxtry,
                    grid.x, grid.radius, grid.grid_lo, grid.inv_cell, grid.ncell, grid.head, grid.next_in_cell)
                stream.pos = last + 1
                v = q = None
                for _ in range(n_v):
                    v = self.velocity()
                    q = self.orientation()
                if status == EXHAUSTED:
                    break
                if status != FOUND:
                    stream.refill()
                    continue
                p = stream.points[last].copy()
                axes = rotated_axes(t.shape, q) if clump else None
                members = member_positions(p, t.shape, axes) if clump else p.reshape(1, 3)
                if o.overlapcheck and any(
                        grid_overlaps(members[j], radii[j], grid.x, grid.radius, grid.grid_lo, grid.inv_cell,
                                      grid.ncell, grid.head, grid.next_in_cell) for j in range(len(radii))):
                    continue
                found = (p, v, members, axes)
            if found is None:
                break
            for j in range(len(radii)):
                grid.add(found[2][j], radii[j])
            accepted.append((t, found))
        stream.rewind()

        mass = 0.0
        bodies = []
        for t, (p, v, members, axes) in accepted:
            mass += self.append_clump(state, t, p, v, members, axes, bodies)
        self.clumps.add_bodies(state, bodies)
        placed = len(accepted)
        self.n_inserted += placed
        self.mass_inserted += mass
        report = InsertReport(step, wanted, placed, mass, self.n_inserted, self.mass_inserted)
        report.lines.append(f"INFO: Particle insertion {self.id}: inserted {placed} particle "
                            f"templates (mass {mass:e}) at step {step}")
        report.lines.append(f" - a total of {self.n_inserted} particle templates (mass "
                            f"{self.mass_inserted:e}) inserted so far.")
        if placed < wanted:
            report.lines.append(
                "WARNING: Particle insertion: Less insertions than requested "
                f"({placed} of {wanted}: all {maxtry} tries (maxattempt {o.maxattempt}) used; {reason})")
        return report

    def append_clump(self, state: ParticleState, template, p, v, members, axes, bodies: list) -> float:
        """The members of one accepted particle (a clump, or a sphere) at the end of the arrays;
        a clump's body goes to `bodies` (fix multisphere adds the event's bodies at once).
        Returns its mass."""
        from pyliggghts.insert.multisphere_template import MultisphereTemplate

        if not isinstance(template, MultisphereTemplate):
            r = np.array([template.radius.a])
            rho = np.array([template.density.a])
            i = self.distribution.templates.index(template)
            return self.append_atoms(state, np.array([i]), members, np.asarray(v).reshape(1, 3), r, rho)
        s = template.shape
        k = len(s.radius)
        first = state.max_tag() + 1
        start = state.n
        state.append(k, tag=np.arange(first, first + k, dtype=np.int64), type=np.int32(template.type),
                     mask=self.template_mask(template), x=members, v=0.0, omega=0.0, radius=s.radius,
                     rmass=s.mass, density=s.density)
        bodies.append((start, template, p, v, np.array(self.options.omega, dtype=np.float64), axes))
        return float(s.mass)

    def append_atoms(self, state: ParticleState, which, x, v, radius, density) -> float:
        """New atoms at the end of the arrays, ids max+1, max+2, ... in list order; returns
        the inserted mass."""
        n = len(which)
        if n == 0:
            return 0.0
        templates = self.distribution.templates
        types = np.array([templates[i].type for i in which], dtype=np.int32)
        masks = np.array([self.template_mask(templates[i]) for i in which], dtype=np.int32)
        mass = sphere_mass(radius, density)
        first = state.max_tag() + 1
        state.append(n, tag=np.arange(first, first + n, dtype=np.int64), type=types,
                     mask=masks, x=x, v=v, omega=np.array(self.options.omega),
                     radius=radius, rmass=mass, density=density)
        return float(np.cumsum(mass)[-1])


def quat_product(a, b) -> tuple[float, float, float, float]:
    """a·b: (a₀b₀ − a₁b₁ − a₂b₂ − a₃b₃, a₀b₁ + b₀a₁ + a₂b₃ − a₃b₂, a₀b₂ + b₀a₂ + a₃b₁ − a₁b₃,
    a₀b₃ + b₀a₃ + a₁b₂ − a₂b₁), left to right (3.8's quatquat)."""
    return (a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + b[0] * a[1] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] + b[0] * a[2] + a[3] * b[1] - a[1] * b[3],
            a[0] * b[3] + b[0] * a[3] + a[1] * b[2] - a[2] * b[1])


def rotated_axes(shape, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The template's principal axes turned by q: v' = q·(0, v)·q* (3.8's vec_quat_rotate)."""
    conj = (q[0], -q[1], -q[2], -q[3])
    out = []
    for axis in (shape.ex, shape.ey, shape.ez):
        r = quat_product(quat_product(q, (0.0, axis[0], axis[1], axis[2])), conj)
        out.append(np.array(r[1:], dtype=np.float64))
    return tuple(out)


def member_positions(p, shape, axes=None) -> np.ndarray:
    """x_j = p + (d₀·ex + d₁·ey + d₂·ez), per component in that order (3.8's
    local_coosys_to_cartesian), with the axes of this orientation (default: the template's)."""
    ex, ey, ez = axes if axes is not None else (shape.ex, shape.ey, shape.ez)
    d = shape.displace
    out = np.empty_like(d)
    for c in range(3):
        out[:, c] = p[c] + (d[:, 0] * ex[c] + d[:, 1] * ey[c] + d[:, 2] * ez[c])
    return out


def existing_partners(state: ParticleState, domain: Domain, extra: float):
    """Existing atoms plus, on periodic axes, their images x ± L for atoms within
    max radius + `extra` of a face (axis by axis, so edge and corner images come too),
    like the ghost atoms an overlap test sees."""
    x = np.array(state.x, dtype=np.float64).reshape(-1, 3)
    r = np.array(state.radius, dtype=np.float64)
    if len(r) == 0:
        return x, r
    cut = float(r.max()) + extra
    lo, hi = np.asarray(domain.lo, float), np.asarray(domain.hi, float)
    for k in np.flatnonzero(domain.periodic):
        length = hi[k] - lo[k]
        near_lo = x[:, k] < lo[k] + cut
        near_hi = x[:, k] > hi[k] - cut
        up, down = x[near_lo].copy(), x[near_hi].copy()
        up[:, k] = up[:, k] + length
        down[:, k] = down[:, k] - length
        x = np.concatenate([x, up, down])
        r = np.concatenate([r, r[near_lo], r[near_hi]])
    return x, r


# ---- insert/pack -----------------------------------------------------------------------


class InsertPack(InsertFixBase):
    """`fix insert/pack`: fill `region` to a target at each event."""

    style = "insert/pack"

    def __init__(self, id, group, options: InsertOptions, target: PackTarget,
                 distribution: Distribution, region, step_defined: int = 0,
                 group_bits: Mapping[str, int] | None = None) -> None:
        super().__init__(id, group, options, distribution, region, step_defined, group_bits)
        self.target = target

    @classmethod
    def from_command(cls, command: Command, fixes: Mapping[str, object],
                     regions: Mapping[str, object], step: int = 0,
                     groups: Mapping[str, int] | None = None) -> "InsertPack":
        """From `fix ID group insert/pack ...`; `fixes`/`regions` map ids to the objects
        defined so far, `step` is the current timestep, `groups` maps group names to bits."""
        words = command.args
        reader = ArgReader(command, 3, f"fix {words[0].text if words else '?'} insert/pack")
        options = read_general_keywords(reader, PACK_KEYWORDS)
        target = read_pack_keywords(reader)
        distribution = lookup_distribution(reader, fixes, options.distribution, clumps_ok=True)
        region = lookup_region(reader, regions, target.region)
        fix = cls(words[0].text, words[1].text, options, target, distribution, region, step, groups)
        fix.span = words[0].span
        return fix

    def maybe_insert(self, step: int, state: ParticleState, domain: Domain) -> InsertReport | None:
        """Called in pre_exchange of every step; inserts if `step` is an event step.
        Returns None when nothing was inserted (no event, or nothing missing)."""
        if not self.is_event(step):
            return None
        t = self.target
        count, volume, mass = self.atoms_in_region(state)
        if t.mode == "particles":
            n = int(t.value) - count
            ratio = count / t.value
            reason = f"{count} of {int(t.value)} particles were already in region {t.region}"
        elif t.mode == "volumefraction":
            goal = t.value * self.volume_region
            n = int((goal - volume) / self.distribution.volume_expect + self.rng.uniform())
            ratio = volume / goal if goal > 0.0 else 1.0
            reason = f"volume fraction goal {t.value:g} of region {t.region} too dense to reach"
        else:
            n = int((t.value - mass) / self.distribution.mass_expect + self.rng.uniform())
            ratio = mass / t.value
            reason = f"mass goal {t.value:g} in region {t.region} too dense to reach"
        n = max(n, 0)
        ratio = min(max(ratio, 0.0), 1.0)
        if ratio >= 1.0:
            maxtry = n * self.options.maxattempt
        else:
            maxtry = int(float(n * self.options.maxattempt) / (1.0 - ratio))
        if n == 0:
            # the MC redo still happens when the box can change (step 3 precedes the split)
            if self.box_can_change(domain):
                self.compute_volume(domain)
            return None
        return self.insert(step, state, domain, n, maxtry,
                           "the region is too full for the overlap check")


def read_pack_keywords(reader: ArgReader) -> PackTarget:
    opts: dict = {}
    modes = []
    while reader.more():
        word = reader.next("keyword")
        key = word.text
        if key == "region":
            opts["region"] = reader.next(key).text
        elif key == "particles_in_region":
            modes.append(("particles", float(reader.int_(key, minimum=1)), word))
        elif key == "volumefraction_region":
            vword = reader.args[reader.pos] if reader.more() else None
            value = reader.float_(key)
            if not 0.0 < value < 1.0:
                raise reader.error(f"'{key}' must be between 0 and 1, got {value:g}", vword)
            modes.append(("volumefraction", value, word))
        elif key == "mass_in_region":
            modes.append(("mass", reader.positive(key), word))
        elif key == "ntry_mc":
            opts["ntry_mc"] = reader.int_(key, minimum=1000)
        elif key == "check_dist_from_subdomain_border":
            opts[key] = reader.yes_no(key)
        elif key in GENERAL_KEYWORDS:
            raise reader.error(
                f"unknown keyword '{key}' here: general insert keywords must come before the "
                "insert/pack keywords (region, particles_in_region, volumefraction_region, "
                "mass_in_region, ntry_mc, check_dist_from_subdomain_border)", word)
        else:
            raise reader.unknown(word, PACK_KEYWORDS)
    if "region" not in opts:
        raise reader.error("missing required keyword 'region'", reader.command.args[2])
    if len(modes) != 1:
        where = modes[1][2] if len(modes) > 1 else reader.command.args[2]
        raise reader.error("exactly one of particles_in_region, volumefraction_region, "
                           "mass_in_region must be given", where)
    mode, value, _ = modes[0]
    return PackTarget(mode=mode, value=value, **opts)
