#!/usr/bin/env python3
"""The LIGGGHTS mesh tutorials (inputs/tutorials/<folder>/, unmodified decks and meshes) with
shortened runs, file by file against the real program.

    python scripts/mesh_tutorials.py --references [NAME ...]   # run LIGGGHTS, write reference_outputs/
    python scripts/mesh_tutorials.py [NAME ...]                # run pyliggghts, compare every file

A shortened deck is the tutorial with the run lengths of SHORTEN replaced in a scratch copy.
reference_outputs/tutorials_<name>/ holds every file LIGGGHTS wrote into post/ (gzipped above
20 kB) and its log.liggghts; the comparison is byte for byte for every file (particles and
meshes) and value by value for the thermo table (tests/regression/test_mesh_tutorials.py).

A tutorial that continues another one's restart file (PRERUN) gets that file from LIGGGHTS:
`--references` first runs the other deck, shortened, with LIGGGHTS and keeps the restart file
it writes (gzipped, next to the references); both programs then read that same file.
"""

from __future__ import annotations

import argparse
import gzip
import io
import re
import pathlib
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
TUTORIALS = ROOT / "inputs" / "tutorials"
REFS = ROOT / "reference_outputs"
GZIP_ABOVE = 20_000

# name → (deck, run-length replacements); the folder is the name
SHORTEN = {
    # insertion every 400 steps; the mesh dump (mesh/stl) every 300
    "meshGran": ("in.meshGran", [("run\t\t\t10000 upto", "run\t\t\t1200 upto"),
                                 ("run\t\t\t40000 upto", "run\t\t\t1800 upto")]),
    # the bucket becomes a wall, moves linearly, then rotates
    "movingMeshGran": ("in.movingMeshGran", [("run\t\t8000 upto", "run\t\t2000 upto"),
                                             ("run\t\t29999 upto", "run\t\t2999 upto"),
                                             ("run\t\t30000 upto", "run\t\t3000 upto"),
                                             ("run\t\t15000\n", "run\t\t1500\n"),
                                             ("run\t\t\t25000\n", "run\t\t\t2500\n")]),
    # two insertion events (steps 1 and 10001) onto the moving belt (surface_vel)
    "conveyor": ("in.conveyor", [("run\t\t\t140000 upto", "run\t\t\t10801 upto")]),
    # mesh/surface/stress with Finnie wear, mesh/gran/VTK stress and wear dumps
    "chute_wear": ("in.chute_wear", [("run    100000 upto", "run    6000 upto")]),
    # a piston (mesh/surface/stress moved by move/mesh linear) pressing soft particles, its
    # force through fix ave/time into a file; each of the four strokes 1500 steps, not 30000
    "hydrogel_multicontact": ("in.hydrogel_default", [("variable ts_move   equal 30000",
                                                       "variable ts_move   equal 1500")]),
    # read_restart of LIGGGHTS's own restart file (written by in.insert_stream, PRERUN), the
    # stream continued across two reset_timestep for 21000 of the 50000 steps: 21 insertion
    # events; the one at step 70000 puts a new atom deep into one passing through the volume
    "insert_stream_reset_timestep": ("in.insert_stream_reset_timestep",
                                     [("run             50000\n", "run             21000\n")]),
}
# tutorials in another tutorial's folder
FOLDER = {"insert_stream_reset_timestep": "insert_stream"}
# name -> (deck LIGGGHTS runs first, its run-length replacements, the restart file it writes):
# in.insert_stream as shipped: 100001 steps, 1000 atoms, the last of them not yet released
PRERUN = {"insert_stream_reset_timestep": ("in.insert_stream", [], "post/liggghts.restart")}
# LIGGGHTS 3.8's reset_timestep before the first run copies insert/stream's v_n while it is still
# unset (uninitialised memory, different in every run of the program): the release velocity of
# the atoms not yet released is then a subnormal number, printed as such in their v; pyliggghts
# prints 0 there, and the comparison reads such a reference value as 0
UNSET_MEMORY = {"insert_stream_reset_timestep"}
_SUBNORMAL = re.compile(rb"(?<![\w.+-])-?\d\.\d+e-3(?:0[89]|1\d|2[0-4])(?![\w.])")


def folder(name: str) -> str:
    return FOLDER.get(name, name)


def restart_reference(name: str) -> pathlib.Path:
    return REFS / f"tutorials_{name}" / (pathlib.Path(PRERUN[name][2]).name + ".gz")


def prepare(name: str, where: pathlib.Path) -> pathlib.Path:
    """A scratch copy of the tutorial folder with the shortened deck and an empty post/."""
    deck, replacements = SHORTEN[name]
    shutil.copytree(TUTORIALS / folder(name), where, dirs_exist_ok=True)
    _shorten(name, where / deck, replacements)
    shutil.rmtree(where / "post", ignore_errors=True)
    (where / "post").mkdir()
    if name in PRERUN and restart_reference(name).exists():
        (where / PRERUN[name][2]).write_bytes(read_output(restart_reference(name)))
    return where / deck


def _shorten(name: str, deck: pathlib.Path, replacements) -> None:
    text = deck.read_text()
    for old, new in replacements:
        if old not in text:
            raise SystemExit(f"{name}: cannot shorten, {old.strip()!r} is not in the deck")
        text = text.replace(old, new)
    deck.write_text(text)


def _liggghts(deck: pathlib.Path) -> None:
    subprocess.run(["liggghts", "-in", deck.name], cwd=deck.parent, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.STDOUT)


def read_output(path: pathlib.Path) -> bytes:
    return gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()


def make_references(name: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        out = REFS / f"tutorials_{name}"
        shutil.rmtree(out, ignore_errors=True)
        (out / "post").mkdir(parents=True)
        deck = prepare(name, pathlib.Path(tmp) / name)
        if name in PRERUN:  # LIGGGHTS writes the restart file this tutorial reads
            first, replacements, restart = PRERUN[name]
            _shorten(name, deck.parent / first, replacements)
            _liggghts(deck.parent / first)
            data = (deck.parent / restart).read_bytes()
            restart_reference(name).write_bytes(gzip.compress(data, mtime=0))
            shutil.rmtree(deck.parent / "post")
            (deck.parent / "post").mkdir()
            (deck.parent / restart).write_bytes(data)
        _liggghts(deck)
        for f in sorted((deck.parent / "post").iterdir()):
            if name in PRERUN and f.name == pathlib.Path(PRERUN[name][2]).name:
                continue  # the input, kept above
            data = f.read_bytes()
            if len(data) > GZIP_ABOVE:
                (out / "post" / (f.name + ".gz")).write_bytes(gzip.compress(data, mtime=0))
            else:
                (out / "post" / f.name).write_bytes(data)
        shutil.copyfile(deck.parent / "log.liggghts", out / "log.liggghts")
        print(f"{name}: {len(list((out / 'post').iterdir()))} files")


def compare(name: str, work: pathlib.Path) -> list[str]:
    """Names of the reference files pyliggghts did not reproduce byte for byte."""
    ref = REFS / f"tutorials_{name}" / "post"
    bad = []
    for f in sorted(ref.iterdir()):
        ours = work / "post" / f.name.removesuffix(".gz")
        expected = read_output(f)
        if name in UNSET_MEMORY:
            expected = _SUBNORMAL.sub(b"0", expected)
        if not ours.exists() or ours.read_bytes() != expected:
            bad.append(f.name)
    return bad


def run_pyliggghts(name: str, work: pathlib.Path) -> None:
    sys.path.insert(0, str(ROOT / "src"))
    from pyliggghts.interp.interpreter import run_file

    deck = prepare(name, work)
    run_file(deck.name, cwd=str(work), log_file=str(work / "log.liggghts"), screen=io.StringIO())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help=f"tutorials (default all: {', '.join(SHORTEN)})")
    ap.add_argument("--references", action="store_true", help="run LIGGGHTS and rewrite reference_outputs/")
    args = ap.parse_args(argv)
    unknown = [n for n in args.names if n not in SHORTEN]
    if unknown:
        ap.error(f"unknown tutorial {unknown[0]!r} (choices: {', '.join(SHORTEN)})")
    bad_total = 0
    for name in args.names or list(SHORTEN):
        if args.references:
            make_references(name)
            continue
        with tempfile.TemporaryDirectory() as tmp:
            run_pyliggghts(name, pathlib.Path(tmp) / name)
            bad = compare(name, pathlib.Path(tmp) / name)
        bad_total += len(bad)
        print(f"{name}: {'every file bit-identical' if not bad else f'{len(bad)} files differ: {bad[:5]}'}")
    return 1 if bad_total else 0


if __name__ == "__main__":
    sys.exit(main())
