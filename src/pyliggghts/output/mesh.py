"""`dump ID group mesh/stl N file ...` and `dump ID group mesh/vtk N file ...`: the triangles of
mesh fixes, byte-compatible with Debian's LIGGGHTS 3.8 (LIGGGHTS manual: dump.html).

mesh/stl (one file per frame, the name needs a `*`): ASCII
`solid LIGGGHTS_STL_EXPORT`, per triangle `  facet normal %g %g %g` / `    outer loop` /
3 × `      vertex %g %g %g` / `    endloop` / `  endfacet`, then `endsolid LIGGGHTS_STL_EXPORT`;
with `binary`, an 80-byte header ("STL File written by LIGGGHTS" padded with spaces), the
uint32 count and per triangle 12 float32 (normal, nodes) and a uint16 0. `region R` keeps the
triangles whose centroid is in R. The group is not used. Nodes and normals are the current ones.
With no mesh IDs a dump takes every mesh fix that exists when it is defined, in creation order.

mesh/vtk (legacy .vtk as 3.8 built on VTK 9.1 writes it [obs]): POLYDATA whose POINTS are the
3 nodes of every triangle (no sharing, float32 printed %g), POLYGONS as OFFSETS/CONNECTIVITY
vtktypeint64 (version 5.1), then the arrays: `%d` for int, `%.11g` for double, `%g` for float,
each value followed by a space, a line break after every 9th value and at the end. The
quantities asked for come in 3.8's fixed order, whatever the deck's order:
  stress → normal_stress_average, shear_stress_average; stresscomponents → stress (the triangle
  force times 1/area); id → meshid (int); wear; owner (int, 0); area; aedges → active_edges
  (int: active edges of the triangle); acorners → active_corners (int); index (int); nneighs
  (int); then the named per-triangle containers, scalars first (`areaAcc`; `sigma_n`,
  `sigma_t`, `wear`, `wear_step` of a mesh/surface/stress mesh) then vectors (`surfaceNorm`,
  `edgeLen`; `f`), all per cell; vel → v (double[3]) per point, only for a mesh with a velocity
  (a moving mesh). stress, stresscomponents and wear exist on mesh/surface/stress meshes (with
  `stress on` / `wear finnie`); temp, distaa and liquid on other styles: 3.8 accepts them for a
  plain mesh and writes nothing.
`output face` (default) averages the point arrays over each cell (after the cell arrays);
`output interpolate` spreads the cell arrays to their points (ints become float, after the point
arrays); `output original` writes CELL_DATA then POINT_DATA as they are. Several meshes go into
one POLYDATA in the dump's order; an array a mesh lacks is zeros there. `dump_modify vtk_legacy 4.2`
writes the VTK < 9 layout (POLYGONS as `3 i j k` lines; not checked against a binary).
A `.vtp` name writes the same data as an XML PolyData of triangles (int → Int32, double →
Float64, float → Float32; output/vtk_xml.py), a `.pvtp` name a parallel summary plus the piece
`<name>_0.vtp` (3.8 allows it with `output original` only); `dump_modify binary yes` writes the
legacy file as big-endian BINARY and the XML arrays base64-encoded, `compressor zlib` compresses
the XML arrays.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import Callable

import numpy as np

from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.geometry.mesh import TriMesh
from pyliggghts.output.dump import make_folder, printf_values
from pyliggghts.output.log import discard, open_output, write_output
from pyliggghts.output.vtk import _be, _values_text
from pyliggghts.output.vtk_xml import Encoding, XmlArray, parallel_text, polydata_text, triangle_cells

STL_NAME = "LIGGGHTS_STL_EXPORT"
STL_BINARY_HEADER = "STL File written by LIGGGHTS".ljust(80).encode("ascii")
_FACET = ("  facet normal %g %g %g\n    outer loop\n      vertex %g %g %g\n      vertex %g %g %g\n"
          "      vertex %g %g %g\n    endloop\n  endfacet\n")

# mesh/vtk quantities, in the order 3.8 writes them
VTK_KEYWORDS = ("stress", "stresscomponents", "id", "vel", "wear", "temp", "owner", "area", "aedges",
                "acorners", "index", "nneighs", "distaa", "liquid")
OUTPUT_MODES = ("face", "interpolate", "original")

MeshList = Callable[[], "list[tuple[str, TriMesh]]"]


def _no_loads(mesh_id: str):
    return None


def mesh_has_velocity(mesh_id: str, mesh: TriMesh) -> bool:
    """3.8 holds node velocities for a mesh a fix move/mesh moves (zeros from the run's setup
    on) or one given a surface velocity."""
    return mesh.moving or mesh.has_velocity


# ---- mesh/stl -------------------------------------------------------------------------------


def stl_records(meshes: list[TriMesh], region=None) -> np.ndarray:
    """float64[n, 12]: normal and the 3 nodes of each triangle written, meshes in order."""
    rows = []
    for mesh in meshes:
        keep = slice(None) if region is None else np.asarray(region.contains(mesh.center), dtype=bool)
        rows.append(np.concatenate([mesh.surface_norm[keep], mesh.nodes[keep].reshape(-1, 9)], axis=1))
    return np.concatenate(rows) if rows else np.zeros((0, 12))


def stl_ascii_text(records: np.ndarray) -> str:
    body = "".join(_FACET % tuple(row) for row in records.tolist())
    return f"solid {STL_NAME}\n{body}endsolid {STL_NAME}\n"


def stl_binary_bytes(records: np.ndarray) -> bytes:
    table = np.zeros(len(records), dtype=[("values", "<f4", (12,)), ("attribute", "<u2")])
    table["values"] = records  # double → float rounds to nearest, as the C cast
    return STL_BINARY_HEADER + struct.pack("<I", len(records)) + table.tobytes()


@dataclass
class MeshDump:
    """What every mesh dump shares with DumpCustom: the schedule and the file name."""

    id: str
    group: str
    every: int
    path: str
    meshes: MeshList
    mesh_ids: tuple[str, ...] = ()  # the mesh fixes this dump holds (3.8 refuses to unfix them)
    first: bool = False
    pad: int = 0
    append: bool = False
    sort_id: bool = False
    user_format: str | None = None
    last_step: int | None = None
    every_var: str | None = None
    next_step: int | None = None
    columns: tuple[str, ...] = ()

    @property
    def multifile(self) -> bool:
        return "*" in self.path

    def formats(self) -> tuple[str, ...]:
        return ()  # dump_modify format does not change a mesh dump

    def due(self, step: int) -> bool:
        if self.every_var is not None:
            return self.next_step == step and self.last_step != step
        return step % self.every == 0 and self.last_step != step

    def frame_path(self, step: int) -> str:
        if not self.multifile:
            return self.path
        return self.path.replace("*", str(step).zfill(self.pad) if self.pad else str(step), 1)

    def _write_file(self, step: int, content, what: str) -> None:
        self._write_path(self.frame_path(step), step, content, what)

    def _write_path(self, name: str, step: int, content, what: str) -> None:
        make_folder(name)
        f = open_output(name, "wb" if isinstance(content, bytes) else "w", what)
        try:
            write_output(f, content, name, what, step)
        except OSError:
            discard(f)
            raise
        f.close()
        self.last_step = step

    def close(self) -> None:
        pass


@dataclass
class DumpMeshSTL(MeshDump):
    """One `dump mesh/stl`; `region` is a geometry Region (centroids inside are written); `part`
    'ghost' writes no triangles (a serial run without periodic boundaries has no ghost ones)."""

    binary: bool = False
    region: object = None
    part: str = "local"

    def write(self, step: int, state: ParticleState | None = None, domain: Domain | None = None,
              mask: np.ndarray | None = None, extra=None) -> None:
        meshes = [mesh for _, mesh in self.meshes()] if self.part != "ghost" else []
        records = stl_records(meshes, self.region)
        content = stl_binary_bytes(records) if self.binary else stl_ascii_text(records)
        self._write_file(step, content, "STL dump file")


# ---- mesh/vtk -------------------------------------------------------------------------------


@dataclass(frozen=True)
class MeshArray:
    """One VTK array: name, value type ('int' | 'double' | 'float') and values[n, components]."""

    name: str
    kind: str
    values: np.ndarray

    @property
    def components(self) -> int:
        return self.values.shape[1]


def mesh_containers(mesh: TriMesh, loads=None) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """The per-triangle containers 3.8 keeps for a mesh, by name: (scalars [n], vectors [n, 3]).
    `loads`: a mesh/surface/stress mesh's measurements (walls.mesh_fixes.MeshLoads), or None."""
    scalars = {"areaAcc": mesh.area_acc}
    vectors = {"surfaceNorm": mesh.surface_norm, "edgeLen": mesh.edge_len}
    if loads is not None and loads.stress:
        scalars.update(sigma_n=loads.sigma_n, sigma_t=loads.sigma_t)
        vectors["f"] = loads.force
    if loads is not None and loads.wear:
        scalars.update(wear=loads.wear_total, wear_step=loads.wear_step)
    return scalars, vectors


def _column(values) -> np.ndarray:
    return np.asarray(values, dtype=np.float64).reshape(-1, 1)


def cell_arrays(mesh: TriMesh, keywords: frozenset[str], containers: tuple[str, ...], loads=None) -> list[MeshArray]:
    """The per-triangle arrays of one mesh, in 3.8's order (what the mesh does not hold is left
    out: stress and wear exist on mesh/surface/stress meshes only)."""
    n = mesh.n
    stress = loads is not None and loads.stress
    out = []
    if "stress" in keywords and stress:
        out.append(MeshArray("normal_stress_average", "double", _column(loads.sigma_n)))
        out.append(MeshArray("shear_stress_average", "double", _column(loads.sigma_t)))
    if "stresscomponents" in keywords and stress:
        inv_area = 1.0 / np.asarray(mesh.area, dtype=np.float64)
        out.append(MeshArray("stress", "double", np.asarray(loads.force, dtype=np.float64) * inv_area[:, None]))
    if "id" in keywords:
        out.append(MeshArray("meshid", "int", np.arange(n, dtype=np.int64)[:, None]))
    if "wear" in keywords and loads is not None and loads.wear:
        out.append(MeshArray("wear", "double", _column(loads.wear_total)))
    if "owner" in keywords:
        out.append(MeshArray("owner", "int", np.zeros((n, 1), dtype=np.int64)))
    if "area" in keywords:
        out.append(MeshArray("area", "double", _column(mesh.area)))
    if "aedges" in keywords:
        out.append(MeshArray("active_edges", "int", mesh.edge_active.sum(axis=1, dtype=np.int64)[:, None]))
    if "acorners" in keywords:
        out.append(MeshArray("active_corners", "int", mesh.corner_active.sum(axis=1, dtype=np.int64)[:, None]))
    if "index" in keywords:
        out.append(MeshArray("index", "int", np.arange(n, dtype=np.int64)[:, None]))
    if "nneighs" in keywords:
        out.append(MeshArray("nneighs", "int", (mesh.neigh_faces >= 0).sum(axis=1, dtype=np.int64)[:, None]))
    scalars, vectors = mesh_containers(mesh, loads)
    out += [MeshArray(name, "double", _column(scalars[name])) for name in containers if name in scalars]
    out += [MeshArray(name, "double", np.asarray(vectors[name], dtype=np.float64).reshape(n, 3))
            for name in containers if name in vectors]
    return _unique(out)


def _unique(arrays: list[MeshArray]) -> list[MeshArray]:
    """One array per name, where it first came (VTK replaces an array added twice in place)."""
    seen, out = set(), []
    for a in arrays:
        if a.name not in seen:
            seen.add(a.name)
            out.append(a)
    return out


def _merge(blocks: list[list[MeshArray]], sizes: list[int]) -> list[MeshArray]:
    """The arrays of several meshes as one: each name over all meshes, zeros where one lacks it."""
    if len(blocks) == 1:
        return blocks[0]
    first = _unique([a for block in blocks for a in block])
    merged = []
    for proto in first:
        parts = []
        for block, size in zip(blocks, sizes):
            match = next((a for a in block if a.name == proto.name), None)
            parts.append(match.values if match is not None
                         else np.zeros((size, proto.components), dtype=proto.values.dtype))
        merged.append(MeshArray(proto.name, proto.kind, np.concatenate(parts)))
    return merged


def points_to_cells(arrays: list[MeshArray]) -> list[MeshArray]:
    """VTK's point → cell data: the mean of each triangle's 3 points (sum from 0, then / 3)."""
    out = []
    for a in arrays:
        v = a.values.reshape(-1, 3, a.components).astype(np.float64)
        mean = (((0.0 + v[:, 0]) + v[:, 1]) + v[:, 2]) / 3.0
        out.append(MeshArray(a.name, "double" if a.kind != "float" else "float", mean))
    return out


def cells_to_points(arrays: list[MeshArray]) -> list[MeshArray]:
    """VTK's cell → point data: every point has one cell, so its value (ints become float;
    the sum from 0 turns -0 into 0)."""
    out = []
    for a in arrays:
        values = np.repeat(a.values, 3, axis=0)
        if a.kind == "double":
            out.append(MeshArray(a.name, "double", 0.0 + values.astype(np.float64)))
        else:
            out.append(MeshArray(a.name, "float", np.float32(0.0) + values.astype(np.float32)))
    return out


def _array_text(a: MeshArray, count: int) -> str:
    flat = a.values.reshape(-1)
    if a.kind == "int":
        return f"{a.name} {a.components} {count} int\n" + _values_text(printf_values(flat, True), "%d")
    if a.kind == "float":
        return f"{a.name} {a.components} {count} float\n" + _values_text(flat.astype(np.float32).astype(np.float64)
                                                                        .tolist(), "%g")
    return f"{a.name} {a.components} {count} double\n" + _values_text(flat.astype(np.float64).tolist(), "%.11g")


def _field_text(section: str, count: int, arrays: list[MeshArray]) -> str:
    if not arrays:
        return ""
    return f"{section} {count}\nFIELD FieldData {len(arrays)}\n" + "".join(_array_text(a, count) for a in arrays)


def mesh_vtk_text(nodes: np.ndarray, cells: list[MeshArray], points: list[MeshArray], version: str = "5.1") -> str:
    """A legacy POLYDATA of triangles: nodes float64[n, 3, 3], cell and point arrays (already
    converted for the output mode)."""
    n = len(nodes)
    xyz = nodes.reshape(-1).astype(np.float32).astype(np.float64).tolist()
    out = [f"# vtk DataFile Version {version}\nGenerated by LIGGGHTS\nASCII\nDATASET POLYDATA\n",
           f"POINTS {3 * n} float\n", _values_text(xyz, "%g")]
    if version == "5.1":
        out.append(f"POLYGONS {n + 1} {3 * n}\nOFFSETS vtktypeint64\n")
        out.append(_values_text(list(range(0, 3 * n + 1, 3)), "%d"))
        out.append("CONNECTIVITY vtktypeint64\n")
        out.append(_values_text(list(range(3 * n)), "%d"))
    else:
        out.append(f"POLYGONS {n} {4 * n}\n")
        out.append("".join(f"3 {3 * t} {3 * t + 1} {3 * t + 2} \n" for t in range(n)))
    out.append(_field_text("CELL_DATA", n, cells))
    out.append(_field_text("POINT_DATA", 3 * n, points))
    return "".join(out)


_BINARY_TYPES = {"int": ">i4", "double": ">f8", "float": ">f4"}


def _field_binary(section: str, count: int, arrays: list[MeshArray]) -> bytes:
    if not arrays:
        return b""
    out = [f"{section} {count}\nFIELD FieldData {len(arrays)}\n".encode()]
    for a in arrays:
        out += [f"{a.name} {a.components} {count} {a.kind}\n".encode(), _be(a.values, _BINARY_TYPES[a.kind])]
    return b"".join(out)


def mesh_vtk_binary(nodes: np.ndarray, cells: list[MeshArray], points: list[MeshArray]) -> bytes:
    """The BINARY twin of mesh_vtk_text (version 5.1): big-endian values, a line break after each."""
    n = len(nodes)
    return b"".join([b"# vtk DataFile Version 5.1\nGenerated by LIGGGHTS\nBINARY\nDATASET POLYDATA\n",
                     f"POINTS {3 * n} float\n".encode(), _be(nodes.reshape(-1, 3), ">f4"),
                     f"POLYGONS {n + 1} {3 * n}\nOFFSETS vtktypeint64\n".encode(),
                     _be(np.arange(0, 3 * n + 1, 3), ">i8"), b"CONNECTIVITY vtktypeint64\n",
                     _be(np.arange(3 * n), ">i8"),
                     _field_binary("CELL_DATA", n, cells), _field_binary("POINT_DATA", 3 * n, points)])


_XML_TYPES = {"int": "Int32", "double": "Float64", "float": "Float32"}


def _xml(arrays: list[MeshArray]) -> list[XmlArray]:
    return [XmlArray(_XML_TYPES[a.kind], a.name, a.values) for a in arrays]


def mesh_vtp_text(nodes: np.ndarray, cells: list[MeshArray], points: list[MeshArray],
                  encoding: Encoding = Encoding()) -> str:
    """An XML PolyData of triangles (3 unshared points each) with the cell and point arrays."""
    n = len(nodes)
    return polydata_text(nodes.reshape(-1, 3), _xml(points), _xml(cells), polys=triangle_cells(n),
                         encoding=encoding)


@dataclass
class DumpMeshVTK(MeshDump):
    """One `dump mesh/vtk` (legacy .vtk). `velocity(mesh_id, mesh)` says whether a mesh has a
    velocity to write (by default `mesh_has_velocity`)."""

    keywords: frozenset = frozenset()
    containers: tuple[str, ...] = ()
    output: str = "face"
    legacy_version: str = "5.1"
    velocity: Callable[[str, TriMesh], bool] = mesh_has_velocity
    loads: Callable[[str], object] = _no_loads  # mesh id → its MeshLoads (mesh/surface/stress) or None
    binary: bool = False
    compressor: str | None = None

    @property
    def suffix(self) -> str:
        return self.path[self.path.rfind("."):]

    def arrays(self, meshes: list[tuple[str, TriMesh]]) -> tuple[list[MeshArray], list[MeshArray]]:
        """(cell arrays, point arrays) of the whole frame, converted for the output mode."""
        sizes = [m.n for _, m in meshes]
        cells = _merge([cell_arrays(m, self.keywords, self.containers, self.loads(mid)) for mid, m in meshes],
                       sizes)
        point_blocks = []
        for mid, m in meshes:
            has_v = "vel" in self.keywords and self.velocity(mid, m)
            point_blocks.append([MeshArray("v", "double", m.node_velocity.reshape(-1, 3))] if has_v else [])
        points = _merge(point_blocks, [3 * s for s in sizes])
        if self.output == "face":
            return cells + points_to_cells(points), []
        if self.output == "interpolate":
            return [], points + cells_to_points(cells)
        return cells, points

    def write(self, step: int, state: ParticleState | None = None, domain: Domain | None = None,
              mask: np.ndarray | None = None, extra=None) -> None:
        meshes = self.meshes()
        nodes = np.concatenate([m.nodes for _, m in meshes]) if meshes else np.zeros((0, 3, 3))
        cells, points = self.arrays(meshes)
        enc = Encoding(self.binary, self.compressor)
        if self.suffix == ".vtk":
            content = (mesh_vtk_binary(nodes, cells, points) if self.binary
                       else mesh_vtk_text(nodes, cells, points, self.legacy_version))
            self._write_file(step, content, "VTK dump file")
        elif self.suffix == ".vtp":
            self._write_file(step, mesh_vtp_text(nodes, cells, points, enc), "VTK dump file")
        else:  # .pvtp: the summary, then our one process's piece
            name = self.frame_path(step)
            piece = name[: -len(".pvtp")] + "_0.vtp"
            pieces = [piece[piece.rfind("/") + 1:]] if len(nodes) else []
            self._write_file(step, parallel_text("PolyData", _xml(points), pieces, enc, _xml(cells)), "VTK dump file")
            if pieces:
                self._write_path(piece, step, mesh_vtp_text(nodes, cells, points, enc), "VTK dump file")


def vtk_suffix_problem(path: str, style: str) -> str | None:
    """3.8's check of a mesh/vtk file name (None for .vtk, .vtp and .pvtp)."""
    allowed = "Allowed file extensions for this dump style are: .vtk .vtp .pvtp"
    if "%" in path:
        return (f"dump {style}: It is no longer allowed to enable parallel writing by setting the % character, "
                f"please see the documentation for help. {allowed}")
    dot = path.rfind(".")
    suffix = path[dot:] if dot >= 0 else ""
    if len(suffix) == 5:
        if suffix == ".pvtp":
            return None
        return f"dump {style}: Could not find allowed filetype for parallel writing. {allowed}"
    if len(suffix) == 4:
        if suffix not in (".vtk", ".vtp"):
            return f"dump {style}: Could not find allowed filetype for serial writing. {allowed}"
        return None
    return f"dump {style}: Could not find allowed filetype for writing of VTK file. {allowed}"
