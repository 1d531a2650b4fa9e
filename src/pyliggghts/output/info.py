"""The text of the `info` command (LIGGGHTS 3.8's layout) from plain descriptions of the
deck's objects; the interpreter gathers them (interp/outputs.py)."""

from __future__ import annotations

import time

BANNER = "\nInfo-Info-Info-Info-Info-Info-Info-Info-Info-Info-Info\n"
SECTIONS = ("communication", "computes", "dumps", "fixes", "groups", "regions", "config", "time",
            "variables", "system")


def section_of(word: str) -> str | None:
    """3.8 matches a flag by its first 3 letters (4 for communication and computes)."""
    if word.startswith("all"):
        return "all"
    for name in SECTIONS:
        size = 4 if name in ("communication", "computes") else 3
        if word[:size] == name[:size] and len(word) >= size:
            return name
    return None


def info_text(wanted: set[str], data: dict) -> str:
    out = [BANNER, "Printed on %s\n" % time.ctime()]
    if "system" in wanted:
        s = data["system"]
        out.append(f"\nSystem information:\nUnits      = {s['units']}\nAtom style = {s['atom_style']}\n"
                   f"Atom map   = array\nAtoms = {s['natoms']},  types = {s['ntypes']},  style = {s['pair_style']}\n"
                   "Kspace style = none\n")
        if s["box"] is None:
            out.append("\nBox has not yet been created\n")
        else:
            lo, hi, bounds = s["box"]
            out.append(f"\nDimensions = {s['dimension']}\nOrthogonal box = %g x %g x %g\n"
                       % tuple(h - l for l, h in zip(lo, hi)))
            out.append("Boundaries = " + " ".join(f"{a},{b}" for a, b in bounds) + "\n")
            for axis, l, h in zip("XYZ", lo, hi):
                out.append(f"{axis}lo, zhi = %g, %g\n" % (l, h))
    if "groups" in wanted:
        out.append("\nGroup information:\n" + "".join("Group[%2d]: %s \n" % (b, g) for g, b in data["groups"]))
    if "regions" in wanted:
        out.append("\nRegion information:\n" + "".join("Region[%3d]: %s,  style = %s,  side = %s\n" % (k, *r)
                                                        for k, r in enumerate(data["regions"])))
    if "computes" in wanted:
        out.append("\nCompute information:\n" + "".join("Compute[%3d]: %s,  style = %s,  group = %s\n" % (k, *c)
                                                         for k, c in enumerate(data["computes"])))
    if "dumps" in wanted:
        out.append("\nDump information:\n" + "".join(
            "Dump[%3d]: %s,  file = %s,  style = %s,  group = %s,  every = %s\n" % (k, *d)
            for k, d in enumerate(data["dumps"])))
    if "fixes" in wanted:
        out.append("\nFix information:\n" + "".join("Fix[%3d]: %s,  style = %s,  group = %s\n" % (k, *f)
                                                     for k, f in enumerate(data["fixes"])))
    if "variables" in wanted:
        out.append("\nVariable information:\n" + "".join(
            "Variable[%3d]: %-10s  style = %-10s  def = %s\n" % (k, *v) for k, v in enumerate(data["variables"])))
    if "time" in wanted:
        out.append("\nTotal time information (MPI rank 0):\n  CPU time: %s\n  Wall time: %s\n" % data["time"])
    out.append(BANNER + "\n")
    return "".join(out)
