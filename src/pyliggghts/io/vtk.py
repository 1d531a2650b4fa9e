"""Reader for the particle files of `dump custom/vtk`: legacy ASCII `.vtk` (POLYDATA with one
FIELD of point arrays, VTK versions 4.2 and 5.1, plain or .gz) and the XML forms (.vtp, .vtu and
the parallel .pvtp/.pvtu with their pieces, the .vtm of dump custom/vtm; ASCII, base64 binary,
zlib-compressed binary).

`read_vtk_particles(path)` gives the points (float64[n, 3], from the float32 values of the file)
and the point arrays by column name, the regrouped triples split back into dump columns
(`v` → vx vy vz, `i` → ix iy iz; other 3-component arrays → name[1] name[2] name[3]).
"""

from __future__ import annotations

import base64
import binascii
import gzip
import os
import zlib
from xml.etree import ElementTree

import numpy as np

_TRIPLES = {"i": ("ix", "iy", "iz"), "v": ("vx", "vy", "vz"), "f": ("fx", "fy", "fz"),
            "omega": ("omegax", "omegay", "omegaz"), "angmom": ("angmomx", "angmomy", "angmomz"),
            "tq": ("tqx", "tqy", "tqz")}
MAX_LINE_CHARS = 1 << 20


class VtkFormatError(ValueError):
    """A particle VTK file this reader cannot read; the message names the file (and line)."""


def column_names(name: str, components: int) -> list[str]:
    if components == 1:
        return [name]
    if components == 3 and name in _TRIPLES:
        return list(_TRIPLES[name])
    return [f"{name}[{k + 1}]" for k in range(components)]


XML_SUFFIXES = (".vtp", ".vtu", ".pvtp", ".pvtu", ".vtm")


def is_vtk(path: str) -> bool:
    return path.endswith((".vtk", ".vtk.gz") + XML_SUFFIXES)


def read_vtk_particles(path: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(points float64[n, 3], {column: float64[n]}) of one custom/vtk particle file."""
    opener = gzip.open if path.endswith(".gz") else open
    try:
        if path.endswith(XML_SUFFIXES):
            return _read_xml(path)
        with opener(path, "rb") as fh:
            head = b"".join(fh.readline(MAX_LINE_CHARS) for _ in range(3))
        if head.splitlines()[2:3] == [b"BINARY"]:
            with opener(path, "rb") as fh:
                return _read_legacy_binary(fh.read(), path)
    except VtkFormatError:
        raise
    except (ValueError, IndexError, KeyError, TypeError, AttributeError) as exc:  # a damaged header or count
        raise VtkFormatError(f"{path}: damaged VTK file ({type(exc).__name__}: {exc})") from None
    with opener(path, "rt", encoding="latin-1") as fh:
        return _read_legacy(_Tokens(fh, path))


class _Tokens:
    """Whitespace-separated words of a file, read line by line (lines are bounded)."""

    def __init__(self, fh, path: str):
        self.fh, self.path, self.line, self._words = fh, path, 0, []

    def header_line(self) -> str:
        """The next whole line (the first lines of the file are not word lists)."""
        self.line += 1
        text = self.fh.readline(MAX_LINE_CHARS + 1)
        if len(text) > MAX_LINE_CHARS:
            raise VtkFormatError(f"{self.path}:{self.line}: line longer than {MAX_LINE_CHARS} characters")
        return text.rstrip("\r\n")

    def word(self, what: str) -> str:
        while not self._words:
            text = self.fh.readline(MAX_LINE_CHARS + 1)
            if not text:
                raise VtkFormatError(f"{self.path}:{self.line}: file ends where {what} should be")
            if len(text) > MAX_LINE_CHARS:
                raise VtkFormatError(f"{self.path}:{self.line + 1}: line longer than {MAX_LINE_CHARS} characters")
            self.line += 1
            self._words = text.split()[::-1]
        return self._words.pop()

    def words(self, n: int, what: str) -> list[str]:
        return [self.word(what) for _ in range(n)]

    def count(self, what: str) -> int:
        word = self.word(what)
        try:
            value = int(word)
        except ValueError:
            raise VtkFormatError(f"{self.path}:{self.line}: expected {what}, found {word[:40]!r}") from None
        if value < 0:
            raise VtkFormatError(f"{self.path}:{self.line}: negative {what}")
        return value

    def numbers(self, n: int, what: str) -> np.ndarray:
        try:
            return np.array(self.words(n, what), dtype=np.float64)
        except ValueError as exc:
            raise VtkFormatError(f"{self.path}:{self.line}: not a number in {what} ({exc})") from None

    def expect(self, keyword: str) -> None:
        word = self.word(keyword)
        if word != keyword:
            raise VtkFormatError(f"{self.path}:{self.line}: expected {keyword}, found {word[:40]!r}")


def _read_legacy(tok: _Tokens) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    if not tok.header_line().startswith("# vtk DataFile Version"):
        raise VtkFormatError(f"{tok.path}:1: not a legacy VTK file (no '# vtk DataFile Version' line)")
    tok.header_line()  # title
    if tok.header_line().strip() != "ASCII":
        raise VtkFormatError(f"{tok.path}:3: only ASCII VTK files are read")
    tok.expect("DATASET")
    kind = tok.word("a dataset type")
    if kind != "POLYDATA":
        raise VtkFormatError(f"{tok.path}:{tok.line}: DATASET {kind} is not a particle file "
                             f"(custom/vtk writes POLYDATA; a boundingBox file holds no particles)")
    tok.expect("POINTS")
    n = tok.count("the point count")
    tok.word("the point type")
    points = tok.numbers(3 * n, "POINTS").reshape(n, 3)
    columns: dict[str, np.ndarray] = {}
    while True:
        try:
            section = tok.word("a section")
        except VtkFormatError:
            return points, columns
        if section == "VERTICES":
            cells, size = tok.count("the cell count"), tok.count("the cell list size")
            if tok.word("OFFSETS or a cell") == "OFFSETS":  # version 5.1
                tok.word("the offset type")
                tok.words(cells, "OFFSETS")
                tok.expect("CONNECTIVITY")
                tok.word("the connectivity type")
                tok.words(cells - 1, "CONNECTIVITY")
            else:
                tok.words(size - 1, "VERTICES")
        elif section == "POINT_DATA":
            if tok.count("the point count") != n:
                raise VtkFormatError(f"{tok.path}:{tok.line}: POINT_DATA count differs from POINTS")
        elif section == "FIELD":
            tok.word("the field name")
            for _ in range(tok.count("the array count")):
                name = tok.word("an array name")
                comps, tuples = tok.count("the component count"), tok.count("the tuple count")
                tok.word("the value type")
                if tuples != n:
                    raise VtkFormatError(f"{tok.path}:{tok.line}: array {name} has {tuples} values for {n} points")
                values = tok.numbers(comps * tuples, f"array {name}").reshape(tuples, comps)
                for k, column in enumerate(column_names(name, comps)):
                    columns[column] = values[:, k]
        else:
            raise VtkFormatError(f"{tok.path}:{tok.line}: unexpected section {section[:40]!r}")


_BINARY_SIZES = {"float": ">f4", "double": ">f8", "int": ">i4", "vtktypeint64": ">i8", "long": ">i8",
                 "unsigned_char": "u1", "char": "i1", "short": ">i2"}


def _read_legacy_binary(data: bytes, path: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """A BINARY legacy POLYDATA: keyword lines, each array as big-endian values then a line break."""
    at = 0

    def line() -> list[str]:
        nonlocal at
        while True:
            end = data.find(b"\n", at)
            if end < 0:
                return []
            text, at = data[at:end].decode("latin-1").split(), end + 1
            if text:
                return text

    def values(count: int, vtype: str) -> np.ndarray:
        nonlocal at
        if vtype not in _BINARY_SIZES:
            raise VtkFormatError(f"{path}: binary values of type {vtype!r} are not read")
        dtype = np.dtype(_BINARY_SIZES[vtype])
        if at + count * dtype.itemsize > len(data):
            raise VtkFormatError(f"{path}: file ends inside {count} {vtype} values")
        out = np.frombuffer(data, dtype, count, at).astype(np.float64)
        at += count * dtype.itemsize
        return out

    for _ in range(3):
        line()
    words = line()
    if words[:1] != ["DATASET"] or words[1:2] != ["POLYDATA"]:
        raise VtkFormatError(f"{path}: DATASET {' '.join(words[1:2])} is not a particle file "
                             f"(custom/vtk writes POLYDATA; a boundingBox file holds no particles)")
    words = line()
    n = int(words[1])
    points = values(3 * n, words[2]).reshape(n, 3)
    columns: dict[str, np.ndarray] = {}
    words = line()
    while words:
        if words[0] == "VERTICES":
            cells, size = int(words[1]), int(words[2])
            if data.startswith(b"OFFSETS", at):  # version 5.1
                values(cells, line()[1])
                values(size, line()[1])
            else:  # version 4.2: the cell list as int
                values(size, "int")
        elif words[0] == "FIELD":
            for _ in range(int(words[2])):
                name, comps, tuples, vtype = line()[:4]
                block = values(int(comps) * int(tuples), vtype).reshape(int(tuples), int(comps))
                for k, column in enumerate(column_names(name, int(comps))):
                    columns[column] = block[:, k]
        elif words[0] != "POINT_DATA":
            raise VtkFormatError(f"{path}: unexpected section {words[0][:40]!r}")
        words = line()
    return points, columns


_XML_TYPES = {"Int8": "i1", "UInt8": "u1", "Int16": "i2", "UInt16": "u2", "Int32": "i4", "UInt32": "u4",
              "Int64": "i8", "UInt64": "u8", "Float32": "f4", "Float64": "f8"}


def _xml_values(array, path: str, root) -> np.ndarray:
    """The values of one XML <DataArray> (ascii, or base64 binary, zlib-compressed or not)."""
    vtype = array.get("type", "")
    if vtype not in _XML_TYPES:
        raise VtkFormatError(f"{path}: DataArray {array.get('Name')!r} of type {vtype!r} is not read")
    order = "<" if root.get("byte_order", "LittleEndian") == "LittleEndian" else ">"
    dtype = np.dtype(order + _XML_TYPES[vtype])
    text = (array.text or "").strip()
    fmt = array.get("format", "ascii")
    try:
        if fmt == "ascii":
            return np.array(text.split(), dtype=np.float64).astype(dtype) if text else np.zeros(0, dtype)
        if fmt != "binary":
            raise VtkFormatError(f"{path}: DataArray format {fmt!r} (appended data) is not read")
        head = np.dtype(order + ("u8" if root.get("header_type") == "UInt64" else "u4"))
        if root.get("compressor") is None:
            raw = base64.b64decode(text)
            return np.frombuffer(raw[head.itemsize:head.itemsize + int(np.frombuffer(raw[:head.itemsize], head)[0])],
                                 dtype)
        if root.get("compressor") != "vtkZLibDataCompressor":
            raise VtkFormatError(f"{path}: compressor {root.get('compressor')!r} is not read")
        blocks = int(np.frombuffer(base64.b64decode(text[:8])[:head.itemsize], head)[0])
        head_chars = -(-(3 + blocks) * head.itemsize // 3) * 4
        sizes = np.frombuffer(base64.b64decode(text[:head_chars])[: (3 + blocks) * head.itemsize], head)[3:]
        packed = base64.b64decode(text[head_chars:])
        raw, at = [], 0
        for size in sizes.tolist():
            raw.append(zlib.decompress(packed[at:at + size]))
            at += size
        return np.frombuffer(b"".join(raw), dtype)
    except (ValueError, zlib.error, binascii.Error) as exc:
        raise VtkFormatError(f"{path}: DataArray {array.get('Name')!r} cannot be decoded ({exc})") from None


def _children(element) -> list:
    return list(element) if element is not None else []


def _xml_root(path: str):
    try:
        return ElementTree.parse(path).getroot()
    except (ElementTree.ParseError, OSError) as exc:
        raise VtkFormatError(f"{path}: not a readable VTK XML file ({exc})") from None


def _read_xml(path: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """A .vtp/.vtu (the Piece's points and point arrays) or a .pvtp/.pvtu (its pieces, in order)."""
    root = _xml_root(path)
    kind = root.get("type", "")
    if kind in ("PPolyData", "PUnstructuredGrid"):
        folder = os.path.dirname(path)
        pieces = [_read_xml(os.path.join(folder, p.get("Source", ""))) for p in root.iter("Piece")]
        if not pieces:  # no process had particles: the summary still names the arrays
            declared = _children(root.find(f"{kind}/PPointData"))
            return np.zeros((0, 3)), {c: np.zeros(0) for a in declared
                                      for c in column_names(a.get("Name", ""), int(a.get("NumberOfComponents", "1")))}
        points = np.concatenate([p for p, _ in pieces])
        return points, {c: np.concatenate([cols[c] for _, cols in pieces]) for c in pieces[0][1]}
    if kind == "vtkMultiBlockDataSet":  # dump custom/vtm: the "Particles" block (absent: none)
        block = next((d for d in root.iter("DataSet") if d.get("name") == "Particles"), None)
        if block is None:
            return np.zeros((0, 3)), {}
        return _read_xml(os.path.join(os.path.dirname(path), block.get("file", "")))
    if kind not in ("PolyData", "UnstructuredGrid"):
        raise VtkFormatError(f"{path}: VTKFile type {kind!r} is not a particle file")
    piece = root.find(f"{kind}/Piece")
    if piece is None:
        raise VtkFormatError(f"{path}: no Piece")
    n = int(piece.get("NumberOfPoints", "0"))
    pts = piece.find("Points/DataArray")
    points = (_xml_values(pts, path, root).astype(np.float64).reshape(n, 3) if pts is not None
              else np.zeros((0, 3)))
    columns = {}
    for array in _children(piece.find("PointData")):
        comps = int(array.get("NumberOfComponents", "1"))
        values = _xml_values(array, path, root).astype(np.float64)
        if values.size != n * comps:
            raise VtkFormatError(f"{path}: array {array.get('Name')!r} has {values.size} values for {n} points")
        for k, column in enumerate(column_names(array.get("Name", ""), comps)):
            columns[column] = values.reshape(n, comps)[:, k]
    return points, columns
