"""`pyliggghts compare A B`: two dumps, two `*` dump series (text or custom/vtk) or two logs' thermo tables
(detected from the files), the table of compare.py on screen or as JSON, exit 0/1 by tolerance,
and `--plot out.png` (viz/difference.py)."""

from __future__ import annotations

import argparse
import gzip
import os
import sys

from pyliggghts.tools.compare import compare_dumps, compare_logs
from pyliggghts.io.dump import DumpFormatError
from pyliggghts.io.vtk import is_vtk
from pyliggghts.viz.difference import PlotUnavailable, plot_report

DUMP_RTOL = 1e-12
LOG_RTOL = 2e-7   # thermo values are printed with 8 significant digits


def detect_kind(path: str) -> str:
    """'dump' for a `*` pattern, a VTK particle file or a file whose first non-blank line is
    `ITEM: TIMESTEP`, else 'log'. FileNotFoundError if there is no such file."""
    if "*" in os.path.basename(path) or is_vtk(path):
        return "dump"
    if not os.path.exists(path) and os.path.exists(path + ".gz"):
        path += ".gz"
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt", encoding="utf-8", errors="replace") as fh:
        while line := fh.readline(1 << 16):  # bounded: a gzip bomb may be one endless line
            if line.strip():
                return "dump" if line.strip() == "ITEM: TIMESTEP" else "log"
    return "log"


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="pyliggghts compare",
        description="Compare two dump files (or two 'dump.*.txt' series, custom/vtk files or series, or "
                    "two log files' thermo tables) value by value: frames by timestep, atoms by id, per column the largest "
                    "absolute and normalised difference |a-b| / max(|a|, |b|, largest |column| in the "
                    "frame), the count of bit-identical values and the first step above tolerance.",
        epilog="exit status: 0 within tolerance, 1 differences above it (or missing atoms/frames), "
               "2 unreadable input")
    ap.add_argument("a", help="first dump / series (quote the '*') / log")
    ap.add_argument("b", help="second dump / series / log")
    ap.add_argument("--rtol", type=float, default=None,
                    help=f"normalised tolerance (default {DUMP_RTOL:g} for dumps, {LOG_RTOL:g} for logs, "
                         "whose values have 8 digits)")
    ap.add_argument("--atol", type=float, default=0.0, help="absolute tolerance (default 0)")
    ap.add_argument("--kind", choices=("auto", "dump", "log"), default="auto",
                    help="what the files are (default: detected from their first line)")
    ap.add_argument("--columns", nargs="+", metavar="NAME", help="compare only these columns")
    ap.add_argument("--per-frame", action="store_true", help="also print one line per frame / run")
    ap.add_argument("--json", nargs="?", const="-", metavar="FILE",
                    help="write the report as JSON to FILE (or to standard output instead of the table)")
    ap.add_argument("--plot", metavar="OUT.png",
                    help="plot the max normalised difference per quantity vs timestep (log scale; "
                         "needs matplotlib: pip install pyliggghts[plot])")
    ap.add_argument("--labels", nargs=2, metavar=("A", "B"),
                    help="names of the two inputs in the plot's title (default: their paths, shortened)")
    return ap


def compare_main(argv=None) -> int:
    """`pyliggghts compare A B [--rtol R] [--atol A] [--json [FILE]] [--plot out.png]`."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2, message already printed)
        return int(exc.code or 0)
    try:
        kinds = {detect_kind(p) for p in (args.a, args.b)} if args.kind == "auto" else {args.kind}
    except OSError as exc:
        print(f"pyliggghts compare: cannot read {exc.filename}: {exc.strerror}", file=sys.stderr)
        return 2
    if len(kinds) > 1:
        print(f"pyliggghts compare: {args.a} and {args.b} are not the same kind of file "
              f"(one dump, one log); use --kind to force one", file=sys.stderr)
        return 2
    kind = kinds.pop()
    rtol = args.rtol if args.rtol is not None else (DUMP_RTOL if kind == "dump" else LOG_RTOL)
    if rtol < 0 or args.atol < 0:
        print("pyliggghts compare: --rtol and --atol must be >= 0", file=sys.stderr)
        return 2
    try:
        fn = compare_dumps if kind == "dump" else compare_logs
        report = fn(args.a, args.b, rtol=rtol, atol=args.atol, columns=args.columns)
    except (DumpFormatError, FileNotFoundError, OSError) as exc:
        print(f"pyliggghts compare: {exc}", file=sys.stderr)
        return 2
    if args.json == "-":
        print(report.to_json())
    else:
        print(report.table(per_frame=args.per_frame))
        if args.json:
            with open(args.json, "w", encoding="utf-8") as fh:
                fh.write(report.to_json() + "\n")
    if args.plot:
        try:
            plot_report(report, args.plot, labels=args.labels)
            print(f"plot: {args.plot}", file=sys.stderr)
        except PlotUnavailable as exc:
            print(f"pyliggghts compare: {exc}", file=sys.stderr)
            return 2
    return 0 if report.ok else 1
