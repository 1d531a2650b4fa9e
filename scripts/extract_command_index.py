#!/usr/bin/env python3
"""Write tests/interp/data/liggghts_index.txt: every name LIGGGHTS 3.8's manual indexes.

Sources (the Debian package's manual, /usr/share/doc/liggghts/doc):
  Section_commands.txt  the list of all commands and the style tables below it
                        (bond_style, compute, dump, fix, pair_style);
  dump.txt              the styles of the dump command's syntax line;
  region.txt            the styles of the region command's syntax line;
  atom_style.txt        the styles of the atom_style command's syntax line.

Output: one `kind name` line per name (kind: command, bond_style, compute, dump, fix,
pair_style, region, atom_style), sorted, each once. tests/interp/test_command_index.py reads it.

Usage (from the repository root):  python scripts/extract_command_index.py [--doc DIR]
"""

from __future__ import annotations

import argparse
import gzip
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parent.parent
OUT = ROOT / "tests" / "interp" / "data" / "liggghts_index.txt"
DOC = pathlib.Path("/usr/share/doc/liggghts/doc")

# the headings of Section_commands' tables and the kind of name each lists
TABLES = {"List of all commands": "command", "bond_style potentials": "bond_style",
          "compute styles": "compute", "dump styles": "dump", "fix styles": "fix",
          "pair_style potentials": "pair_style"}
LINK = re.compile(r'"([^"]+)"_\S+?\.html')
BRACED = re.compile(r"\{([^}]+)\}")


def read_page(doc: pathlib.Path, name: str) -> str:
    """A manual page's txt source (gzipped or not)."""
    plain = doc / f"{name}.txt"
    if plain.exists():
        return plain.read_text(errors="replace")
    return gzip.open(doc / f"{name}.txt.gz", "rt", errors="replace").read()


def table_names(text: str) -> list[tuple[str, str]]:
    """(kind, name) for each linked name in the tables of Section_commands."""
    found, kind = [], None
    for line in text.splitlines():
        heading = next((k for title, k in TABLES.items() if title in line and ":h4" in line), None)
        if heading is not None:
            kind = heading
            continue
        if kind is None or not line.startswith('"'):
            continue
        found += [(kind, name) for name in LINK.findall(line)]
        if ":tb(" in line:  # the table's last entry
            kind = None
    return found


def syntax_styles(text: str, command: str) -> list[str]:
    """The {styles} of a page's `style = {a} or {b} ...` syntax line (continued lines joined)."""
    joined = re.sub(r"\\\s*\n\s*", " ", text)
    line = next(l for l in joined.splitlines() if l.strip().startswith("style = {"))
    return BRACED.findall(line.split(":", 1)[0] if line.rstrip().endswith((":l", ":ul")) else line)


def index_entries(doc: pathlib.Path) -> list[tuple[str, str]]:
    entries = table_names(read_page(doc, "Section_commands"))
    for page, kind in (("dump", "dump"), ("region", "region"), ("atom_style", "atom_style")):
        entries += [(kind, name) for name in syntax_styles(read_page(doc, page), kind)]
    return sorted(set(entries))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--doc", type=pathlib.Path, default=DOC)
    args = parser.parse_args()
    entries = index_entries(args.doc)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("".join(f"{kind} {name}\n" for kind, name in entries))
    print(f"{OUT.relative_to(ROOT)}: {len(entries)} names")


if __name__ == "__main__":
    main()
