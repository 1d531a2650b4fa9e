"""Sphere–triangle contacts of `fix wall/gran ... mesh`, as LIGGGHTS 3.8 computes them.

Imported only when a deck has a mesh wall. Three kernels:

* `build_mesh_lists`: at every neighbour rebuild, which triangles each atom of the wall's
  group may touch before the next one (a triangle lists an atom whose centre lies within
  R + skin_m of its plane and of each of its edge planes); per atom, ascending triangle ids.
* `compute_mesh_forces`: per atom, its triangles in ascending id order (the order in which
  3.8's triangle-major loop adds them to that atom): the closest point (face, edge or
  corner, by barycentric sign; inactive edges and corners give no contact), the contact
  bookkeeping of 3.8's per-(atom, triangle) history, and the wall form of the contact law.
* `repage_contacts`: 3.8's slot handling at a rebuild (compaction, dropping partners that
  left the lists).

Contact slots are 3.8's: atom i has `nneighs[i]` slots (its number of listed triangles);
slot s holds `partner[i, s]` (a triangle id or −1) and that contact's history. A new contact
takes the first free slot; a face contact is dropped when a coplanar neighbour of the
triangle already holds a contact this step, and a new face contact copies the history of
coplanar neighbours (so a sphere rolling over a flat seam keeps its shear).
"""

from __future__ import annotations

import math

import numpy as np
from numba import literally, njit, prange

from pyliggghts.engine.neighbor import coord_to_bin
from pyliggghts.engine.kernels import JIT, _entry_point, read_history, type_pair_parameters, wall_response, \
    write_history

SMALL_EDGE = 1.0e-10  # beyond an edge's end by more than this, the closest point is the node
NO_CONTACT = 1.0e6  # the distance an inactive edge or corner reports


@njit(inline="always")
def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(inline="always")
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(inline="always")
def _distance(p, q):
    return math.sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]))


@njit(inline="always")
def _vec(a, t, k):
    return (a[t, k, 0], a[t, k, 1], a[t, k, 2])


@njit(inline="always")
def _along(p, s, e):
    return (p[0] + s * e[0], p[1] + s * e[1], p[2] + s * e[2])


@njit(inline="always")
def _unit(k, w):
    """Barycentric coordinates (w at node k, 1 − w at node k+1, 0 at node k+2)."""
    if k == 0:
        return (w, 1.0 - w, 0.0)
    if k == 1:
        return (0.0, w, 1.0 - w)
    return (1.0 - w, 0.0, w)


@njit(inline="always")
def _node_bary(k):
    if k == 0:
        return (1.0, 0.0, 0.0)
    if k == 1:
        return (0.0, 1.0, 0.0)
    return (0.0, 0.0, 1.0)


@njit(inline="always")
def _edge_contact(nodes, edge_vec, edge_len, edge_active, corner_active, t, e, p):
    """Closest point on edge e (node e → node e+1), or its end nodes: (d, cp, bary)."""
    n_e = _vec(nodes, t, e)
    s = _dot(_sub(p, n_e), _vec(edge_vec, t, e))
    e1 = (e + 1) % 3
    if s < -SMALL_EDGE:
        if not corner_active[t, e]:
            return NO_CONTACT, p, (0.0, 0.0, 0.0)
        return _distance(p, n_e), n_e, _node_bary(e)
    if s > edge_len[t, e] + SMALL_EDGE:
        if not corner_active[t, e1]:
            return NO_CONTACT, p, (0.0, 0.0, 0.0)
        n1 = _vec(nodes, t, e1)
        return _distance(p, n1), n1, _node_bary(e1)
    if not edge_active[t, e]:
        return NO_CONTACT, p, (0.0, 0.0, 0.0)
    cp = _along(n_e, s, _vec(edge_vec, t, e))
    w = 1.0 - s / edge_len[t, e]
    return _distance(p, cp), cp, _unit(e, w)


@njit(inline="always")
def _corner_contact(nodes, edge_vec, edge_len, edge_active, corner_active, t, k, obtuse, p):
    """Closest point near corner k: the node, or (at an obtuse corner) a point of its edges."""
    k1 = (k + 1) % 3
    k2 = (k + 2) % 3
    n_k = _vec(nodes, t, k)
    if obtuse:
        to_p = _sub(p, n_k)
        s = _dot(to_p, _vec(edge_vec, t, k2))
        if s < SMALL_EDGE:
            if s > -edge_len[t, k2]:
                if not edge_active[t, k2]:
                    return NO_CONTACT, p, (0.0, 0.0, 0.0)
                cp = _along(n_k, s, _vec(edge_vec, t, k2))
                w = 1.0 + s / edge_len[t, k2]
                if k == 0:
                    bary = (w, 0.0, 1.0 - w)
                elif k == 1:
                    bary = (1.0 - w, w, 0.0)
                else:
                    bary = (0.0, 1.0 - w, w)
                return _distance(p, cp), cp, bary
            if not corner_active[t, k2]:
                return NO_CONTACT, p, (0.0, 0.0, 0.0)
            n2 = _vec(nodes, t, k2)
            return _distance(p, n2), n2, _node_bary(k2)
        s = _dot(to_p, _vec(edge_vec, t, k))
        if s > -SMALL_EDGE:
            if s < edge_len[t, k]:
                if not edge_active[t, k]:
                    return NO_CONTACT, p, (0.0, 0.0, 0.0)
                cp = _along(n_k, s, _vec(edge_vec, t, k))
                w = 1.0 - s / edge_len[t, k]
                return _distance(p, cp), cp, _unit(k, w)
            if not corner_active[t, k1]:
                return NO_CONTACT, p, (0.0, 0.0, 0.0)
            n1 = _vec(nodes, t, k1)
            return _distance(p, n1), n1, _node_bary(k1)
    if not corner_active[t, k]:
        return NO_CONTACT, p, (0.0, 0.0, 0.0)
    return _distance(p, n_k), n_k, _node_bary(k)


@njit(inline="always")
def triangle_gap(nodes, edge_vec, edge_len, surface_norm, rbound, obtuse, edge_active, corner_active,
                 precision, t, p, radius):
    """(gap d − R, closest point, barycentric weights, face?) of a sphere at p and triangle t.

    The region follows from the signs of the barycentric coordinates (with a tolerance of
    precision/(2 r_bound), so a centre right above a shared edge is a face contact of both
    triangles): all three positive → the face; two → an edge; one → a corner."""
    n0 = _vec(nodes, t, 0)
    ap = _sub(p, n0)
    e0 = _vec(edge_vec, t, 0)
    e2 = _vec(edge_vec, t, 2)
    a = _dot(ap, e0)
    b = _dot(ap, e2)
    c = _dot(e0, e2)
    one_minus_c2 = 1 - c * c
    b1 = (a - b * c) / (edge_len[t, 0] * one_minus_c2)
    b2 = (a * c - b) / (edge_len[t, 2] * one_minus_c2)
    b0 = 1.0 - b1 - b2
    invlen = 1.0 / (2.0 * rbound[t])
    thr = -precision * invlen
    sign = (1 if b0 > thr else 0) + (2 if b1 > thr else 0) + (4 if b2 > thr else 0)
    if sign == 7:
        sn = (surface_norm[t, 0], surface_norm[t, 1], surface_norm[t, 2])
        dn = _dot(sn, ap)
        cp = (p[0] - sn[0] * dn, p[1] - sn[1] * dn, p[2] - sn[2] * dn)
        return _distance(p, cp) - radius, cp, (b0, b1, b2), True
    if sign == 3:
        d, cp, bary = _edge_contact(nodes, edge_vec, edge_len, edge_active, corner_active, t, 0, p)
    elif sign == 6:
        d, cp, bary = _edge_contact(nodes, edge_vec, edge_len, edge_active, corner_active, t, 1, p)
    elif sign == 5:
        d, cp, bary = _edge_contact(nodes, edge_vec, edge_len, edge_active, corner_active, t, 2, p)
    elif sign == 1:
        d, cp, bary = _corner_contact(nodes, edge_vec, edge_len, edge_active, corner_active, t, 0,
                                      obtuse[t] == 0, p)
    elif sign == 2:
        d, cp, bary = _corner_contact(nodes, edge_vec, edge_len, edge_active, corner_active, t, 1,
                                      obtuse[t] == 1, p)
    elif sign == 4:
        d, cp, bary = _corner_contact(nodes, edge_vec, edge_len, edge_active, corner_active, t, 2,
                                      obtuse[t] == 2, p)
    else:  # no coordinate positive: only a NaN position gets here
        return NO_CONTACT - radius, p, (0.0, 0.0, 0.0), False
    return d - radius, cp, bary, False


@njit(inline="always")
def _close(a, b, precision):
    if a == b:
        return True
    x = a if b == 0.0 else a - b
    return -precision < x < precision


@njit(inline="always")
def _shared_nodes(nodes, center, rbound, a, b, precision):
    """3.8's nSharedNodes: node pairs equal to within precision (0 if the bounding spheres miss)."""
    d = _sub((center[a, 0], center[a, 1], center[a, 2]), (center[b, 0], center[b, 1], center[b, 2]))
    radsum = rbound[a] + rbound[b]
    if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > radsum * radsum:
        return 0
    count = 0
    for i in range(3):
        for j in range(3):
            if (_close(nodes[a, i, 0], nodes[b, j, 0], precision) and _close(nodes[a, i, 1], nodes[b, j, 1], precision)
                    and _close(nodes[a, i, 2], nodes[b, j, 2], precision)):
                count += 1
    return count


@njit(inline="always")
def coplanar_node_neighbours(nodes, center, rbound, surface_norm, neigh_faces, a, b, precision, curvature):
    """Are triangles a and b edge neighbours, or share a node, and (nearly) parallel?"""
    neighbours = False
    for k in range(neigh_faces.shape[1]):
        if neigh_faces[a, k] == b:
            neighbours = True
    if not neighbours and _shared_nodes(nodes, center, rbound, a, b, precision) == 0:
        return False
    dot = surface_norm[a, 0] * surface_norm[b, 0] + surface_norm[a, 1] * surface_norm[b, 1] \
        + surface_norm[a, 2] * surface_norm[b, 2]
    return abs(dot) > curvature


@njit(inline="always")
def _mesh_atom(i, model, c, wall_type, geo, atoms, slots, rec, has_velocity, precision, curvature, dt,
               update_history, status, record):
    """The mesh contacts of atom i (compute_mesh_forces; the arrays come in tuples, as a call
    with this many arguments cannot be inlined)."""
    (nodes, center, rbound, edge_vec, edge_len, surface_norm, obtuse, edge_active, corner_active, neigh_faces,
     node_velocity) = geo
    x, v, omega, radius, rmass, type_, f, torque = atoms
    tri_first, tri_index, nneighs, partner, keep, history = slots
    rec_tri, rec_atom, rec_force, rec_delta, rec_wall_velocity = rec
    C = partner.shape[1]
    H = history.shape[1]
    q0 = tri_first[i]
    q1 = tri_first[i + 1]
    ns = nneighs[i]
    for s in range(ns):
        keep[i, s] = 0
    if q0 == q1:
        return
    p = (x[i, 0], x[i, 1], x[i, 2])
    radius_i = radius[i]
    for q in range(q0, q1):
        t = tri_index[q]
        gap, cp, bary, face = triangle_gap(nodes, edge_vec, edge_len, surface_norm, rbound, obtuse,
                                           edge_active, corner_active, precision, t, p, radius_i)
        if not gap <= 0.0:
            continue
        # the contact's slot: the one it had, or none (a coplanar neighbour took this step's
        # face contact), or the first free one
        slot = -1
        for s in range(ns):
            if partner[i, s] == t:
                slot = s
                break
        if slot < 0:
            dropped = False
            if face:
                for s in range(ns):
                    other = partner[i, s]
                    if other >= 0 and other != t and keep[i, s] != 0 and coplanar_node_neighbours(
                            nodes, center, rbound, surface_norm, neigh_faces, other, t, precision, curvature):
                        dropped = True
                        break
            if dropped:
                continue
            for s in range(ns):
                if partner[i, s] < 0:
                    slot = s
                    break
            if slot < 0:
                status[0] = i
                return
            partner[i, slot] = t
            row = i * C + slot
            for col in range(H):
                history[row, col] = 0.0
            if face:
                for s in range(ns):
                    other = partner[i, s]
                    if other >= 0 and other != t and coplanar_node_neighbours(
                            nodes, center, rbound, surface_norm, neigh_faces, other, t, precision, curvature):
                        for col in range(H):
                            history[row, col] = history[i * C + s, col]
        keep[i, slot] = 1
        if has_velocity:
            w = (bary[0] * node_velocity[t, 0, 0] + bary[1] * node_velocity[t, 1, 0] + bary[2] * node_velocity[t, 2, 0],
                 bary[0] * node_velocity[t, 0, 1] + bary[1] * node_velocity[t, 1, 1] + bary[2] * node_velocity[t, 2, 1],
                 bary[0] * node_velocity[t, 0, 2] + bary[1] * node_velocity[t, 1, 2] + bary[2] * node_velocity[t, 2, 2])
        else:
            w = (0.0, 0.0, 0.0)
        row = i * C + slot
        state = read_history(model, history, row)
        df, dti, state = wall_response(
            model, type_pair_parameters(c, type_[i], wall_type), (p[0] - cp[0], p[1] - cp[1], p[2] - cp[2]),
            gap, radius_i, rmass[i], (v[i, 0], v[i, 1], v[i, 2]), (omega[i, 0], omega[i, 1], omega[i, 2]),
            w, state, dt, update_history)
        write_history(model, history, row, state)
        if record:
            r = status[1]
            for a in range(3):
                before = f[i, a]
                f[i, a] += df[a]
                rec_force[r, a] = f[i, a] - before
                torque[i, a] += dti[a]
            rec_tri[r] = t
            rec_atom[r] = i
            rec_delta[r, 0] = cp[0] - p[0]
            rec_delta[r, 1] = cp[1] - p[1]
            rec_delta[r, 2] = cp[2] - p[2]
            for a in range(3):
                rec_wall_velocity[r, a] = w[a]
            status[1] = r + 1
        else:
            for a in range(3):
                f[i, a] += df[a]
                torque[i, a] += dti[a]
    for s in range(ns):  # a contact not seen this step ends here
        if keep[i, s] == 0 and partner[i, s] >= 0:
            partner[i, s] = -1
            for col in range(H):
                history[i * C + s, col] = 0.0


@njit(**JIT)
def compute_mesh_forces(model, c, wall_type,
                        nodes, center, rbound, edge_vec, edge_len, surface_norm, obtuse, edge_active, corner_active,
                        neigh_faces, node_velocity, has_velocity, precision, curvature,
                        x, v, omega, radius, rmass, type_, nlocal, tri_first, tri_index,
                        nneighs, partner, keep, history, dt, update_history, f, torque, status,
                        record, rec_tri, rec_atom, rec_force, rec_delta, rec_wall_velocity):
    """The forces of one mesh on the atoms it lists (module docstring); history is
    float64[n·C, H], row i·C + s for slot s of atom i (C = partner.shape[1]).
    status[0] receives the atom whose slots ran out (−1 if none), status[1] the number of
    contacts recorded: with `record`, each contact's triangle, atom, the change of f_i it made
    ((f + ΔF) − f, as 3.8 measures it), cp − x_i and the wall velocity (mesh/surface/stress)."""
    literally(model)
    geo = (nodes, center, rbound, edge_vec, edge_len, surface_norm, obtuse, edge_active, corner_active, neigh_faces,
           node_velocity)
    atoms = (x, v, omega, radius, rmass, type_, f, torque)
    slots = (tri_first, tri_index, nneighs, partner, keep, history)
    rec = (rec_tri, rec_atom, rec_force, rec_delta, rec_wall_velocity)
    for i in range(nlocal):
        if tri_first[i] == tri_first[i + 1]:  # no triangle lists it (no slots either): skip the call,
            continue                          # whose tuple unpacking costs ~0.2 µs in reference counts
        _mesh_atom(i, model, c, wall_type, geo, atoms, slots, rec, has_velocity, precision, curvature, dt,
                   update_history, status, record)
        if status[0] >= 0:
            return


@njit(parallel=True, **JIT)
def compute_mesh_forces_threaded(model, c, wall_type,
                                 nodes, center, rbound, edge_vec, edge_len, surface_norm, obtuse, edge_active, corner_active,
                                 neigh_faces, node_velocity, has_velocity, precision, curvature,
                                 x, v, omega, radius, rmass, type_, nlocal, tri_first, tri_index,
                                 nneighs, partner, keep, history, dt, update_history, f, torque, status,
                                 record, rec_tri, rec_atom, rec_force, rec_delta, rec_wall_velocity):
    """compute_mesh_forces with the atoms split over threads: an atom's mesh forces, slots and
    histories depend on that atom alone, so the result is the same bit for bit (not with
    `record`, whose contacts the serial kernel lists in order)."""
    literally(model)
    geo = (nodes, center, rbound, edge_vec, edge_len, surface_norm, obtuse, edge_active, corner_active, neigh_faces,
           node_velocity)
    atoms = (x, v, omega, radius, rmass, type_, f, torque)
    slots = (tri_first, tri_index, nneighs, partner, keep, history)
    rec = (rec_tri, rec_atom, rec_force, rec_delta, rec_wall_velocity)
    for i in prange(nlocal):
        if tri_first[i] != tri_first[i + 1]:
            _mesh_atom(i, model, c, wall_type, geo, atoms, slots, rec, has_velocity, precision, curvature, dt,
                       update_history, status, record)


@njit(cache=True)
def _in_neighbour_range(nodes, center, surface_norm, edge_norm, t, p, reach):
    """3.8's list test: within `reach` of the triangle's plane and of each edge's outer side."""
    dn = abs((p[0] - center[t, 0]) * surface_norm[t, 0] + (p[1] - center[t, 1]) * surface_norm[t, 1]
             + (p[2] - center[t, 2]) * surface_norm[t, 2])
    if dn > reach:
        return False
    limit = reach * reach
    for k in range(3):
        d = ((p[0] - nodes[t, k, 0]) * edge_norm[t, k, 0] + (p[1] - nodes[t, k, 1]) * edge_norm[t, k, 1]
             + (p[2] - nodes[t, k, 2]) * edge_norm[t, k, 2])
        if d > 0 and d * d > limit:
            return False
    return True


@njit(cache=True)
def atom_bins(x, n, lo, hi, nbin, bininv):
    """int64[n, 3]: each atom's neighbour bin (LAMMPS's coord2bin), the order in which 3.8's
    triangle lists meet the atoms (bins x-major, then the atoms of a bin by index)."""
    out = np.empty((n, 3), np.int64)
    for i in range(n):
        for k in range(3):
            out[i, k] = coord_to_bin(x[i, k], lo[k], hi[k], nbin[k], bininv[k])
    return out


@njit(cache=True)
def build_mesh_lists(nodes, center, surface_norm, edge_norm, x, radius, in_group, nlocal, skin_m, distmax,
                     bins, lo, hi, nbin, bininv):
    """(tri_first int64[nlocal + 1], tri_index int32[m]): per atom, the triangles that list it,
    ascending. As in 3.8, a triangle looks at the atoms of the neighbour bins its box grown by
    `distmax` covers (`bins`: each atom's bin), and lists those within R + skin_m of its plane
    and of each edge's outer side. A grid of cells finds the candidates quickly."""
    ntri = nodes.shape[0]
    counts = np.zeros(nlocal + 1, np.int64)
    if nlocal == 0 or ntri == 0:
        return counts, np.zeros(0, np.int32)
    rmax = 0.0
    plo = np.full(3, np.inf)
    phi = np.full(3, -np.inf)
    for i in range(nlocal):
        if in_group[i] == 0:
            continue
        rmax = max(rmax, radius[i])
        for a in range(3):
            plo[a] = min(plo[a], x[i, a])
            phi[a] = max(phi[a], x[i, a])
    if not plo[0] <= phi[0]:
        return counts, np.zeros(0, np.int32)
    margin = max(rmax + skin_m, distmax)
    h = max(2.0 * margin, 1e-12)
    dims = np.empty(3, np.int64)
    while True:
        total = 1
        for a in range(3):
            dims[a] = int((phi[a] - plo[a]) / h) + 1
            total *= dims[a]
        if total <= (1 << 22):
            break
        h *= 2.0
    head = np.full(total, -1, np.int64)
    nxt = np.full(nlocal, -1, np.int64)
    for i in range(nlocal - 1, -1, -1):
        if in_group[i] == 0:
            continue
        cx = min(int((x[i, 0] - plo[0]) / h), dims[0] - 1)
        cy = min(int((x[i, 1] - plo[1]) / h), dims[1] - 1)
        cz = min(int((x[i, 2] - plo[2]) / h), dims[2] - 1)
        c = (cx * dims[1] + cy) * dims[2] + cz
        nxt[i] = head[c]
        head[c] = i
    # pass 1 counts, pass 2 fills (triangle-major, so each atom's triangles come ascending)
    pairs_t = np.empty(0, np.int32)
    pairs_i = np.empty(0, np.int64)
    bmin = np.empty(3, np.int64)
    bmax = np.empty(3, np.int64)
    tbin_lo = np.empty(3, np.int64)
    tbin_hi = np.empty(3, np.int64)
    for fill in range(2):
        m = 0
        for t in range(ntri):
            empty = False
            for a in range(3):
                tlo = min(nodes[t, 0, a], min(nodes[t, 1, a], nodes[t, 2, a]))
                thi = max(nodes[t, 0, a], max(nodes[t, 1, a], nodes[t, 2, a]))
                tbin_lo[a] = coord_to_bin(tlo - distmax, lo[a], hi[a], nbin[a], bininv[a])
                tbin_hi[a] = coord_to_bin(thi + distmax, lo[a], hi[a], nbin[a], bininv[a])
                glo = tlo - margin
                ghi = thi + margin
                if ghi < plo[a] or glo > phi[a]:
                    empty = True
                bmin[a] = max(0, int(math.floor((glo - plo[a]) / h)))
                bmax[a] = min(dims[a] - 1, int(math.floor((ghi - plo[a]) / h)))
            if empty:
                continue
            for cx in range(bmin[0], bmax[0] + 1):
                for cy in range(bmin[1], bmax[1] + 1):
                    for cz in range(bmin[2], bmax[2] + 1):
                        i = head[(cx * dims[1] + cy) * dims[2] + cz]
                        while i >= 0:
                            if (tbin_lo[0] <= bins[i, 0] <= tbin_hi[0] and tbin_lo[1] <= bins[i, 1] <= tbin_hi[1]
                                    and tbin_lo[2] <= bins[i, 2] <= tbin_hi[2]
                                    and _in_neighbour_range(nodes, center, surface_norm, edge_norm, t,
                                                            (x[i, 0], x[i, 1], x[i, 2]), radius[i] + skin_m)):
                                if fill == 0:
                                    counts[i + 1] += 1
                                else:
                                    pairs_t[m] = t
                                    pairs_i[m] = i
                                m += 1
                            i = nxt[i]
        if fill == 0:
            pairs_t = np.empty(m, np.int32)
            pairs_i = np.empty(m, np.int64)
    for i in range(nlocal):
        counts[i + 1] += counts[i]
    tri_index = np.empty(counts[nlocal], np.int32)
    pos = counts[:nlocal].copy()
    for q in range(pairs_t.shape[0]):  # stable by atom: triangles stay ascending
        i = pairs_i[q]
        tri_index[pos[i]] = pairs_t[q]
        pos[i] += 1
    return counts, tri_index


@njit(cache=True)
def repage_contacts(partner, history3, nneighs_old, tri_first, tri_index, new_capacity, hsize):
    """3.8's slot handling at a rebuild, per atom: compact the slots (swap the first free one
    with the last used one until none is out of place), drop partners whose triangle no longer
    lists the atom (swapping the last partner into their place), then give the atom as many
    slots as triangles list it. history3: float64[n, C_old, H]. Returns the new
    (partner, history3, nneighs, ok)."""
    n = tri_first.shape[0] - 1
    new_partner = np.full((n, new_capacity), -1, np.int32)
    new_history = np.zeros((n, new_capacity, hsize))
    nneighs = np.empty(n, np.int32)
    ok = True
    rows = min(n, partner.shape[0])
    tmp = np.empty(hsize)
    for i in range(n):
        nneighs[i] = tri_first[i + 1] - tri_first[i]
        if i >= rows:
            continue
        ns = nneighs_old[i]
        # sort_contacts
        while True:
            first_empty = -1
            last_filled = -1
            for j in range(ns):
                if first_empty == -1 and partner[i, j] == -1:
                    first_empty = j
                if partner[i, j] >= 0:
                    last_filled = j
            if first_empty > -1 and last_filled > -1 and first_empty < last_filled:
                partner[i, first_empty], partner[i, last_filled] = partner[i, last_filled], partner[i, first_empty]
                for col in range(hsize):
                    tmp[col] = history3[i, first_empty, col]
                    history3[i, first_empty, col] = history3[i, last_filled, col]
                    history3[i, last_filled, col] = tmp[col]
            else:
                break
        npartner = 0
        for j in range(ns):
            if partner[i, j] >= 0:
                npartner += 1
        # cleanUpContactJumps
        k = 0
        while k < npartner:
            t = partner[i, k]
            listed = False
            for q in range(tri_first[i], tri_first[i + 1]):
                if tri_index[q] == t:
                    listed = True
                    break
            if listed:
                k += 1
                continue
            partner[i, k] = -1
            for col in range(hsize):
                history3[i, k, col] = 0.0
            last = npartner - 1
            partner[i, k], partner[i, last] = partner[i, last], partner[i, k]
            for col in range(hsize):
                tmp[col] = history3[i, k, col]
                history3[i, k, col] = history3[i, last, col]
                history3[i, last, col] = tmp[col]
            npartner -= 1
        if npartner > nneighs[i]:
            ok = False
            continue
        for j in range(npartner):
            new_partner[i, j] = partner[i, j]
            for col in range(hsize):
                new_history[i, j, col] = history3[i, j, col]
    return new_partner, new_history, nneighs, ok


class MeshKernel:
    """The mesh contacts of one `fix wall/gran ... mesh` law (its contact code and material
    table); `compute` runs it on one mesh."""

    def __init__(self, spec, materials):
        from pyliggghts.engine.plan import contact_coefficients, make_plan

        self.spec = spec
        self.plan = make_plan(spec)
        self.coefficients = contact_coefficients(spec, materials)
        self.history_size = self.plan.history_size
        self._literals = (self.plan.code,)
        self._fixed = (self.coefficients,)
        self._entries: dict = {}
        self._threaded_entries: dict = {}
        self.status = np.full(2, -1, np.int64)

    def compute(self, mesh, wall_type, contacts, x, v, omega, radius, rmass, type_, n, dt, update_history,
                f, torque, records=None, threaded: bool = False) -> int:
        """Add the mesh's contact forces; returns −1, or an atom whose slots ran out. `records`
        (ContactRecords) receives every contact when the mesh measures its loads."""
        self.status[0] = -1
        self.status[1] = 0
        rec = records if records is not None else _NO_RECORDS
        c = contacts.partner.shape[1]
        history = contacts.history.reshape(-1, self.history_size) if self.history_size else \
            np.zeros((len(contacts.partner) * c, 0))
        args = (int(wall_type), mesh.nodes, mesh.center, mesh.rbound, mesh.edge_vec, mesh.edge_len,
                mesh.surface_norm, mesh.obtuse, mesh.edge_active, mesh.corner_active, mesh.neigh_faces,
                mesh.node_velocity, bool(mesh.has_velocity), float(mesh.precision), float(mesh.curvature),
                x, v, omega, radius, rmass, type_, int(n), contacts.tri_first, contacts.tri_index,
                contacts.nneighs, contacts.partner, contacts.keep, history, float(dt), bool(update_history),
                f, torque, self.status, records is not None, rec.tri, rec.atom, rec.force, rec.delta,
                rec.wall_velocity)
        if threaded and records is None:
            kernel, entries = compute_mesh_forces_threaded, self._threaded_entries
        else:
            kernel, entries = compute_mesh_forces, self._entries
        _entry_point(kernel, self._literals, self._fixed, args, entries)(*self._literals, *self._fixed, *args)
        if records is not None:
            records.count = int(self.status[1])
        return int(self.status[0])


class ContactRecords:
    """The contacts of one mesh in one force evaluation (room for every listed pair)."""

    def __init__(self, capacity: int):
        self.tri = np.empty(capacity, np.int32)
        self.atom = np.empty(capacity, np.int64)
        self.force = np.empty((capacity, 3))
        self.delta = np.empty((capacity, 3))
        self.wall_velocity = np.empty((capacity, 3))
        self.count = 0


_NO_RECORDS = ContactRecords(0)


@njit(inline="always")
def _keep_zero_abs(a):
    """3.8's abs: −a if a < 0, else a (so −0 stays −0)."""
    return -a if a < 0.0 else a


@njit(cache=True)
def add_loads(order, rec_tri, rec_atom, rec_force, rec_delta, rec_wall_velocity, x, v, type_, in_group,
              surface_norm, area, reference_point, wall_type, k_finnie, stress, wear, dt,
              force, total_force, total_torque, wear_step):
    """Each recorded contact's load on the mesh, in 3.8's order (`order`: by triangle, then by
    the atom's bin and index, as its triangle-major loop meets them): the reaction −Δf on the
    triangle, the total force and its torque about the reference point; Finnie wear
    E = 2 k v_rel |F| · (sin 2γ − 3 sin²γ, or cos²γ/3 at grazing angles), per unit area."""
    for q in range(order.shape[0]):
        r = order[q]
        i = rec_atom[r]
        if in_group[i] == 0:
            continue
        t = rec_tri[r]
        frc = (-rec_force[r, 0], -rec_force[r, 1], -rec_force[r, 2])
        cp = (x[i, 0] + rec_delta[r, 0], x[i, 1] + rec_delta[r, 1], x[i, 2] + rec_delta[r, 2])
        if stress:
            for a in range(3):
                force[t, a] = force[t, a] + frc[a]
                total_force[a] = total_force[a] + frc[a]
            arm = (cp[0] - reference_point[0], cp[1] - reference_point[1], cp[2] - reference_point[2])
            total_torque[0] = total_torque[0] + (arm[1] * frc[2] - arm[2] * frc[1])
            total_torque[1] = total_torque[1] + (arm[2] * frc[0] - arm[0] * frc[2])
            total_torque[2] = total_torque[2] + (arm[0] * frc[1] - arm[1] * frc[0])
        if not wear:
            continue
        c = (cp[0] - x[i, 0], cp[1] - x[i, 1], cp[2] - x[i, 2])
        vr = (v[i, 0] - rec_wall_velocity[r, 0], v[i, 1] - rec_wall_velocity[r, 1], v[i, 2] - rec_wall_velocity[r, 2])
        if c[0] * vr[0] + c[1] * vr[1] + c[2] * vr[2] < 0.0:
            continue
        speed = math.sqrt(vr[0] * vr[0] + vr[1] * vr[1] + vr[2] * vr[2])
        if 0.0000001 > speed:
            continue
        sn = (surface_norm[t, 0], surface_norm[t, 1], surface_norm[t, 2])
        sin_g = _keep_zero_abs(vr[0] * sn[0] + vr[1] * sn[1] + vr[2] * sn[2]) / speed
        cr = (vr[1] * sn[2] - vr[2] * sn[1], vr[2] * sn[0] - vr[0] * sn[2], vr[0] * sn[1] - vr[1] * sn[0])
        cos_g = _keep_zero_abs(math.sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2])) / speed
        if cos_g > 1.0:
            cos_g = 1.0
        if sin_g > 1.0:
            sin_g = 1.0
        if cos_g < 0.0001 or 3.0 * sin_g > cos_g:
            e = 0.33333 * cos_g * cos_g
        else:
            e = 2.0 * sin_g * cos_g - 3.0 * sin_g * sin_g
        fmag = math.sqrt(frc[0] * frc[0] + frc[1] * frc[1] + frc[2] * frc[2])
        e *= 2.0 * k_finnie[wall_type, type_[i]] * speed * fmag
        wear_step[t] += e * dt / area[t]


@njit(cache=True)
def count_crossings(order, visit_tri, x, radius, rmass, in_group, counter, nodes, edge_vec, edge_len, surface_norm,
                    rbound, obtuse, edge_active, corner_active, precision, pref, nvec, use_outlet, outlet,
                    inside_out, once, counted):
    """One step of fix massflow/mesh (walls/massflow.py) over its visits (atom order[q] by
    triangle visit_tri[q]); returns (mass, particles, k): the atoms counted now are counted[:k],
    in order. Masses add in visiting order, as in 3.8."""
    mass_this = 0.0
    n_this = 0.0
    k = 0
    for q in range(order.shape[0]):
        i = order[q]
        t = visit_tri[q]
        if in_group[i] == 0 or counter[i] == 2.0:
            continue
        p = (x[i, 0], x[i, 1], x[i, 2])
        gap, cp, bary, face = triangle_gap(nodes, edge_vec, edge_len, surface_norm, rbound, obtuse, edge_active,
                                           corner_active, precision, t, p, radius[i])
        if use_outlet:
            if not gap < radius[i]:
                continue
            delta = (cp[0] - p[0], cp[1] - p[1], cp[2] - p[2])
            dot = delta[0] * (p[0] - outlet[0]) + delta[1] * (p[1] - outlet[1]) + delta[2] * (p[2] - outlet[2])
            if inside_out:
                dot = -dot
        else:
            dot = (p[0] - pref[0]) * nvec[0] + (p[1] - pref[1]) * nvec[1] + (p[2] - pref[2]) * nvec[2]
        if counter[i] == -1.0:
            counter[i] = 0.0 if dot <= 0.0 else 1.0
            continue
        if dot > 0.0 and face:
            if counter[i] == 0.0:
                mass_this += rmass[i]
                n_this += 1.0
                counted[k] = i
                k += 1
            counter[i] = 2.0 if once else 1.0
        elif dot <= 0.0:
            counter[i] = 0.0
    return mass_this, n_this, k
