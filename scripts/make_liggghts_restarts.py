#!/usr/bin/env python3
"""Write the LIGGGHTS-made restart files the read_restart cases continue from.

Each entry of CASES is a case folder inputs/<case>/ holding a deck `gen.<case>` that LIGGGHTS
3.8 runs (in a scratch copy, with the extra inputs listed) to write the restart file (and a
`write_data` file at the same step, which tests/io/test_liggghts_restart.py compares the reader
with). The files it writes are copied back: the restart file next to the deck that reads it,
the data file under tests/io/data/.

    python scripts/make_liggghts_restarts.py [case ...]
    python scripts/make_references.py <case>          # then the continuation's reference
"""

from __future__ import annotations

import argparse
import pathlib
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
INPUTS = ROOT / "inputs"
TEST_DATA = ROOT / "tests" / "io" / "data"

# case -> (extra inputs: scratch name -> source, restart file, data file)
CASES = {
    "restart_liggghts_walls": ({"data.rs": "inputs/many_mixed_options/data.many_mixed_options"},
                               "restart.walls", "data.walls_3000"),
    "restart_liggghts_midrun": ({"data.rs": "inputs/many_mixed_options/data.many_mixed_options"},
                                "midrun.2000", None),
    "restart_liggghts_pack_every": ({}, "restart.pack", None),
    "restart_liggghts_pack_once": ({}, "restart.pack", None),
    "restart_liggghts_mesh": ({}, "restart.mesh", None),
    "restart_liggghts_two_procs": ({"data.rs": "inputs/many_mixed_options/data.many_mixed_options"},
                                   "restart.two_procs", None),
}
# cases whose restart file LIGGGHTS writes on several MPI processes
PROCESSES = {"restart_liggghts_two_procs": 2}


def make(case: str) -> None:
    extras, restart, data = CASES[case]
    with tempfile.TemporaryDirectory() as tmp:
        work = pathlib.Path(tmp)
        shutil.copytree(INPUTS / case, work, dirs_exist_ok=True)
        for name, source in extras.items():
            shutil.copy(ROOT / source, work / name)
        command = ["liggghts", "-in", f"gen.{case}"]
        if case in PROCESSES:
            command = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(PROCESSES[case])] + command
        subprocess.run(command, cwd=work, check=True, stdout=subprocess.DEVNULL)
        shutil.copy(work / restart, INPUTS / case / restart)
        if data:
            TEST_DATA.mkdir(parents=True, exist_ok=True)
            shutil.copy(work / data, TEST_DATA / data)
        print(f"{case}: {restart} ({(work / restart).stat().st_size} bytes)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cases", nargs="*")
    args = ap.parse_args(argv)
    for case in args.cases or sorted(CASES):
        make(case)
    return 0


if __name__ == "__main__":
    sys.exit(main())
