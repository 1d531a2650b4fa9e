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
