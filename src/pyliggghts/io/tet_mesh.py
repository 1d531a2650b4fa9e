"""Reader for the tetrahedral meshes of `region mesh/tet`: legacy ASCII VTK unstructured grids.

It reads the file the way LIGGGHTS 3.8 does: lines ending in `&` continue on the next line, `#`
starts a comment, lines with no words are skipped (each one a note on the screen) and do not
count. Of the counted lines the first (the title) is ignored; then come `ASCII`,
`DATASET UNSTRUCTURED_GRID`, `POINTS n [type]` and the point coordinates (any multiple of
three per line), `CELLS n size` and one cell per line, `CELL_TYPES n` and one type per line.
Whatever follows (CELL_DATA, POINT_DATA, ...) is ignored. A cell is kept when its line has five
words (the count and four point indices) and its type is 10 (VTK_TETRA).

Where 3.8 would read past its arrays or silently take garbage (a count that does not match,
a word that is not a number, a point index out of range, a tetrahedron without four points,
the file ending inside a section) this reader stops with the file and line. Memory stays
bounded by the file: lines are capped and no declared count allocates more than the file
can hold.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass

import numpy as np

MAX_LINE_CHARS = 1 << 20
VTK_TETRA = "10"
_WHITESPACE = re.compile(r"[ \t\n\v\f\r]+")
_REAL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
_COUNT = re.compile(r"[+]?\d+")


class TetMeshFormatError(ValueError):
    """A mesh file this reader refuses; the message starts with file:line."""


@dataclass(frozen=True)
class TetMeshFile:
    """points float64[npoints, 3] as written; tets int64[ntet, 4] the point indices of the kept
    cells in file order; empty_lines the skipped empty lines; other_cells: did the file hold
    cells that are not tetrahedra (3.8 warns)."""

    points: np.ndarray
    tets: np.ndarray
    empty_lines: int
    other_cells: bool


def _strip_comment(text: str) -> str:
    """Text before the first `#` that is not inside single or double quotes."""
    quote = ""
    for k, ch in enumerate(text):
        if ch == "#" and not quote:
            return text[:k]
        if ch == quote:
            quote = ""
        elif not quote and ch in "\"'":
            quote = ch
    return text


def _logical_lines(fh, path: str):
    """(line number of the first physical line, words) per logical line, `&` joined."""
    number = 0
    while True:
        start, parts = number + 1, []
        while True:
            text = fh.readline(MAX_LINE_CHARS + 1)
            if len(text) > MAX_LINE_CHARS:
                raise TetMeshFormatError(f"{path}:{number + 1}: line longer than {MAX_LINE_CHARS} characters")
            if not text:
                if not parts:
                    return
                break
            number += 1
            body = text.rstrip(" \t\n\v\f\r")
            if text.endswith("\n") and body.endswith("&"):
                parts.append(body[:-1])
                continue
            parts.append(text)
            break
        words = [w for w in _WHITESPACE.split(_strip_comment("".join(parts))) if w]
        yield start, words


def _real(word: str, path: str, line: int) -> float:
    if not _REAL.fullmatch(word):
        raise TetMeshFormatError(f"{path}:{line}: '{word}' is not a number")
    return float(word)


def _count(words: list[str], k: int, what: str, path: str, line: int) -> int:
    if len(words) <= k or not _COUNT.fullmatch(words[k]):
        got = f"'{words[k]}'" if len(words) > k else "nothing"
        raise TetMeshFormatError(f"{path}:{line}: expected the number of {what} after '{words[0]}', got {got}")
    return int(words[k])


def _bounded(n: int, per_item: int, size: int, what: str, path: str, line: int) -> int:
    """Refuse a declared count the file is too short to hold (so nothing huge is allocated)."""
    if n * per_item > size:
        raise TetMeshFormatError(f"{path}:{line}: declares {n} {what}, more than a file of {size} bytes can hold")
    return n


def read_tet_mesh(path: str) -> TetMeshFile:
    """The points and tetrahedra of an ASCII legacy VTK unstructured grid (see module doc)."""
    try:
        size = os.path.getsize(path)
        fh = open(path, "r", encoding="latin-1", newline="")
    except OSError as exc:
        raise TetMeshFormatError(f"Cannot open mesh file {path}: {exc.strerror}") from None
    with fh:
        return _parse(_logical_lines(fh, path), path, size)


def _parse(lines, path: str, size: int) -> TetMeshFile:
    empty = 0
    counted = 0
    npoints = ncells = -1
    coords: list[float] = []
    cell_nodes: list[list[str] | None] = []
    cell_lines: list[int] = []
    types_seen = -1  # -1: the CELL_TYPES header not read yet
    tet_flags: list[bool] = []
    section, last = "header", 0
    for line, words in lines:
        if not words:
            empty += 1
            continue
        counted += 1
        last = line
        if counted == 1:
            continue
        if counted == 2:
            if words[0] != "ASCII":
                raise TetMeshFormatError(f"{path}:{line}: expected 'ASCII' (only ASCII VTK mesh files are read), "
                                         f"got '{words[0]}'")
            continue
        if counted == 3:
            if words[0] != "DATASET" or len(words) < 2 or words[1] != "UNSTRUCTURED_GRID":
                raise TetMeshFormatError(f"{path}:{line}: expected 'DATASET UNSTRUCTURED_GRID', "
                                         f"got '{' '.join(words[:2])}'")
            continue
        if counted == 4:
            if words[0] != "POINTS":
                raise TetMeshFormatError(f"{path}:{line}: expected the 'POINTS n type' section, got '{words[0]}'")
            npoints = _bounded(_count(words, 1, "points", path, line), 6, size, "points", path, line)
            if npoints == 0:
                raise TetMeshFormatError(f"{path}:{line}: the mesh has no points")
            section = "points"
            continue
        if section == "points":
            if len(words) % 3:
                raise TetMeshFormatError(f"{path}:{line}: expected 3 values for each point in the POINTS "
                                         f"section, got {len(words)} values")
            if len(coords) + len(words) > 3 * npoints:
                raise TetMeshFormatError(f"{path}:{line}: more than the {npoints} points the POINTS line declares")
            coords.extend(_real(w, path, line) for w in words)
            if len(coords) == 3 * npoints:
                section = "cells header"
            continue
        if section == "cells header":
            if words[0] != "CELLS":
                raise TetMeshFormatError(f"{path}:{line}: expected the 'CELLS n size' section after the "
                                         f"{npoints} points, got '{words[0]}'")
            ncells = _bounded(_count(words, 1, "cells", path, line), 2, size, "cells", path, line)
            if ncells == 0:
                raise TetMeshFormatError(f"{path}:{line}: VTK mesh file containing no tet cell")
            section = "cells"
            continue
        if section == "cells":
            # a cell with five words may be a tetrahedron; the cell types decide
            cell_nodes.append(words[1:] if len(words) == 5 else None)
            cell_lines.append(line)
            if len(cell_nodes) == ncells:
                section = "types header"
            continue
        if section == "types header":
            if words[0] != "CELL_TYPES":
                raise TetMeshFormatError(f"{path}:{line}: expected the 'CELL_TYPES n' section after the "
                                         f"{ncells} cells, got '{words[0]}'")
            if _count(words, 1, "cell types", path, line) != ncells:
                raise TetMeshFormatError(f"{path}:{line}: CELL_TYPES declares {words[1]} cells, CELLS {ncells}")
            section, types_seen = "types", 0
            continue
        if section == "types":
            if len(words) != 1:
                raise TetMeshFormatError(f"{path}:{line}: expected one cell type per line (LIGGGHTS 3.8 reads "
                                         f"one per line), got {len(words)} words")
            is_tet = words[0] == VTK_TETRA
            if is_tet:
                where = cell_lines[types_seen]
                if cell_nodes[types_seen] is None:
                    raise TetMeshFormatError(f"{path}:{where}: cell {types_seen} has type 10 (tetrahedron, "
                                             f"line {line}) but not 4 point indices")
                cell_nodes[types_seen] = [_index(w, npoints, path, where) for w in cell_nodes[types_seen]]
            tet_flags.append(is_tet)
            types_seen += 1
            if types_seen == ncells:
                section = "done"
            continue
    if section != "done":
        missing = _missing(section, len(coords) // 3, npoints, len(cell_nodes), ncells, types_seen)
        raise TetMeshFormatError(f"{path}:{last}: the file ends before {missing}")
    points = np.array(coords, dtype=np.float64).reshape(npoints, 3)
    kept = [nodes for nodes, tet in zip(cell_nodes, tet_flags) if tet]
    tets = np.array(kept, dtype=np.int64).reshape(-1, 4)
    return TetMeshFile(points, tets, empty, not all(tet_flags))


def _index(word: str, npoints: int, path: str, line: int) -> int:
    if not _COUNT.fullmatch(word) or int(word) >= npoints:
        raise TetMeshFormatError(f"{path}:{line}: point index '{word}' is not one of the {npoints} points (0..{npoints - 1})")
    return int(word)


def _missing(section: str, points: int, npoints: int, cells: int, ncells: int, types: int) -> str:
    return {
        "header": "the 'POINTS' section",
        "points": f"all points are read ({points} of {npoints})",
        "cells header": "the 'CELLS' section",
        "cells": f"all cells are read ({cells} of {ncells})",
        "types header": "the 'CELL_TYPES' section",
        "types": f"all cell types are read ({types} of {ncells})",
    }[section]
