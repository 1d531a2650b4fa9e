"""Whole-process start-up: pyliggghts (this tree, and optionally an earlier commit) against
Debian LIGGGHTS 3.8.0 on small decks, runs interleaved, medians and spreads.

    python bench/startup.py [--rounds 5] [--before REF | --before-src DIR] [--only CASE ...]
                            [--cap STEPS] [--out bench/startup.md]

Cases (each in its own scratch folder, screen to /dev/null, log written as usual):
- tiny: the README demo (inputs/demo: 250 spheres, hertz + history, five plane walls) with
  `run 10` and a dump every 5 steps: almost only start-up;
- check: `pyliggghts --check` of the demo deck (pyliggghts only; no numba);
- demo: the README demo as it is (20 000 steps);
- the 5 tutorials of scripts/run_tutorials.py (newModels, cohesion, packing, insert_stream,
  mesh_tet) in their shortened form, every `run N` further capped at --cap steps (default
  500; 0: no cap), so start-up weighs in as it does for a user's first look at a deck;
- compute_com, hertz_headon: two tiny reference decks of inputs/ (5 and 2 spheres).

Each round runs every case once per program, the program order rotating from round to
round; one warm-up round first (not counted: it fills numba's and the parser's caches, and
compiles the earlier commit's kernels on its first run, which takes minutes). Wall time is
perf_counter around the process; CPU is its user + system time (getrusage of the child),
steadier on a shared machine. `--before REF` extracts `git archive REF src grammars` into
bench/.startup/<sha>/ (git-ignored; kept, with the numba cache its first run fills) and runs
it as the earlier version; `--before-src DIR` names a tree's src/ directly. Bytecode is
written (PYTHONDONTWRITEBYTECODE is removed from the environment), as a user's install has it.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SRC = ROOT / "src"
WORK = HERE / ".startup"

TUTORIALS = ("newModels", "cohesion", "packing", "insert_stream", "mesh_tet")
INPUT_DECKS = {"compute_com": "in.compute_com", "hertz_headon": "in.hertz_headon"}


def _tutorial_module():
    spec = importlib.util.spec_from_file_location("run_tutorials", ROOT / "scripts" / "run_tutorials.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def cap_runs(text: str, cap: int) -> str:
    """Every literal `run N` capped at N <= cap steps, and `run N upto` at cap steps past the
    runs before it (the tutorials run straight through: no loops)."""
    if cap <= 0:
        return text
    done = 0

    def capped(m: re.Match) -> str:
        nonlocal done
        n = int(m.group(2))
        if m.group(3):  # upto: a step number, not a count
            n = min(n, done + cap)
            done = max(done, n)
        else:
            n = min(n, cap)
            done += n
        return m.group(1) + str(n) + (m.group(3) or "")

    return re.sub(r"(?m)^(\s*run\s+)(\d+)(\s+upto)?", capped, text)


def prepare_cases(where: Path, cap: int, only: list[str] | None) -> dict[str, tuple[Path, bool]]:
    """case name -> (deck path, whether LIGGGHTS runs it too)."""
    cases: dict[str, tuple[Path, bool]] = {}

    def wanted(name: str) -> bool:
        return not only or name in only

    demo = ROOT / "inputs" / "demo"
    for name in ("tiny", "check", "demo"):
        if not wanted(name):
            continue
        folder = where / name
        shutil.copytree(demo, folder)
        deck = folder / "in.settle"
        if name == "tiny":
            text = deck.read_text().replace("run 20000", "run 10").replace("custom 4000", "custom 5")
            deck.write_text(text)
        cases[name] = (deck, name != "check")
    tut = _tutorial_module()
    for name in TUTORIALS:
        if not wanted(name):
            continue
        deck = tut.prepare(name, True, where / name)
        deck.write_text(cap_runs(deck.read_text(), cap))
        cases[name] = (deck, True)
    for name, deck_name in INPUT_DECKS.items():
        if not wanted(name):
            continue
        folder = where / name
        shutil.copytree(ROOT / "inputs" / name, folder)
        cases[name] = (folder / deck_name, True)
    return cases


def extract(ref: str) -> Path:
    """`git archive REF src grammars` under bench/.startup/<sha>/ (kept: its numba cache too)."""
    sha = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", ref], check=True,
                         capture_output=True, text=True).stdout.strip()
    target = WORK / sha
    if not (target / "src").is_dir():
        target.mkdir(parents=True, exist_ok=True)
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", sha, "src", "grammars"], check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(target)], input=archive, check=True)
    return target / "src"


def command(program: str, src: Path | None, deck: Path, check: bool) -> tuple[list[str], dict]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    if program == "liggghts":
        return ["liggghts", "-in", deck.name], env
    env["PYTHONPATH"] = str(src)
    argv = [sys.executable, "-m", "pyliggghts", "-progress", "no"]
    return argv + (["--check", deck.name] if check else ["-in", deck.name]), env


def timed(argv: list[str], env: dict, cwd: Path) -> tuple[float, float, int]:
    """(wall seconds, child CPU seconds, exit status) of one process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    rc = subprocess.run(argv, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, rc


def spread(values: list[float]) -> str:
    if not values:
        return "–"
    med = statistics.median(values)
    return f"{med:.2f} [{min(values):.2f}–{max(values):.2f}]"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--before", metavar="REF", help="an earlier commit to compare with (git archive)")
    parser.add_argument("--before-src", metavar="DIR", help="an earlier tree's src/ to compare with")
    parser.add_argument("--only", nargs="*", metavar="CASE")
    parser.add_argument("--cap", type=int, default=500, help="cap on every `run N` of the tutorials (0: none)")
    parser.add_argument("--out", default=str(HERE / "startup.md"))
    parser.add_argument("--no-liggghts", action="store_true")
    args = parser.parse_args(argv)
    cli_words = " ".join(sys.argv[1:] if argv is None else argv)

    programs: dict[str, Path | None] = {"pyliggghts": SRC}
    if args.before or args.before_src:
        label = f"pyliggghts {args.before}" if args.before else "pyliggghts before"
        programs = {label: extract(args.before) if args.before else Path(args.before_src).resolve(), **programs}
    if not args.no_liggghts and shutil.which("liggghts"):
        programs["liggghts"] = None
    names = list(programs)
    results: dict[tuple[str, str], list[tuple[float, float]]] = {}
    failures: list[str] = []
    started = time.time()
    with tempfile.TemporaryDirectory(prefix="startup-bench-") as tmp:
        cases = prepare_cases(Path(tmp), args.cap, args.only)
        for rnd in range(args.rounds + 1):
            order = names[rnd % len(names):] + names[: rnd % len(names)]
            for case, (deck, both) in cases.items():
                for program in order:
                    if program == "liggghts" and not both:
                        continue
                    argv, env = command("liggghts" if programs[program] is None else "py", programs[program],
                                        deck, case == "check")
                    wall, cpu, rc = timed(argv, env, deck.parent)
                    if rc != 0:
                        failures.append(f"{case} / {program}: exit {rc}")
                    if rnd > 0:  # round 0 warms the caches
                        results.setdefault((case, program), []).append((wall, cpu))
            print(f"round {rnd}/{args.rounds} done ({time.time() - started:.0f} s)", file=sys.stderr, flush=True)
    lines = [f"Command: `python bench/startup.py {cli_words}`  ",
             f"{args.rounds} interleaved rounds after one warm-up round, {os.cpu_count()} cores, "
             f"load average at the end {os.getloadavg()[0]:.2f}; total {time.time() - started:.0f} s.  ",
             "Median [min–max] seconds of the whole process: wall clock, then CPU (user + system).", "",
             "| case | " + " | ".join(f"{p} wall | {p} CPU" for p in names) + " |",
             "|---|" + "---|---|" * len(names)]
    for case in cases:
        cells = []
        for program in names:
            rows = results.get((case, program), [])
            cells += [spread([w for w, _ in rows]), spread([c for _, c in rows])]
        lines.append(f"| {case} | " + " | ".join(cells) + " |")
    if failures:
        lines += ["", "Failed runs: " + "; ".join(sorted(set(failures)))]
    text = "\n".join(lines) + "\n"
    Path(args.out).write_text(text)
    print(text)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
