"""read_data / write_data (atom_style granular) against a LIGGGHTS 3.8 write_data file."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.io.data import DataFileError, append_atoms, data_text, parse_data

DATA = Path(__file__).parent / "data"


def load(text: str):
    data = parse_data(text)
    state = ParticleState()
    domain = Domain(data.lo.copy(), data.hi.copy(), (("f", "f"),) * 3)
    append_atoms(state, domain, data)
    return data, state, domain


def body(text: str) -> str:
    return text.split("\n", 1)[1]  # everything after the version header line


def test_liggghts_data_file_round_trips_byte_for_byte():
    text = (DATA / "data.liggghts").read_text()
    data, state, domain = load(text)
    assert data.natoms == 3 and data.ntypes == 2
    assert list(state.tag) == [3, 2, 1]
    assert state.type.tolist() == [0, 0, 1]
    # density 1.9999999999999998e+03 in the file gives back exactly the mass LIGGGHTS had
    out = data_text(state, domain, 2, 0, "Version LIGGGHTS-PUBLIC 3.8.0, pyliggghts")
    assert body(out) == body(text)
    assert out.startswith("LAMMPS data file via write_data, version Version LIGGGHTS-PUBLIC 3.8.0, pyliggghts, "
                          "timestep = 0\n")


def test_velocities_and_radius_are_read():
    _, state, _ = load((DATA / "data.liggghts").read_text())
    assert state.v[0].tolist() == [-3.3333333333, 0.0, 0.0]
    assert state.omega[2].tolist() == [3.0, -1.0, 0.123456789]
    assert state.radius.tolist() == [0.00615, 0.004, 0.005]


def test_periodic_atoms_are_wrapped_with_image_flags():
    text = ("x\n\n1 atoms\n1 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms\n\n"
            "1 1 0.1 1000 1.25 0.5 0.5 0 0 0\n")
    data = parse_data(text)
    state = ParticleState()
    append_atoms(state, Domain(np.zeros(3), np.ones(3), (("p", "p"), ("f", "f"), ("f", "f"))), data)
    assert state.x[0].tolist() == [0.25, 0.5, 0.5]
    assert state.image[0].tolist() == [1, 0, 0]


def test_bad_atom_line_names_its_line():
    text = "x\n\n1 atoms\n1 atom types\n\nAtoms\n\n1 1 0.1 1000 0.5 0.5\n"
    with pytest.raises(DataFileError, match="needs 'id type diameter density x y z") as info:
        parse_data(text)
    assert info.value.line == 8


def test_type_out_of_range_is_rejected():
    text = "x\n\n1 atoms\n1 atom types\n\nAtoms\n\n1 2 0.1 1000 0.5 0.5 0.5\n"
    with pytest.raises(DataFileError, match="Invalid atom type 2"):
        parse_data(text)


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs Debian's liggghts")
def test_liggghts_reads_our_write_data(tmp_path):
    _, state, domain = load((DATA / "data.liggghts").read_text())
    state.x[1, 2] = 0.0731234567890123  # a value LIGGGHTS did not write itself
    ours = data_text(state, domain, 2, 0, "Version LIGGGHTS-PUBLIC 3.8.0, pyliggghts")
    (tmp_path / "ours.data").write_text(ours)
    (tmp_path / "in.rw").write_text("atom_style granular\natom_modify map array\nboundary f f f\n"
                                    "newton off\ncommunicate single vel yes\nunits si\n"
                                    "read_data ours.data\nwrite_data theirs.data\n")
    subprocess.run(["liggghts", "-in", "in.rw", "-log", "none"], cwd=tmp_path, check=True,
                   capture_output=True, timeout=60)
    assert body((tmp_path / "theirs.data").read_text()) == body(ours)
