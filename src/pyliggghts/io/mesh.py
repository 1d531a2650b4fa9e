"""Triangle-mesh files as `fix mesh/surface file F` reads them in LIGGGHTS 3.8: ASCII STL,
binary STL and the legacy ASCII VTK unstructured grid.

The format follows the name: it must end in `stl`/`STL` or `vtk`/`VTK`. An STL file is ASCII
when the first word of its first line is `solid`, binary otherwise (a first line with no word
at all, e.g. blank or a `#` comment, counts as ASCII).

Lines are read as 3.8 reads its input files: a line ending in `&` goes on with the next one,
`#` starts a comment (outside quotes), quotes group words, blank lines are skipped but counted.
The number 3.8 keeps with each triangle (`MeshFile.line`) is its logical line count: the line
of the `facet` word (ASCII STL), the line of the cell (VTK), or the 1-based facet index
(binary STL). Messages give the physical line of the file.

ASCII STL: file normals are ignored; unknown words are skipped, as in 3.8 (`color ...`); each
vertex is a decimal number converted to the nearest double (as atof). Where 3.8 reads a
number from the start of a malformed word (`0.3abc` → 0.3) or reads nothing (`abc` → 0), this
reader stops with an error instead, as it does for a vertex with fewer than three numbers
(3.8 crashes) and for non-finite coordinates.

Binary STL: 80-byte header, uint32 count, then per facet 12 float32 (normal, 3 vertices) and
a uint16; the vertices are widened to double. Bytes after the counted facets are ignored; a
count of 0 or one the file is too short for is an error (3.8 reads on past the end and stops).

VTK: 3.8's reader counts the non-blank lines and, because `# vtk DataFile ...` is a comment
for it, expects `ASCII` on the third of them and the single (quoted) word
`"DATASET UNSTRUCTURED_GRID"` on the fourth; a standard legacy file therefore fails with
"Expecting ASCII VTK mesh file". Then POINTS (n lines of 3 numbers), CELLS (one line per
cell; a line of 4 words is a triangle of its last 3), CELL_TYPES (type 5 keeps the cell).

Triangles with repeated vertices are kept here; the mesh builder drops them.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass

import numpy as np

WHITESPACE = " \t\n\v\f\r"
STL_HEADER_BYTES = 80
STL_RECORD = np.dtype([("normal", "<f4", (3,)), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])
VTK_TRIANGLE = "5"

_DECIMAL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
_HEX = re.compile(r"[+-]?0[xX]([0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)([pP][+-]?\d+)?")
_INTEGER = re.compile(r"[+-]?\d+")
# characters that need the full word splitter (str.split also splits on these latin-1 spaces)
_SPECIAL = re.compile("[#\"'\x1c-\x1f\x85\xa0]")


class MeshFileError(Exception):
    """A mesh file that cannot be read: its path, the 1-based line (None where there is no
    line: a missing file, a binary STL) and the message, formatted 'path:line: message'."""

    def __init__(self, path: str, line: int | None, message: str):
        self.path = path
        self.line = line
        self.reason = message
        super().__init__(f"{path}:{line}: {message}" if line is not None else f"{path}: {message}")


@dataclass
class MeshFile:
    """The triangles of one mesh file in file order: triangles[t, k] is node k of triangle t,
    line[t] the number 3.8 keeps with it (see the module text)."""

    path: str
    format: str  # 'stl-ascii' | 'stl-binary' | 'vtk'
    triangles: np.ndarray  # float64[n, 3, 3]
    line: np.ndarray  # int64[n]

    @property
    def n(self) -> int:
        return len(self.triangles)


# ---- lines and words as 3.8's input reader forms them ------------------------------------


def logical_lines(text: str):
    """(physical line number, text) of each line, `&` continuations joined (the number is that
    of the line's first physical line). A last line without a newline is taken as it is."""
    pos, physical, end = 0, 0, len(text)
    while pos < end:
        first = physical + 1
        parts = []
        while True:
            newline = text.find("\n", pos)
            if newline < 0:
                parts.append(text[pos:])
                physical += 1
                pos = end
                break
            physical += 1
            piece = text[pos:newline].rstrip(WHITESPACE)
            pos = newline + 1
            if piece.endswith("&"):
                if pos >= end:  # nothing to join: 3.8 keeps the '&'
                    parts.append(piece)
                    break
                parts.append(piece[:-1])
                continue
            parts.append(piece)
            break
        yield first, "".join(parts)


def _strip_comment(text: str) -> str:
    quote = ""
    for i, ch in enumerate(text):
        if ch == "#" and not quote:
            return text[:i]
        if ch == quote:
            quote = ""
        elif ch in "\"'":
            quote = ch
    return text


def split_words(text: str) -> list[str]:
    """The words of one line: comment stripped, quoted text one word (ValueError with 3.8's
    message for an unbalanced quote or a quote not followed by whitespace)."""
    if not _SPECIAL.search(text):
        return text.split()  # no comment, no quote, only C whitespace: the common case
    text = _strip_comment(text)
    words, pos, end = [], 0, len(text)
    while pos < end:
        while pos < end and text[pos] in WHITESPACE:
            pos += 1
        if pos >= end:
            break
        if text[pos] in "\"'":
            stop = text.find(text[pos], pos + 1)
            if stop < 0:
                raise ValueError("Unbalanced quotes in input line")
            if stop + 1 < end and text[stop + 1] not in WHITESPACE:
                raise ValueError("Input line quote not followed by whitespace")
            words.append(text[pos + 1:stop])
        else:
            stop = pos
            while stop < end and text[stop] not in WHITESPACE:
                stop += 1
            words.append(text[pos:stop])
        pos = stop + 1
    return words


def parse_number(word: str) -> float | None:
    """A whole word as a decimal (or C hex) number, rounded to the nearest double; None if the
    word is not entirely a number. Infinite and NaN words are numbers here (checked later)."""
    if _DECIMAL.fullmatch(word):
        return float(word)
    if _HEX.fullmatch(word):
        sign = -1.0 if word[0] == "-" else 1.0
        return sign * float.fromhex(word.lstrip("+-"))
    if word.lower().lstrip("+-") in ("inf", "infinity", "nan"):
        return float(word)
    return None


class _Reader:
    """Line-by-line reading of one text mesh file, with errors naming path and line."""

    def __init__(self, path: str, text: str):
        self.path = path
        self.lines = logical_lines(text)
        self.physical = 0

    def __iter__(self):
        count = 0
        for physical, text in self.lines:
            count += 1
            self.physical = physical
            try:
                words = split_words(text)
            except ValueError as exc:
                raise self.error(str(exc)) from None
            yield count, words, text

    def error(self, message: str) -> MeshFileError:
        return MeshFileError(self.path, self.physical, message)

    def coordinates(self, words: list[str], text: str) -> list[float]:
        values = []
        for word in words:
            value = parse_number(word)
            if value is None:
                raise self.error(f"'{word}' is not a number in '{text.strip()}' (LIGGGHTS 3.8 would read "
                                 f"{_atof_reading(word)} from it)")
            if not math.isfinite(value):
                raise self.error(f"non-finite coordinate '{word}' in '{text.strip()}'")
            values.append(value)
        return values


def _atof_reading(word: str) -> str:
    match = _DECIMAL.match(word)
    return repr(float(match.group(0))) if match else "0"


# ---- STL ------------------------------------------------------------------------------------


def _first_word(data: bytes) -> str | None:
    """The first word of the first line as 3.8 sees it (the line ends at a newline or at a NUL
    byte, since 3.8 reads it as a C string); None for a line with no word."""
    newline = data.find(b"\n")
    first = data[: newline if newline >= 0 else len(data)]
    nul = first.find(b"\0")
    if nul >= 0:
        first = first[:nul]
    try:
        words = split_words(first.decode("latin-1"))
    except ValueError:
        return "solid"  # a quote problem: the ASCII reader reports it with its line
    return words[0] if words else None


def _read_stl_ascii(path: str, data: bytes) -> MeshFile:
    if b"\0" in data:
        raise MeshFileError(path, None, "holds NUL bytes, so it is binary STL, but its first line has the "
                            "word 'solid' or no word at all: LIGGGHTS 3.8 reads such a file as ASCII STL "
                            "and finds no triangles (a binary STL header must begin with another word)")
    reader = _Reader(path, data.decode("latin-1"))
    triangles: list[list[float]] = []
    lines: list[int] = []
    in_solid = in_facet = in_loop = False
    vertices: list[list[float]] = []
    facet_line = 0
    skipped: list[str] = []  # words 3.8 ignores inside the current facet
    for count, words, text in reader:
        if not words:
            continue
        key = words[0]
        if key == "solid":
            if in_solid:
                raise reader.error("Corrupt or unknown STL file: New solid object begins without closing "
                                   "prior solid object.")
            in_solid = True
        elif key == "endsolid":
            if not in_solid:
                raise reader.error("Corrupt or unknown STL file: End of solid object found, but no begin.")
            in_solid = False
        elif key == "facet":
            if in_facet:
                raise reader.error("Corrupt or unknown STL file: New facet begins without closing prior facet.")
            if not in_solid:
                raise reader.error("Corrupt or unknown STL file: New facet begins outside solid object.")
            if len(words) < 2 or words[1] != "normal":
                raise reader.error("Corrupt or unknown STL file: Facet normal not defined.")
            in_facet, facet_line, skipped = True, count, []
        elif key == "endfacet":
            if not in_facet:
                raise reader.error("Corrupt or unknown STL file: End of facet found, but no begin.")
            in_facet = False
            if len(vertices) != 3:
                hint = f" (ignored: {', '.join(repr(s) for s in skipped)})" if skipped else ""
                raise reader.error("Corrupt or unknown STL file: Number of vertices not equal to three "
                                   f"(no triangle): {len(vertices)} vertices{hint}")
            triangles.append(vertices[0] + vertices[1] + vertices[2])
            lines.append(facet_line)
        elif key == "outer":
            if in_loop:
                raise reader.error("Corrupt or unknown STL file: New outer loop begins without closing prior "
                                   "outer loop.")
            if not in_facet:
                raise reader.error("Corrupt or unknown STL file: New outer loop begins outside facet.")
            in_loop, vertices = True, []
        elif key == "endloop":
            if not in_loop:
                raise reader.error("Corrupt or unknown STL file: End of outer loop found, but no begin.")
            in_loop = False
        elif key == "vertex":
            if not in_loop:
                raise reader.error("Corrupt or unknown STL file: Vertex found outside a loop.")
            if len(words) < 4:
                raise reader.error(f"expected 'vertex x y z', got '{text.strip()}'")
            if len(vertices) == 3:
                raise reader.error("Corrupt or unknown STL file: Can not have more than 3 vertices in a facet "
                                   "(only triangular meshes supported).")
            vertices.append(reader.coordinates(words[1:4], text))
        elif in_facet:
            skipped.append(text.strip())
    if not triangles:
        raise MeshFileError(path, None, "no triangles in the file (LIGGGHTS 3.8 stops with 'Mesh error - root "
                            "causes: (a) mesh empty ...')")
    return MeshFile(path, "stl-ascii", np.array(triangles, dtype=np.float64).reshape(-1, 3, 3),
                    np.array(lines, dtype=np.int64))


def _read_stl_binary(path: str, data: bytes, first_word: str) -> MeshFile:
    why = f" (read as binary STL: the first word, '{first_word[:40]}', is not 'solid')"
    header = STL_HEADER_BYTES + 4
    if len(data) < header:
        raise MeshFileError(path, None, f"shorter than the {header}-byte header of a binary STL: {len(data)} bytes"
                            + why)
    count = int(np.frombuffer(data, "<u4", 1, STL_HEADER_BYTES)[0])
    room = (len(data) - header) // STL_RECORD.itemsize
    if count == 0:
        raise MeshFileError(path, None, "binary STL with a facet count of 0 (LIGGGHTS 3.8 stops with 'Corrupt "
                            "STL file: Error in reading binary STL file.')" + why)
    if count > room:
        raise MeshFileError(path, None, f"binary STL header says {count} facets but the file ({len(data)} bytes) "
                            f"holds {room}: Corrupt STL file: Error in reading binary STL file." + why)
    records = np.frombuffer(data, STL_RECORD, count, header)
    triangles = records["vertices"].astype(np.float64)
    bad = ~np.isfinite(triangles).reshape(count, 9).all(axis=1)
    if bad.any():
        facet = int(np.argmax(bad)) + 1
        raise MeshFileError(path, None, f"binary STL facet {facet} has a non-finite coordinate")
    return MeshFile(path, "stl-binary", triangles, np.arange(1, count + 1, dtype=np.int64))


# ---- VTK ------------------------------------------------------------------------------------


def _count(reader: _Reader, words: list[str], section: str) -> int:
    if len(words) < 2 or not _INTEGER.fullmatch(words[1]) or int(words[1]) < 0:
        raise reader.error(f"'{section}' needs a count: '{section} n ...'")
    return int(words[1])


def _read_vtk(path: str, data: bytes) -> MeshFile:
    reader = _Reader(path, data.decode("latin-1"))
    points: list[list[float]] = []
    cells: list[tuple[int, int, int] | None] = []
    cell_lines: list[int] = []
    npoints = ncells = -1
    nonblank = 0
    typed = 0  # cells whose type line was read
    for count, words, text in reader:
        if not words:
            continue
        nonblank += 1
        if nonblank < 3:
            continue
        if nonblank == 3:
            if words[0] != "ASCII":
                raise reader.error("Expecting ASCII VTK mesh file, cannot continue (LIGGGHTS 3.8 takes "
                                   "'# vtk DataFile ...' for a comment and wants 'ASCII' on the third non-blank line)")
        elif nonblank == 4:
            if words[0] != "DATASET UNSTRUCTURED_GRID":
                raise reader.error("Expecting ASCII VTK unstructured grid mesh file, cannot continue (LIGGGHTS "
                                   "3.8 compares the first word with 'DATASET UNSTRUCTURED_GRID', so it must be "
                                   "quoted)")
        elif nonblank == 5:
            if words[0] != "POINTS":
                raise reader.error("Expecting 'POINTS' section in ASCII VTK mesh file, cannot continue")
            npoints = _count(reader, words, "POINTS")
        elif nonblank <= 5 + npoints:
            if len(words) != 3:
                raise reader.error("Expecting 3 values for each point in 'POINTS' section of ASCII VTK mesh "
                                   "file, cannot continue")
            points.append(reader.coordinates(words, text))
        elif nonblank == 6 + npoints:
            if words[0] != "CELLS":
                raise reader.error("Expecting 'CELLS' section in ASCII VTK mesh file, cannot continue")
            ncells = _count(reader, words, "CELLS")
        elif nonblank <= 6 + npoints + ncells:
            cell = None
            if len(words) == 4:
                if not all(_INTEGER.fullmatch(w) for w in words[1:]):
                    raise reader.error(f"cell point indices must be integers: '{text.strip()}'")
                cell = tuple(int(w) for w in words[1:])
                if not all(0 <= k < npoints for k in cell):
                    raise reader.error(f"cell point index outside 0..{npoints - 1}: '{text.strip()}'")
            cells.append(cell)
            cell_lines.append(count)
        elif nonblank == 7 + npoints + ncells:
            if words[0] != "CELL_TYPES":
                raise reader.error("Expecting 'CELL_TYPES' section in ASCII VTK mesh file, cannot continue")
            if _count(reader, words, "CELL_TYPES") != ncells:
                raise reader.error("Inconsistency in 'CELL_TYPES' section in ASCII VTK mesh file, cannot continue")
        elif nonblank <= 7 + npoints + 2 * ncells:
            if words[0] != VTK_TRIANGLE:
                cells[typed] = None
            typed += 1
    if npoints >= 0 and len(points) < npoints:
        raise MeshFileError(path, None, f"the file ends inside POINTS: {len(points)} of {npoints} points")
    if ncells >= 0 and len(cells) < ncells:
        raise MeshFileError(path, None, f"the file ends inside CELLS: {len(cells)} of {ncells} cells")
    # cells without a type line (the file ends early) stay, as in 3.8
    keep = [k for k, c in enumerate(cells) if c is not None]
    if not keep:
        raise MeshFileError(path, None, "no triangles (cells of type 5 with 3 points) in the file")
    xyz = np.array(points, dtype=np.float64).reshape(-1, 3)
    index = np.array([cells[k] for k in keep], dtype=np.int64)
    return MeshFile(path, "vtk", xyz[index], np.array([cell_lines[k] for k in keep], dtype=np.int64))


# ---- entry ----------------------------------------------------------------------------------


def mesh_format(path: str) -> str:
    """'stl' or 'vtk' from the name's last 3 characters, as 3.8 decides (MeshFileError else)."""
    if len(path) < 5:
        raise MeshFileError(path, None, "Illegal command, file name too short for input of triangular mesh")
    ext = path[-3:]
    if ext in ("stl", "STL"):
        return "stl"
    if ext in ("vtk", "VTK"):
        return "vtk"
    raise MeshFileError(path, None, "Illegal command, need either an STL file or a VTK file as input for "
                        "triangular mesh.")


def read_mesh_file(path) -> MeshFile:
    """The triangles of an STL (ASCII or binary) or VTK mesh file; MeshFileError for anything
    3.8 refuses or this reader cannot read. Memory stays proportional to the file size."""
    path = os.fspath(path)
    if len(path) < 5:
        mesh_format(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except FileNotFoundError:
        raise MeshFileError(path, None, f"Cannot open mesh file {path}: file not found") from None
    except OSError as exc:
        raise MeshFileError(path, None, f"Cannot open mesh file {path}: {exc.strerror or exc}") from None
    kind = mesh_format(path)
    if kind == "vtk":
        return _read_vtk(path, data)
    if not data:
        raise MeshFileError(path, None, "empty file (LIGGGHTS 3.8 stops with 'Mesh error - root causes: (a) mesh "
                            "empty ...')")
    first = _first_word(data)
    if first is not None and first != "solid":
        return _read_stl_binary(path, data, first)
    return _read_stl_ascii(path, data)
