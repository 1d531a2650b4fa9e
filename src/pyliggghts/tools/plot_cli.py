"""`pyliggghts plot`: the thermo plot of one log, the difference plot of two dumps/logs, or two
logs drawn over each other (`--overlay`).

The drawing is in viz/ (thermo.py, difference.py); this module only reads the command line.
Two inputs are told apart by name everywhere: the title says which is A and which is B, the
overlay's legend names the input of every line; names are `--labels A B` or the shortest ends
of the two paths that differ (`run1/log.liggghts` against `run2/log.liggghts`).
"""

from __future__ import annotations

import argparse
import io
import sys
from contextlib import redirect_stdout

from pyliggghts.io.dump import DumpFormatError, read_log
from pyliggghts.tools.compare_cli import compare_main
from pyliggghts.viz.difference import INSTALL_HINT, PlotUnavailable, _matplotlib, distinct_names
from pyliggghts.viz.thermo import overlay_figure, plot_thermo, thermo_series


def build_parser():
    ap = argparse.ArgumentParser(
        prog="pyliggghts plot",
        description="Plot the thermo output of a log (kinetic and rotational energy, atom count and the other "
                    "thermo columns against time). With two files A B: the difference plot of "
                    "'pyliggghts compare A B --plot' (see pyliggghts plot A B -h), or with --overlay both "
                    "logs' thermo columns in the same panels.")
    ap.add_argument("files", nargs="+", metavar="FILE", help="a log.liggghts (or two dumps/logs to compare)")
    ap.add_argument("-o", "--output", default=None, metavar="OUT.png",
                    help="image to write (default thermo.png, differences.png for two files)")
    ap.add_argument("--columns", nargs="+", default=None, metavar="NAME",
                    help="the columns to plot: thermo columns besides the energies and the atom count "
                         "(default: all); for a difference plot the quantities to compare")
    ap.add_argument("--labels", nargs="+", default=None, metavar="NAME",
                    help="a name per file for the title and legends (default: the file names, shortened)")
    ap.add_argument("--overlay", action="store_true", help="two logs: draw both in the same panels")
    ap.add_argument("--rtol", default=None, help="difference plot only: tolerance line")
    ap.add_argument("--kind", default=None, help="difference plot only: auto, dump or log")
    return ap


def plot_main(argv=None) -> int:
    """`pyliggghts plot LOG [-o out.png]`, `plot A B ...` (difference plot), `plot A B --overlay`."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    if len(args.files) not in (1, 2):
        print("pyliggghts plot: give one log (thermo plot) or two files (difference plot, or --overlay)",
              file=sys.stderr)
        return 2
    if args.labels is not None and len(args.labels) != len(args.files):
        print(f"pyliggghts plot: --labels needs one name per file ({len(args.files)})", file=sys.stderr)
        return 2
    if len(args.files) == 2 and not args.overlay:
        return difference_main(_difference_argv(args))
    return thermo_main(args)


def _difference_argv(args) -> list[str]:
    out = list(args.files)
    if args.output:
        out += ["-o", args.output]
    for flag, value in (("--rtol", args.rtol), ("--kind", args.kind)):
        if value is not None:
            out += [flag, value]
    if args.columns:
        out += ["--columns", *args.columns]
    if args.labels:
        out += ["--labels", *args.labels]
    return out


def thermo_main(args) -> int:
    """One log's thermo plot, or two logs over each other."""
    names = args.labels or (list(distinct_names(*args.files)) if len(args.files) == 2 else [str(args.files[0])])
    path = args.files[0]
    try:
        if len(args.files) == 1:
            out = plot_thermo(read_log(path), args.output or "thermo.png", path=path, columns=args.columns,
                              title=names[0])
        else:
            inputs = []
            for letter, name, path in zip("AB", names, args.files):
                inputs.append((f"{letter} = {name}", *thermo_series(read_log(path), path)))
            fig = overlay_figure(inputs, columns=args.columns,
                                 title=f"thermo: A = {names[0]}  vs  B = {names[1]}")
            out = args.output or "thermo.png"
            fig.savefig(out)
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
    ap.add_argument("--columns", nargs="+", default=None, metavar="NAME", help="only these quantities")
    ap.add_argument("--labels", nargs=2, default=None, metavar=("A", "B"), help="names of A and B in the title")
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
    if args.columns:
        argv2 += ["--columns", *args.columns]
    if args.labels:
        argv2 += ["--labels", *args.labels]
    with redirect_stdout(io.StringIO()):   # the table is compare's job
        rc = compare_main(argv2)
    return 0 if rc in (0, 1) else rc
