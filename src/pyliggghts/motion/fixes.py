"""Fixes that change forces or prescribe motion: addforce, setforce, aveforce, lineforce,
planeforce, viscous (per-type scales), spring (tether, couple), spring/self, buoyancy,
momentum, nve/limit, nve/noforce, move (linear, wiggle, rotate, variable).

Each acts in LIGGGHTS 3.8's hook (engine/fix.py): the force fixes in post_force (the setup's
included, as 3.8's setup() calls post_force), the integrators in initial/final_integrate,
momentum in end_of_step. Their loops are motion/kernels.py, imported on first use.

Values that come from variables are read through `values` (the interpreter's adapter, with
`equal(name) -> float` and `atom(name) -> float64[n]`), regions through `region` (an object
with `contains(x) -> bool[n]`): the engine imports neither.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from pyliggghts.engine.fix import Fix
from pyliggghts.engine.fixes import GravityFix


def _kernels():
    from pyliggghts.motion import kernels as motion_kernels  # numba: only when a deck has one of these fixes

    return motion_kernels


def _box_arrays(system):
    """(prd float64[3], periodic bool[3]) of the orthogonal box."""
    dom = system.domain
    return (np.ascontiguousarray(dom.hi - dom.lo, dtype=np.float64),
            np.ascontiguousarray(dom.periodic, dtype=np.bool_))


def _selected(system, group: str, region) -> np.ndarray:
    """uint8[n]: the group's atoms, inside `region` when there is one."""
    st = system.state
    sel = (st.mask & np.int32(1 << system.groups[group])) != 0
    if region is not None and st.n:
        sel &= region.contains(st.x)
    return sel.astype(np.uint8)


@dataclass(frozen=True)
class Component:
    """One of a fix's x/y/z values: a number, `v_name` (equal- or atom-style), or NULL."""

    value: float = 0.0
    variable: str | None = None
    null: bool = False


def _values_now(values, comps, n):
    """(const float64[3], atomvals float64[n, 4], from_atom uint8[3]) for this step."""
    const = np.zeros(3)
    atomvals = np.zeros((n, 4))
    from_atom = np.zeros(3, np.uint8)
    for k, comp in enumerate(comps):
        if comp.variable is None:
            const[k] = comp.value
        elif values.style(comp.variable) == "atom":
            atomvals[:, k] = values.atom(comp.variable, n)
            from_atom[k] = 1
        else:
            const[k] = values.equal(comp.variable)
    return const, atomvals, from_atom


class _ForceFix(Fix):
    """Common part of addforce/setforce/aveforce: components, region, the sums it reports."""

    def __init__(self, fid, group, comps, region=None, values=None):
        self.id, self.group = fid, group
        self.comps = tuple(comps)
        self.region, self.values = region, values
        self.sums = np.zeros(4)

    def global_vector(self):
        return self.sums[1:4].copy()


class AddForceFix(_ForceFix):
    """fix addforce: adds (fx, fy, fz) to each selected atom; f_ID = energy, f_ID[k] = Σf before."""

    style: ClassVar[str] = "addforce"

    def __init__(self, fid, group, comps, region=None, values=None, energy: str | None = None):
        super().__init__(fid, group, comps, region, values)
        self.energy = energy

    def post_force(self, system, run) -> None:
        k = _kernels()
        st = system.state
        n = st.n
        const, atomvals, from_atom = _values_now(self.values, self.comps, n)
        mode = 0
        if any(c.variable is not None for c in self.comps):
            mode = 1
            if self.energy is not None:
                mode = 2
                atomvals[:, 3] = self.values.atom(self.energy, n)
        prd, _ = _box_arrays(system)
        k.add_force(st.x, st.image, prd, st.f, _selected(system, self.group, self.region), n, const, atomvals,
                    from_atom, mode, self.sums)

    def global_scalar(self):
        return float(self.sums[0])


class SetForceFix(_ForceFix):
    """fix setforce: sets the non-NULL components; f_ID[k] = Σf before."""

    style: ClassVar[str] = "setforce"

    def __init__(self, fid, group, comps, region=None, values=None):
        super().__init__(fid, group, comps, region, values)
        self.sums = np.zeros(3)

    def post_force(self, system, run) -> None:
        k = _kernels()
        st = system.state
        n = st.n
        const, atomvals, from_atom = _values_now(self.values, self.comps, n)
        active = np.array([not c.null for c in self.comps], np.uint8)
        k.set_force(st.f, _selected(system, self.group, self.region), n, const, atomvals, from_atom, active,
                    self.sums)

    def global_vector(self):
        return self.sums.copy()


class AveForceFix(_ForceFix):
    """fix aveforce: every selected atom gets the average force plus (fx, fy, fz) in the
    non-NULL components; f_ID[k] = Σf before."""

    style: ClassVar[str] = "aveforce"

    def post_force(self, system, run) -> None:
        k = _kernels()
        st = system.state
        sel = _selected(system, self.group, self.region)
        k.force_sum(st.f, sel, st.n, self.sums)
        count = int(self.sums[3])
        if count == 0:
            return
        add = [0.0 if c.null else (self.values.equal(c.variable) if c.variable else c.value) for c in self.comps]
        fave = np.array([self.sums[j] / count + add[j] for j in range(3)])
        active = np.array([not c.null for c in self.comps], np.uint8)
        k.assign_force(st.f, sel, st.n, fave, active)

    def global_vector(self):
        return self.sums[:3].copy()


@dataclass(frozen=True)
class ProjectForceFix(Fix):
    """fix lineforce (keep_line) / planeforce: keeps the force along the unit vector d, or
    removes that part."""

    id: str
    group: str
    direction: tuple[float, float, float]
    keep_line: bool

    @property
    def style(self) -> str:
        return "lineforce" if self.keep_line else "planeforce"

    def post_force(self, system, run) -> None:
        st = system.state
        _kernels().project_force(st.f, st.mask, run.group_bits[self.group], st.n,
                                 np.array(self.direction), self.keep_line)


@dataclass(frozen=True)
class ViscousByTypeFix(Fix):
    """fix viscous ... scale: f −= γ_type·v, γ_type = γ·scale_type."""

    style: ClassVar[str] = "viscous"

    id: str
    group: str
    gamma: tuple[float, ...]  # per 0-based type

    def post_force(self, system, run) -> None:
        st = system.state
        _kernels().add_viscous_by_type(st.f, st.v, st.type, st.mask, run.group_bits[self.group], st.n,
                                       np.array(self.gamma))


def unit(direction) -> tuple[float, float, float]:
    dx, dy, dz = (float(c) for c in direction)
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    return (dx / length, dy / length, dz / length)


# r below this counts as this (fix spring's guard against r = 0)
SPRING_SMALL = 1.0e-10


def spring_force(k_spring, dx, dy, dz, r0):
    """(f, dr, energy): f = k·d·(r − r0)/r with r = max(|d|, SMALL)."""
    r = max(math.sqrt(dx * dx + dy * dy + dz * dz), SPRING_SMALL)
    dr = r - r0
    f = (k_spring * dx * dr / r, k_spring * dy * dr / r, k_spring * dz * dr / r)
    return f, dr, 0.5 * k_spring * dr * dr


class SpringFix(Fix):
    """fix spring tether (to a point) or couple (to a second group's centre of mass); NULL
    components are left free. The group masses are taken at every run's setup."""

    style: ClassVar[str] = "spring"

    def __init__(self, fid, group, k_spring, center, r0, group2=None):
        self.id, self.group = fid, group
        self.k_spring, self.center, self.r0, self.group2 = k_spring, center, r0, group2
        self.masstotal = self.masstotal2 = 0.0
        self.ftotal = np.zeros(4)
        self.espring = 0.0

    def setup(self, system, run) -> None:
        k = _kernels()
        st = system.state
        self.masstotal = k.group_mass(st.rmass, st.mask, run.group_bits[self.group], st.n)
        if self.group2 is not None:
            self.masstotal2 = k.group_mass(st.rmass, st.mask, run.group_bits[self.group2], st.n)

    def post_force(self, system, run) -> None:
        k = _kernels()
        st = system.state
        n = st.n
        prd, _ = _box_arrays(system)
        bit = run.group_bits[self.group]
        xcm = k.group_xcm(st.x, st.image, prd, st.rmass, st.mask, bit, n, self.masstotal)
        if self.group2 is None:
            d = [xcm[j] - c if c is not None else 0.0 for j, c in enumerate(self.center)]
        else:
            bit2 = run.group_bits[self.group2]
            xcm2 = k.group_xcm(st.x, st.image, prd, st.rmass, st.mask, bit2, n, self.masstotal2)
            d = [xcm2[j] - xcm[j] - c if c is not None else 0.0 for j, c in enumerate(self.center)]
        f, dr, self.espring = spring_force(self.k_spring, d[0], d[1], d[2], self.r0)
        sign = -1.0 if self.group2 is None else 1.0
        self.ftotal[:3] = [sign * f[0], sign * f[1], sign * f[2]]
        mag = math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2])
        self.ftotal[3] = -mag if dr < 0.0 else mag
        a1 = np.array([f[0] / self.masstotal, f[1] / self.masstotal, f[2] / self.masstotal])
        if self.group2 is None:
            k.add_mass_weighted(st.f, st.rmass, st.mask, bit, n, a1, -1)
        else:
            a2 = np.array([f[0] / self.masstotal2, f[1] / self.masstotal2, f[2] / self.masstotal2])
            k.couple_forces(st.f, st.rmass, st.mask, bit, run.group_bits[self.group2], n, a1, a2)

    def global_scalar(self):
        return self.espring

    def global_vector(self):
        return self.ftotal.copy()


@dataclass
class AtomOrigins:
    """Per-atom reference positions kept with the atoms' tags: realigned to the current atom
    order at every run's setup, then following every reorder of the run (run.per_atom)."""

    tags: np.ndarray
    rows: np.ndarray  # float64[len(tags), 3]

    def follow(self, order: np.ndarray) -> None:
        self.tags, self.rows = self.tags[order], self.rows[order]

    def align(self, state, default: np.ndarray) -> None:
        """Rows for the current atoms, by tag; an atom without one takes its `default` row."""
        tags = state.tag
        if len(tags) == len(self.tags) and np.array_equal(tags, self.tags):
            return
        rows = np.array(default, dtype=np.float64)
        if len(self.tags):
            sorter = np.argsort(self.tags, kind="stable")
            pos = np.minimum(np.searchsorted(self.tags, tags, sorter=sorter), len(self.tags) - 1)
            idx = sorter[pos]
            hit = self.tags[idx] == tags
            rows[hit] = self.rows[idx[hit]]
        self.tags, self.rows = tags.copy(), rows


def unwrapped_positions(state, domain, in_group: np.ndarray) -> np.ndarray:
    """x + image·L for the group's atoms, 0 for the others (the reference of spring/self, move)."""
    prd = domain.hi - domain.lo
    out = np.zeros((state.n, 3))
    for k in range(3):
        out[:, k] = np.where(in_group, state.x[:, k] + state.image[:, k] * prd[k], 0.0)
    return out


class _OriginFix(Fix):
    """A fix with reference positions taken when it is defined (spring/self, move)."""

    def __init__(self, fid, group, origins: AtomOrigins):
        self.id, self.group, self.origins = fid, group, origins

    def setup(self, system, run) -> None:
        st = system.state
        in_group = system.group_mask(self.group)
        self.origins.align(st, unwrapped_positions(st, system.domain, in_group))
        run.per_atom[self.id] = self.origins


class SpringSelfFix(_OriginFix):
    """fix spring/self: each atom tied to where it was when the fix was defined."""

    style: ClassVar[str] = "spring/self"

    def __init__(self, fid, group, origins, k_spring, flags):
        super().__init__(fid, group, origins)
        self.k_spring, self.flags = k_spring, np.array(flags, np.uint8)
        self.espring = 0.0

    def post_force(self, system, run) -> None:
        st = system.state
        prd, _ = _box_arrays(system)
        self.espring = _kernels().spring_self(st.x, st.image, prd, st.f, st.mask, run.group_bits[self.group],
                                              st.n, self.origins.rows, self.k_spring, self.flags)

    def global_scalar(self):
        return self.espring


class BuoyancyFix(Fix):
    """fix buoyancy: the weight of the displaced fluid (density, free surface at `level`
    along axis `dim`), opposite to the deck's one fix gravity."""

    style: ClassVar[str] = "buoyancy"

    def __init__(self, fid, group, density, level, dim, region):
        self.id, self.group = fid, group
        self.density, self.level, self.dim, self.region = density, level, dim, region
        self.total = 0.0

    def post_force(self, system, run) -> None:
        st = system.state
        g = next(f for f in system.fixes if isinstance(f, GravityFix)).acceleration
        gmag = math.sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2])
        direction = g[self.dim]
        direction = direction / abs(direction)
        self.total = _kernels().buoyancy(st.x, st.radius, st.f, _selected(system, self.group, self.region), st.n,
                                         self.dim, self.level, direction, gmag, self.density)

    def global_vector(self):
        out = np.zeros(3)
        out[self.dim] = self.total
        return out


class MomentumFix(Fix):
    """fix momentum N: every N steps (end_of_step) removes the group's centre-of-mass velocity
    (components flagged in `linear`) and/or its rigid rotation (`angular`)."""

    style: ClassVar[str] = "momentum"

    def __init__(self, fid, group, every, linear, angular):
        self.id, self.group = fid, group
        self.every, self.linear, self.angular = every, linear, angular
        self.masstotal = 0.0

    def setup(self, system, run) -> None:
        st = system.state
        self.masstotal = _kernels().group_mass(st.rmass, st.mask, run.group_bits[self.group], st.n)

    def end_of_step(self, system, run) -> None:
        if system.step % self.every:
            return
        k = _kernels()
        st = system.state
        bit = run.group_bits[self.group]
        if self.linear is not None:
            vcm = k.group_vcm(st.v, st.rmass, st.mask, bit, st.n, self.masstotal)
            k.zero_linear_momentum(st.v, st.mask, bit, st.n, vcm, np.array(self.linear, np.uint8))
        if self.angular:
            prd, _ = _box_arrays(system)
            xcm = k.group_xcm(st.x, st.image, prd, st.rmass, st.mask, bit, st.n, self.masstotal)
            w = k.group_omega(st.x, st.image, prd, st.v, st.rmass, st.mask, bit, st.n, xcm)
            k.zero_angular_momentum(st.x, st.image, prd, st.v, st.mask, bit, st.n, xcm, w)


class NveLimitFix(Fix):
    """fix nve/limit absolute|radius_ratio X: velocity Verlet of translation with each step's
    displacement capped at X (or X·R); f_ID counts the capped velocities since the run began."""

    style: ClassVar[str] = "nve/limit"

    def __init__(self, fid, group, xlimit, relative):
        self.id, self.group, self.xlimit, self.relative = fid, group, xlimit, relative
        self.ncount = 0

    def setup(self, system, run) -> None:
        self.ncount = 0

    def initial_integrate(self, system, run) -> None:
        st = system.state
        self.ncount += _kernels().nve_limit_initial(st.x, st.v, st.f, st.radius, st.rmass, st.mask,
                                                    run.group_bits[self.group], st.n, system.dt, self.xlimit,
                                                    self.relative)

    def final_integrate(self, system, run) -> None:
        st = system.state
        self.ncount += _kernels().nve_limit_final(st.v, st.f, st.radius, st.rmass, st.mask,
                                                  run.group_bits[self.group], st.n, system.dt, self.xlimit,
                                                  self.relative)

    def global_scalar(self):
        return float(self.ncount)


@dataclass(frozen=True)
class NveNoforceFix(Fix):
    """fix nve/noforce: x += dt·v, velocities untouched."""

    style: ClassVar[str] = "nve/noforce"

    id: str
    group: str

    def initial_integrate(self, system, run) -> None:
        st = system.state
        _kernels().drift(st.x, st.v, st.mask, run.group_bits[self.group], st.n, system.dt)


@dataclass(frozen=True)
class MoveStyle:
    """fix move's style: linear (velocity), wiggle (amplitude, period), rotate (point, axis,
    period) or variable (x, y, z displacements and vx, vy, vz velocities as variable names).
    A None component is NULL (integrated from the forces)."""

    kind: str
    vector: tuple = (None, None, None)  # linear velocity or wiggle amplitude
    period: float = 0.0
    point: tuple = (0.0, 0.0, 0.0)
    axis: tuple = (0.0, 0.0, 1.0)
    displacements: tuple = (None, None, None)  # variable: names
    velocities: tuple = (None, None, None)


class MoveFix(_OriginFix):
    """fix move: positions (and velocities) prescribed from the reference positions taken at
    its definition, as functions of the time since then; NULL components follow the forces."""

    style: ClassVar[str] = "move"

    def __init__(self, fid, group, origins, style: MoveStyle, time_origin: int, values=None):
        super().__init__(fid, group, origins)
        self.motion, self.time_origin, self.values = style, time_origin, values
        s = style
        if s.kind in ("wiggle", "rotate"):
            self.omega_rotate = 2.0 * math.pi / s.period
        if s.kind == "rotate":
            self.runit = np.array(unit(s.axis))
        if s.kind in ("linear", "wiggle"):
            prescribed = [c is not None for c in s.vector]
        elif s.kind == "rotate":
            prescribed = [True, True, True]
        else:
            prescribed = [s.displacements[k] is not None or s.velocities[k] is not None for k in range(3)]
        self.free = np.array([not p for p in prescribed], np.uint8)

    def initial_integrate(self, system, run) -> None:
        k = _kernels()
        st = system.state
        n = st.n
        s = self.motion
        dt = system.dt
        delta = (system.step - self.time_origin) * dt
        prd, periodic = _box_arrays(system)
        bit = run.group_bits[self.group]
        if s.kind == "rotate":
            arg = self.omega_rotate * delta
            k.move_rotate(st.x, st.v, st.omega, st.mask, bit, n, self.origins.rows, np.array(s.point, float),
                          self.runit, self.omega_rotate, math.sin(arg), math.cos(arg), prd, periodic)
            return
        set_x = np.zeros(3, np.uint8)
        set_v = np.zeros(3, np.uint8)
        xdisp = np.zeros((n, 3))
        vel = np.zeros((n, 3))
        if s.kind == "linear":
            for c, value in enumerate(s.vector):
                if value is not None:
                    set_x[c] = set_v[c] = 1
                    vel[:, c] = value
                    xdisp[:, c] = value * delta
        elif s.kind == "wiggle":
            arg = self.omega_rotate * delta
            sine, cosine = math.sin(arg), math.cos(arg)
            for c, amp in enumerate(s.vector):
                if amp is not None:
                    set_x[c] = set_v[c] = 1
                    vel[:, c] = amp * self.omega_rotate * cosine
                    xdisp[:, c] = amp * sine
        else:
            for c in range(3):
                for names, flags, out in ((s.displacements, set_x, xdisp), (s.velocities, set_v, vel)):
                    name = names[c]
                    if name is None:
                        continue
                    flags[c] = 1
                    if self.values.style(name) == "atom":
                        out[:, c] = self.values.atom(name, n)
                    else:
                        out[:, c] = self.values.equal(name)
        k.move_prescribed(st.x, st.v, st.f, st.rmass, st.mask, bit, n, dt, self.origins.rows, set_x, set_v,
                          xdisp, vel, prd, periodic)

    def final_integrate(self, system, run) -> None:
        if not self.free.any():
            return
        st = system.state
        _kernels().half_kick_components(st.v, st.f, st.rmass, st.mask, run.group_bits[self.group], st.n,
                                        system.dt, self.free)


class DtResetFix(Fix):
    """fix dt/reset N Tmin Tmax Xmax: every N steps (and at the setup, after the forces) the
    time step becomes the largest with which no group atom moves more than Xmax, bounded by
    Tmin/Tmax (None: no bound). `on_change(step, dt)` books the elapsed time before the change;
    f_ID is the step of the last change."""

    style: ClassVar[str] = "dt/reset"

    BIG = 1.0e20

    def __init__(self, fid, group, every, tmin, tmax, xmax, on_change):
        self.id, self.group = fid, group
        self.every, self.tmin, self.tmax, self.xmax = every, tmin, tmax, xmax
        self.on_change = on_change
        self.laststep = 0

    def post_force(self, system, run) -> None:
        if run.in_setup:  # 3.8's setup() runs end_of_step after the setup forces
            self._reset(system, run)

    def end_of_step(self, system, run) -> None:
        if system.step % self.every == 0:
            self._reset(system, run)

    def _reset(self, system, run) -> None:
        st = system.state
        dt = _kernels().smallest_safe_dt(st.v, st.f, st.rmass, st.mask, run.group_bits[self.group], st.n,
                                         self.xmax, 1.0, self.BIG)
        if self.tmin is not None:
            dt = max(dt, self.tmin)
        if self.tmax is not None:
            dt = min(dt, self.tmax)
        if dt == system.dt:
            return
        self.laststep = system.step
        self.on_change(system.step, dt)
        system.dt = dt

    def global_scalar(self):
        return float(self.laststep)


@dataclass(frozen=True)
class DeformDim:
    """One box dimension of fix deform: style final (lo, hi), delta (dlo, dhi), scale (s),
    vel (v), erate (rate) or trate (rate)."""

    style: str
    values: tuple[float, ...]


class DeformFix(Fix):
    """fix deform N x|y|z style ... [remap x|none]: every N steps (end_of_step) each deformed
    dimension of the box goes to its target at this step (linear in the run's step from its
    start value to its end value; trate exponential in time); with remap x the group's atoms
    keep their fractional coordinates. Start values are the box at each run's setup, or at the
    fix's definition when the run has `start`/`stop` (`bounds()` gives begin and end steps)."""

    style: ClassVar[str] = "deform"

    def __init__(self, fid, group, every, dims, remap, box0, bounds):
        self.id, self.group, self.every = fid, group, every
        self.dims, self.remap = dims, remap  # dims: {axis: DeformDim}
        self.box0 = box0  # (lo, hi) when the fix was defined
        self.bounds = bounds  # () -> (firststep, beginstep, endstep)
        self.start = self.stop = None

    def setup(self, system, run) -> None:
        first, begin, end = self.bounds()
        dom = system.domain
        delt = (end - begin) * system.dt
        lo = np.array(dom.lo, float) if first == begin else np.array(self.box0[0], float)
        hi = np.array(dom.hi, float) if first == begin else np.array(self.box0[1], float)
        self.start, self.stop = (lo.copy(), hi.copy()), (lo.copy(), hi.copy())
        for d, spec in self.dims.items():
            self.stop[0][d], self.stop[1][d] = _deform_stop(spec, lo[d], hi[d], delt)
        self.begin, self.end = begin, end

    def end_of_step(self, system, run) -> None:
        if system.step % self.every:
            return
        dom = system.domain
        delta = float(system.step - self.begin)
        if delta != 0.0:
            delta /= self.end - self.begin
        lo, hi = np.array(dom.lo, float), np.array(dom.hi, float)
        new_lo, new_hi = lo.copy(), hi.copy()
        for d, spec in self.dims.items():
            lo0, hi0 = self.start[0][d], self.start[1][d]
            if spec.style == "trate":
                delt = (system.step - self.begin) * system.dt
                mid = 0.5 * (lo0 + hi0)
                grown = (hi0 - lo0) * math.exp(spec.values[0] * delt)
                new_lo[d], new_hi[d] = mid - 0.5 * grown, mid + 0.5 * grown
            else:
                new_lo[d] = lo0 + delta * (self.stop[0][d] - lo0)
                new_hi[d] = hi0 + delta * (self.stop[1][d] - hi0)
        if self.remap:
            st = system.state
            members = system.group_mask(self.group)
            inv = 1.0 / (hi - lo)
            prd = new_hi - new_lo
            for d in range(3):
                lam = inv[d] * (st.x[members, d] - lo[d])
                st.x[members, d] = prd[d] * lam + new_lo[d]
        dom.lo, dom.hi = new_lo, new_hi


def _deform_stop(spec: DeformDim, lo: float, hi: float, delt: float) -> tuple[float, float]:
    """The box bounds at the end of the run (FixDeform::init)."""
    v = spec.values
    if spec.style == "final":
        return v[0], v[1]
    if spec.style == "delta":
        return lo + v[0], hi + v[1]
    if spec.style == "scale":
        return 0.5 * (lo + hi) - 0.5 * v[0] * (hi - lo), 0.5 * (lo + hi) + 0.5 * v[0] * (hi - lo)
    if spec.style == "vel":
        return lo - 0.5 * delt * v[0], hi + 0.5 * delt * v[0]
    if spec.style == "erate":
        return lo - 0.5 * delt * v[0] * (hi - lo), hi + 0.5 * delt * v[0] * (hi - lo)
    grown = (hi - lo) * math.exp(v[0] * delt)  # trate
    return 0.5 * (lo + hi) - 0.5 * grown, 0.5 * (lo + hi) + 0.5 * grown
