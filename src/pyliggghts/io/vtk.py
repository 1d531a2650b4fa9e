"""Reader for the particle files of `dump custom/vtk`: legacy ASCII `.vtk` (POLYDATA with one
FIELD of point arrays, VTK versions 4.2 and 5.1, plain or .gz) by this module, XML `.vtu` through
meshio where it is installed (`pip install pyliggghts[vtk]`).

`read_vtk_particles(path)` gives the points (float64[n, 3], from the float32 values of the file)
and the point arrays by column name, the regrouped triples split back into dump columns
(`v` → vx vy vz, `i` → ix iy iz; other 3-component arrays → name[1] name[2] name[3]).
"""

from __future__ import annotations

import gzip

import numpy as np

_TRIPLES = {"i": ("ix", "iy", "iz"), "v": ("vx", "vy", "vz"), "f": ("fx", "fy", "fz"),
            "omega": ("omegax", "omegay", "omegaz"), "angmom": ("angmomx", "angmomy", "angmomz"),
            "tq": ("tqx", "tqy", "tqz")}
MAX_LINE_CHARS = 1 << 20


class VtkFormatError(ValueError):
    """A particle VTK file this reader cannot read; the message names the file (and line)."""


class MeshioUnavailable(VtkFormatError):
    """A .vtu file and no meshio to read it."""


def column_names(name: str, components: int) -> list[str]:
    if components == 1:
        return [name]
    if components == 3 and name in _TRIPLES:
        return list(_TRIPLES[name])
    return [f"{name}[{k + 1}]" for k in range(components)]


def is_vtk(path: str) -> bool:
    return path.endswith((".vtk", ".vtk.gz", ".vtu"))


def read_vtk_particles(path: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(points float64[n, 3], {column: float64[n]}) of one custom/vtk particle file."""
    if path.endswith(".vtu"):
        return _read_vtu(path)
    opener = gzip.open if path.endswith(".gz") else open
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


def _read_vtu(path: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    try:
        import meshio  # optional: only .vtu files need it
    except ImportError:
        raise MeshioUnavailable(f"{path}: reading .vtu files needs meshio (pip install pyliggghts[vtk])") from None
    try:
        mesh = meshio.read(path)
    except Exception as exc:  # meshio raises many types for a damaged file
        raise VtkFormatError(f"{path}: meshio cannot read it ({exc})") from None
    columns = {}
    for name, values in mesh.point_data.items():
        values = np.asarray(values, dtype=np.float64).reshape(len(mesh.points), -1)
        for k, column in enumerate(column_names(name, values.shape[1])):
            columns[column] = values[:, k]
    return np.asarray(mesh.points, dtype=np.float64), columns
