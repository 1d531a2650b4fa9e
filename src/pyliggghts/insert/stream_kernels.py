"""Compiled draw loops of `fix insert/stream` (numba), kept apart so that reading the fix
does not load numba.

Two generators take part in every point: the face mesh's own (triangle by accumulated area,
then barycentric u, v redrawn until u + v ≤ 1) and the insert fix's (the depth below the
face). Both are Park–Miller states passed in and returned.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pyliggghts.insert.lehmer import RECIPROCAL
from pyliggghts.insert.placement import grid_add, grid_overlaps
from pyliggghts.insert.random_kernels import park_miller_step


@njit(cache=True, error_model="numpy")
def triangle_by_area(area, area_acc, lo, hi):
    """The triangle whose accumulated-area interval (acc[t−1], acc[t]] holds `area`, by the
    same bisection as 3.8 (both ends tested first, then the half holding the value)."""
    while True:
        if (lo < 1 or area > area_acc[lo - 1]) and area <= area_acc[lo]:
            return lo
        if (hi < 1 or area > area_acc[hi - 1]) and area <= area_acc[hi]:
            return hi
        mid = (lo + hi) // 2
        if area > area_acc[mid]:
            lo = mid
        else:
            hi = mid


@njit(cache=True, error_model="numpy")
def face_point(seed, area_acc, nodes, out):
    """A uniform point on the face into `out`; returns (the mesh generator's new state, the
    triangle). pos = (1 − u − v)·n0 + v·n1 + u·n2 per component, left to right."""
    seed = park_miller_step(seed)
    n_tri = len(area_acc)
    chosen = triangle_by_area(seed * RECIPROCAL * area_acc[n_tri - 1], area_acc, 0, n_tri - 1)
    while True:
        seed = park_miller_step(seed)
        u = seed * RECIPROCAL
        seed = park_miller_step(seed)
        v = seed * RECIPROCAL
        if not u + v > 1.0:
            break
    b0 = 1.0 - u - v
    for k in range(3):
        out[k] = b0 * nodes[chosen, 0, k] + v * nodes[chosen, 1, k] + u * nodes[chosen, 2, k]
    return seed, chosen


@njit(cache=True, error_model="numpy")
def edge_point_distance(t, e, p, nodes, edge_vec, edge_len, edge_norm):
    """Distance of p from edge e of triangle t: to the nearer end node beyond the ends, else
    |edge normal · (p − n_e)| (the in-plane distance)."""
    d0 = p[0] - nodes[t, e, 0]
    d1 = p[1] - nodes[t, e, 1]
    d2 = p[2] - nodes[t, e, 2]
    along = edge_vec[t, e, 0] * d0 + edge_vec[t, e, 1] * d1 + edge_vec[t, e, 2] * d2
    if along < 0:
        return np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if along > edge_len[t, e]:
        f = (e + 1) % 3
        d0 = p[0] - nodes[t, f, 0]
        d1 = p[1] - nodes[t, f, 1]
        d2 = p[2] - nodes[t, f, 2]
        return np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    return abs(edge_norm[t, e, 0] * d0 + edge_norm[t, e, 1] * d1 + edge_norm[t, e, 2] * d2)


@njit(cache=True, error_model="numpy")
def face_point_within(seed, delta, face, out):
    """`all_in yes` on a planar face: face points redrawn (at most 500) while closer than delta
    to one of the active edges listed for the chosen triangle. Returns (state, gave up)."""
    area_acc, nodes, edge_vec, edge_len, edge_norm, min_edge_dist, near_tri, near_edge = face
    ntry = 0
    while True:
        ntry += 1
        seed, t = face_point(seed, area_acc, nodes, out)
        far = True
        if min_edge_dist[t] < delta:
            i = 0
            while i < 6 and near_tri[t, i] >= 0 and far:
                d = edge_point_distance(near_tri[t, i], near_edge[t, i], out, nodes, edge_vec, edge_len, edge_norm)
                if d < 2.0 * delta and d < delta:
                    far = False
                i += 1
        if far or ntry >= 500:
            return seed, ntry == 500


@njit(cache=True, error_model="numpy")
def in_subdomain(p, check_lo, check_hi):
    for k in range(3):
        if not (p[k] >= check_lo[k] and p[k] < check_hi[k]):
            return False
    return True


@njit(cache=True, error_model="numpy")
def dist_subbox_borders(p, sub_lo, sub_hi):
    dlo = min(abs(sub_lo[0] - p[0]), abs(sub_lo[1] - p[1]), abs(sub_lo[2] - p[2]))
    dhi = min(abs(sub_hi[0] - p[0]), abs(sub_hi[1] - p[1]), abs(sub_hi[2] - p[2]))
    return dlo if dlo < dhi else dhi


@njit(cache=True, error_model="numpy")
def count_in_subdomain(mesh_seed, seed, ntry, area_acc, nodes, normal, length, check_lo, check_hi):
    """The insertion-fraction estimate: ntry points of the whole extruded face (depth u·L),
    counting those in the sub-domain. Returns (count, mesh state, insert state)."""
    p = np.empty(3)
    n_in = 0
    for _ in range(ntry):
        mesh_seed, _ = face_point(mesh_seed, area_acc, nodes, p)
        seed = park_miller_step(seed)
        r = -1.0 * (seed * RECIPROCAL * length)
        for k in range(3):
            p[k] = p[k] + normal[k] * r
        if in_subdomain(p, check_lo, check_hi):
            n_in += 1
    return n_in, mesh_seed, seed


@njit(cache=True, error_model="numpy")
def candidate(mesh_seed, seed, rad, overlapcheck, all_in, face, normal, ext_min, ext_max, p, gave_up):
    """One candidate centre into p: a face point (with all_in at least r from the active
    edges) moved against the normal by −((u·L_max + r) + L_min) with the overlap check,
    −((u·(L_max − 2r) + r) + L_min) without. gave_up[0] counts all_in draws that gave up."""
    if all_in:
        mesh_seed, failed = face_point_within(mesh_seed, rad, face, p)
        if failed:
            gave_up[0] += 1
    else:
        mesh_seed, _ = face_point(mesh_seed, face[0], face[1], p)
    seed = park_miller_step(seed)
    u = seed * RECIPROCAL
    if overlapcheck:
        r = -1.0 * (u * ext_max + rad + ext_min)
    else:
        r = -1.0 * (u * (ext_max - 2.0 * rad) + rad + ext_min)
    for k in range(3):
        p[k] = p[k] + normal[k] * r
    return mesh_seed, seed


@njit(cache=True, error_model="numpy")
def place_stream(mesh_seed, seed, radius, maxtry, overlapcheck, all_in, face, normal, ext_min, ext_max,
                 check_lo, check_hi, sub_lo, sub_hi, x, xrad, count, grid_lo, inv_cell, ncell, head, next_in_cell):
    """The candidate loop of one event for spheres `radius` (insertion order), at most maxtry
    tries in all. Without the overlap check every sphere gets one draw sequence (redrawn while
    outside the sub-domain) and is placed if the tries are not used up; with it, each sphere
    is retried (also while closer than r to the sub-box border) until it overlaps no partner
    x[:count] (which it then joins), and the loop ends when the tries run out.
    `face`: (area_acc, nodes, edge_vec, edge_len, edge_norm, min_edge_dist, near_tri,
    near_edge), the last three the planar face's edge lists (used with all_in).
    Returns (positions, placed, mesh state, insert state, all_in draws that gave up)."""
    gave_up = np.zeros(1, dtype=np.int64)
    n = len(radius)
    out = np.empty((n, 3))
    p = np.empty(3)
    ntry = 0
    placed = 0
    if not overlapcheck:
        for _ in range(n):
            rad = radius[placed]
            while True:
                mesh_seed, seed = candidate(mesh_seed, seed, rad, False, all_in, face, normal, ext_min, ext_max, p,
                                            gave_up)
                ntry += 1
                if not (ntry < maxtry and not in_subdomain(p, check_lo, check_hi)):
                    break
            if ntry < maxtry:
                out[placed] = p
                placed += 1
        return out, placed, mesh_seed, seed, gave_up[0]
    while ntry < maxtry and placed < n:
        rad = radius[placed]
        found = False
        while not found and ntry < maxtry:
            while True:
                mesh_seed, seed = candidate(mesh_seed, seed, rad, True, all_in, face, normal, ext_min, ext_max, p,
                                            gave_up)
                ntry += 1
                if not (ntry < maxtry and (not in_subdomain(p, check_lo, check_hi)
                                           or dist_subbox_borders(p, sub_lo, sub_hi) < rad)):
                    break
            if ntry < maxtry:
                if not grid_overlaps(p, rad, x, xrad, grid_lo, inv_cell, ncell, head, next_in_cell):
                    found = True
                    x[count] = p
                    xrad[count] = rad
                    grid_add(count, x, grid_lo, inv_cell, ncell, head, next_in_cell)
                    count += 1
        if found:
            out[placed] = p
            placed += 1
    return out, placed, mesh_seed, seed, gave_up[0]


@njit(cache=True, error_model="numpy")
def points_on_face(points, nodes):
    """bool[k]: the point lies on some triangle (3.8's barycentric test, 1e-10 tolerance; a
    point off the plane counts by its projection)."""
    out = np.zeros(len(points), dtype=np.bool_)
    for i in range(len(points)):
        for t in range(len(nodes)):
            v0 = nodes[t, 2] - nodes[t, 0]
            v1 = nodes[t, 1] - nodes[t, 0]
            v2 = points[i] - nodes[t, 0]
            dot00 = v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2]
            dot01 = v0[0] * v1[0] + v0[1] * v1[1] + v0[2] * v1[2]
            dot02 = v0[0] * v2[0] + v0[1] * v2[1] + v0[2] * v2[2]
            dot11 = v1[0] * v1[0] + v1[1] * v1[1] + v1[2] * v1[2]
            dot12 = v1[0] * v2[0] + v1[1] * v2[1] + v1[2] * v2[2]
            inv = 1.0 / (dot00 * dot11 - dot01 * dot01)
            u = (dot11 * dot02 - dot01 * dot12) * inv
            v = (dot00 * dot12 - dot01 * dot02) * inv
            if u > -1e-10 and v > -1e-10 and u + v < 1.0 + 1e-10:
                out[i] = True
                break
    return out


@njit(cache=True, error_model="numpy")
def move_unreleased(step, dt, groupbit, mask, release, x, v, omega, f, torque, n, body_row):
    """Until its release step an inserted atom sits at x_ins + v_n·((step − i_step)·dt) with
    v = v_n, ω = 0, f = τ = 0; at the release step it gets the insertion v and ω instead. A
    clump member (body_row ≥ 0) is left alone on its release step: its body is released."""
    for i in range(n):
        if not (mask[i] & groupbit):
            continue
        rd = release[i]
        if rd[3] == 0.0 or (rd[3] < 1e-13 and rd[3] > -1e-13):
            continue
        i_step = int(rd[3] + 1e-14)
        r_step = int(rd[4] + 1e-14)
        if step > r_step:
            continue
        if r_step == step and body_row[i] >= 0:
            continue
        elapsed = (step - i_step) * dt
        for k in range(3):
            x[i, k] = rd[k] + rd[5 + k] * elapsed
            f[i, k] = 0.0
            torque[i, k] = 0.0
        if r_step == step:
            for k in range(3):
                v[i, k] = rd[8 + k]
                omega[i, k] = rd[11 + k]
        else:
            for k in range(3):
                v[i, k] = rd[5 + k]
                omega[i, k] = 0.0
