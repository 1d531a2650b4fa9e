"""Thermo plots of a log: `pyliggghts plot log.liggghts -o thermo.png` and `read_log(path).plot()`.

Data flow:  log text ──io.dump.read_log──▶ ThermoRun tables ──thermo_series──▶ time[k], {column: values[k]}
            ──plot_thermo──▶ PNG (one panel for the energies, one for the atom count, one per
            other column asked for).

Time axis: the `Time` column when the table has one; else the step times the `timestep` in
effect (read from the echoed input lines, which both programs write to the log), accumulated
over runs as LIGGGHTS does when the time step changes; else the step itself.
Rotational energy: a column computed by `compute ID group erotate/sphere` (headed `ID`).
With two files, `pyliggghts plot A B` is the *difference* plot of `plot.plot_main`.
matplotlib is an optional extra (`pip install pyliggghts[plot]`).
"""

from __future__ import annotations

import re
import sys

import numpy as np

from pyliggghts.plot import INSTALL_HINT, PlotUnavailable, _matplotlib

_TIMESTEP = re.compile(r"^\s*timestep\s+(\S+)")
_EROTATE = re.compile(r"^\s*compute\s+(\S+)\s+\S+\s+erotate/sphere\b")
# columns that say nothing physical on a plot
_SKIP = frozenset({"Step", "Time", "CPU", "T/CPU", "S/CPU", "Elapsed", "Elaplong", "Dt"})


def log_facts(path) -> tuple[dict[int, float | None], set[str]]:
    """({1-based log line: the time step in effect there, None before any}, the names of the
    erotate/sphere columns), from the echoed input lines."""
    from pyliggghts.io.dump import _open_text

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
    """Write the thermo PNG of `runs` (a read_log result) to `out` and return `out`.
    Panels: kinetic + rotational energy (log axis), atom count, then each column of `columns`
    (default: every other numeric column). PlotUnavailable without matplotlib."""
    Figure, FigureCanvasAgg = _matplotlib()
    x, xlabel, series, rotational = thermo_series(runs, path)
    if not len(x):
        raise ValueError("no thermo rows to plot (not a log.liggghts?)")
    energy = [n for n in series if n == "KinEng" or n in rotational]
    unknown = [c for c in (columns or []) if c not in series]
    if unknown:
        raise KeyError(f"no thermo column {', '.join(unknown)} (columns: {' '.join(series)})")
    others = list(columns) if columns is not None else [
        n for n in series if n not in _SKIP and n not in energy and n != "Atoms"]
    panels = ([("energy", energy)] if energy else []) + ([("atoms", ["Atoms"])] if "Atoms" in series else [])
    panels += [(n, [n]) for n in others if n not in energy and n != "Atoms"]
    fig = Figure(figsize=(8, 2.4 * max(len(panels), 1) + 0.6), dpi=100)
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(len(panels), 1, k + 1) for k in range(len(panels))]
    for ax, (ylabel, names) in zip(axes, panels):
        energies = ylabel == "energy"
        for n in names:
            label = f"{n} (rotational)" if n in rotational else ("kinetic" if n == "KinEng" else n)
            y = series[n]
            if energies:  # rotational energy is often orders below kinetic: log axis, zeros left out
                y = np.where(y > 0.0, y, np.nan)
            ax.plot(x, y, marker=".", markersize=3, linewidth=1, label=label)
        if energies and any(np.any(series[n] > 0.0) for n in names):
            ax.set_yscale("log")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        if len(names) > 1 or ylabel == "energy":
            ax.legend(fontsize=8, loc="best")
    axes[-1].set_xlabel(xlabel)
    axes[0].set_title(title or "thermo", fontsize=9)
    fig.tight_layout()
    fig.savefig(out)
    return out


def build_parser():
    import argparse

    ap = argparse.ArgumentParser(
        prog="pyliggghts plot",
        description="Plot the thermo output of a log (kinetic and rotational energy, atom count and the other "
                    "thermo columns against time). With two files A B: the difference plot of "
                    "'pyliggghts compare A B --plot' (see pyliggghts plot A B -h).")
    ap.add_argument("files", nargs="+", metavar="FILE", help="a log.liggghts (or two dumps/logs to compare)")
    ap.add_argument("-o", "--output", default=None, metavar="OUT.png",
                    help="image to write (default thermo.png, differences.png for two files)")
    ap.add_argument("--columns", nargs="+", default=None, metavar="NAME",
                    help="thermo columns to plot besides the energies and the atom count (default: all)")
    ap.add_argument("--rtol", default=None, help="difference plot only: tolerance line")
    ap.add_argument("--kind", default=None, help="difference plot only: auto, dump or log")
    return ap


def plot_main(argv=None) -> int:
    """`pyliggghts plot LOG [-o out.png]`, or `pyliggghts plot A B ...` (difference plot)."""
    from pyliggghts.io.dump import DumpFormatError, read_log

    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    if len(args.files) == 2 and args.columns is None:
        from pyliggghts.plot import plot_main as difference_main

        return difference_main(argv)
    if len(args.files) != 1:
        print("pyliggghts plot: give one log (thermo plot) or two files (difference plot)", file=sys.stderr)
        return 2
    path = args.files[0]
    try:
        runs = read_log(path)
        out = plot_thermo(runs, args.output or "thermo.png", path=path, columns=args.columns,
                          title=str(path))
    except PlotUnavailable as exc:
        print(f"pyliggghts plot: {exc}", file=sys.stderr)
        return 2
    except (OSError, DumpFormatError, ValueError, KeyError) as exc:
        print(f"pyliggghts plot: {path}: {exc}", file=sys.stderr)
        return 2
    print(f"pyliggghts plot: wrote {out}")
    return 0


__all__ = ["INSTALL_HINT", "PlotUnavailable", "plot_main", "plot_thermo", "thermo_series"]
