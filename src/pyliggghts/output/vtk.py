"""`dump ID group custom/vtk N file_*.vtk|.vtu columns...`: VTK files of the particles
(LIGGGHTS manual: dump.html, custom/vtk), one file per frame plus its bounding box file.

Layout of the legacy `.vtk` as Debian's LIGGGHTS 3.8 (built on VTK 9.1) writes it [obs]:
POLYDATA whose POINTS are x, y, z as float32 (printed `%g`), one vertex per particle (version
5.1: `OFFSETS`/`CONNECTIVITY vtktypeint64` arrays; version 4.2, for readers built on VTK < 9:
one `1 i` cell per line), then `POINT_DATA n` and one `FIELD FieldData k` with the columns
regrouped: complete triples `vx vy vz` → `v`, `fx..` → `f`, `omegax..` → `omega`, `tqx..` → `tq`,
`angmomx..` → `angmom`, `ix..` → `i` (an incomplete triple stays scalar columns); `x`, `y`, `z`
only as the points, even when given alone; duplicates dropped. Built-in columns come in
LIGGGHTS's attribute order (not the deck's), then c_/f_/v_ columns in deck order (`v_name` is named `name`). Integers are `%d`,
doubles `%.11g` (VTK's ASCII precision), each followed by a space, a line break after every 9th
value of an array and at its end. The bounding box goes to `<name with * → boundingBox_N>.vtk`
as a RECTILINEAR_GRID (`.vtr` XML for `.vtu` dumps).

The suffix picks the form, as in 3.8: `.vtk` legacy POLYDATA, `.vtp` XML PolyData (one vertex
cell per particle), `.vtu` XML UnstructuredGrid (VTK_VERTEX cells), `.pvtp`/`.pvtu` a parallel
summary naming one piece per process, `<name>_0.vtp`/`.vtu` for our one process (none when it has
no particles). XML files hold the same arrays as Int32/Float64 with Float32 points, laid out by
output/vtk_xml.py; the box of an XML dump is a `.vtr` (`.pvtr` beside a parallel dump, still a
serial RectilinearGrid). `dump_modify binary yes` writes legacy files as big-endian BINARY and
XML arrays base64-encoded; `compressor zlib` compresses the XML arrays (and turns binary on).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.output.dump import INT_COLUMNS, DumpCustom, atom_column, make_folder, printf_values
from pyliggghts.output.log import discard, open_output, write_output
from pyliggghts.output.vtk_xml import (Encoding, XmlArray, multiblock_text, parallel_text, polydata_text,
                                       rectilinear_box_text, unstructured_text, vertex_cells)

LEGACY_VERSIONS = ("5.1", "4.2")
SUFFIXES = (".vtk", ".vtp", ".vtu", ".pvtp", ".pvtu")  # what 3.8's dump custom/vtk accepts

# LIGGGHTS's attribute order for the built-in columns (triples by their first component)
_ORDER = ("id", "mol", "proc", "procp1", "type", "element", "mass", "x", "y", "z", "xs", "ys", "zs",
          "xu", "yu", "zu", "xsu", "ysu", "zsu", "ix", "iy", "iz", "vx", "vy", "vz", "fx", "fy", "fz",
          "q", "mux", "muy", "muz", "mu", "radius", "diameter", "omegax", "omegay", "omegaz",
          "angmomx", "angmomy", "angmomz", "tqx", "tqy", "tqz", "density")
# triple name → components
_TRIPLES = {"i": ("ix", "iy", "iz"), "v": ("vx", "vy", "vz"), "f": ("fx", "fy", "fz"),
            "omega": ("omegax", "omegay", "omegaz"), "angmom": ("angmomx", "angmomy", "angmomz"),
            "tq": ("tqx", "tqy", "tqz")}


@dataclass(frozen=True)
class Field:
    """One VTK array: its name, the dump columns it holds (1 or 3) and whether it is integer."""

    name: str
    columns: tuple[str, ...]
    integer: bool


def vtk_fields(columns: tuple[str, ...]) -> tuple[Field, ...]:
    """The regrouped arrays of a custom/vtk column list, in the order LIGGGHTS writes them."""
    present = set(columns)
    grouped = {c: name for name, comps in _TRIPLES.items() if present.issuperset(comps) for c in comps}
    fields, seen = [], set()
    for c in _ORDER:
        if c not in present or c in ("x", "y", "z"):  # the points hold them
            continue
        name = grouped.get(c, c)
        if name in seen:
            continue
        seen.add(name)
        comps = _TRIPLES[name] if name in _TRIPLES else (c,)
        fields.append(Field(name, comps, c in INT_COLUMNS))
    for c in columns:
        if c.startswith(("c_", "f_", "v_")) and c not in seen:
            seen.add(c)
            fields.append(Field(c[2:] if c.startswith("v_") else c, (c,), False))
    return tuple(fields)


def suffix_problem(path: str) -> str | None:
    """3.8's check of a custom/vtk file name (None when the suffix is one it writes)."""
    allowed = "Allowed file extensions for this dump style are: .vtk .vtu .pvtu .vtp .pvtp"
    dot = path.rfind(".")
    suffix = path[dot:] if dot >= 0 else ""
    if len(suffix) == 5:
        if suffix in (".pvtu", ".pvtp"):
            return None
        return f"dump custom/vtk: Could not find allowed filetype for parallel writing. {allowed}"
    if len(suffix) == 4:
        if suffix in (".vtk", ".vtu", ".vtp"):
            return None
        return f"dump custom/vtk: Could not find allowed filetype for serial writing. {allowed}"
    return f"dump custom/vtk: Could not find allowed filetype for writing of VTK file. {allowed}"


def _values_text(values: list, fmt: str) -> str:
    """VTK's ASCII array: each value + space, a newline after every 9th value and at the end
    (one `%` over the whole array)."""
    n = len(values)
    cell = fmt + " "
    pattern = (cell * 9 + "\n") * (n // 9) + cell * (n % 9) + "\n"
    return pattern % tuple(values)


def legacy_text(points: np.ndarray, arrays: list[tuple[Field, np.ndarray]], version: str = "5.1") -> str:
    """A legacy POLYDATA file: points float64[n, 3] (written as float32), arrays [(field, [n, k])]."""
    n = len(points)
    p32 = points.astype(np.float32).reshape(-1).tolist()
    out = [f"# vtk DataFile Version {version}\nGenerated by LIGGGHTS\nASCII\nDATASET POLYDATA\n",
           f"POINTS {n} float\n", _values_text(p32, "%g")]
    if n == 0:  # VTK writes no cells and no point data for an empty set (a frame before insertion)
        return "".join(out)
    if version == "5.1":
        out.append(f"VERTICES {n + 1} {n}\nOFFSETS vtktypeint64\n")
        out.append(_values_text(list(range(n + 1)), "%d"))
        out.append("CONNECTIVITY vtktypeint64\n")
        out.append(_values_text(list(range(n)), "%d"))
    else:
        out.append(f"VERTICES {n} {2 * n}\n")
        out.append(("1 %d \n" * n) % tuple(range(n)))
    out.append(f"POINT_DATA {n}\nFIELD FieldData {len(arrays)}\n")
    for field, data in arrays:
        kind = "int" if field.integer else "double"
        out.append(f"{field.name} {len(field.columns)} {n} {kind}\n")
        flat = data.reshape(-1)
        values = printf_values(flat, True) if field.integer else flat.astype(np.float64).tolist()
        out.append(_values_text(values, "%d" if field.integer else "%.11g"))
    return "".join(out)


def _be(values: np.ndarray, dtype: str) -> bytes:
    return np.ascontiguousarray(values, dtype=dtype).tobytes() + b"\n"


def legacy_binary(points: np.ndarray, arrays: list[tuple[Field, np.ndarray]]) -> bytes:
    """The BINARY twin of legacy_text (version 5.1): the same lines, each array as big-endian
    values followed by a line break."""
    n = len(points)
    out = [b"# vtk DataFile Version 5.1\nGenerated by LIGGGHTS\nBINARY\nDATASET POLYDATA\n",
           f"POINTS {n} float\n".encode(), _be(points, ">f4")]
    if n == 0:
        return b"".join(out)
    out += [f"VERTICES {n + 1} {n}\nOFFSETS vtktypeint64\n".encode(), _be(np.arange(n + 1), ">i8"),
            b"CONNECTIVITY vtktypeint64\n", _be(np.arange(n), ">i8"),
            f"POINT_DATA {n}\nFIELD FieldData {len(arrays)}\n".encode()]
    for field, data in arrays:
        kind = "int" if field.integer else "double"
        out.append(f"{field.name} {len(field.columns)} {n} {kind}\n".encode())
        out.append(_be(data, ">i4" if field.integer else ">f8"))
    return b"".join(out)


def legacy_box_binary(domain: Domain) -> bytes:
    out = [b"# vtk DataFile Version 5.1\nGenerated by LIGGGHTS\nBINARY\nDATASET RECTILINEAR_GRID\n"
           b"DIMENSIONS 2 2 2\n"]
    for k, axis in enumerate("XYZ"):
        out += [f"{axis}_COORDINATES 2 double\n".encode(), _be([domain.lo[k], domain.hi[k]], ">f8")]
    return b"".join(out)


def legacy_box_text(domain: Domain, version: str = "5.1") -> str:
    out = [f"# vtk DataFile Version {version}\nGenerated by LIGGGHTS\nASCII\nDATASET RECTILINEAR_GRID\n"
           "DIMENSIONS 2 2 2\n"]
    for k, axis in enumerate("XYZ"):
        out.append(f"{axis}_COORDINATES 2 double\n")
        out.append(_values_text([float(domain.lo[k]), float(domain.hi[k])], "%.11g"))
    return "".join(out)


def xml_arrays(arrays: list[tuple[Field, np.ndarray]]) -> list[XmlArray]:
    """The regrouped columns as XML arrays: Int32 for integer columns, Float64 otherwise."""
    return [XmlArray("Int32" if f.integer else "Float64", f.name, data) for f, data in arrays]


def vtu_text(points: np.ndarray, arrays: list[tuple[Field, np.ndarray]], encoding: Encoding = Encoding()) -> str:
    """XML UnstructuredGrid: Float32 points, one VTK_VERTEX cell per particle."""
    return unstructured_text(points, xml_arrays(arrays), encoding)


def vtp_text(points: np.ndarray, arrays: list[tuple[Field, np.ndarray]], encoding: Encoding = Encoding()) -> str:
    """XML PolyData: Float32 points, one vertex cell per particle."""
    return polydata_text(points, xml_arrays(arrays), [], verts=vertex_cells(len(points)), encoding=encoding)


def vtr_box_text(domain: Domain, encoding: Encoding = Encoding()) -> str:
    return rectilinear_box_text(np.asarray(domain.lo, float), np.asarray(domain.hi, float), encoding)


def columns_fields(columns: tuple[str, ...]) -> tuple[Field, ...]:
    """vtk_fields of any column list: names LIGGGHTS does not know (a reader's own columns) are
    kept as Float64 scalars after the others."""
    fields = vtk_fields(columns)
    held = {c for f in fields for c in f.columns} | {"x", "y", "z"}
    return fields + tuple(Field(c, (c,), False) for c in dict.fromkeys(columns) if c not in held)


def frame_text(points: np.ndarray, columns: dict[str, np.ndarray], suffix: str = ".vtp",
               encoding: Encoding = Encoding()) -> str:
    """A .vtp or .vtu of one snapshot given as dump columns {name: values[n]} (x y z excluded):
    the columns regrouped as custom/vtk does."""
    arrays = [(f, np.stack([np.asarray(columns[c]) for c in f.columns], axis=1).reshape(len(points), -1))
              for f in columns_fields(tuple(columns))]
    arrays = [(f, np.rint(a) if f.integer else a) for f, a in arrays]
    return (vtp_text if suffix == ".vtp" else vtu_text)(points, arrays, encoding)


def multiblock_files(name: str, points: np.ndarray, arrays, domain: Domain, encoding: Encoding):
    """`dump custom/vtm ... particle_properties`: `<name>.vtm` and, in the folder `<name>/`,
    block 0 "Particles" (`<name>_0.vtu`, left out when there are none) and block 1 "Domain"
    (`<name>_1.vtr`, the box)."""
    stem = name[: -len(".vtm")]
    base = os.path.basename(stem)
    blocks, out = [], []
    if len(points):
        blocks.append((0, "Particles", f"{base}/{base}_0.vtu"))
        out.append((f"{stem}/{base}_0.vtu", vtu_text(points, arrays, encoding)))
    blocks.append((1, "Domain", f"{base}/{base}_1.vtr"))
    out.append((f"{stem}/{base}_1.vtr", vtr_box_text(domain, encoding)))
    return [(name, multiblock_text(blocks, encoding))] + out


class DumpCustomVTK(DumpCustom):
    """One `dump custom/vtk` (same scheduling as DumpCustom; `legacy_version` "5.1" or "4.2";
    `binary` and `compressor` as dump_modify sets them)."""

    legacy_version: str = "5.1"
    binary: bool = False
    compressor: str | None = None

    @property
    def suffix(self) -> str:
        return os.path.splitext(self.path)[1]

    @property
    def encoding(self) -> Encoding:
        return Encoding(self.binary, self.compressor)

    def fields(self) -> tuple[Field, ...]:
        return vtk_fields(self.columns)

    def box_path(self, step: int) -> str:
        """`<name with * → boundingBox_N>`: .vtk beside a legacy dump, else the suffix's last
        letter turned into r (.vtr, .pvtr)."""
        stem, suffix = os.path.splitext(self.path)
        box_suffix = ".vtk" if suffix == ".vtk" else suffix[:-1] + "r"
        return stem.replace("*", f"boundingBox_{step}") + box_suffix

    def files(self, name: str, points: np.ndarray, arrays, domain: Domain, step: int) -> list[tuple[str, object]]:
        """(path, text or bytes) of every file one snapshot writes."""
        suffix, enc = self.suffix, self.encoding
        if suffix == ".vtm":
            return multiblock_files(name, points, arrays, domain, enc)
        if suffix == ".vtk":
            if self.binary:
                return [(name, legacy_binary(points, arrays)), (self.box_path(step), legacy_box_binary(domain))]
            return [(name, legacy_text(points, arrays, self.legacy_version)),
                    (self.box_path(step), legacy_box_text(domain, self.legacy_version))]
        box = (self.box_path(step), vtr_box_text(domain, enc))
        if suffix in (".vtp", ".vtu"):
            writer = vtp_text if suffix == ".vtp" else vtu_text
            return [(name, writer(points, arrays, enc)), box]
        serial = suffix[:1] + suffix[2:]  # .pvtp → .vtp
        piece = os.path.splitext(name)[0] + "_0" + serial
        kind = "PolyData" if serial == ".vtp" else "UnstructuredGrid"
        out = []
        if len(points):
            writer = vtp_text if serial == ".vtp" else vtu_text
            out.append((piece, writer(points, arrays, enc)))
        pieces = [os.path.basename(piece)] if len(points) else []
        out.insert(0, (name, parallel_text(kind, xml_arrays(arrays), pieces, enc)))
        return out + [box]

    def write(self, step: int, state: ParticleState, domain: Domain, mask: np.ndarray, extra=None) -> None:
        def column(c):
            v = atom_column(state, domain, c)
            if v is None:
                if extra is None:
                    raise ValueError(f"dump {self.id}: no value for column '{c}'")
                v = np.asarray(extra(c))
            return np.asarray(v)[: state.n][mask]

        order = np.argsort(state.tag[: state.n][mask], kind="stable") if self.sort_id else None
        pick = (lambda a: a[order]) if order is not None else (lambda a: a)
        points = pick(np.asarray(state.x[: state.n][mask], dtype=np.float64))
        arrays = [(f, np.stack([pick(column(c)) for c in f.columns], axis=1)) for f in self.fields()]
        name = self.path.replace("*", str(step).zfill(self.pad) if self.pad else str(step))
        for path, content in self.files(name, points, arrays, domain, step):
            make_folder(path)
            f = open_output(path, "wb" if isinstance(content, bytes) else "w", "VTK dump file")
            try:
                write_output(f, content, path, "VTK dump file", step)
            except OSError:
                discard(f)
                raise
            f.close()
        self.last_step = step

    def close(self) -> None:
        pass
