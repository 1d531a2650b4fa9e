#!/usr/bin/env python3
"""The LIGGGHTS heat-transfer tutorials (inputs/tutorials/heatTransfer_1, heatTransfer_2: the
shipped decks, unmodified) with shortened runs, file by file against the real program, through
the machinery of scripts/mesh_tutorials.py.

    python scripts/heat_tutorials.py --references [NAME ...]   # run LIGGGHTS, write reference_outputs/
    python scripts/heat_tutorials.py [NAME ...]                # run pyliggghts, compare every file
    python scripts/heat_tutorials.py --full [NAME ...]         # both programs, the full tutorial

How the shortened decks differ from the tutorials (SHORTEN below): the settling and heating runs
end at steps 2000 and 4000 instead of 20000 (10000 and 20000 for heatTransfer_2) and 50000, and
the VTK dump is written every 2000 steps instead of 800, so that the references stay small.
Everything else (890 particles inserted at step 1, the temperatures set at the settling run's
end: 800 K for half the bed, or ±1.5 W heat sources) is as shipped.
"""

from __future__ import annotations

import argparse
import importlib.util
import io
import pathlib
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("mesh_tutorials", ROOT / "scripts" / "mesh_tutorials.py")
base = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(base)

_DUMP_EVERY = ("custom/vtk 800 post", "custom/vtk 2000 post")
SHORTEN = {
    "heatTransfer_1": ("in.heatGran", [_DUMP_EVERY, ("run\t\t20000 upto", "run\t\t2000 upto"),
                                       ("run\t\t50000 upto", "run\t\t4000 upto")]),
    "heatTransfer_2": ("in.heatGran", [_DUMP_EVERY, ("run\t\t10000 upto", "run\t\t1000 upto"),
                                       ("run\t\t20000 upto", "run\t\t2000 upto"),
                                       ("run\t\t50000 upto", "run\t\t4000 upto")]),
}
base.SHORTEN.update(SHORTEN)  # prepare/make_references/compare of mesh_tutorials.py read this table


def run_full(name: str, where: pathlib.Path) -> list[str]:
    """The unshortened tutorial in both programs: names of the files that differ."""
    deck = SHORTEN[name][0]
    folders = {}
    for program in ("liggghts", "pyliggghts"):
        work = where / program
        shutil.copytree(base.TUTORIALS / name, work)
        shutil.rmtree(work / "post")
        (work / "post").mkdir()
        folders[program] = work
    subprocess.run(["liggghts", "-in", deck], cwd=folders["liggghts"], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.STDOUT)
    sys.path.insert(0, str(ROOT / "src"))
    from pyliggghts.interp.interpreter import run_file
    from pyliggghts.tools.compare import compare_logs

    work = folders["pyliggghts"]
    run_file(deck, cwd=str(work), log_file=str(work / "log.liggghts"), screen=io.StringIO())
    bad = [f.name for f in sorted((folders["liggghts"] / "post").iterdir())
           if not (work / "post" / f.name).exists() or (work / "post" / f.name).read_bytes() != f.read_bytes()]
    rep = compare_logs(folders["liggghts"] / "log.liggghts", work / "log.liggghts", rtol=0.0)
    files = len(list((folders["liggghts"] / "post").iterdir()))
    print(f"{name} (full): {files} files, {'all bit-identical' if not bad else f'{len(bad)} differ: {bad[:5]}'}; "
          f"thermo {'equal' if rep.ok else 'differs'}")
    return bad + ([] if rep.ok else ["log.liggghts"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help=f"tutorials (default all: {', '.join(SHORTEN)})")
    ap.add_argument("--references", action="store_true", help="run LIGGGHTS and rewrite reference_outputs/")
    ap.add_argument("--full", action="store_true", help="run the full tutorials in both programs and compare")
    args = ap.parse_args(argv)
    unknown = [n for n in args.names if n not in SHORTEN]
    if unknown:
        ap.error(f"unknown tutorial {unknown[0]!r} (choices: {', '.join(SHORTEN)})")
    bad_total = 0
    for name in args.names or list(SHORTEN):
        if args.references:
            base.make_references(name)
            continue
        with tempfile.TemporaryDirectory() as tmp:
            if args.full:
                bad_total += len(run_full(name, pathlib.Path(tmp)))
                continue
            base.run_pyliggghts(name, pathlib.Path(tmp) / name)
            bad = base.compare(name, pathlib.Path(tmp) / name)
        bad_total += len(bad)
        print(f"{name}: {'every file bit-identical' if not bad else f'{len(bad)} files differ: {bad[:5]}'}")
    return 1 if bad_total else 0


if __name__ == "__main__":
    sys.exit(main())
