"""`pyliggghts plot`: the thermo plot of one log, or the difference plot of two dumps/logs.

The drawing is in viz/ (thermo.py, difference.py); this module only reads the command line.
"""

from __future__ import annotations

import argparse
import io
import sys
from contextlib import redirect_stdout

from pyliggghts.io.dump import DumpFormatError, read_log
from pyliggghts.tools.compare_cli import compare_main
from pyliggghts.viz.difference import INSTALL_HINT, PlotUnavailable, _matplotlib
from pyliggghts.viz.thermo import plot_thermo


def build_parser():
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
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    if len(args.files) == 2 and args.columns is None:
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


def difference_parser():
    ap = argparse.ArgumentParser(
        prog="pyliggghts plot",
        description="Plot the largest normalised difference per quantity against the timestep for two "
                    "dumps (or two 'dump.*' series, or two logs), on a log scale. The same comparison as "
                    "'pyliggghts compare A B --plot OUT' without the table.",
        epilog="exit status: 0 plot written, 2 unreadable input or matplotlib missing "
               f"({INSTALL_HINT})")
    ap.add_argument("a", help="first dump / series (quote the '*') / log")
    ap.add_argument("b", help="second dump / series / log")
    ap.add_argument("-o", "--output", default="differences.png", metavar="OUT.png",
                    help="image file to write (default differences.png)")
    ap.add_argument("--rtol", type=float, default=None, help="tolerance line to draw (default as compare)")
    ap.add_argument("--kind", choices=("auto", "dump", "log"), default="auto", help="what the files are")
    return ap


def difference_main(argv=None) -> int:
    """`pyliggghts plot A B [-o out.png]`: 0 when the plot is written, 2 otherwise."""
    try:
        args = difference_parser().parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        _matplotlib()
    except PlotUnavailable as exc:
        print(f"pyliggghts plot: {exc}", file=sys.stderr)
        return 2
    argv2 = [args.a, args.b, "--plot", args.output, "--kind", args.kind]
    if args.rtol is not None:
        argv2 += ["--rtol", str(args.rtol)]
    with redirect_stdout(io.StringIO()):   # the table is compare's job
        rc = compare_main(argv2)
    return 0 if rc in (0, 1) else rc
