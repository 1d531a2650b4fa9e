"""Compare two dumps (or two logs' thermo tables) value by value: the engine of `pyliggghts compare`
and of the regression suite.

Dumps (`dump custom` text or `custom/vtk` particle files, read by io/dump.py) are matched by
timestep and atom id; a dump whose last frame is cut short is compared on its complete frames
and the cut is noted. For every numeric column except `id`, per frame and
overall, the report gives the largest absolute difference, the largest normalised difference

    norm = |a - b| / max(|a|, |b|, scale)

where **scale is the largest magnitude of that column in that frame, over both inputs** (so a
velocity component that is ~0 for one atom is judged against the frame's typical velocity,
not against its own near-zero value), and the count of bit-identical values (same IEEE bits;
0.0 and -0.0 differ, two NaNs with the same bits are identical). A value exceeds the tolerance
when |a - b| > atol + rtol·max(|a|, |b|, scale), i.e. when norm > rtol for atol = 0. NaN against
a number is an infinite difference. Atoms or frames present in only one input are listed and
make the comparison fail.

Logs: thermo runs are matched by position, rows by the `Step` value (by row index if there is
no Step column), columns by name, without the wall-clock columns (CPU, T/CPU, S/CPU, CPULeft);
the counters printed after each run (steps, atoms, neighbour list builds, dangerous builds)
must be equal where both logs print them.
"""

from __future__ import annotations

import gzip
import json
import math
import os
import re
from dataclasses import asdict, dataclass, field

import numpy as np

from pyliggghts.io.dump import DumpFrame, ThermoRun, read_dump, read_log

SCALE_RULE = "max(|a|, |b|, max |column| in the frame over both inputs)"
# thermo columns that measure the computer, not the physics: never compared
WALL_CLOCK_COLUMNS = ("CPU", "T/CPU", "S/CPU", "CPULeft")


@dataclass(frozen=True)
class ColumnStats:
    """One column over all matched frames."""

    column: str
    max_abs: float
    max_norm: float
    n_values: int
    n_identical: int
    n_exceeded: int
    worst_step: int | None = None   # where max_norm occurs
    worst_id: int | None = None     # atom id (dumps) or row step (logs)
    first_exceeded_step: int | None = None


@dataclass(frozen=True)
class FrameStats:
    """One matched frame (dumps) or one thermo run (logs)."""

    label: str
    timestep: int
    n_a: int
    n_b: int
    n_matched: int
    max_abs: dict
    max_norm: dict
    n_identical: int
    n_values: int
    exceeded: tuple          # columns above tolerance in this frame
    missing_in_a: tuple = ()   # ids (rows) only in b
    missing_in_b: tuple = ()   # ids (rows) only in a


@dataclass
class Report:
    kind: str                # "dump" or "log"
    a: str
    b: str
    rtol: float
    atol: float
    columns: list = field(default_factory=list)
    frames: list = field(default_factory=list)
    frames_only_in_a: list = field(default_factory=list)
    frames_only_in_b: list = field(default_factory=list)
    columns_only_in_a: list = field(default_factory=list)
    columns_only_in_b: list = field(default_factory=list)
    # logs: (run, counter, value in a, value in b) for run counters that differ (steps, atoms,
    # neighbor_builds, dangerous_builds), compared where both logs print them
    summary_mismatches: list = field(default_factory=list)
    # dumps whose last frame was cut short: one sentence each (the complete frames are compared)
    cut: list = field(default_factory=list)
    # logs: the wall-clock columns both logs print, left out of the comparison
    skipped_columns: list = field(default_factory=list)
    scale_rule: str = SCALE_RULE

    @property
    def missing_atoms(self) -> list:
        """(timestep, id, 'a'|'b') for each atom missing from input a or b."""
        out = []
        for fr in self.frames:
            out += [(fr.timestep, i, "a") for i in fr.missing_in_a]
            out += [(fr.timestep, i, "b") for i in fr.missing_in_b]
        return out

    @property
    def first_exceeded(self):
        """(timestep, [columns]) of the first frame above tolerance, or None."""
        for fr in self.frames:
            if fr.exceeded:
                return fr.timestep, list(fr.exceeded)
        return None

    @property
    def first_bad_frame(self):
        """Timestep of the first frame that fails for any reason (tolerance or missing atoms)."""
        for fr in self.frames:
            if fr.exceeded or fr.missing_in_a or fr.missing_in_b:
                return fr.timestep
        return None

    @property
    def ok(self) -> bool:
        return (bool(self.frames) and self.first_bad_frame is None and not self.frames_only_in_a
                and not self.frames_only_in_b and not self.columns_only_in_a and not self.columns_only_in_b
                and not self.summary_mismatches)

    def max_norm(self) -> float:
        return max((c.max_norm for c in self.columns), default=0.0)

    def failures(self) -> list[str]:
        """One sentence per reason the comparison fails (empty if it passes)."""
        out = []
        if not self.frames:
            out.append("no frame/run is present in both inputs")
        for c in self.columns:
            if c.n_exceeded:
                if self.kind == "dump":
                    first, worst = f"at step {c.first_exceeded_step}", f"step {c.worst_step}, id {c.worst_id}"
                else:
                    first, worst = f"in run {c.first_exceeded_step}", f"run {c.worst_step}, Step {c.worst_id}"
                out.append(f"column {c.column}: {c.n_exceeded} values above tolerance, first {first}, "
                           f"max normalised difference {c.max_norm:.3g} ({worst})")
        if self.frames_only_in_a:
            out.append(f"steps only in A ({self.a}): {_short(self.frames_only_in_a)}")
        if self.frames_only_in_b:
            out.append(f"steps only in B ({self.b}): {_short(self.frames_only_in_b)}")
        miss = self.missing_atoms
        if miss:
            what = "atoms" if self.kind == "dump" else "rows"
            out.append(f"{len(miss)} {what} missing, first: step {miss[0][0]} id {miss[0][1]} not in "
                       f"{miss[0][2].upper()}")
        for run, key, va, vb in self.summary_mismatches:
            out.append(f"run {run}: {key.replace('_', ' ')} {va} in A, {vb} in B")
        if self.columns_only_in_a or self.columns_only_in_b:
            out.append(f"columns differ: only in A {self.columns_only_in_a}, only in B {self.columns_only_in_b}")
        return out

    def compared(self) -> str:
        """What was compared, in a few words: frames (runs), atoms (rows), columns, skipped ones."""
        unit = ("frames", "atoms") if self.kind == "dump" else ("thermo runs", "rows")
        out = (f"{len(self.frames)} {unit[0]}, {sum(f.n_matched for f in self.frames)} {unit[1]}, "
               f"columns {' '.join(c.column for c in self.columns) or '(none)'}")
        if self.skipped_columns:
            out += f"; wall-clock columns not compared: {' '.join(self.skipped_columns)}"
        return out

    def table(self, per_frame: bool = False) -> str:
        lines = [f"compare {self.kind}s  A = {self.a}  B = {self.b}",
                 f"tolerance: rtol {self.rtol:g}, atol {self.atol:g}; normalised difference = |a-b| / "
                 f"{self.scale_rule}"]
        n_at = sum(f.n_matched for f in self.frames)
        lines.append(f"{'frames' if self.kind == 'dump' else 'runs'}: {len(self.frames)} matched, "
                     f"{len(self.frames_only_in_a)} only in A, {len(self.frames_only_in_b)} only in B; "
                     f"{'atoms' if self.kind == 'dump' else 'rows'}: {n_at} matched, "
                     f"{len(self.missing_atoms)} missing")
        where = ("worst step", "worst id") if self.kind == "dump" else ("worst run", "at Step")
        head = f"{'column':<10} {'max abs diff':>13} {'max norm diff':>13} {'bit-identical':>17} {'above tol':>9} " \
               f"{where[0]:>10} {where[1]:>8}"
        lines += [head, "-" * len(head)]
        for c in self.columns:
            ws = "-" if c.worst_step is None else str(c.worst_step)
            wi = "-" if c.worst_id is None else str(c.worst_id)
            lines.append(f"{c.column:<10} {c.max_abs:>13.4g} {c.max_norm:>13.4g} "
                         f"{f'{c.n_identical}/{c.n_values}':>17} {c.n_exceeded:>9} {ws:>10} {wi:>8}")
        if per_frame:
            lines.append("")
            lines.append(f"{'step' if self.kind == 'dump' else 'run':>10} {'matched':>8} {'max norm diff':>13} "
                         f"{'bit-identical':>17}  above tol")
            for f in self.frames:
                worst = max(f.max_norm.values(), default=0.0)
                lines.append(f"{f.timestep:>10} {f.n_matched:>8} {worst:>13.4g} "
                             f"{f'{f.n_identical}/{f.n_values}':>17}  {' '.join(f.exceeded)}")
        lines += [f"note: {c}" for c in self.cut]
        if self.skipped_columns:
            lines.append(f"note: wall-clock columns not compared: {' '.join(self.skipped_columns)}")
        if self.ok:
            lines.append("result: OK" + (" (bit-identical)" if self.max_norm() == 0.0 and all(
                c.n_identical == c.n_values for c in self.columns) else ""))
        else:
            lines.append("result: FAIL")
            lines += [f"  - {s}" for s in self.failures()]
        return "\n".join(lines)

    def to_dict(self) -> dict:
        d = {k: v for k, v in asdict(self).items()}
        d.update(ok=self.ok, first_exceeded=self.first_exceeded, first_bad_frame=self.first_bad_frame,
                 missing_atoms=self.missing_atoms, max_norm=self.max_norm(), failures=self.failures())
        return _jsonable(d)

    def to_json(self, indent: int = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)


def _short(items, n=8) -> str:
    s = ", ".join(str(x) for x in items[:n])
    return s + (f", ... ({len(items)} in all)" if len(items) > n else "")


def _jsonable(x):
    """JSON has no inf/nan: write them as strings."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else str(x)
    return x


# ---------------------------------------------------------------------------------------------

def value_differences(a: np.ndarray, b: np.ndarray, scale: float):
    """Element-wise (abs diff, normalised diff, bit-identical) of two float64 arrays.

    norm = |a-b| / max(|a|, |b|, scale); 0 where both are 0; inf where exactly one is NaN."""
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    identical = a.view(np.int64) == b.view(np.int64)
    with np.errstate(invalid="ignore", divide="ignore"):
        diff = np.abs(a - b)
        denom = np.maximum(np.maximum(np.abs(a), np.abs(b)), scale)
        norm = np.where(denom > 0, diff / np.where(denom > 0, denom, 1.0), 0.0)
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    both = nan_a & nan_b
    one = nan_a ^ nan_b
    diff = np.where(both, 0.0, np.where(one, np.inf, diff))
    norm = np.where(both, 0.0, np.where(one, np.inf, norm))
    # inf against inf of the same sign: a-b is nan, treat as equal
    same_inf = np.isinf(a) & (a == b)
    diff = np.where(same_inf, 0.0, diff)
    norm = np.where(same_inf, 0.0, norm)
    denom = np.where(np.isfinite(denom), denom, 0.0)
    return diff, norm, identical, denom


class _ColumnAccumulator:
    def __init__(self, name):
        self.name = name
        self.max_abs = 0.0
        self.max_norm = 0.0
        self.n = 0
        self.identical = 0
        self.exceeded = 0
        self.worst_step = None
        self.worst_id = None
        self.first_exceeded = None

    def add(self, step, ids, diff, norm, identical, over):
        self.n += len(diff)
        self.identical += int(identical.sum())
        self.exceeded += int(over.sum())
        if len(diff):
            self.max_abs = max(self.max_abs, float(diff.max()))
            k = int(np.argmax(norm))
            if self.worst_step is None or norm[k] > self.max_norm:
                self.max_norm = float(norm[k])
                self.worst_step = step
                self.worst_id = int(ids[k])
            if self.first_exceeded is None and over.any():
                self.first_exceeded = step

    def stats(self) -> ColumnStats:
        return ColumnStats(self.name, self.max_abs, self.max_norm, self.n, self.identical, self.exceeded,
                           self.worst_step if self.max_norm > 0 else None,
                           self.worst_id if self.max_norm > 0 else None, self.first_exceeded)


def _frames(x) -> tuple[str, list[DumpFrame]]:
    if isinstance(x, (str, os.PathLike)):
        return os.fspath(x), read_dump(x)
    return "<frames>", list(x)


def _keyed(frames):
    """{(timestep, occurrence): frame}: a step dumped twice is matched in order of appearance."""
    seen, out = {}, {}
    for f in frames:
        k = seen.get(f.timestep, 0)
        seen[f.timestep] = k + 1
        out[(f.timestep, k)] = f
    return out


def _compare_tables(label, step, keys_a, rows_a, keys_b, rows_b, columns, rtol, atol, acc):
    """Match rows by key and compare the named columns (dict name -> (col_a, col_b))."""
    pos_a = {k: i for i, k in enumerate(keys_a)}
    pos_b = {k: i for i, k in enumerate(keys_b)}
    common = [k for k in keys_a if k in pos_b]
    ia = np.array([pos_a[k] for k in common], dtype=np.int64)
    ib = np.array([pos_b[k] for k in common], dtype=np.int64)
    max_abs, max_norm, exceeded = {}, {}, []
    n_ident = n_val = 0
    for name, (ca, cb) in columns.items():
        va, vb = rows_a[:, ca], rows_b[:, cb]
        with np.errstate(invalid="ignore"):
            finite = np.concatenate([np.abs(va[np.isfinite(va)]), np.abs(vb[np.isfinite(vb)])])
        scale = float(finite.max()) if finite.size else 0.0
        diff, norm, ident, denom = value_differences(va[ia], vb[ib], scale)
        over = diff > atol + rtol * denom
        acc[name].add(step, np.array(common, dtype=np.int64), diff, norm, ident, over)
        max_abs[name] = float(diff.max()) if diff.size else 0.0
        max_norm[name] = float(norm.max()) if norm.size else 0.0
        n_ident += int(ident.sum())
        n_val += len(diff)
        if over.any():
            exceeded.append(name)
    return FrameStats(label, step, len(keys_a), len(keys_b), len(common), max_abs, max_norm, n_ident, n_val,
                      tuple(exceeded), tuple(int(k) for k in keys_b if k not in pos_a),
                      tuple(int(k) for k in keys_a if k not in pos_b))


def _shared_columns(rep: Report, cols_a, cols_b, key: str, columns) -> list[str]:
    """Columns compared (in A's order, without the matching key); unless the caller chose
    `columns`, record those only one side has on the report."""
    wanted = [c for c in cols_a if c in cols_b and c != key]
    if columns is not None:
        return [c for c in wanted if c in columns]
    rep.columns_only_in_a = [c for c in cols_a if c not in cols_b]
    rep.columns_only_in_b = [c for c in cols_b if c not in cols_a]
    return wanted


# files of dump custom/vtk and mesh/vtk (and their bounding boxes), compared byte for byte
VTK_FILE_SUFFIXES = (".vtk", ".vtp", ".vtu", ".pvtp", ".pvtu", ".vtm", ".vtr", ".pvtr")
_VTK_ADDRESS = re.compile(rb'Name="Array 0x[0-9a-f]+"')


def is_vtk_file(name: str) -> bool:
    return str(name).removesuffix(".gz").endswith(VTK_FILE_SUFFIXES)


def vtk_bytes(path) -> bytes:
    """A VTK file's bytes with the names VTK gives unnamed arrays ("Array 0x<address>", a
    different address in every run) blanked out."""
    path = str(path)
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rb") as fh:
        return _VTK_ADDRESS.sub(b'Name="Array"', fh.read())


def same_vtk_bytes(a, b) -> bool:
    return vtk_bytes(a) == vtk_bytes(b)


def compare_dumps(a, b, rtol: float = 1e-12, atol: float = 0.0, columns=None) -> Report:
    """Compare two dumps (paths, `*` series, .gz, or lists of DumpFrame); see the module docstring.

    columns: restrict to these names (default: every column both inputs have, except id)."""
    name_a, fa = _frames(a)
    name_b, fb = _frames(b)
    rep = Report("dump", name_a, name_b, rtol, atol)
    rep.cut = [*getattr(fa, "cut", ()), *getattr(fb, "cut", ())]
    ka, kb = _keyed(fa), _keyed(fb)
    rep.frames_only_in_a = [k[0] for k in ka if k not in kb]
    rep.frames_only_in_b = [k[0] for k in kb if k not in ka]
    cols_a = fa[0].columns if fa else ()
    cols_b = fb[0].columns if fb else ()
    wanted = _shared_columns(rep, cols_a, cols_b, "id", columns)
    acc = {c: _ColumnAccumulator(c) for c in wanted}
    for key in sorted(k for k in ka if k in kb):
        fra, frb = ka[key], kb[key]
        if "id" not in fra.columns or "id" not in frb.columns:
            ids_a, ids_b = list(range(1, fra.natoms + 1)), list(range(1, frb.natoms + 1))
        else:
            ids_a, ids_b = [int(i) for i in fra.ids], [int(i) for i in frb.ids]
        cols = {c: (fra.columns.index(c), frb.columns.index(c)) for c in wanted
                if c in fra.columns and c in frb.columns}
        rep.frames.append(_compare_tables(f"step {key[0]}", key[0], ids_a, fra.data, ids_b, frb.data, cols,
                                          rtol, atol, acc))
    rep.columns = [acc[c].stats() for c in wanted]
    return rep


def _runs(x) -> tuple[str, list[ThermoRun]]:
    if isinstance(x, (str, os.PathLike)):
        return os.fspath(x), read_log(x)
    return "<runs>", list(x)


def compare_logs(a, b, rtol: float = 1e-12, atol: float = 0.0, columns=None) -> Report:
    """Compare the thermo tables of two logs (paths or lists of ThermoRun): runs by position,
    rows by Step, columns by name; the wall-clock columns (`WALL_CLOCK_COLUMNS`) are left out. The printed values have 8 significant digits, so use
    rtol ≥ 1e-7 unless the two logs come from bit-identical runs."""
    name_a, ra = _runs(a)
    name_b, rb = _runs(b)
    rep = Report("log", name_a, name_b, rtol, atol)
    rep.frames_only_in_a = list(range(len(rb), len(ra)))
    rep.frames_only_in_b = list(range(len(ra), len(rb)))
    cols_a = ra[0].columns if ra else ()
    cols_b = rb[0].columns if rb else ()
    rep.skipped_columns = [c for c in WALL_CLOCK_COLUMNS if c in cols_a or c in cols_b]
    cols_a = tuple(c for c in cols_a if c not in WALL_CLOCK_COLUMNS)
    cols_b = tuple(c for c in cols_b if c not in WALL_CLOCK_COLUMNS)
    wanted = _shared_columns(rep, cols_a, cols_b, "Step", columns)
    acc = {c: _ColumnAccumulator(c) for c in wanted}
    for k, (x, y) in enumerate(zip(ra, rb)):
        def keys(run):
            if "Step" in run.columns:
                return [int(s) for s in run.column("Step")]
            return list(range(len(run.rows)))
        cols = {c: (x.columns.index(c), y.columns.index(c)) for c in wanted if c in x.columns and c in y.columns}
        rep.frames.append(_compare_tables(f"run {k + 1}", k + 1, keys(x), x.rows, keys(y), y.rows, cols,
                                          rtol, atol, acc))
        sa, sb = getattr(x, "summary", {}) or {}, getattr(y, "summary", {}) or {}
        rep.summary_mismatches += [(k + 1, key, sa[key], sb[key]) for key in sa if key in sb and sa[key] != sb[key]]
    rep.columns = [acc[c].stats() for c in wanted]
    return rep
