"""Local (per-contact) outputs: the columns of `compute pair/gran/local` and the `dump local`
writer, byte-compatible with LIGGGHTS 3.8 (manual: compute_pair_gran_local.html, dump.html).

pair/gran/local columns, always in this order whatever the deck's keyword order:
pos (x_i, x_j remapped into the periodic box, 6), vel (v_i, v_j, 6), id (tag_i, tag_j, 1 if
j is a periodic image else 0), force (ΔF on i, 3), force_normal and force_tangential (ΔF split
along the unit vector x_j − x_i, 3 each), torque (Δτ_i, 3), torque_normal and
torque_tangential (3 each), history (the pair law's columns), contactArea
−π/4·(r−R_i−R_j)(r+R_i−R_j)(r−R_i+R_j)(r+R_i+R_j)/r², delta (R_i + R_j − r), contactPoint
((x_i R_j + x_j R_i)/(R_i + R_j), 3). The arithmetic follows 3.8's expression by expression.

dump local frame: ITEM: TIMESTEP / NUMBER OF <label> / BOX BOUNDS / `ITEM: <label> ` + each
column and a space, one line per row (`%d ` for index, `%g ` for compute columns by default).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.output.dump import DumpCustom, boundary_string, format_value
from pyliggghts.output.log import discard, write_output

# keyword → number of columns, in 3.8's output order (history: the pair law's size)
PAIR_LOCAL_KEYWORDS = ("pos", "vel", "id", "force", "force_normal", "force_tangential", "torque",
                       "torque_normal", "torque_tangential", "history", "contactArea", "delta", "heatFlux",
                       "contactPoint", "ms_id")
KEYWORD_WIDTH = {"pos": 6, "vel": 6, "id": 3, "force": 3, "force_normal": 3, "force_tangential": 3, "torque": 3,
                 "torque_normal": 3, "torque_tangential": 3, "contactArea": 1, "delta": 1, "heatFlux": 1,
                 "contactPoint": 3, "ms_id": 2}
DEFAULT_KEYWORDS = ("pos", "vel", "id", "force", "torque", "history", "contactArea")
# contactPoint comes after heatFlux in the flags but 3.8 writes heatFlux into the last column
_ROW_ORDER = ("pos", "vel", "id", "force", "force_normal", "force_tangential", "torque", "torque_normal",
              "torque_tangential", "history", "contactArea", "delta", "contactPoint", "ms_id", "heatFlux")


def local_width(keywords, history_size: int) -> int:
    """Number of columns of a pair/gran/local with these keywords."""
    return sum(history_size if k == "history" else KEYWORD_WIDTH[k] for k in set(keywords))


def remap_into_box(x: np.ndarray, lo, hi, periodic) -> np.ndarray:
    """Domain::remap of each row: along a periodic axis add or subtract the period until
    lo ≤ x < hi, then max(x, lo)."""
    x = np.array(x, dtype=np.float64)
    for k in range(3):
        if not periodic[k]:
            continue
        period = hi[k] - lo[k]
        c = x[:, k]
        while True:
            below = c < lo[k]
            if not below.any():
                break
            c[below] += period
        while True:
            above = c >= hi[k]
            if not above.any():
                break
            c[above] -= period
        np.maximum(c, lo[k], out=c)
    return x


def _split_along(vec: np.ndarray, x_i: np.ndarray, x_j: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(normal part, tangential part) of vec along the unit vector x_j − x_i
    (vectorNormalize3D: a zero length gives a zero normal)."""
    n = x_j - x_i
    norm = np.sqrt(n[:, 0] * n[:, 0] + n[:, 1] * n[:, 1] + n[:, 2] * n[:, 2])
    with np.errstate(divide="ignore"):
        inv = np.where(norm == 0.0, 0.0, 1.0 / np.where(norm == 0.0, 1.0, norm))
    n = n * inv[:, None]
    mag = vec[:, 0] * n[:, 0] + vec[:, 1] * n[:, 1] + vec[:, 2] * n[:, 2]
    normal = mag[:, None] * n
    return normal, vec - normal


@dataclass
class PairContacts:
    """The touching pairs the compute reports, one row each: i, j indices over owned atoms
    and ghosts (j ≥ nlocal an image), ΔF on i, Δτ_i and the history after the evaluation."""

    i: np.ndarray  # int64[q]
    j: np.ndarray  # int64[q]
    force: np.ndarray  # float64[q, 3]
    torque: np.ndarray  # float64[q, 3]
    history: np.ndarray  # float64[q, history_size]
    heat_flux: np.ndarray | None = None  # float64[q]: heatFlux, filled for the selected rows


def select_pairs(contacts: PairContacts, in_group: np.ndarray, tag: np.ndarray, nlocal: int) -> PairContacts:
    """The rows of pairs with both atoms in the group; of a pair with an image (listed from
    both sides with newton off) the row of the atom with the larger ID. in_group, tag: over
    owned atoms and ghosts."""
    i, j = contacts.i, contacts.j
    keep = in_group[i] & in_group[j] & ~((j >= nlocal) & (tag[i] <= tag[j]))
    return PairContacts(i[keep], j[keep], contacts.force[keep], contacts.torque[keep], contacts.history[keep])


def pair_local_array(c: PairContacts, keywords, x: np.ndarray, v: np.ndarray, radius: np.ndarray, tag: np.ndarray,
                     nlocal: int, domain: Domain) -> np.ndarray:
    """float64[q, ncols]: the pair/gran/local columns of the chosen keywords (module docstring)."""
    chosen = set(keywords)
    x_i, x_j = x[c.i], x[c.j]
    r_i, r_j = radius[c.i], radius[c.j]
    d = x_i - x_j
    rsq = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]
    r = np.sqrt(rsq)
    parts = []
    for key in _ROW_ORDER:
        if key not in chosen:
            continue
        if key == "pos":
            lo, hi, per = domain.lo, domain.hi, domain.periodic
            parts += [remap_into_box(x_i, lo, hi, per), remap_into_box(x_j, lo, hi, per)]
        elif key == "vel":
            parts += [v[c.i], v[c.j]]
        elif key == "id":
            image = (c.j >= nlocal).astype(np.float64)
            parts.append(np.stack([tag[c.i].astype(np.float64), tag[c.j].astype(np.float64), image], axis=1))
        elif key == "force":
            parts.append(c.force)
        elif key in ("force_normal", "force_tangential"):
            normal, tangential = _split_along(c.force, x_i, x_j)
            parts.append(normal if key == "force_normal" else tangential)
        elif key == "torque":
            parts.append(c.torque)
        elif key in ("torque_normal", "torque_tangential"):
            normal, tangential = _split_along(c.torque, x_i, x_j)
            parts.append(normal if key == "torque_normal" else tangential)
        elif key == "history":
            parts.append(c.history)
        elif key == "contactArea":
            area = (-math.pi / 4 * ((((r - r_i) - r_j) * ((r + r_i) - r_j)) * ((r - r_i) + r_j)
                                    * ((r + r_i) + r_j))) / rsq
            parts.append(area[:, None])
        elif key == "delta":
            parts.append(((r_i + r_j) - r)[:, None])
        elif key == "contactPoint":
            parts.append((x_i * r_j[:, None] + x_j * r_i[:, None]) / (r_i + r_j)[:, None])
        elif key == "heatFlux" and c.heat_flux is not None:
            parts.append(c.heat_flux[:, None])
        else:
            raise ValueError(f"compute pair/gran/local: '{key}' is not supported yet")
    if not parts:
        return np.zeros((len(c.i), 0))
    return np.concatenate([np.asarray(p, dtype=np.float64) for p in parts], axis=1)


def wall_local_array(rows: dict, mesh_index: int, keywords, x: np.ndarray, v: np.ndarray, radius: np.ndarray,
                     tag: np.ndarray) -> np.ndarray:
    """float64[q, ncols]: the wall/gran/local columns of one mesh's contacts (rows from
    walls/mesh_local.py, in 3.8's order), d = −(cp − x_i): pos is x_i − d then x_i, vel the
    wall's velocity there then v_i, id (mesh index in the wall fix, triangle id, atom ID);
    the normal of the split is −d/r with r = R_i − (−gap); contactArea (R_i² − r²)·π, delta
    R_i − √(r²)."""
    chosen = set(keywords)
    atom = rows["atom"]
    x_i, r_i = x[atom], radius[atom]
    d = -(rows["cp"] - x_i)  # 3.8 negates the particle→contact vector (so 0 becomes −0)
    r = r_i - (-rows["gap"])
    rinv = 1.0 / r
    normal = -(d * rinv[:, None])
    rsq = r * r
    parts = []
    for key in _ROW_ORDER:
        if key not in chosen:
            continue
        if key == "pos":
            parts += [x_i - d, x_i]
        elif key == "vel":
            parts += [rows["w"], v[atom]]
        elif key == "id":
            parts.append(np.stack([np.full(len(atom), float(mesh_index)), rows["tri"].astype(np.float64),
                                   tag[atom].astype(np.float64)], axis=1))
        elif key in ("force", "torque"):  # 3.8 scales the torque by an area ratio of 1
            parts.append(rows[key])
        elif key in ("force_normal", "force_tangential", "torque_normal", "torque_tangential"):
            vec = rows["force" if key.startswith("force") else "torque"]
            mag = vec[:, 0] * normal[:, 0] + vec[:, 1] * normal[:, 1] + vec[:, 2] * normal[:, 2]
            along = mag[:, None] * normal
            parts.append(along if key.endswith("normal") else vec - along)
        elif key == "history":
            parts.append(rows["history"])
        elif key == "contactArea":
            parts.append(((r_i * r_i - rsq) * math.pi)[:, None])
        elif key == "delta":
            parts.append((r_i - np.sqrt(rsq))[:, None])
        else:
            raise ValueError(f"compute wall/gran/local: '{key}' is not supported yet")
    if not parts:
        return np.zeros((len(atom), 0))
    return np.concatenate([np.asarray(p, dtype=np.float64) for p in parts], axis=1)


def local_frame_text(step: int, domain: Domain, label: str, columns: tuple[str, ...], values: list[np.ndarray],
                     formats: tuple[str, ...]) -> str:
    """One dump local frame (values: one array per column, all of one length)."""
    n = len(values[0]) if values else 0
    out = ["ITEM: TIMESTEP\n%d\n" % step, f"ITEM: NUMBER OF {label}\n%d\n" % n,
           "ITEM: BOX BOUNDS %s\n" % boundary_string(domain)]
    for k in range(3):
        out.append("%g %g\n" % (domain.lo[k], domain.hi[k]))
    out.append(f"ITEM: {label} " + "".join(c + " " for c in columns) + "\n")
    flags = [c == "index" for c in columns]
    lists = [v.tolist() for v in values]
    cells = [f + " " for f in formats]
    for i in range(n):
        out.append("".join(format_value(cells[c], lists[c][i], flags[c]) for c in range(len(columns))))
        out.append("\n")
    return "".join(out)


@dataclass
class DumpLocal(DumpCustom):
    """One `dump local`: columns `index` and c_ID / c_ID[k] of local computes; `extra(name)`
    gives each compute column as float64[rows]. The dump's group plays no part (as in 3.8)."""

    label: str = "ENTRIES"

    def formats(self) -> tuple[str, ...]:
        if self.user_format is None:
            return tuple("%d" if c == "index" else "%g" for c in self.columns)
        words = self.user_format.split()
        if len(words) < len(self.columns):
            raise ValueError(f"Dump_modify format string is too short: {len(words)} formats for "
                             f"{len(self.columns)} columns")
        return tuple(words[: len(self.columns)])

    def write(self, step: int, state: ParticleState, domain: Domain, mask: np.ndarray, extra=None) -> None:
        if self.sort_id:
            raise ValueError("Dump local cannot sort by atom ID")
        given = {c: np.asarray(extra(c), dtype=np.float64) for c in self.columns if c != "index"}
        counts = {len(v) for v in given.values()}
        if len(counts) > 1:
            raise ValueError("Dump local count is not consistent across input fields")
        n = counts.pop() if counts else 0
        values = [np.arange(1, n + 1) if c == "index" else given[c] for c in self.columns]
        text = local_frame_text(step, domain, self.label, self.columns, values, self.formats())
        f = self.file_for(step)
        try:
            write_output(f, text, f.name, "dump file", step)
        except OSError:
            discard(f)
            self._file = None
            raise
        if self.multifile:
            f.close()
        self.last_step = step
