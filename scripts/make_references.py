#!/usr/bin/env python3
"""Regenerate reference_outputs/<case>/ by running the real LIGGGHTS on every inputs/<case>/in.*.

For each deck: copy its folder to a scratch directory, run `liggghts -in in.<case>` there, fail
if the log has an ERROR line, then copy every dump the deck wrote and log.liggghts (as is,
nothing masked) into reference_outputs/<case>/, gzipping dumps above GZIP_ABOVE bytes, and
write case.json:

    deck, liggghts_version (the log's first line), liggghts_command, tolerance, exercises,
    steps (sum of the `run N` lines), runs, dumps (file names), atoms_per_dump_frame, log

Decks in the seed's 2.x syntax (header line `# reference: <case>`) are rejected by LIGGGHTS 3.8;
they get a case.json whose "reference" names the 3.x case they must reproduce, plus the real
program's error line ("liggghts_error") as evidence that 3.8 itself cannot run them.

Usage (from the repository root):  python scripts/make_references.py [case ...] [--liggghts PATH]
"""

from __future__ import annotations

import argparse
import gzip
import json
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
INPUTS = ROOT / "inputs"
OUTPUTS = ROOT / "reference_outputs"
GZIP_ABOVE = 200_000
HEADER = re.compile(r"^#\s*(case|exercises|tolerance|reference):\s*(.*?)\s*$")


def deck_header(deck: pathlib.Path) -> dict:
    """The `# key: value` lines at the top of a deck."""
    meta = {}
    for line in deck.read_text().splitlines():
        if not line.startswith("#"):
            break
        m = HEADER.match(line)
        if m:
            meta[m.group(1)] = m.group(2)
    return meta


def deck_runs(deck: pathlib.Path) -> list[int]:
    return [int(m.group(1)) for m in re.finditer(r"^\s*run\s+(\d+)", deck.read_text(), re.M)]


def log_runs(log: str) -> list[int]:
    """Steps of each run as the real program reports them (`... for N steps with ...`)."""
    return [int(m.group(1)) for m in re.finditer(r"^Loop time of \S+ on \d+ procs for (\d+) steps", log, re.M)]


def deck_dumps(deck: pathlib.Path) -> list[str]:
    """File names of the `dump ID group style N file ...` and `write_dump group style file ...` lines."""
    text = deck.read_text()
    return ([m.group(1) for m in re.finditer(r"^\s*dump\s+\S+\s+\S+\s+\S+\s+\d+\s+(\S+)", text, re.M)]
            + [m.group(1) for m in re.finditer(r"^\s*write_dump\s+\S+\s+\S+\s+(\S+)", text, re.M)])


def deck_fix_files(deck: pathlib.Path) -> list[str]:
    """Files the averaging and printing fixes write (`fix ... ave/time|ave/spatial|ave/histo|
    ave/euler|print ... file|append F`, ave/spatial's `std N1 N2 F`), compared byte for byte."""
    found = []
    for m in re.finditer(r"^\s*fix\s+\S+\s+\S+\s+(?:ave/\S+|print)\s(.*)$", deck.read_text(), re.M):
        words = re.findall(r'"[^"]*"|\'[^\']*\'|\S+', m.group(1))
        words = words[:next((k for k, w in enumerate(words) if w.startswith("#")), len(words))]  # a comment
        found += [words[k + 1] for k in range(len(words) - 1) if words[k] in ("file", "append")]
        found += [words[k + 3] for k in range(len(words) - 3) if words[k] == "std"]  # ave/spatial's statistics
    return list(dict.fromkeys(found))


VTK_SUFFIXES = (".vtk", ".vtp", ".vtu", ".pvtp", ".pvtu", ".vtm")


def dump_files(name: str) -> str:
    """The glob of a dump's files: a VTK series brings its bounding boxes, pieces and blocks
    (`name_boundingBox_N.vtr`, `name_N_0.vtp`, the folder `name_N/` of a .vtm), which share the
    part before the `*`."""
    if "*" in name and name.endswith(VTK_SUFFIXES):
        return name.split("*", 1)[0] + "*"
    return name


def run_liggghts(binary: str, case_dir: pathlib.Path, deck: pathlib.Path, scratch: pathlib.Path):
    shutil.copytree(case_dir, scratch, dirs_exist_ok=True)
    proc = subprocess.run([binary, "-in", deck.name], cwd=scratch, capture_output=True, text=True, errors="replace", timeout=600)
    log = scratch / "log.liggghts"
    text = log.read_text(errors="replace") if log.exists() else ""
    errors = [line for line in (text + proc.stdout).splitlines() if line.startswith("ERROR")]
    return proc.returncode, text, errors, (log.read_bytes() if log.exists() else b"")


def make_case(binary: str, deck: pathlib.Path) -> dict:
    meta = deck_header(deck)
    case = meta.get("case", deck.parent.name)
    out = OUTPUTS / case
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        rc, log, errors, log_bytes = run_liggghts(binary, deck.parent, deck, pathlib.Path(tmp))
        manifest = {
            "case": case,
            "deck": str(deck.relative_to(ROOT)),
            "liggghts_version": log.splitlines()[0] if log else "",
            "liggghts_command": f"liggghts -in {deck.name}",
            "tolerance": float(meta.get("tolerance", "1e-12")),
            "exercises": meta.get("exercises", ""),
            "runs": deck_runs(deck),
            "steps": sum(deck_runs(deck)),
        }
        if "reference" in meta:
            if not errors:
                raise SystemExit(f"{case}: a 2.x deck ran in LIGGGHTS 3.8; expected it to be rejected")
            manifest.update(reference=meta["reference"], syntax="2.x", liggghts_error=errors[0],
                            dumps=[])
            for stale in out.iterdir():
                if stale.name != "case.json":
                    stale.unlink()
        else:
            if errors or rc != 0:
                raise SystemExit(f"{case}: liggghts failed (rc {rc}): {errors[:1]}")
            manifest["syntax"] = "3.x"
            manifest["runs"] = log_runs(log)  # counts `run ${var}` lines too
            manifest["steps"] = sum(manifest["runs"])
            dumps, frames = [], {}
            for stale in out.iterdir():
                shutil.rmtree(stale) if stale.is_dir() else stale.unlink()
            for name in deck_dumps(deck):
                numbered = lambda p: [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", p.name)]
                found = sorted(pathlib.Path(tmp).glob(dump_files(name)), key=numbered)  # a `*` series in step order
                for src in (f for p in found for f in (sorted(p.rglob("*")) if p.is_dir() else [p]) if f.is_file()):
                    data = src.read_bytes()
                    rel = src.relative_to(tmp).as_posix()  # a custom/vtm block lies in its own folder
                    target = out / (rel + ".gz" if len(data) > GZIP_ABOVE else rel)
                    target.parent.mkdir(parents=True, exist_ok=True)
                    if len(data) > GZIP_ABOVE:
                        with gzip.GzipFile(target, "wb", mtime=0) as fh:  # mtime 0: reproducible bytes
                            fh.write(data)
                    else:
                        target.write_bytes(data)
                    name_in_case = target.relative_to(out).as_posix()
                    dumps.append(name_in_case)
                    frames[name_in_case] = data.count(b"ITEM: TIMESTEP")
            files = deck_fix_files(deck)
            for name in files:
                (out / name).write_bytes((pathlib.Path(tmp) / name).read_bytes())
            (out / "log.liggghts").write_bytes(log_bytes)  # as written, nothing masked
            manifest.update(dumps=dumps, frames=frames, log="log.liggghts")
            if files:
                manifest["files"] = files
    (out / "case.json").write_text(json.dumps(manifest, indent=2) + "\n")
    return manifest


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="*", help="case names (default: every inputs/*/in.*)")
    ap.add_argument("--liggghts", default=shutil.which("liggghts") or "liggghts")
    args = ap.parse_args(argv)
    if not shutil.which(args.liggghts) and not pathlib.Path(args.liggghts).exists():
        print("liggghts not found: install it with `apt-get install liggghts`", file=sys.stderr)
        return 2
    decks = sorted(INPUTS.glob("*/in.*"))
    if args.cases:
        decks = [d for d in decks if d.parent.name in args.cases]
    for deck in decks:
        m = make_case(args.liggghts, deck)
        what = f"-> {m['reference']} (2.x, rejected by 3.8)" if "reference" in m else ", ".join(m["dumps"])
        print(f"{m['case']:40s} {what}")
    total = sum(f.stat().st_size for f in OUTPUTS.rglob("*") if f.is_file())
    print(f"{len(decks)} cases, reference_outputs/ = {total / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
