"""The mesh contacts `compute wall/gran/local` reports: 3.8 re-evaluates the wall's mesh
contacts at output time (histories used, not advanced, no force added) and writes one row
per touching (triangle, atom) in its triangle-major order.

`mesh_contact_rows` walks each atom's listed triangles as walls/mesh_contact.py's force loop
does (the same slot choice, so the same contacts and histories), on copies of the contact
slots, and records every contact instead of adding its force.
"""

from __future__ import annotations

import numpy as np
from numba import literally, njit

from pyliggghts.engine.kernels import JIT, _entry_point, read_history, type_pair_parameters, wall_response, \
    write_history
from pyliggghts.walls.mesh_contact import coplanar_node_neighbours, triangle_gap


@njit(**JIT)
def mesh_contact_rows(model, c, wall_type,
                      nodes, center, rbound, edge_vec, edge_len, surface_norm, obtuse, edge_active, corner_active,
                      neigh_faces, node_velocity, has_velocity, precision, curvature,
                      x, v, omega, radius, rmass, type_, nlocal, tri_first, tri_index,
                      nneighs, partner, keep, history, dt,
                      out_atom, out_tri, out_cp, out_gap, out_w, out_force, out_torque, out_history):
    """Per touching contact q: atom, triangle, the contact point cp, the gap, the wall velocity, ΔF,
    Δτ_i and the history after the call (partner, keep, history: copies, changed here as the
    force loop changes its own). Returns the number of contacts, or −1 − i if atom i ran out
    of slots."""
    literally(model)
    C = partner.shape[1]
    H = history.shape[1]
    n_out = 0
    for i in range(nlocal):
        q0 = tri_first[i]
        q1 = tri_first[i + 1]
        ns = nneighs[i]
        for s in range(ns):
            keep[i, s] = 0
        if q0 == q1:
            continue
        p = (x[i, 0], x[i, 1], x[i, 2])
        radius_i = radius[i]
        for q in range(q0, q1):
            t = tri_index[q]
            gap, cp, bary, face = triangle_gap(nodes, edge_vec, edge_len, surface_norm, rbound, obtuse,
                                               edge_active, corner_active, precision, t, p, radius_i)
            if not gap <= 0.0:
                continue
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
                    return -1 - i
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
                w = (bary[0] * node_velocity[t, 0, 0] + bary[1] * node_velocity[t, 1, 0]
                     + bary[2] * node_velocity[t, 2, 0],
                     bary[0] * node_velocity[t, 0, 1] + bary[1] * node_velocity[t, 1, 1]
                     + bary[2] * node_velocity[t, 2, 1],
                     bary[0] * node_velocity[t, 0, 2] + bary[1] * node_velocity[t, 1, 2]
                     + bary[2] * node_velocity[t, 2, 2])
            else:
                w = (0.0, 0.0, 0.0)
            row = i * C + slot
            d = (p[0] - cp[0], p[1] - cp[1], p[2] - cp[2])
            state = read_history(model, history, row)
            df, dti, state = wall_response(
                model, type_pair_parameters(c, type_[i], wall_type), d,
                gap, radius_i, rmass[i], (v[i, 0], v[i, 1], v[i, 2]), (omega[i, 0], omega[i, 1], omega[i, 2]),
                w, state, dt, False)
            write_history(model, out_history, n_out, state)
            out_atom[n_out] = i
            out_tri[n_out] = t
            out_gap[n_out] = gap
            for a in range(3):
                out_cp[n_out, a] = cp[a]
                out_w[n_out, a] = w[a]
                out_force[n_out, a] = df[a]
                out_torque[n_out, a] = dti[a]
            n_out += 1
    return n_out


_ENTRIES: dict = {}


def mesh_rows(kernel, mesh, wall_type: int, contacts, x, v, omega, radius, rmass, type_, n: int, dt: float) -> dict:
    """The touching contacts of one mesh now (mesh_contact_rows on copies of its slots), in
    the force loop's atom-major order: dict of arrays atom, tri, cp, gap, w, force, torque,
    history."""
    c = contacts.partner.shape[1]
    hsize = kernel.history_size
    history = (contacts.history.reshape(-1, hsize) if hsize else np.zeros((len(contacts.partner) * c, 0))).copy()
    m = len(contacts.tri_index)
    out = dict(atom=np.empty(m, np.int64), tri=np.empty(m, np.int64), cp=np.empty((m, 3)), gap=np.empty(m),
               w=np.empty((m, 3)), force=np.empty((m, 3)), torque=np.empty((m, 3)), history=np.empty((m, hsize)))
    args = (int(wall_type), mesh.nodes, mesh.center, mesh.rbound, mesh.edge_vec, mesh.edge_len,
            mesh.surface_norm, mesh.obtuse, mesh.edge_active, mesh.corner_active, mesh.neigh_faces,
            mesh.node_velocity, bool(mesh.has_velocity), float(mesh.precision), float(mesh.curvature),
            x, v, omega, radius, rmass, type_, int(n), contacts.tri_first, contacts.tri_index,
            contacts.nneighs, contacts.partner.copy(), contacts.keep.copy(), history, float(dt),
            out["atom"], out["tri"], out["cp"], out["gap"], out["w"], out["force"], out["torque"], out["history"])
    cache = _ENTRIES.setdefault(kernel.plan.code, {})
    count = _entry_point(mesh_contact_rows, kernel._literals, kernel._fixed, args, cache)(
        *kernel._literals, *kernel._fixed, *args)
    if count < 0:
        raise ValueError("mesh contact history: an atom touches more triangles than list it (internal error)")
    return {k: a[:count] for k, a in out.items()}
