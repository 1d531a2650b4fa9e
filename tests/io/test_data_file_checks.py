"""What read_data refuses, as LIGGGHTS 3.8 does: impossible atom counts (before allocating),
negative radii, non-positive densities, atom IDs below 1, Velocities rows for unknown IDs and
atoms outside the box or at NaN; and what it accepts: latin-1 bytes in comments."""

from __future__ import annotations

import numpy as np
import pytest

from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.io import data as datafile
from pyliggghts.io.data import DataFileError, NotTextError, append_atoms, parse_data, read_data_file

HEAD = "LAMMPS data file\n\n{n} atoms\n1 atom types\n\n-0.1 0.1 xlo xhi\n-0.1 0.1 ylo yhi\n-0.1 0.1 zlo zhi\n\n"
ROWS = ["1 1 0.01 2500 0.0 0.0 0.0", "2 1 0.01 2500 0.02 0.0 0.0"]


def text(rows=ROWS, n=None, velocities=None):
    out = HEAD.format(n=len(rows) if n is None else n) + "Atoms\n\n" + "\n".join(rows) + "\n"
    if velocities:
        out += "\nVelocities\n\n" + "\n".join(velocities) + "\n"
    return out


def error(read):
    with pytest.raises(DataFileError) as info:
        read()
    return str(info.value), info.value.line


def load(data, boundary=("ff", "ff", "ff"), state=None):
    state = ParticleState() if state is None else state
    domain = Domain(lo=data.lo.copy(), hi=data.hi.copy(), boundary=list(boundary))
    return state, append_atoms(state, domain, data)


@pytest.mark.parametrize("row, message", [
    ("2 1 -0.01 2500 0.02 0.0 0.0", "Invalid radius in Atoms section of data file: diameter -0.01 is negative"),
    ("2 1 0.01 0 0.02 0.0 0.0", "Invalid density in Atoms section of data file: density 0 is not positive"),
    ("2 1 0.01 -2500 0.02 0.0 0.0", "Invalid density in Atoms section of data file: density -2500 is not positive"),
    ("0 1 0.01 2500 0.02 0.0 0.0", "Invalid atom ID 0 in Atoms section of data file (atom IDs start at 1)"),
    ("-3 1 0.01 2500 0.02 0.0 0.0", "Invalid atom ID -3 in Atoms section of data file (atom IDs start at 1)"),
])
def test_bad_atom_values_are_refused_at_their_line(row, message, tmp_path):
    body = text([ROWS[0], row])
    assert error(lambda: parse_data(body)) == (message, 13)
    path = tmp_path / "data.bad"
    path.write_text(body)
    assert error(lambda: read_data_file(path)) == (message, 13)


def test_zero_diameter_is_a_point_particle():
    data = parse_data(text([ROWS[0], "2 1 0 2500 0.02 0.0 0.0"]))
    assert data.diameter.tolist() == [0.01, 0.0]


def test_huge_atom_count_fails_before_any_allocation(tmp_path):
    path = tmp_path / "data.big"
    path.write_text(text(n=10**12))
    message, line = error(lambda: read_data_file(path))
    assert line == 3 and message.startswith("Per-processor system is too big: the header declares "
                                            "1000000000000 atoms")
    path.write_text(text(n=10**6))
    message, line = error(lambda: read_data_file(path))
    assert line == 3 and message.startswith("the header declares 1000000 atoms, more than a file of ")
    assert error(lambda: parse_data(text(n=-2)))[0] == "invalid atom count -2 in the header"


def test_dev_zero_and_random_bytes_are_refused_without_reading_them_whole():
    with pytest.raises(NotTextError) as info:
        read_data_file("/dev/zero")
    assert info.value.reason == "nul"
    with pytest.raises(NotTextError) as info:
        read_data_file("/dev/urandom")  # non-ASCII from the first byte: NUL within the first MiB
    assert info.value.reason == "nul"


def test_non_ascii_file_over_the_cap_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(datafile, "MAX_DECODED_BYTES", 1000)
    path = tmp_path / "data.latin"
    path.write_bytes(("# caf\xe9\n" + text()).encode("latin-1") + b"#" * 2000 + b"\n")
    with pytest.raises(NotTextError) as info:
        read_data_file(path)
    assert info.value.reason == "too large"


def test_latin1_comment_is_accepted(tmp_path):
    path = tmp_path / "data.latin"
    path.write_bytes(text().replace("1 atom types", "1 atom types # caf\xe9 \xb5m").encode("latin-1"))
    data = read_data_file(path)
    assert data.tag.tolist() == [1, 2] and data.ntypes == 1


def test_velocity_for_an_unknown_id_is_an_error():
    data = parse_data(text(velocities=["1 0 0 0 0 0 0", "7 1 0 0 0 0 0"]))
    state = ParticleState()
    message = error(lambda: load(data, state=state))[0]
    assert message == ("Invalid atom ID in Velocities section of data file: atom 7 is not in the "
                       "Atoms section (1 such IDs)")
    assert state.n == 0


@pytest.mark.parametrize("x", ["0.5", "nan", "-0.1000001"])
def test_atom_outside_the_box_or_at_nan_is_an_error(x):
    data = parse_data(text([ROWS[0], f"2 1 0.01 2500 {x} 0.0 0.0"]))
    state = ParticleState()
    message = error(lambda: load(data, state=state))[0]
    assert state.n == 0  # nothing half-added
    assert message.startswith(f"Did not assign all atoms correctly: 1 of 2 atoms lie outside the box "
                              f"or at NaN, the first is atom 2 at ({float(x)!r} 0.0 0.0)")


def test_nan_along_a_periodic_axis_is_an_error_too():
    data = parse_data(text([ROWS[0], "2 1 0.01 2500 nan 0.0 0.0"]))
    assert error(lambda: load(data, ("pp", "ff", "ff")))[0].startswith("Did not assign all atoms correctly")
    data = parse_data(text([ROWS[0], "2 1 0.01 2500 0.15 0.0 0.0"]))
    state, n = load(data, ("pp", "ff", "ff"))  # wrapped, not refused
    assert n == 2 and np.isclose(state.x[1, 0], -0.05) and state.image[1, 0] == 1
