"""`compare --plot`: the largest normalised difference per quantity against the timestep, on a
log scale, as a PNG. matplotlib is an optional extra (`pip install pyliggghts[plot]`).

Data flow:  Report (tools/compare.py) ──difference_series──▶ steps[k], {column: max norm at step k}
            ──plot_series──▶ PNG file.
Dumps give one point per matched frame (FrameStats.max_norm). A log's Report has one entry per
run, so for logs the rows are re-read and compared row by row (`log_difference_series`), with
the same normalisation as tools/compare.py (scale = largest |value| of the column in that run).
Exact zeros cannot sit on a log axis: they are drawn at `floor` and the axis label says so.
"""

from __future__ import annotations

import numpy as np

from pyliggghts.tools.compare import Report, value_differences
from pyliggghts.io.dump import read_log

INSTALL_HINT = "pip install pyliggghts[plot]"
DEFAULT_FLOOR = 1e-18


class PlotUnavailable(RuntimeError):
    """matplotlib is not installed; the message says how to install it."""


def _matplotlib():
    """(Figure, FigureCanvasAgg) without touching pyplot's global state."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise PlotUnavailable(f"plotting needs matplotlib, which is not installed: {INSTALL_HINT}") from None
    return Figure, FigureCanvasAgg


def difference_series(report: Report) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Per frame of a dump Report: (timesteps, {column: max normalised difference})."""
    if report.kind == "log":
        return log_difference_series(report.a, report.b, [c.column for c in report.columns])
    steps = np.array([f.timestep for f in report.frames], dtype=np.int64)
    names = [c.column for c in report.columns]
    series = {c: np.array([f.max_norm.get(c, np.nan) for f in report.frames], dtype=np.float64) for c in names}
    return steps, series


def log_difference_series(a, b, columns=None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Row by row normalised difference of two logs' thermo tables (runs in order, rows by Step).
    A step printed by two consecutive runs (the end of one = the start of the next) keeps the
    larger value."""
    runs_a, runs_b = read_log(a), read_log(b)
    per_step: dict[int, dict[str, float]] = {}
    for ra, rb in zip(runs_a, runs_b):
        if "Step" not in ra.columns or "Step" not in rb.columns:
            continue
        names = [c for c in ra.columns if c in rb.columns and c != "Step" and (columns is None or c in columns)]
        sa = [int(s) for s in ra.column("Step")]
        sb = {int(s): k for k, s in enumerate(rb.column("Step"))}
        rows = [(k, sb[s]) for k, s in enumerate(sa) if s in sb]
        if not rows:
            continue
        ia = np.array([r[0] for r in rows])
        ib = np.array([r[1] for r in rows])
        for name in names:
            va, vb = ra.column(name), rb.column(name)
            finite = np.concatenate([np.abs(va[np.isfinite(va)]), np.abs(vb[np.isfinite(vb)])])
            scale = float(finite.max()) if finite.size else 0.0
            _, norm, _, _ = value_differences(va[ia], vb[ib], scale)
            for k, value in zip(ia, norm):
                slot = per_step.setdefault(sa[k], {})
                slot[name] = max(slot.get(name, 0.0), float(value))
    steps = np.array(sorted(per_step), dtype=np.int64)
    names = sorted({n for row in per_step.values() for n in row},
                   key=lambda n: (columns.index(n) if columns and n in columns else 0, n))
    series = {n: np.array([per_step[s].get(n, np.nan) for s in steps], dtype=np.float64) for n in names}
    return steps, series


def plot_series(steps, series: dict[str, np.ndarray], out: str, *, title: str = "", rtol: float | None = None,
                floor: float = DEFAULT_FLOOR) -> str:
    """Write the PNG: one line per quantity, log y axis, zeros drawn at `floor`, the tolerance
    as a dashed line. Returns `out`. PlotUnavailable without matplotlib."""
    Figure, FigureCanvasAgg = _matplotlib()
    fig = Figure(figsize=(9, 5.5), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    styles = ["-", "--", "-.", ":"]
    zero = [n for n, v in series.items() if np.all(v == 0.0)]
    shown = {n: v for n, v in series.items() if n not in zero}
    for k, (name, values) in enumerate(shown.items()):
        y = np.where(np.isfinite(values), values, np.nan)
        y = np.where(y > floor, y, floor)  # exact zeros (bit-identical or equal) sit on the floor
        ax.plot(steps, y, styles[(k // 10) % len(styles)], marker=".", markersize=3, linewidth=1, label=name)
    if rtol:
        ax.axhline(rtol, color="k", linestyle="--", linewidth=0.8, label=f"rtol {rtol:g}")
    ax.set_yscale("log")
    ax.set_ylim(bottom=floor / 2)
    ax.set_xlabel("timestep")
    ax.set_ylabel(f"max normalised difference (0 drawn at {floor:g})")
    ax.set_title(title or "difference per quantity", fontsize=9)
    if zero:  # quantities that never differ would only stack on the floor line
        ax.text(0.01, 0.01, "0 at every step: " + " ".join(zero), transform=ax.transAxes, fontsize=7,
                va="bottom", ha="left", wrap=True)
    ax.grid(True, which="major", alpha=0.3)
    if shown or rtol:
        ax.legend(fontsize=7, ncol=2 if len(shown) > 8 else 1, loc="best")
    fig.tight_layout()
    fig.savefig(out)
    return out


def distinct_names(a: str, b: str) -> tuple[str, str]:
    """Short names that tell two paths apart: the last two components, or as many more as it
    takes for them to differ (two `log.liggghts` of two folders)."""
    pa = [p for p in str(a).replace("\\", "/").split("/") if p]
    pb = [p for p in str(b).replace("\\", "/").split("/") if p]
    k = 2
    while k < max(len(pa), len(pb)) and pa[-k:] == pb[-k:]:
        k += 1
    return "/".join(pa[-k:]) or str(a), "/".join(pb[-k:]) or str(b)


def plot_report(report: Report, out: str, *, floor: float = DEFAULT_FLOOR, labels=None) -> str:
    """`compare --plot out.png` for a dump or log Report; `labels`: names for A and B in the
    title (default: the shortest ends of the two paths that differ)."""
    _matplotlib()  # fail before any work if matplotlib is missing
    steps, series = difference_series(report)
    name_a, name_b = labels or distinct_names(report.a, report.b)
    title = f"{report.kind}s: A = {name_a}  vs  B = {name_b}"
    return plot_series(steps, series, out, title=title, rtol=report.rtol or None, floor=floor)
