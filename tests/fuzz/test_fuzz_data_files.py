"""Property-based fuzzing of the data-file reader (hypothesis): random edits of a good data file,
as text and as bytes on disk, never give anything but the reader's own errors (DataFileError,
NotTextError) or a number it could not read (ValueError, OverflowError, which read_data reports
as 'malformed data file'); what it accepts is added to a state whole or not at all.
Bounded for CI: derandomized, a fixed number of examples, no deadline."""

import tempfile
from pathlib import Path

import pytest

pytest.importorskip("hypothesis")  # in the [test] extras

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.io.data import DataFileError, append_atoms, parse_data, read_data_file

GOOD = """LAMMPS data file

3 atoms
2 atom types

-0.1 0.1 xlo xhi
-0.1 0.1 ylo yhi
-0.1 0.1 zlo zhi

Atoms

1 1 0.01 2500 0.0 0.0 0.0
2 2 0.01 2500 0.02 0.0 0.0 0 0 0
3 1 0.008 2000 -0.02 0.01 0.0

Velocities

1 0.1 0 0 0 0 0
2 0 0 0 0 0 0
3 -0.1 0 0 0 0 0
"""
TOKENS = ["nan", "inf", "-1", "0", "1e400", "-0", "1e", "99999999999999999999", "#", "\x00", "\xe9", "\r",
          "\t", "Atoms", "Velocities", "Masses", "atoms", "xlo xhi", "", "\n", "1e12 atoms", "3 3 3"]
ALLOWED = (DataFileError, ValueError, OverflowError)  # NotTextError is a DataFileError


@st.composite
def edited(draw):
    lines = GOOD.split("\n")
    for _ in range(draw(st.integers(1, 4))):
        k = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["delete", "duplicate", "word", "insert", "cut"]))
        if kind == "delete":
            del lines[k]
        elif kind == "duplicate":
            lines.insert(k, lines[k])
        elif kind == "word":
            words = lines[k].split(" ")
            words[draw(st.integers(0, len(words) - 1))] = draw(st.sampled_from(TOKENS))
            lines[k] = " ".join(words)
        elif kind == "insert":
            lines.insert(k, draw(st.sampled_from(TOKENS)))
        else:
            text = "\n".join(lines)
            lines = text[: draw(st.integers(0, len(text)))].split("\n")
        if not lines:
            lines = [""]
    return "\n".join(lines)


def load(data):
    state = ParticleState()
    domain = Domain(lo=data.lo.copy(), hi=data.hi.copy(), boundary=[("f", "f")] * 3)
    before = state.n
    try:
        n = append_atoms(state, domain, data)
    except DataFileError:
        assert state.n == before  # refused whole
        return
    assert n == state.n == len(data.tag)


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(edited())
def test_edited_data_text_gives_only_reader_errors(text):
    try:
        data = parse_data(text)
    except ALLOWED:
        return
    load(data)


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(edited(), st.sampled_from(["utf-8", "latin-1"]))
def test_edited_data_file_on_disk_gives_only_reader_errors(text, encoding):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "data.fuzz"
        path.write_bytes(text.encode(encoding, errors="replace"))
        try:
            data = read_data_file(path)
        except ALLOWED:
            return
        load(data)
