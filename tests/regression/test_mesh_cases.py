"""Properties of the mesh reference cases themselves (each case is also run against its
LIGGGHTS 3.8 reference by test_references.py)."""

from __future__ import annotations

import gzip
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFS = ROOT / "reference_outputs"


def _read(path: pathlib.Path) -> bytes:
    return gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()


def test_binary_and_ascii_stl_of_one_geometry_give_one_run():
    a = _read(REFS / "mesh_ascii_stl" / "dump.mesh_stl")
    b = _read(REFS / "mesh_binary_stl" / "dump.mesh_stl")
    assert a == b and a.count(b"ITEM: TIMESTEP") == 31
    assert (ROOT / "inputs" / "mesh_binary_stl" / "fan.stl").read_bytes()[:6] != b"solid "


def test_the_hopper_discharges_through_the_outlet():
    log = (REFS / "mesh_hopper_discharge" / "log.liggghts").read_text().splitlines()
    last = next(line for line in reversed(log) if line.strip().startswith("15000 "))
    step, atoms, ke, mass, particles, rate = last.split()
    assert int(atoms) == 238 and int(particles) == 56 and float(mass) > 0.0


def test_store_force_keeps_each_atoms_wall_forces_byte_for_byte(tmp_path):
    """`store_force yes` on a mesh wall (a sphere on a fold touches both faces: 3.8 sums the
    two contacts' forces triangle by triangle) and on a primitive floor: the per-atom vectors
    force_walls and force_floor in the dump are LIGGGHTS's own bytes, and they are not zero."""
    import io
    import shutil

    from pyliggghts.interp.interpreter import run_file

    case = "mesh_store_force"
    shutil.copytree(ROOT / "inputs" / case, tmp_path, dirs_exist_ok=True)
    run_file(f"in.{case}", cwd=str(tmp_path), screen=io.StringIO())
    ref = _read(REFS / case / f"dump.{case}")
    assert (tmp_path / f"dump.{case}").read_bytes() == ref
    rows = [line.split() for line in ref.decode().splitlines() if len(line.split()) == 16]
    assert sum(any(float(w) != 0.0 for w in r[10:13]) for r in rows) > 10
    assert sum(any(float(w) != 0.0 for w in r[13:16]) for r in rows) > 10
