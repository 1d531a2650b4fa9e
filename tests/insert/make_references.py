"""Regenerate tests/insert/data/dump.<name> with Debian's liggghts (not a test).

    PYTHONPATH=src python tests/insert/make_references.py [name ...]

Each deck's dumps are written in a scratch directory. A dump with `dump_modify ... every v_nd`
keeps all its frames but step 0; any other dump keeps only its last frame (the insertion
step of a short `run`). The kept frames, in step order, become dump.<name>.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from pathlib import Path

DATA = Path(__file__).parent / "data"


def frames(path: Path) -> list[tuple[int, str]]:
    parts = [p for p in path.read_text().split("ITEM: TIMESTEP\n") if p]
    return [(int(p.split("\n", 1)[0]), "ITEM: TIMESTEP\n" + p) for p in parts]


def make(name: str) -> str:
    deck = (DATA / f"in.{name}").read_text()
    dumps = re.findall(r"^dump\s+(\S+)\s+\S+\s+custom\s+\S+\s+(\S+)", deck, flags=re.M)
    every = set(re.findall(r"^dump_modify\s+(\S+)\s.*\bevery\s+v_", deck, flags=re.M))
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / f"in.{name}").write_text(deck)
        subprocess.run(["liggghts", "-in", f"in.{name}", "-log", "none"], cwd=tmp, check=True,
                       capture_output=True, timeout=600)
        kept = []
        for dump_id, file in dumps:
            fr = [f for f in frames(Path(tmp) / file) if f[0] != 0]
            kept += fr if dump_id in every else fr[-1:]
    return "".join(text for _, text in sorted(kept, key=lambda f: f[0]))


if __name__ == "__main__":
    names = sys.argv[1:] or sorted(p.name[3:] for p in DATA.glob("in.*"))
    for name in names:
        (DATA / f"dump.{name}").write_text(make(name))
        print("wrote", DATA / f"dump.{name}")
