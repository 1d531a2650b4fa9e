"""Array edits of atom positions as LIGGGHTS 3.8's setup commands make them (delete_atoms,
displace_atoms, change_box): which atoms an overlap deletion removes, the order the removal
leaves, periodic remapping, rotation about an axis. Pure numpy/Python, index order."""

from __future__ import annotations

import math

import numpy as np


def overlap_deletions(x, tag, in1, in2, cut: float, lo, hi, periodic) -> np.ndarray:
    """bool[n]: 3.8's choice of atoms to delete so no (group1, group2) pair is closer than
    `cut`. Atom i (in index order) goes when some j ≠ i of group 2 is within the cutoff that is
    not already deleted; a partner across a periodic boundary counts unless both are in both
    groups and i has the larger ID."""
    n = len(x)
    prd = hi - lo
    cutsq = cut * cut
    cell = max(cut, 1e-300)
    keys = np.floor((x - lo) / cell).astype(np.int64)
    bins: dict[tuple, list[int]] = {}
    for i in range(n):
        bins.setdefault(tuple(keys[i]), []).append(i)
    ncell = np.maximum(np.ceil(prd / cell).astype(np.int64), 1)
    dead = np.zeros(n, bool)
    offsets = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)]
    for i in range(n):
        if not in1[i]:
            continue
        for off in offsets:
            key = keys[i] + off
            for k in range(3):
                if periodic[k]:
                    key[k] %= ncell[k]
            for j in bins.get(tuple(key), ()):
                if j == i or not in2[j]:
                    continue
                d = x[i] - x[j]
                direct = float(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) < cutsq
                if direct:
                    if dead[j]:
                        continue
                else:
                    for k in range(3):
                        if periodic[k]:
                            d[k] -= prd[k] * round(d[k] / prd[k])
                    if float(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) >= cutsq:
                        continue
                    if in2[i] and in1[j] and tag[i] > tag[j]:
                        continue
                dead[i] = True
                break
            if dead[i]:
                break
    return dead


def removal_order(dead: np.ndarray) -> np.ndarray:
    """New atom k = old atom order[k] after 3.8's removal: a deleted atom's slot takes the last
    atom, whose own mark moves with it."""
    idx = list(range(len(dead)))
    marks = dead.tolist()
    i, nlocal = 0, len(idx)
    while i < nlocal:
        if marks[i]:
            idx[i] = idx[nlocal - 1]
            marks[i] = marks[nlocal - 1]
            nlocal -= 1
        else:
            i += 1
    return np.array(idx[:nlocal], np.int64)


def remap_periodic(x, image, lo, hi, periodic) -> None:
    """Domain::remap: periodic coordinates back into [lo, hi), the image counts kept."""
    prd = hi - lo
    for k in range(3):
        if not periodic[k]:
            continue
        for i in range(len(x)):
            while x[i, k] < lo[k]:
                x[i, k] += prd[k]
                image[i, k] -= 1
            while x[i, k] >= hi[k]:
                x[i, k] -= prd[k]
                image[i, k] += 1
            x[i, k] = max(x[i, k], lo[k])


def rotate_about_axis(x, members, point, r, angle: float, move_z: bool) -> None:
    """displace_atoms rotate: each member turned by `angle` about the unit axis r through
    `point` (the parallel part C kept, the perpendicular part A turned to A·cos + (r×A)·sin);
    z is left alone in 2-d."""
    sine, cosine = math.sin(angle), math.cos(angle)
    for i in members:
        d = [x[i, k] - point[k] for k in range(3)]
        ddotr = d[0] * r[0] + d[1] * r[1] + d[2] * r[2]
        c = [ddotr * r[k] for k in range(3)]
        a = [d[k] - c[k] for k in range(3)]
        b = [r[1] * a[2] - r[2] * a[1], r[2] * a[0] - r[0] * a[2], r[0] * a[1] - r[1] * a[0]]
        disp = [a[k] * cosine + b[k] * sine for k in range(3)]
        x[i, 0] = point[0] + c[0] + disp[0]
        x[i, 1] = point[1] + c[1] + disp[1]
        if move_z:
            x[i, 2] = point[2] + c[2] + disp[2]


def remove_rigid_rotation(x_unwrapped, v, rmass, members) -> None:
    """velocity zero angular: v −= ω × (x − x_cm) with ω = I⁻¹·L of the members about their
    centre of mass (LAMMPS's Group::xcm, angmom, inertia, omega; sums in index order)."""
    total = 0.0
    for i in members:
        total += rmass[i]
    cm = [0.0, 0.0, 0.0]
    for i in members:
        for k in range(3):
            cm[k] += x_unwrapped[i, k] * rmass[i]
    if total > 0.0:
        cm = [c / total for c in cm]
    lmom = [0.0, 0.0, 0.0]
    t = [[0.0] * 3 for _ in range(3)]
    for i in members:
        dx, dy, dz = (x_unwrapped[i, k] - cm[k] for k in range(3))
        m = rmass[i]
        lmom[0] += m * (dy * v[i, 2] - dz * v[i, 1])
        lmom[1] += m * (dz * v[i, 0] - dx * v[i, 2])
        lmom[2] += m * (dx * v[i, 1] - dy * v[i, 0])
    for i in members:
        dx, dy, dz = (x_unwrapped[i, k] - cm[k] for k in range(3))
        m = rmass[i]
        t[0][0] += m * (dy * dy + dz * dz)
        t[1][1] += m * (dx * dx + dz * dz)
        t[2][2] += m * (dx * dx + dy * dy)
        t[0][1] -= m * dx * dy
        t[1][2] -= m * dy * dz
        t[0][2] -= m * dx * dz
    t[1][0], t[2][1], t[2][0] = t[0][1], t[1][2], t[0][2]
    inv = [[t[1][1] * t[2][2] - t[1][2] * t[2][1], -(t[0][1] * t[2][2] - t[0][2] * t[2][1]),
            t[0][1] * t[1][2] - t[0][2] * t[1][1]],
           [-(t[1][0] * t[2][2] - t[1][2] * t[2][0]), t[0][0] * t[2][2] - t[0][2] * t[2][0],
            -(t[0][0] * t[1][2] - t[0][2] * t[1][0])],
           [t[1][0] * t[2][1] - t[1][1] * t[2][0], -(t[0][0] * t[2][1] - t[0][1] * t[2][0]),
            t[0][0] * t[1][1] - t[0][1] * t[1][0]]]
    det = (t[0][0] * t[1][1] * t[2][2] + t[0][1] * t[1][2] * t[2][0] + t[0][2] * t[1][0] * t[2][1]
           - t[0][0] * t[1][2] * t[2][1] - t[0][1] * t[1][0] * t[2][2] - t[2][0] * t[1][1] * t[0][2])
    if det > 0.0:
        inv = [[value / det for value in row] for row in inv]
    w = [inv[a][0] * lmom[0] + inv[a][1] * lmom[1] + inv[a][2] * lmom[2] for a in range(3)]
    for i in members:
        dx, dy, dz = (x_unwrapped[i, k] - cm[k] for k in range(3))
        v[i, 0] -= w[1] * dz - w[2] * dy
        v[i, 1] -= w[2] * dx - w[0] * dz
        v[i, 2] -= w[0] * dy - w[1] * dx
