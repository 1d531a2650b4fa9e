"""VTK XML files as LIGGGHTS 3.8 writes them through VTK 9.1's XML writers [obs]: PolyData
(.vtp), UnstructuredGrid (.vtu), their parallel summaries (.pvtp, .pvtu) and the
RectilinearGrid of a bounding box (.vtr).

What the bytes depend on (all checked against Debian's 3.8 build):
- every DataArray carries RangeMin/RangeMax: min/max of the values for one component, of the
  tuple norms for several (squares summed in double),
  followed for several components by an `L2_NORM_RANGE` InformationKey whose two values are
  printed with 11 significant digits; an empty array has the range (1e+299, -1e+299);
- numbers are printed shortest-round-trip in ECMAScript layout (`0.00005`, `1e-7`, `1e+299`,
  no `-0`); Float32 values are printed as the doubles they widen to; integers as integers;
- ASCII data: six values a line, each line indented two more than its DataArray tag;
- binary (`dump_modify binary yes`): base64 of a UInt32 byte count followed by the raw
  little-endian values, in one base64 stream; with `compressor zlib`: base64 of the block
  header (blocks, block size 32768, size of the last partial block, compressed sizes) then
  base64 of the zlib (level 5) blocks.
"""

from __future__ import annotations

import base64
import math
import struct
import zlib
from dataclasses import dataclass

import numpy as np

BLOCK_SIZE = 32768      # vtkZLibDataCompressor's block
ZLIB_LEVEL = 5          # and its default compression level
EMPTY_RANGE = (1e299, -1e299)
VALUES_PER_LINE = 6

# VTK type name → numpy type (little-endian)
VTK_TYPES = {"Int32": np.dtype("<i4"), "Int64": np.dtype("<i8"), "UInt8": np.dtype("u1"),
             "Float32": np.dtype("<f4"), "Float64": np.dtype("<f8")}


@dataclass(frozen=True)
class Encoding:
    """How the arrays are stored: ASCII, or binary (base64) optionally zlib-compressed."""

    binary: bool = False
    compressor: str | None = None   # None or "zlib"

    @property
    def format(self) -> str:
        return "binary" if self.binary else "ascii"


ASCII = Encoding()


@dataclass(frozen=True)
class XmlArray:
    """One DataArray: its VTK type, name (None for an unnamed one) and values[n, components]."""

    vtk_type: str
    name: str | None
    values: np.ndarray

    @property
    def components(self) -> int:
        return self.values.shape[1]

    def typed(self) -> np.ndarray:
        return np.ascontiguousarray(self.values, dtype=VTK_TYPES[self.vtk_type])


def number_text(x: float) -> str:
    """Shortest digits that read back to x, laid out as ECMAScript's Number.toString does."""
    x = float(x)
    if x == 0.0:
        return "0"
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "Infinity" if x > 0 else "-Infinity"
    text = repr(x)
    if "e" not in text:  # repr's plain layout (1e-4 <= |x| < 1e16) is ECMAScript's too, less a ".0"
        return text[:-2] if text.endswith(".0") else text
    sign = "-" if x < 0 else ""
    digits, point = _shortest_digits(abs(x))
    k = len(digits)
    if k <= point <= 21:
        body = digits + "0" * (point - k)
    elif 0 < point <= 21:
        body = digits[:point] + "." + digits[point:]
    elif -6 < point <= 0:
        body = "0." + "0" * (-point) + digits
    else:
        e = point - 1
        body = digits[0] + ("." + digits[1:] if k > 1 else "") + ("e+" if e >= 0 else "e-") + str(abs(e))
    return sign + body


def _shortest_digits(x: float) -> tuple[str, int]:
    """(digits, decimal point position) of repr(x): x = 0.d1d2... × 10**point."""
    text = repr(x)
    mant, _, exp = text.partition("e")
    exponent = int(exp) if exp else 0
    whole, _, frac = mant.partition(".")
    digits = (whole + frac).lstrip("0")
    lead = len(whole + frac) - len((whole + frac).lstrip("0"))
    point = len(whole) + exponent - lead
    return digits.rstrip("0") or "0", point


def _text(values: np.ndarray, vtk_type: str) -> list[str]:
    if vtk_type.startswith(("Int", "UInt")):
        return [str(int(v)) for v in values.tolist()]
    return [number_text(v) for v in values.astype(np.float64).tolist()]


def value_range(a: XmlArray) -> tuple[float, float]:
    """VTK's range of an array: of the values (one component) or of the tuple norms."""
    v = a.typed()
    if v.shape[0] == 0:
        return EMPTY_RANGE
    if a.components == 1:
        return float(v.min()), float(v.max())
    squares = np.zeros(v.shape[0])
    for k in range(a.components):  # summed component by component, in double
        squares = squares + v[:, k].astype(np.float64) * v[:, k].astype(np.float64)
    return math.sqrt(float(squares.min())), math.sqrt(float(squares.max()))


def _g11(x: float) -> str:
    return "%.11g" % x


def _binary_text(raw: bytes, encoding: Encoding) -> str:
    if encoding.compressor is None:
        return base64.b64encode(struct.pack("<I", len(raw)) + raw).decode("ascii")
    blocks = [raw[k:k + BLOCK_SIZE] for k in range(0, len(raw), BLOCK_SIZE)]
    packed = [zlib.compress(b, ZLIB_LEVEL) for b in blocks]
    header = struct.pack(f"<{3 + len(packed)}I", len(blocks), BLOCK_SIZE, len(raw) % BLOCK_SIZE,
                         *(len(p) for p in packed))
    return base64.b64encode(header).decode("ascii") + base64.b64encode(b"".join(packed)).decode("ascii")


def data_array(a: XmlArray, encoding: Encoding, indent: int) -> str:
    """One <DataArray> element with its range, data and (several components) norm range key."""
    pad = " " * indent
    lo, hi = value_range(a)
    name = f' Name="{a.name}"' if a.name is not None else ""
    comps = f' NumberOfComponents="{a.components}"' if a.components > 1 else ""
    out = [f'{pad}<DataArray type="{a.vtk_type}"{name}{comps} format="{encoding.format}" '
           f'RangeMin="{number_text(lo)}" RangeMax="{number_text(hi)}">\n']
    inner = pad + "  "
    if encoding.binary:
        out.append(inner + _binary_text(a.typed().tobytes(), encoding) + "\n")
    else:
        words = _text(a.typed().reshape(-1), a.vtk_type)
        for k in range(0, len(words), VALUES_PER_LINE):
            out.append(inner + " ".join(words[k:k + VALUES_PER_LINE]) + "\n")
    if a.components > 1:
        out.append(f'{inner}<InformationKey name="L2_NORM_RANGE" location="vtkDataArray" length="2">\n')
        for k, value in enumerate((lo, hi)):
            out.append(f'{inner}  <Value index="{k}">\n{inner}    {_g11(value)}\n{inner}  </Value>\n')
        out.append(f"{inner}</InformationKey>\n")
    out.append(f"{pad}</DataArray>\n")
    return "".join(out)


def _header(kind: str, encoding: Encoding) -> str:
    comp = ' compressor="vtkZLibDataCompressor"' if encoding.compressor == "zlib" else ""
    return (f'<?xml version="1.0"?>\n<VTKFile type="{kind}" version="0.1" byte_order="LittleEndian" '
            f'header_type="UInt32"{comp}>\n')


def _section(tag: str, arrays: list[XmlArray], encoding: Encoding, indent: int) -> str:
    pad = " " * indent
    return f"{pad}<{tag}>\n" + "".join(data_array(a, encoding, indent + 2) for a in arrays) + f"{pad}</{tag}>\n"


def _cell_block(tag: str, connectivity: np.ndarray, offsets: np.ndarray, encoding: Encoding) -> str:
    return _section(tag, [XmlArray("Int64", "connectivity", connectivity.reshape(-1, 1)),
                          XmlArray("Int64", "offsets", offsets.reshape(-1, 1))], encoding, 6)


_NO_CELLS = np.zeros(0, dtype=np.int64)


@dataclass(frozen=True)
class Cells:
    """Cells as VTK 9 stores them: connectivity (point ids) and offsets (end of each cell)."""

    connectivity: np.ndarray
    offsets: np.ndarray

    @property
    def count(self) -> int:
        return len(self.offsets)


def vertex_cells(n: int) -> Cells:
    return Cells(np.arange(n, dtype=np.int64), np.arange(1, n + 1, dtype=np.int64))


def triangle_cells(n: int) -> Cells:
    return Cells(np.arange(3 * n, dtype=np.int64), np.arange(3, 3 * n + 1, 3, dtype=np.int64))


def polydata_text(points: np.ndarray, point_data: list[XmlArray], cell_data: list[XmlArray],
                  verts: Cells | None = None, polys: Cells | None = None, encoding: Encoding = ASCII) -> str:
    """A .vtp: Float32 points, their arrays, vertex and polygon cells and the cells' arrays."""
    verts = verts or Cells(_NO_CELLS, _NO_CELLS)
    polys = polys or Cells(_NO_CELLS, _NO_CELLS)
    out = [_header("PolyData", encoding), "  <PolyData>\n",
           f'    <Piece NumberOfPoints="{len(points)}" NumberOfVerts="{verts.count}" NumberOfLines="0" '
           f'NumberOfStrips="0" NumberOfPolys="{polys.count}">\n',
           _section("PointData", point_data, encoding, 6), _section("CellData", cell_data, encoding, 6),
           _section("Points", [XmlArray("Float32", "Points", points.reshape(-1, 3))], encoding, 6),
           _cell_block("Verts", verts.connectivity, verts.offsets, encoding),
           _cell_block("Lines", _NO_CELLS, _NO_CELLS, encoding),
           _cell_block("Strips", _NO_CELLS, _NO_CELLS, encoding),
           _cell_block("Polys", polys.connectivity, polys.offsets, encoding),
           "    </Piece>\n  </PolyData>\n</VTKFile>\n"]
    return "".join(out)


VTK_VERTEX = 1


def unstructured_text(points: np.ndarray, point_data: list[XmlArray], encoding: Encoding = ASCII) -> str:
    """A .vtu of one VTK_VERTEX cell per point."""
    n = len(points)
    cells = vertex_cells(n)
    out = [_header("UnstructuredGrid", encoding), "  <UnstructuredGrid>\n",
           f'    <Piece NumberOfPoints="{n}" NumberOfCells="{n}">\n',
           _section("PointData", point_data, encoding, 6), _section("CellData", [], encoding, 6),
           _section("Points", [XmlArray("Float32", "Points", points.reshape(-1, 3))], encoding, 6),
           _section("Cells", [XmlArray("Int64", "connectivity", cells.connectivity.reshape(-1, 1)),
                              XmlArray("Int64", "offsets", cells.offsets.reshape(-1, 1)),
                              XmlArray("UInt8", "types", np.full((n, 1), VTK_VERTEX))], encoding, 6),
           "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n"]
    return "".join(out)


def _pdata_array(a: XmlArray, indent: int) -> str:
    comps = f' NumberOfComponents="{a.components}"' if a.components > 1 else ""
    return f'{" " * indent}<PDataArray type="{a.vtk_type}" Name="{a.name}"{comps}/>\n'


def parallel_text(kind: str, point_data: list[XmlArray], pieces: list[str], encoding: Encoding = ASCII,
                  cell_data: list[XmlArray] | None = None) -> str:
    """A .pvtp (kind "PolyData") or .pvtu ("UnstructuredGrid") naming its piece files; a
    process with no points writes no piece, and the summary then lists none."""
    out = [_header("P" + kind, encoding), f'  <P{kind} GhostLevel="0">\n']
    for tag, arrays in (("PPointData", point_data), ("PCellData", cell_data or [])):
        if arrays:
            out.append(f"    <{tag}>\n" + "".join(_pdata_array(a, 6) for a in arrays) + f"    </{tag}>\n")
    out.append('    <PPoints>\n      <PDataArray type="Float32" Name="Points" NumberOfComponents="3"/>\n'
               "    </PPoints>\n")
    out += [f'    <Piece Source="{p}"/>\n' for p in pieces]
    out.append(f"  </P{kind}>\n</VTKFile>\n")
    return "".join(out)


def box_array_names() -> tuple[str, str, str]:
    """VTK names an unnamed array by its address ("Array 0x55..."), different in every run;
    these stand in for the three coordinate arrays."""
    return ("Array 0x0", "Array 0x1", "Array 0x2")


def rectilinear_box_text(lo: np.ndarray, hi: np.ndarray, encoding: Encoding = ASCII) -> str:
    """The .vtr of a bounding box: a 2×2×2 RectilinearGrid with Float64 coordinates."""
    arrays = [XmlArray("Float64", name, np.array([[lo[k]], [hi[k]]], dtype=np.float64))
              for k, name in enumerate(box_array_names())]
    out = [_header("RectilinearGrid", encoding), '  <RectilinearGrid WholeExtent="0 1 0 1 0 1">\n',
           '  <Piece Extent="0 1 0 1 0 1">\n', "    <PointData>\n    </PointData>\n",
           "    <CellData>\n    </CellData>\n", "    <Coordinates>\n",
           *(data_array(a, encoding, 6) for a in arrays),
           "    </Coordinates>\n  </Piece>\n  </RectilinearGrid>\n</VTKFile>\n"]
    return "".join(out)


def pvd_text(entries: list[tuple[float, str]]) -> str:
    """A ParaView collection (.pvd): one DataSet per (time, file), the time index of a series
    that ParaView and OVITO open as one animation."""
    out = ['<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n',
           "  <Collection>\n"]
    out += [f'    <DataSet timestep="{number_text(t)}" group="" part="0" file="{f}"/>\n' for t, f in entries]
    out.append("  </Collection>\n</VTKFile>\n")
    return "".join(out)


def multiblock_text(blocks: list[tuple[int, str, str]], encoding: Encoding = ASCII) -> str:
    """A .vtm naming its blocks [(index, name, file relative to the .vtm)]."""
    head = _header("vtkMultiBlockDataSet", encoding).replace('version="0.1"', 'version="1.0"')
    out = [head, "  <vtkMultiBlockDataSet>\n"]
    out += [f'    <DataSet index="{k}" name="{name}" file="{f}"/>\n' for k, name, f in blocks]
    out.append("  </vtkMultiBlockDataSet>\n</VTKFile>\n")
    return "".join(out)
