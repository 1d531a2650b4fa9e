"""The per-atom loops of the force-changing and motion fixes (addforce, setforce, aveforce,
lineforce/planeforce, viscous with per-type scales, spring, spring/self, buoyancy, momentum,
nve/limit, nve/noforce, move). motion/fixes.py imports this module only when a deck
has one of them, so a deck without them compiles none of it.

Every loop visits the atoms in index order (LIGGGHTS's local order) and sums in that order,
each expression written in 3.8's operand order: the results are bit-identical to 3.8's.
`sel` is a uint8[n] of the atoms a fix acts on (its group, and its region where it has one).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def unwrapped(x, image, prd, i, k):
    """x + image·L along axis k (LAMMPS's Domain::unmap of an orthogonal box)."""
    return x[i, k] + image[i, k] * prd[k]


@njit(cache=True, error_model="numpy")
def add_force(x, image, prd, f, sel, n, const, atomvals, from_atom, mode, out):
    """fix addforce: f_k += value_k; out = (energy, Σf_x, Σf_y, Σf_z) of the forces before.

    const: float64[3]; atomvals: float64[n, 4] (atom-style values by component, the 4th the
    energy variable); from_atom: uint8[3]. mode 0 (numbers only): energy −Σ value·x_unwrapped;
    1 (variables): energy 0; 2 (variables and `energy`): energy Σ of the 4th column."""
    out[:] = 0.0
    for i in range(n):
        if sel[i]:
            if mode == 0:
                ux = unwrapped(x, image, prd, i, 0)
                uy = unwrapped(x, image, prd, i, 1)
                uz = unwrapped(x, image, prd, i, 2)
                out[0] -= const[0] * ux + const[1] * uy + const[2] * uz
            elif mode == 2:
                out[0] += atomvals[i, 3]
            out[1] += f[i, 0]
            out[2] += f[i, 1]
            out[3] += f[i, 2]
            for k in range(3):
                if from_atom[k]:
                    f[i, k] += atomvals[i, k]
                else:
                    f[i, k] += const[k]


@njit(cache=True, error_model="numpy")
def set_force(f, sel, n, const, atomvals, from_atom, active, out):
    """fix setforce: f_k := value_k for the active components; out = Σf before."""
    out[:] = 0.0
    for i in range(n):
        if sel[i]:
            out[0] += f[i, 0]
            out[1] += f[i, 1]
            out[2] += f[i, 2]
            for k in range(3):
                if from_atom[k]:
                    f[i, k] = atomvals[i, k]
                elif active[k]:
                    f[i, k] = const[k]


@njit(cache=True, error_model="numpy")
def force_sum(f, sel, n, out):
    """out = (Σf_x, Σf_y, Σf_z, count) over the selected atoms."""
    out[:] = 0.0
    for i in range(n):
        if sel[i]:
            out[0] += f[i, 0]
            out[1] += f[i, 1]
            out[2] += f[i, 2]
            out[3] += 1.0


@njit(cache=True, error_model="numpy")
def assign_force(f, sel, n, value, active):
    """f_k := value_k for the active components of the selected atoms."""
    for i in range(n):
        if sel[i]:
            for k in range(3):
                if active[k]:
                    f[i, k] = value[k]


@njit(cache=True, error_model="numpy")
def project_force(f, mask, groupbit, n, d, keep_line):
    """fix lineforce (keep_line): f := (f·d)·d; fix planeforce: f −= (f·d)·d (d a unit vector)."""
    for i in range(n):
        if mask[i] & groupbit:
            dot = f[i, 0] * d[0] + f[i, 1] * d[1] + f[i, 2] * d[2]
            if keep_line:
                f[i, 0] = dot * d[0]
                f[i, 1] = dot * d[1]
                f[i, 2] = dot * d[2]
            else:
                f[i, 0] -= dot * d[0]
                f[i, 1] -= dot * d[1]
                f[i, 2] -= dot * d[2]


@njit(cache=True, error_model="numpy")
def add_viscous_by_type(f, v, type_, mask, groupbit, n, gamma):
    """fix viscous with `scale`: f −= γ_type·v (gamma: float64[ntypes], 0-based types)."""
    for i in range(n):
        if mask[i] & groupbit:
            drag = gamma[type_[i]]
            f[i, 0] -= drag * v[i, 0]
            f[i, 1] -= drag * v[i, 1]
            f[i, 2] -= drag * v[i, 2]


@njit(cache=True, error_model="numpy")
def group_mass(rmass, mask, groupbit, n):
    total = 0.0
    for i in range(n):
        if mask[i] & groupbit:
            total += rmass[i]
    return total


@njit(cache=True, error_model="numpy")
def group_xcm(x, image, prd, rmass, mask, groupbit, n, masstotal):
    """Centre of mass of the unwrapped positions (Group::xcm)."""
    cm = np.zeros(3)
    for i in range(n):
        if mask[i] & groupbit:
            m = rmass[i]
            cm[0] += unwrapped(x, image, prd, i, 0) * m
            cm[1] += unwrapped(x, image, prd, i, 1) * m
            cm[2] += unwrapped(x, image, prd, i, 2) * m
    if masstotal > 0.0:
        cm[0] /= masstotal
        cm[1] /= masstotal
        cm[2] /= masstotal
    return cm


@njit(cache=True, error_model="numpy")
def group_vcm(v, rmass, mask, groupbit, n, masstotal):
    p = np.zeros(3)
    for i in range(n):
        if mask[i] & groupbit:
            m = rmass[i]
            p[0] += v[i, 0] * m
            p[1] += v[i, 1] * m
            p[2] += v[i, 2] * m
    if masstotal > 0.0:
        p[0] /= masstotal
        p[1] /= masstotal
        p[2] /= masstotal
    return p


@njit(cache=True, error_model="numpy")
def group_omega(x, image, prd, v, rmass, mask, groupbit, n, cm):
    """Angular velocity of the group about cm: I⁻¹·L (Group::angmom, inertia, omega)."""
    lmom = np.zeros(3)
    ione = np.zeros((3, 3))
    for i in range(n):
        if mask[i] & groupbit:
            dx = unwrapped(x, image, prd, i, 0) - cm[0]
            dy = unwrapped(x, image, prd, i, 1) - cm[1]
            dz = unwrapped(x, image, prd, i, 2) - cm[2]
            m = rmass[i]
            lmom[0] += m * (dy * v[i, 2] - dz * v[i, 1])
            lmom[1] += m * (dz * v[i, 0] - dx * v[i, 2])
            lmom[2] += m * (dx * v[i, 1] - dy * v[i, 0])
    for i in range(n):
        if mask[i] & groupbit:
            dx = unwrapped(x, image, prd, i, 0) - cm[0]
            dy = unwrapped(x, image, prd, i, 1) - cm[1]
            dz = unwrapped(x, image, prd, i, 2) - cm[2]
            m = rmass[i]
            ione[0, 0] += m * (dy * dy + dz * dz)
            ione[1, 1] += m * (dx * dx + dz * dz)
            ione[2, 2] += m * (dx * dx + dy * dy)
            ione[0, 1] -= m * dx * dy
            ione[1, 2] -= m * dy * dz
            ione[0, 2] -= m * dx * dz
    ione[1, 0] = ione[0, 1]
    ione[2, 1] = ione[1, 2]
    ione[2, 0] = ione[0, 2]
    t = ione
    inv = np.empty((3, 3))
    inv[0, 0] = t[1, 1] * t[2, 2] - t[1, 2] * t[2, 1]
    inv[0, 1] = -(t[0, 1] * t[2, 2] - t[0, 2] * t[2, 1])
    inv[0, 2] = t[0, 1] * t[1, 2] - t[0, 2] * t[1, 1]
    inv[1, 0] = -(t[1, 0] * t[2, 2] - t[1, 2] * t[2, 0])
    inv[1, 1] = t[0, 0] * t[2, 2] - t[0, 2] * t[2, 0]
    inv[1, 2] = -(t[0, 0] * t[1, 2] - t[0, 2] * t[1, 0])
    inv[2, 0] = t[1, 0] * t[2, 1] - t[1, 1] * t[2, 0]
    inv[2, 1] = -(t[0, 0] * t[2, 1] - t[0, 1] * t[2, 0])
    inv[2, 2] = t[0, 0] * t[1, 1] - t[0, 1] * t[1, 0]
    det = (t[0, 0] * t[1, 1] * t[2, 2] + t[0, 1] * t[1, 2] * t[2, 0] + t[0, 2] * t[1, 0] * t[2, 1]
           - t[0, 0] * t[1, 2] * t[2, 1] - t[0, 1] * t[1, 0] * t[2, 2] - t[2, 0] * t[1, 1] * t[0, 2])
    if det > 0.0:
        for a in range(3):
            for b in range(3):
                inv[a, b] /= det
    w = np.zeros(3)
    for a in range(3):
        w[a] = inv[a, 0] * lmom[0] + inv[a, 1] * lmom[1] + inv[a, 2] * lmom[2]
    return w


@njit(cache=True, error_model="numpy")
def zero_linear_momentum(v, mask, groupbit, n, vcm, flags):
    for i in range(n):
        if mask[i] & groupbit:
            for k in range(3):
                if flags[k]:
                    v[i, k] -= vcm[k]


@njit(cache=True, error_model="numpy")
def zero_angular_momentum(x, image, prd, v, mask, groupbit, n, cm, w):
    """v −= ω × (x_unwrapped − cm)."""
    for i in range(n):
        if mask[i] & groupbit:
            dx = unwrapped(x, image, prd, i, 0) - cm[0]
            dy = unwrapped(x, image, prd, i, 1) - cm[1]
            dz = unwrapped(x, image, prd, i, 2) - cm[2]
            v[i, 0] -= w[1] * dz - w[2] * dy
            v[i, 1] -= w[2] * dx - w[0] * dz
            v[i, 2] -= w[0] * dy - w[1] * dx


@njit(cache=True, error_model="numpy")
def add_mass_weighted(f, rmass, mask, groupbit, n, a, sign):
    """f += sign·a·m for the group atoms (fix spring's share of the restoring force)."""
    for i in range(n):
        if mask[i] & groupbit:
            m = rmass[i]
            if sign > 0:
                f[i, 0] += a[0] * m
                f[i, 1] += a[1] * m
                f[i, 2] += a[2] * m
            else:
                f[i, 0] -= a[0] * m
                f[i, 1] -= a[1] * m
                f[i, 2] -= a[2] * m


@njit(cache=True, error_model="numpy")
def couple_forces(f, rmass, mask, bit1, bit2, n, a1, a2):
    """fix spring couple: group 1 gets +a1·m, group 2 −a2·m, atom by atom."""
    for i in range(n):
        if mask[i] & bit1:
            m = rmass[i]
            f[i, 0] += a1[0] * m
            f[i, 1] += a1[1] * m
            f[i, 2] += a1[2] * m
        if mask[i] & bit2:
            m = rmass[i]
            f[i, 0] -= a2[0] * m
            f[i, 1] -= a2[1] * m
            f[i, 2] -= a2[2] * m


@njit(cache=True, error_model="numpy")
def spring_self(x, image, prd, f, mask, groupbit, n, origin, k, flags):
    """fix spring/self: f −= k·(x_unwrapped − x0) per active component; returns ½·k·Σ|Δ|²."""
    energy = 0.0
    for i in range(n):
        if mask[i] & groupbit:
            dx = unwrapped(x, image, prd, i, 0) - origin[i, 0]
            dy = unwrapped(x, image, prd, i, 1) - origin[i, 1]
            dz = unwrapped(x, image, prd, i, 2) - origin[i, 2]
            if not flags[0]:
                dx = 0.0
            if not flags[1]:
                dy = 0.0
            if not flags[2]:
                dz = 0.0
            f[i, 0] -= k * dx
            f[i, 1] -= k * dy
            f[i, 2] -= k * dz
            energy += k * (dx * dx + dy * dy + dz * dz)
    return energy * 0.5


@njit(cache=True, error_model="numpy")
def buoyancy(x, radius, f, sel, n, dim, level, direction, gmag, density):
    """fix buoyancy: f_dim += −dir·|g|·V_immersed·ρ_fluid (spherical cap volumes); returns Σ."""
    c = 4.0 * math.pi / 3.0
    pi6 = math.pi / 6.0
    total = 0.0
    for i in range(n):
        if not sel[i]:
            continue
        r = radius[i]
        h = (x[i, dim] - level) * direction
        hmag = abs(h)
        if hmag > r and h < 0:
            continue
        elif hmag > r and h > 0:
            vim = c * r * r * r
        elif h > 0:
            h = r - h
            a = math.sqrt(2.0 * r * h - h * h)
            vseg = h * pi6 * (3.0 * a * a + h * h)
            vim = c * r * r * r - vseg
        else:
            h = -h
            h = r - h
            a = math.sqrt(2.0 * r * h - h * h)
            vim = h * pi6 * (3.0 * a * a + h * h)
        force = -direction * gmag * vim * density
        f[i, dim] += force
        total += force
    return total


@njit(cache=True, error_model="numpy")
def nve_limit_initial(x, v, f, radius, rmass, mask, groupbit, n, dt, xlimit, relative):
    """fix nve/limit, first half: v += (dtf/m)·f, capped at xlimit/dt (times R with
    radius_ratio), x += dt·v. Returns how many atoms were capped."""
    dtf = 0.5 * dt
    vlimitsq = (xlimit / dt) * (xlimit / dt)
    count = 0
    for i in range(n):
        if mask[i] & groupbit:
            dtfm = dtf / rmass[i]
            v[i, 0] += dtfm * f[i, 0]
            v[i, 1] += dtfm * f[i, 1]
            v[i, 2] += dtfm * f[i, 2]
            count += _cap_velocity(v, radius, i, vlimitsq, relative)
            x[i, 0] += dt * v[i, 0]
            x[i, 1] += dt * v[i, 1]
            x[i, 2] += dt * v[i, 2]
    return count


@njit(cache=True, error_model="numpy")
def nve_limit_final(v, f, radius, rmass, mask, groupbit, n, dt, xlimit, relative):
    dtf = 0.5 * dt
    vlimitsq = (xlimit / dt) * (xlimit / dt)
    count = 0
    for i in range(n):
        if mask[i] & groupbit:
            dtfm = dtf / rmass[i]
            v[i, 0] += dtfm * f[i, 0]
            v[i, 1] += dtfm * f[i, 1]
            v[i, 2] += dtfm * f[i, 2]
            count += _cap_velocity(v, radius, i, vlimitsq, relative)
    return count


@njit(cache=True, error_model="numpy")
def _cap_velocity(v, radius, i, vlimitsq, relative):
    vsq = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]
    if relative:
        rsq = radius[i] * radius[i]
        if vsq > vlimitsq * rsq:
            scale = math.sqrt(vlimitsq * rsq / vsq)
        else:
            return 0
    else:
        if vsq > vlimitsq:
            scale = math.sqrt(vlimitsq / vsq)
        else:
            return 0
    v[i, 0] *= scale
    v[i, 1] *= scale
    v[i, 2] *= scale
    return 1


@njit(cache=True, error_model="numpy")
def drift(x, v, mask, groupbit, n, dt):
    """fix nve/noforce: x += dt·v."""
    for i in range(n):
        if mask[i] & groupbit:
            x[i, 0] += dt * v[i, 0]
            x[i, 1] += dt * v[i, 1]
            x[i, 2] += dt * v[i, 2]


@njit(cache=True, error_model="numpy")
def remap_near(x, i, xold, prd, periodic):
    """Put x[i] on the periodic image nearest xold (Domain::remap_near)."""
    for k in range(3):
        if not periodic[k]:
            continue
        period = prd[k]
        half = 0.5 * period
        if x[i, k] - xold[k] > period:
            m = int((x[i, k] - xold[k]) / period)
            x[i, k] -= m * period
        while x[i, k] - xold[k] > half:
            x[i, k] -= period
        if xold[k] - x[i, k] > period:
            m = int((xold[k] - x[i, k]) / period)
            x[i, k] += m * period
        while xold[k] - x[i, k] > half:
            x[i, k] += period


@njit(cache=True, error_model="numpy")
def move_prescribed(x, v, f, rmass, mask, groupbit, n, dt, origin, set_x, set_v, xdisp, vel, prd, periodic):
    """fix move linear/wiggle/variable, first half: per component k either the prescribed
    x = x0 + disp (set_x[k]) and/or v = vel (set_v[k]), or velocity Verlet on f.

    xdisp, vel: float64[n, 3] (rows broadcast from the style's values)."""
    dtf = 0.5 * dt
    xold = np.empty(3)
    for i in range(n):
        if mask[i] & groupbit:
            xold[0] = x[i, 0]
            xold[1] = x[i, 1]
            xold[2] = x[i, 2]
            for k in range(3):
                if set_x[k]:
                    if set_v[k]:
                        v[i, k] = vel[i, k]
                    x[i, k] = origin[i, k] + xdisp[i, k]
                elif set_v[k]:
                    v[i, k] = vel[i, k]
                    x[i, k] += dt * v[i, k]
                else:
                    dtfm = dtf / rmass[i]
                    v[i, k] += dtfm * f[i, k]
                    x[i, k] += dt * v[i, k]
            remap_near(x, i, xold, prd, periodic)


@njit(cache=True, error_model="numpy")
def move_rotate(x, v, omega, mask, groupbit, n, origin, point, runit, omega_rotate, sine, cosine, prd, periodic):
    """fix move rotate: x = P + C + A·cos + B·sin about the axis runit through P; v = ω·R×disp;
    the spin is set to ω·R."""
    xold = np.empty(3)
    for i in range(n):
        if mask[i] & groupbit:
            xold[0] = x[i, 0]
            xold[1] = x[i, 1]
            xold[2] = x[i, 2]
            d0 = origin[i, 0] - point[0]
            d1 = origin[i, 1] - point[1]
            d2 = origin[i, 2] - point[2]
            ddotr = d0 * runit[0] + d1 * runit[1] + d2 * runit[2]
            c0 = ddotr * runit[0]
            c1 = ddotr * runit[1]
            c2 = ddotr * runit[2]
            a0 = d0 - c0
            a1 = d1 - c1
            a2 = d2 - c2
            b0 = runit[1] * a2 - runit[2] * a1
            b1 = runit[2] * a0 - runit[0] * a2
            b2 = runit[0] * a1 - runit[1] * a0
            disp0 = a0 * cosine + b0 * sine
            disp1 = a1 * cosine + b1 * sine
            disp2 = a2 * cosine + b2 * sine
            x[i, 0] = point[0] + c0 + disp0
            x[i, 1] = point[1] + c1 + disp1
            x[i, 2] = point[2] + c2 + disp2
            v[i, 0] = omega_rotate * (runit[1] * disp2 - runit[2] * disp1)
            v[i, 1] = omega_rotate * (runit[2] * disp0 - runit[0] * disp2)
            v[i, 2] = omega_rotate * (runit[0] * disp1 - runit[1] * disp0)
            omega[i, 0] = omega_rotate * runit[0]
            omega[i, 1] = omega_rotate * runit[1]
            omega[i, 2] = omega_rotate * runit[2]
            remap_near(x, i, xold, prd, periodic)


@njit(cache=True, error_model="numpy")
def half_kick_components(v, f, rmass, mask, groupbit, n, dt, free):
    """fix move, second half: v_k += (dtf/m)·f_k for the components it does not prescribe."""
    dtf = 0.5 * dt
    for i in range(n):
        if mask[i] & groupbit:
            for k in range(3):
                if free[k]:
                    dtfm = dtf / rmass[i]
                    v[i, k] += dtfm * f[i, k]


@njit(cache=True, error_model="numpy")
def smallest_safe_dt(v, f, rmass, mask, groupbit, n, xmax, ftm2v, big):
    """fix dt/reset: the largest dt for which no group atom moves more than xmax, from its
    velocity (xmax/|v|), its force (√(2·xmax·m/|f|)) and the resulting displacement."""
    dtmin = big
    for i in range(n):
        if mask[i] & groupbit:
            massinv = 1.0 / rmass[i]
            vsq = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]
            fsq = f[i, 0] * f[i, 0] + f[i, 1] * f[i, 1] + f[i, 2] * f[i, 2]
            dtv = big
            dtf = big
            if vsq > 0.0:
                dtv = xmax / math.sqrt(vsq)
            if fsq > 0.0:
                dtf = math.sqrt(2.0 * xmax / (ftm2v * math.sqrt(fsq) * massinv))
            dt = min(dtv, dtf)
            dtsq = dt * dt
            delx = dt * v[i, 0] + 0.5 * dtsq * massinv * f[i, 0] * ftm2v
            dely = dt * v[i, 1] + 0.5 * dtsq * massinv * f[i, 1] * ftm2v
            delz = dt * v[i, 2] + 0.5 * dtsq * massinv * f[i, 2] * ftm2v
            delr = math.sqrt(delx * delx + dely * dely + delz * delz)
            if delr > xmax:
                dt *= xmax / delr
            dtmin = min(dtmin, dt)
    return dtmin
