"""Thermo plots of a log: `pyliggghts plot log.liggghts -o thermo.png` and `plot_thermo(read_log(path), "thermo.png")`.

Data flow:  log text ──io.dump.read_log──▶ ThermoRun tables ──thermo_series──▶ time[k], {column: values[k]}
            ──plot_thermo──▶ PNG (one panel for the energies, one for the atom count, one per
            other column asked for).

Time axis: the `Time` column when the table has one; else the step times the `timestep` in
effect (read from the echoed input lines, which both programs write to the log), accumulated
over runs as LIGGGHTS does when the time step changes; else the step itself.
Rotational energy: a column computed by `compute ID group erotate/sphere` (headed `ID`).
With two files, `pyliggghts plot A B` is the *difference* plot of `viz/difference.py`;
`pyliggghts plot A B --overlay` draws both logs in the same panels (`overlay_figure`).
matplotlib is an optional extra (`pip install pyliggghts[plot]`).
"""

from __future__ import annotations

import re

import numpy as np

from pyliggghts.io.dump import ThermoLog, _open_text
from pyliggghts.viz.difference import _matplotlib

_TIMESTEP = re.compile(r"^\s*timestep\s+(\S+)")
_EROTATE = re.compile(r"^\s*compute\s+(\S+)\s+\S+\s+erotate/sphere\b")
# columns that say nothing physical on a plot
_SKIP = frozenset({"Step", "Time", "CPU", "T/CPU", "S/CPU", "Elapsed", "Elaplong", "Dt"})


def log_facts(path) -> tuple[dict[int, float | None], set[str]]:
    """({1-based log line: the time step in effect there, None before any}, the names of the
    erotate/sphere columns), from the echoed input lines."""
    with _open_text(str(path)) as fh:
        lines = fh.read().splitlines()
    return _facts(lines)


def _facts(lines: list[str]) -> tuple[dict[int, float | None], set[str]]:
    dt, per_line, rotational = None, {}, set()
    for k, line in enumerate(lines):
        m = _TIMESTEP.match(line)
        if m:
            try:
                dt = float(m.group(1))
            except ValueError:
                pass  # `timestep ${dt}` before substitution: the echo of the value follows
        m = _EROTATE.match(line)
        if m:
            rotational.add(m.group(1))
        per_line[k + 1] = dt
    return per_line, rotational


def thermo_series(runs, path=None) -> tuple[np.ndarray, str, dict[str, np.ndarray], set[str]]:
    """(x, x_label, {column: values}, rotational column names) over all runs of a log, in order.
    A column absent from some run is NaN there."""
    per_line, rotational = {}, set()
    if path is not None:
        per_line, rotational = log_facts(path)
    names: list[str] = []
    for run in runs:
        names += [c for c in run.columns if c not in names]
    xs, label, series = [], "step", {n: [] for n in names}
    use_time = bool(runs) and all("Time" in r.columns for r in runs)
    dts = [per_line.get(r.line) for r in runs]
    use_dt = (not use_time and bool(runs) and all(d is not None for d in dts)
              and all("Step" in r.columns for r in runs))
    t_offset, step_offset = 0.0, 0
    for run, dt in zip(runs, dts):
        nrow = len(run.rows)
        if use_time:
            x = run.column("Time")
        elif "Step" in run.columns:
            steps = run.column("Step")
            if use_dt and nrow:
                x = t_offset + (steps - step_offset) * dt  # time since the last time-step change
                t_offset, step_offset = float(x[-1]), int(steps[-1])
            else:
                x = steps
        else:
            x = np.arange(nrow, dtype=float)
        xs.append(np.asarray(x, float))
        for n in names:
            series[n].append(run.column(n) if n in run.columns else np.full(nrow, np.nan))
    if use_time or use_dt:
        label = "time"
    x = np.concatenate(xs) if xs else np.zeros(0)
    return x, label, {n: np.concatenate(v) if v else np.zeros(0) for n, v in series.items()}, rotational


def plot_thermo(runs, out: str, *, path=None, columns=None, title: str = "") -> str:
    """Write the thermo PNG of `runs` (a read_log result) to `out` and return `out`; `path`
    (default: the log `runs` was read from) supplies the time step and erotate columns.
    Panels: kinetic + rotational energy (log axis), atom count, then each column of `columns`
    (default: every other numeric column). PlotUnavailable without matplotlib."""
    _matplotlib()
    if path is None:
        path = (runs.path or None) if isinstance(runs, ThermoLog) else None
    x, xlabel, series, rotational = thermo_series(runs, path)
    fig = thermo_figure(x, xlabel, series, rotational=rotational, columns=columns,
                        title=title or (str(path) if path else ""))
    fig.savefig(out)
    return out


def thermo_figure(x, xlabel: str, series: dict[str, np.ndarray], *, rotational=frozenset(), columns=None,
                  title: str = ""):
    """The thermo panels as a matplotlib Figure (not attached to pyplot: a notebook shows it,
    `fig.savefig` writes it). `series`: {column: values along x}; `rotational`: the names of
    the rotational-energy columns. KeyError for a column of `columns` not in `series`."""
    return _draw([("", np.asarray(x), xlabel, series, set(rotational))], columns, title or "thermo")


def overlay_figure(inputs, *, columns=None, title: str = ""):
    """Several logs in the same panels: `inputs` = [(label, x, x_label, series, rotational)],
    as thermo_series gives them with a label each; input k is drawn in colour k and its label
    is in every legend entry."""
    return _draw(list(inputs), columns, title or " vs ".join(label for label, *_ in inputs))


def _draw(inputs, columns, title: str):
    Figure, FigureCanvasAgg = _matplotlib()
    if not any(len(x) for _, x, _, _, _ in inputs):
        raise ValueError("no thermo rows to plot (not a log.liggghts?)")
    names: list[str] = []
    for _, _, _, series, _ in inputs:
        names += [n for n in series if n not in names]
    rotational = set().union(*(rot & set(series) for _, _, _, series, rot in inputs))
    energy = [n for n in names if n == "KinEng" or n in rotational]
    unknown = [c for c in (columns or []) if c not in names]
    if unknown:
        raise KeyError(f"no thermo column {', '.join(unknown)} (columns: {' '.join(names)})")
    others = list(columns) if columns is not None else [
        n for n in names if n not in _SKIP and n not in energy and n != "Atoms"]
    panels = ([("energy", energy)] if energy else []) + ([("atoms", ["Atoms"])] if "Atoms" in names else [])
    panels += [(n, [n]) for n in others if n not in energy and n != "Atoms"]
    fig = Figure(figsize=(8, 2.4 * max(len(panels), 1) + 0.6), dpi=100)
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(len(panels), 1, k + 1) for k in range(len(panels))]
    styles = ["-", "--", "-.", ":"]
    several = len(inputs) > 1
    for ax, (ylabel, panel) in zip(axes, panels):
        energies = ylabel == "energy"
        for k, (source, x, _, series, _) in enumerate(inputs):
            for m, n in enumerate(panel):
                if n not in series:
                    continue
                label = f"{n} (rotational)" if n in rotational else ("kinetic" if n == "KinEng" else n)
                if several:
                    label = f"{label}: {source}"
                y = series[n]
                if energies:  # rotational energy is often orders below kinetic: log axis, zeros left out
                    y = np.where(y > 0.0, y, np.nan)
                style = dict(color=f"C{k}", linestyle=styles[m % len(styles)]) if several else {}
                ax.plot(x, y, marker=".", markersize=3, linewidth=1, label=label, **style)
        if energies and any(np.any(series[n] > 0.0) for _, _, _, series, _ in inputs for n in panel if n in series):
            ax.set_yscale("log")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        if several or len(panel) > 1 or energies:
            ax.legend(fontsize=8, loc="best")
    axes[-1].set_xlabel(" / ".join(dict.fromkeys(xlabel for _, _, xlabel, _, _ in inputs)))
    axes[0].set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


__all__ = ["log_facts", "overlay_figure", "plot_thermo", "thermo_figure", "thermo_series"]
