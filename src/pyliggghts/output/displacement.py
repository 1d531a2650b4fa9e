"""Centre of mass and displacements from a reference, on unwrapped coordinates (compute com,
displace/atom and msd). Sums run one atom at a time in storage order, as LIGGGHTS loops."""

from __future__ import annotations

import math

import numpy as np


def unwrapped(x: np.ndarray, image: np.ndarray, prd: np.ndarray) -> np.ndarray:
    """x + image·L per axis (orthogonal box)."""
    return x + image * prd


def group_mass(rmass: np.ndarray, chosen: np.ndarray) -> float:
    total = 0.0
    for m in rmass[chosen].tolist():
        total += m
    return total


def centre_of_mass(x, image, prd, rmass, chosen, masstotal: float) -> np.ndarray:
    """Σ m·x_unwrapped / masstotal (masstotal taken by the caller; 0 leaves the plain sum)."""
    xu = unwrapped(x, image, prd)[chosen].tolist()
    m = rmass[chosen].tolist()
    p = [0.0, 0.0, 0.0]
    for xi, mi in zip(xu, m):
        p[0] += xi[0] * mi
        p[1] += xi[1] * mi
        p[2] += xi[2] * mi
    if masstotal > 0.0:
        p = [p[0] / masstotal, p[1] / masstotal, p[2] / masstotal]
    return np.array(p)


def displacement_rows(x, image, prd, reference, chosen) -> np.ndarray:
    """[dx, dy, dz, |d|] per atom from its reference, 0 outside the group."""
    d = unwrapped(x, image, prd) - reference
    out = np.zeros((len(x), 4))
    out[:, :3] = d
    out[:, 3] = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
    out[~chosen] = 0.0
    return out


def mean_squared_displacement(x, image, prd, reference, chosen, cm, count: int) -> np.ndarray:
    """[<dx²>, <dy²>, <dz²>, <|d|²>] over the group, d = x_unwrapped − cm − reference."""
    xu = (unwrapped(x, image, prd)[chosen] - cm).tolist()
    ref = reference[chosen].tolist()
    msd = [0.0, 0.0, 0.0, 0.0]
    for (ux, uy, uz), (rx, ry, rz) in zip(xu, ref):
        dx, dy, dz = ux - rx, uy - ry, uz - rz
        msd[0] += dx * dx
        msd[1] += dy * dy
        msd[2] += dz * dz
        msd[3] += dx * dx + dy * dy + dz * dz
    if count:
        msd = [v / count for v in msd]
    return np.array(msd)


def contact_counts(x, radius, chosen, prd, periodic, skin: float, touching_too: bool = False) -> np.ndarray:
    """compute contact/atom: per atom, the neighbours (periodic images included) within
    r_i + r_j + skin. As 3.8 walks the half neighbour list, a pair of owned atoms counts for
    both only when the lower-indexed one is in the group; an image pair counts for the owned
    atom when it is in the group (the image's own tally is dropped with newton off).
    `touching_too` (contact/atom/gran with a history pair) also counts the pairs the last force
    evaluation saw touching, r² < (r_i + r_j)²: the overlap now, where no run list holds 3.8's
    flags (which stay set after a touch while the pair stays listed)."""
    n = len(x)
    counts = np.zeros(n)
    if n == 0:
        return counts
    pos, owner, owned = _images_along_x(x, prd, periodic)
    reach = (2.0 * float(radius.max()) + max(skin, 0.0)) * (1.0 + 1e-12) + 1e-300
    lo = np.searchsorted(pos[:, 0], x[:, 0] - reach, side="left")
    hi = np.searchsorted(pos[:, 0], x[:, 0] + reach, side="right")
    for i in np.flatnonzero(chosen).tolist():
        window = slice(lo[i], hi[i])
        keep = ~owned[window] | (owner[window] > i)  # owned partners: the pair is i's when i is the lower
        others, mine = owner[window][keep], owned[window][keep]
        d = x[i] - pos[window][keep]
        rsq = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]
        radsum = radius[i] + radius[others] + skin
        near = rsq <= radsum * radsum
        if touching_too:
            contact = radius[i] + radius[others]
            near |= rsq < contact * contact
        counts[i] += np.count_nonzero(near)
        np.add.at(counts, others[near & mine], 1.0)
    return counts


def _images_along_x(x, prd, periodic):
    """Every atom once per periodic shift (27 at most), sorted by x: image positions, the
    owning atom's index, and whether the entry is the atom itself (no shift)."""
    n = len(x)
    axes = [(-1, 0, 1) if periodic[k] else (0,) for k in range(3)]
    shifts = [np.array([a, b, c]) * prd for a in axes[0] for b in axes[1] for c in axes[2]]
    pos = np.concatenate([x if not shift.any() else x + shift for shift in shifts])
    owner = np.tile(np.arange(n), len(shifts))
    owned = np.concatenate([np.full(n, not shift.any()) for shift in shifts])
    order = np.argsort(pos[:, 0], kind="stable")
    return pos[order], owner[order], owned[order]


def listed_contact_counts(x_all, radius_all, nlocal: int, first, neighbors, chosen, skin: float,
                          touch=None) -> np.ndarray:
    """contact_counts over the run's half neighbour list (ghosts after the owned atoms):
    each listed pair within r_i + r_j + skin, or flagged in `touch` when given, counts for
    both atoms when its first atom is in the group; a ghost's count is dropped."""
    m = int(first[nlocal])
    owner = np.repeat(np.arange(nlocal), np.diff(first[: nlocal + 1]))
    other = neighbors[:m]
    d = x_all[owner] - x_all[other]
    rsq = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]
    radsum = radius_all[owner] + radius_all[other] + skin
    hit = rsq <= radsum * radsum
    if touch is not None:
        hit |= touch[:m] != 0
    hit &= chosen[owner]
    counts = np.bincount(owner[hit], minlength=nlocal).astype(np.float64)
    owned = other[hit]
    counts += np.bincount(owned[owned < nlocal], minlength=nlocal)
    return counts


def coordination_counts(x, type_, chosen, prd, periodic, cutsq: float, ranges, mix: bool) -> np.ndarray:
    """compute coord/atom: per atom of the group and per type range, the other atoms (periodic
    images included) with r² < cutsq whose type lies in the range; `mix yes` (one range only)
    leaves out partners of the atom's own type. Types 1-based as in the deck. float64[n, len(ranges)],
    0 outside the group. Candidates come from a window of the images sorted along x."""
    n = len(x)
    counts = np.zeros((n, len(ranges)))
    if n == 0:
        return counts
    pos, owner, owned = _images_along_x(x, prd, periodic)
    reach = math.sqrt(cutsq) * (1.0 + 1e-12) + 1e-300  # a window wider than the cutoff, never narrower
    lo = np.searchsorted(pos[:, 0], x[:, 0] - reach, side="left")
    hi = np.searchsorted(pos[:, 0], x[:, 0] + reach, side="right")
    for i in np.flatnonzero(chosen).tolist():
        window = slice(lo[i], hi[i])
        keep = ~(owned[window] & (owner[window] == i))
        others = owner[window][keep]
        d = x[i] - pos[window][keep]
        rsq = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]
        near = rsq < cutsq
        jtype = type_[others]
        if mix:
            near &= jtype != type_[i]
        for m, (tlo, thi) in enumerate(ranges):
            counts[i, m] += np.count_nonzero(near & (jtype >= tlo) & (jtype <= thi))
    return counts
