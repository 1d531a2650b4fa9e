"""A small valid 2-type deck and helpers to break it one line at a time."""

from __future__ import annotations

from pyliggghts.checker import analyse

# line numbers are part of the golden messages: keep this deck stable
BASE_DECK = """\
units si
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 2 reg
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6 1.e7
fix m2 all property/global poissonsRatio peratomtype 0.45 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.7 0.7 0.9
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.3 0.3 0.4
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-6
fix wall all wall/gran model hertz tangential history primitive type 2 zplane 0.0
create_atoms 1 single 0 0 0.05 units box
set atom 1 diameter 0.01 density 2500
fix integr all nve/sphere
run 100
"""


def deck(replace: dict[int, str] | None = None, append: str = "") -> str:
    """BASE_DECK with line N (1-based) replaced by replace[N] (one line, numbering kept)."""
    lines = BASE_DECK.splitlines()
    for number, text in (replace or {}).items():
        assert "\n" not in text
        lines[number - 1] = text
    return "\n".join(lines) + "\n" + append


def errors(text: str, name: str = "in.bad", variables=None) -> list[str]:
    """'file:line:col: error: message' for every diagnostic of a deck given as text."""
    report = analyse(name, variables, text=text)
    return [f"{d.span}: {d.severity}: {d.message}" if d.span else f"{d.severity}: {d.message}"
            for d in report.diagnostics]
