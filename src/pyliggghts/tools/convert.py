"""`pyliggghts convert DUMP... [-o OUT.pvd] [--format vtp|vtu] [--dt DT] [--binary]`: a dump
series as one VTK XML file per frame plus a ParaView `.pvd` time index.

Input: anything io/dump.read_dump reads: LAMMPS/LIGGGHTS text `dump custom` files (one or many
frames, `*` series, .gz) and `dump custom/vtk` files (legacy .vtk, .vtp, .vtu, .pvtp, .pvtu and
their `*` series). Frames from several inputs are taken in step order; one frame per step.
Output: `<OUT stem>_<step>.vtp` (default; ParaView and OVITO both open it and the .pvd) or
`.vtu` (what meshio reads), the columns regrouped as `dump custom/vtk` does (`vx vy vz` → `v`,
id/type/ix.. as Int32), points from x y z (else xu yu zu, else the scaled xs ys zs and the box).
The .pvd's times are the steps, or step × DT with --dt.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

from pyliggghts.io.dump import DumpFormatError, DumpFrame, read_dump
from pyliggghts.output.vtk import frame_text
from pyliggghts.output.vtk_xml import Encoding, pvd_text


class ConvertError(ValueError):
    """Input that cannot be converted; the message names the file."""


def frame_points(frame: DumpFrame) -> tuple[np.ndarray, tuple[str, ...]]:
    """(positions float64[n, 3], the columns they came from)."""
    for names in (("x", "y", "z"), ("xu", "yu", "zu")):
        if all(c in frame.columns for c in names):
            return np.stack([frame.column(c) for c in names], axis=1), names
    if all(c in frame.columns for c in ("xs", "ys", "zs")) and frame.box.shape == (3, 2):
        lo, hi = frame.box[:, 0], frame.box[:, 1]
        scaled = np.stack([frame.column(c) for c in ("xs", "ys", "zs")], axis=1)
        return lo + scaled * (hi - lo), ()
    raise ConvertError(f"{frame.source}: step {frame.timestep} has no positions (columns x y z, xu yu zu "
                       f"or xs ys zs); it has {' '.join(frame.columns)}")


def frame_file_text(frame: DumpFrame, suffix: str, encoding: Encoding) -> str:
    points, used = frame_points(frame)
    columns = {c: frame.column(c) for c in frame.columns if c not in ("x", "y", "z") or c not in used}
    columns = {c: v for c, v in columns.items() if c not in ("x", "y", "z")}
    return frame_text(points, columns, suffix, encoding)


def convert(inputs: list[str], pvd: str, suffix: str = ".vtp", dt: float | None = None,
            binary: bool = False) -> list[str]:
    """Write the frames of `inputs` beside `pvd` and the .pvd itself; the files written."""
    frames: dict[int, DumpFrame] = {}
    for path in inputs:
        for frame in read_dump(path):
            frames.setdefault(frame.timestep, frame)
    sources = {os.path.abspath(f.source) for f in frames.values()}
    if not frames:
        raise ConvertError(f"{' '.join(inputs)}: no complete frame to convert")
    stem = pvd[: -len(".pvd")] if pvd.endswith(".pvd") else pvd
    folder = os.path.dirname(stem)
    if folder:
        os.makedirs(folder, exist_ok=True)
    written, entries = [], []
    encoding = Encoding(binary=binary)
    for step in sorted(frames):
        name = f"{stem}_{step}{suffix}"
        if os.path.abspath(name) in sources:
            raise ConvertError(f"{name}: would overwrite an input; give another -o")
        with open(name, "w", encoding="ascii") as fh:
            fh.write(frame_file_text(frames[step], suffix, encoding))
        written.append(name)
        entries.append((step * dt if dt is not None else float(step), os.path.basename(name)))
    with open(stem + ".pvd", "w", encoding="ascii") as fh:
        fh.write(pvd_text(entries))
    return written + [stem + ".pvd"]


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="pyliggghts convert",
                                 description="turn a dump series into VTK XML files and a .pvd time index")
    ap.add_argument("inputs", nargs="+", help="dump files or series ('dump.*.txt', 'post/p_*.vtk')")
    ap.add_argument("-o", "--output", help="the .pvd to write (default: beside the first input)")
    ap.add_argument("--format", choices=("vtp", "vtu"), default="vtp",
                    help="vtp (ParaView, OVITO; default) or vtu (ParaView, meshio)")
    ap.add_argument("--dt", type=float, help="time step: the .pvd's times become step × DT")
    ap.add_argument("--binary", action="store_true", help="base64 binary arrays (default ASCII)")
    return ap


def default_output(path: str) -> str:
    base = os.path.basename(path).replace("*", "")
    for ext in (".gz", ".vtk", ".vtp", ".vtu", ".pvtp", ".pvtu", ".txt"):
        base = base.removesuffix(ext)
    return os.path.join(os.path.dirname(path), base.rstrip("._-") or "frames") + ".pvd"


def convert_main(argv=None) -> int:
    """The exit status: 0 ok, 2 bad input."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    pvd = args.output or default_output(args.inputs[0])
    try:
        written = convert(args.inputs, pvd, "." + args.format, args.dt, args.binary)
    except (ConvertError, DumpFormatError) as exc:
        print(f"pyliggghts convert: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"pyliggghts convert: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    print(f"{len(written) - 1} frames -> {written[-1]}", file=sys.stderr)
    return 0
