#!/usr/bin/env python3
"""Run the LIGGGHTS tutorial decks of inputs/tutorials/ in both programs and compare them.

    python scripts/run_tutorials.py [--short] [--only NAME ...] [--keep DIR] [--pyliggghts-only REF_DIR]

Each deck runs unmodified (or, with --short, with the run lengths of SHORT substituted in a
copy) in a scratch folder, once with `liggghts -in` and once with pyliggghts. The last
`dump custom/vtk` frame both programs wrote is compared: number of particles, highest particle
top (max z + r), centre of mass (mass-weighted), the bed's packing fraction (particle volume over
cross-section × bed height), and whether the frame files are bit-identical. `--pyliggghts-only
DIR` compares against frames the real program already wrote instead of running it: DIR is
reference_outputs/ (its tutorials_<name>/post, the committed short runs: use with --short) or
an earlier --keep folder.
Exit status 1 if a bed measure differs by more than 1 %.
"""

from __future__ import annotations

import argparse
import gzip
import io
import math
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
TUTORIALS = ROOT / "inputs" / "tutorials"

# name → (folder, deck, container cross-section area in m², dump file prefix)
DECKS = {
    "newModels": ("contactModels", "in.newModels", math.pi * 0.05 ** 2, "newModels_"),
    "cohesion": ("cohesion", "in.cohesion", math.pi * 0.05 ** 2, "cohesion_"),
    "packing": ("packing", "in.packing", 0.1 * 0.1, "packing_"),
    "insert_stream": ("insert_stream", "in.insert_stream", 2.0 * 2.0, "stream_"),
    "mesh_tet": ("mesh_tet", "in.mesh_tet", math.pi * 0.75 ** 2, "tetmesh_"),
}
# files a deck reads besides itself, copied next to it (relative to its folder)
EXTRA_FILES = {"insert_stream": ("meshes/face.stl",), "mesh_tet": ("data/test.vtk",)}
# the shortened runs (text replacements in a scratch copy); the last dump step of each is a
# multiple of its dump interval so that both programs write the same final frame
SHORT = {
    "newModels": [("run\t\t\t\t5000\n", "run\t\t\t\t800\n"), ("run\t\t\t\t50000 upto", "run\t\t\t\t1600 upto")],
    "cohesion": [("run\t\t\t10000\n", "run\t\t\t3200\n"), ("run\t\t\t50000 upto", "run\t\t\t4000 upto")],
    "packing": [("growts equal 50000", "growts equal 2100"), ("relaxts equal 20000", "relaxts equal 700")],
    # the second insertion event (step 30001) with the first stream still near the face
    "insert_stream": [("run\t\t100000\n", "run\t\t32000\n")],
    "mesh_tet": [("run\t\t1000\n", "run\t\t800\n")],
}


def deck_text(name: str, short: bool) -> str:
    folder, deck, _, _ = DECKS[name]
    text = (TUTORIALS / folder / deck).read_text()
    if short:
        for old, new in SHORT[name]:
            if old not in text:
                raise SystemExit(f"{name}: cannot shorten, '{old.strip()}' not in the deck")
            text = text.replace(old, new)
    return text


def prepare(name: str, short: bool, where: pathlib.Path) -> pathlib.Path:
    """A scratch copy of the tutorial folder: the (possibly shortened) deck, the files it reads,
    an empty post/."""
    folder, deck, _, _ = DECKS[name]
    where.mkdir(parents=True, exist_ok=True)
    (where / deck).write_text(deck_text(name, short))
    for extra in EXTRA_FILES.get(name, ()):
        (where / extra).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(TUTORIALS / folder / extra, where / extra)
    (where / "post").mkdir(exist_ok=True)
    return where / deck


def run_liggghts(deck: pathlib.Path) -> float:
    t0 = time.perf_counter()
    subprocess.run(["liggghts", "-in", deck.name], cwd=deck.parent, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.STDOUT)
    return time.perf_counter() - t0


def run_pyliggghts(deck: pathlib.Path) -> float:
    sys.path.insert(0, str(ROOT / "src"))
    from pyliggghts.interp.interpreter import run_file

    t0 = time.perf_counter()
    run_file(deck.name, cwd=str(deck.parent), log_file=str(deck.parent / "log.liggghts"), screen=io.StringIO())
    return time.perf_counter() - t0


def frames(post: pathlib.Path, prefix: str) -> dict[int, pathlib.Path]:
    """Particle frames (not bounding boxes) by step, plain or gzipped."""
    out = {}
    for path in post.iterdir():
        m = re.fullmatch(re.escape(prefix) + r"(\d+)\.vtk(\.gz)?", path.name)
        if m:
            out[int(m.group(1))] = path
    return out


def read_text(path: pathlib.Path) -> str:
    return gzip.open(path, "rt").read() if path.suffix == ".gz" else path.read_text()


def read_legacy_vtk(path: pathlib.Path) -> dict[str, np.ndarray]:
    """Points and POINT_DATA arrays of a legacy ASCII POLYDATA file (5.1 or 4.2)."""
    tokens = read_text(path).split()
    out: dict[str, np.ndarray] = {}
    k = tokens.index("POINTS")
    n = int(tokens[k + 1])
    out["points"] = np.array(tokens[k + 3: k + 3 + 3 * n], dtype=np.float64).reshape(n, 3)
    k = tokens.index("FieldData")
    count = int(tokens[k + 1])
    k += 2
    for _ in range(count):
        name, comps, rows, kind = tokens[k: k + 4]
        size = int(comps) * int(rows)
        out[name] = np.array(tokens[k + 4: k + 4 + size], dtype=np.float64).reshape(int(rows), int(comps))
        k += 4 + size
    return out


def bed_measures(frame: dict[str, np.ndarray], area: float) -> dict[str, float]:
    x = frame["points"]
    r = frame["radius"][:, 0]
    volume = 4.0 / 3.0 * math.pi * r ** 3
    mass = frame["mass"][:, 0] if "mass" in frame else volume  # the tutorials use one density
    top = float((x[:, 2] + r).max()) if len(r) else 0.0
    com = (x * mass[:, None]).sum(axis=0) / mass.sum() if len(r) else np.zeros(3)
    return {"particles": float(len(r)), "highest top": top, "com x": float(com[0]), "com y": float(com[1]),
            "com z": float(com[2]), "packing fraction": float(volume.sum() / (area * top)) if top > 0 else 0.0}


def compare(name: str, ours_post: pathlib.Path, ref_post: pathlib.Path) -> tuple[bool, list[str]]:
    """(all bed measures within 1 %, report lines) for the last frame both folders hold."""
    _, _, area, prefix = DECKS[name]
    ours, ref = frames(ours_post, prefix), frames(ref_post, prefix)
    common = sorted(set(ours) & set(ref))
    if not common:
        return False, [f"{name}: no common dump frame (ours {sorted(ours)}, LIGGGHTS {sorted(ref)})"]
    step = common[-1]
    a, b = read_legacy_vtk(ours[step]), read_legacy_vtk(ref[step])
    ma, mb = bed_measures(a, area), bed_measures(b, area)
    identical = read_text(ours[step]) == read_text(ref[step])
    lines = [f"{name}: step {step}, frame files {'bit-identical' if identical else 'differ'}"]
    ok = True
    for key in ma:
        rel = abs(ma[key] - mb[key]) / max(abs(mb[key]), 1e-300)
        # centre-of-mass x and y are near 0 in these axisymmetric beds: judged against the radius
        if key in ("com x", "com y"):
            rel = abs(ma[key] - mb[key]) / float(np.mean(b["radius"]))
        ok &= rel <= 0.01
        lines.append(f"  {key:16s} pyliggghts {ma[key]:.10g}  LIGGGHTS {mb[key]:.10g}  rel {rel:.2e}")
    return ok, lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--short", action="store_true", help="shortened run lengths (SHORT table)")
    ap.add_argument("--only", nargs="*", choices=sorted(DECKS), help="tutorials to run (default all)")
    ap.add_argument("--keep", help="scratch folder to keep (default a temporary one)")
    ap.add_argument("--pyliggghts-only", metavar="REF_DIR",
                    help="compare with LIGGGHTS frames already in REF_DIR/<name>/ (no liggghts run)")
    args = ap.parse_args(argv)
    base = pathlib.Path(args.keep) if args.keep else pathlib.Path(tempfile.mkdtemp(prefix="tutorials_"))
    ok_all = True
    for name in args.only or sorted(DECKS):
        work = base / name
        ours = prepare(name, args.short, work / "pyliggghts")
        t_ours = run_pyliggghts(ours)
        if args.pyliggghts_only:
            ref_root = pathlib.Path(args.pyliggghts_only)
            # reference_outputs/ layout (tutorials_<name>/post) or a --keep folder (<name>/liggghts/post)
            candidates = [ref_root / f"tutorials_{name}" / "post", ref_root / name / "liggghts" / "post", ref_root / name]
            ref_post, t_ref = next((c for c in candidates if c.is_dir()), candidates[0]), None
        else:
            if shutil.which("liggghts") is None:
                raise SystemExit("liggghts is not installed (or use --pyliggghts-only)")
            ref = prepare(name, args.short, work / "liggghts")
            t_ref = run_liggghts(ref)
            ref_post = ref.parent / "post"
        ok, lines = compare(name, ours.parent / "post", ref_post)
        ok_all &= ok
        timing = f"pyliggghts {t_ours:.1f} s" + (f", LIGGGHTS {t_ref:.1f} s" if t_ref is not None else "")
        print("\n".join(lines) + f"\n  wall time: {timing}\n  {'OK' if ok else 'DIFFERS by more than 1 %'}",
              flush=True)
    if not args.keep:
        shutil.rmtree(base, ignore_errors=True)
    return 0 if ok_all else 1


if __name__ == "__main__":
    sys.exit(main())
