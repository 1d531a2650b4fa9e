"""read_data's bulk path (numpy-parsed chunks, one bulk append) against its line-by-line path:
the same doubles bit for bit, the same errors at the same lines, exact capacity, lean memory."""

from __future__ import annotations

import math
import pathlib
import tracemalloc

import numpy as np
import pytest

from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.io import data as datafile
from pyliggghts.io.data import DataFileError, NotTextError, append_atoms, parse_data, read_data_file

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA_FILES = sorted({p for pattern in ("inputs/*/data.*", "tests/**/data.*", "bench/data/*.data")
                     for p in ROOT.glob(pattern) if p.is_file() and p.stat().st_size < 4_000_000})
FIELDS = ("tag", "type", "diameter", "density", "x", "image", "lo", "hi", "vel_tag", "vel")

HEAD = "LAMMPS data file\n\n{n} atoms\n2 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\n"
ROWS = ["1 1 0.1 2500 0.25 0.5 0.5 0 0 0", "2 2 0.2 2500.5 0.75 0.5 0.5 0 1 -1",
        "3 1 0 7 1.0000000000000002e-1 5e-1 0.3333333333333333 0 0 0"]
GOOD = HEAD.format(n=3) + "Atoms\n\n" + "\n".join(ROWS) + "\n\nVelocities\n\n" + \
    "3 1 2 3 4 5 6\n1 -1e-3 0 0 0.5 0.25 0.125\n2 0 0 0 0 0 0\n"


def line_by_line(monkeypatch):
    """Make the bulk parser give up on every chunk, leaving the line parser to do all rows."""
    monkeypatch.setattr(datafile, "_bulk", lambda chunk, rows, dtype: None)


def assert_same(a, b):
    for name in FIELDS:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert np.array_equal(x.view(np.uint8), y.view(np.uint8)), name  # bit for bit, NaN included
    assert (a.natoms, a.ntypes) == (b.natoms, b.ntypes)


def outcome(read):
    try:
        return read()
    except DataFileError as exc:
        return (type(exc).__name__, str(exc), exc.line)
    except (ValueError, OverflowError) as exc:
        return (type(exc).__name__, str(exc))


@pytest.mark.parametrize("path", DATA_FILES, ids=lambda p: p.name)
def test_bulk_numbers_are_bit_identical_to_float(path, monkeypatch):
    fast = read_data_file(path)
    assert fast.natoms == len(fast.tag) > 0
    line_by_line(monkeypatch)
    assert_same(fast, read_data_file(path))
    assert_same(fast, parse_data(path.read_text()))


def test_good_file_values():
    data = parse_data(GOOD)
    assert data.tag.tolist() == [1, 2, 3] and data.type.tolist() == [1, 2, 1]
    assert data.x[2].tolist() == [float("1.0000000000000002e-1"), 0.5, 0.3333333333333333]
    assert data.image[1].tolist() == [0, 1, -1]
    assert data.density[1] == 2500.5 and data.n_velocities == 3
    assert data.velocities[1] == (-1e-3, 0.0, 0.0, 0.5, 0.25, 0.125)


# (what to do to GOOD, expected error text, expected line)
BROKEN = [
    (lambda t: t.replace("2500.5", "2500.5x"), "non-numeric value in an Atoms line", 13),
    (lambda t: t.replace("2 2 0.2", "2.0 2 0.2"), "non-numeric value in an Atoms line", 13),
    (lambda t: t.replace("0 1 -1", "0 1 1.0"), "non-numeric value in an Atoms line", 13),
    (lambda t: t.replace("0 1 -1", "0 1 2147483648"), "Python integer 2147483648 out of bounds for int32", None),
    (lambda t: t.replace("0 1 -1", "0 1"), "got 9 values", 13),
    (lambda t: t.replace("2 2 0.2", "2 3 0.2"), "Invalid atom type 3", 13),
    (lambda t: t.replace("2 2 0.2", "2 0 0.2"), "Invalid atom type 0", 13),
    (lambda t: t.replace("3 1 2 3 4 5 6", "3 1 2 3 4 5"), "a Velocities line needs", 18),
    (lambda t: t.replace("3 1 2 3 4 5 6", "3 1 2 3 4 5 6e"), "could not convert string to float: '6e'", None),
    (lambda t: t.replace("Velocities", "Velocity"), "unknown section 'Velocity'", 16),
    (lambda t: t.replace("Velocities", "Bonds"), "section 'Bonds' is not supported", 16),
    (lambda t: t[: t.index("2 0 0 0")], "unexpected end of data file in section 'Velocities'", 19),
    (lambda t: t[: t.index("Atoms") + 6], "unexpected end of data file in section 'Atoms'", 11),
    (lambda t: t[: t.index("Atoms") + 5], "unexpected end of data file in section 'Atoms'", 11),
    (lambda t: t.replace("0 1 zlo", "0 zlo"), "invalid header line '0 zlo zhi'", 8),
]


@pytest.mark.parametrize("case", range(len(BROKEN)))
def test_errors_are_the_line_parsers_errors(case, tmp_path, monkeypatch):
    edit, message, line = BROKEN[case]
    text = edit(GOOD)
    path = tmp_path / "data.bad"
    path.write_text(text)
    fast = outcome(lambda: read_data_file(path))
    assert message in fast[1] and (line is None or fast[2] == line), fast
    assert outcome(lambda: parse_data(text)) == fast
    line_by_line(monkeypatch)
    assert outcome(lambda: read_data_file(path)) == fast


ODD_TOKENS = ["nan(1)", "infinity", "-Infinity", "+inf", "1e+", "1E5", "1.e5", ".e5", "0001", "1__0", "_1",
              "1.5e0_1", "0b1", "0o7", "0x1p3", "1j", "1,5", "1d5", "--1", "1-2", "+-1", "١", "1e400",
              "-1e-400", "4.9406564584124654e-324", "2.2250738585072011e-308", "9007199254740993"]


@pytest.mark.parametrize("column", [0, 1, 4, 9])
def test_odd_tokens_read_as_int_and_float_read_them(column, tmp_path, monkeypatch):
    """Each token in an int (id, type, image) or a float column: numpy's verdict must be
    int()'s or float()'s, value or error alike."""
    for token in ODD_TOKENS:
        words = ROWS[1].split()
        words[column] = token
        text = GOOD.replace(ROWS[1], " ".join(words))
        path = tmp_path / "data.tok"
        path.write_text(text, encoding="utf-8")
        with monkeypatch.context() as m:
            fast = outcome(lambda: read_data_file(path))
            line_by_line(m)
            slow = outcome(lambda: read_data_file(path))
        if isinstance(fast, tuple):
            assert fast == slow, token
        else:
            assert_same(fast, slow)


@pytest.mark.parametrize("chunk", [1, 2, 3])
def test_chunk_boundaries_keep_line_numbers(chunk, tmp_path, monkeypatch):
    """Blank and comment-only lines between rows, chunks of a few lines: a bad row deep in the
    section is still named by its own line."""
    monkeypatch.setattr(datafile, "_CHUNK", chunk)
    rows = [f"{i} 1 0.1 2500 0.{i} 0.5 0.5" + (" # c" if i % 3 == 0 else "") for i in range(1, 10)]
    for at in (7, 3, 2):
        rows.insert(at, "   # comment only" if at == 3 else "")
    rows[-1] = "9 1 0.1 2500 0.9 0.5"  # line 23: a column short
    text = HEAD.format(n=9) + "Atoms\n\n" + "\n".join(rows) + "\n"
    path = tmp_path / "data.chunks"
    path.write_text(text)
    assert outcome(lambda: read_data_file(path))[2] == outcome(lambda: parse_data(text))[2] == 23
    path.write_text(text.replace("0.9 0.5\n", "0.9 0.5 0.5\n"))
    fast = read_data_file(path)
    assert fast.tag.tolist() == list(range(1, 10)) and fast.x[8].tolist() == [0.9, 0.5, 0.5]
    line_by_line(monkeypatch)
    assert_same(fast, read_data_file(path))


def test_mixed_image_columns_and_odd_numbers_fall_back_to_the_line_parser(tmp_path):
    """Rows with and without image flags, '1_0' (float() reads it), 'nan': what float() says."""
    rows = ["1 1 0.1 2500 0.5 0.5 0.5", "2 1 0.1 2_500 0.5 0.5 0.5 1 0 0", "3 1 0.1 2500 -nan 0.5 0.5"]
    path = tmp_path / "data.odd"
    path.write_text(HEAD.format(n=3) + "Atoms\n\n" + "\n".join(rows) + "\n")
    data = read_data_file(path)
    assert data.density.tolist() == [2500.0, 2500.0, 2500.0]
    assert data.image.tolist() == [[0, 0, 0], [1, 0, 0], [0, 0, 0]]
    assert math.isnan(data.x[2, 0]) and math.copysign(1.0, data.x[2, 0]) == -1.0


@pytest.mark.parametrize("newline", ["\r\n", "\r", "\x0c", "\u2028"])
def test_line_ends_count_lines_as_splitlines_does(newline, tmp_path):
    text = GOOD.replace("2500.5", "2500.5x").replace("\n", newline)
    path = tmp_path / "data.nl"
    path.write_bytes(text.encode())
    assert outcome(lambda: read_data_file(path)) == outcome(lambda: parse_data(text))
    assert outcome(lambda: read_data_file(path))[2] == 13
    path.write_bytes(GOOD.replace("\n", newline).encode())
    assert_same(read_data_file(path), parse_data(GOOD))


@pytest.mark.parametrize("raw, reason", [(b"", "empty"), (b" \n\t\n", "empty"), (b"\x1f\n", "empty"),
                                          (b"x\n\x00\n", "nul"), (b"x\n\xff\x00\n", "nul"),
                                          (b"\x1f\x8b\x08\x00", "gzip")])
def test_not_text(raw, reason, tmp_path):
    path = tmp_path / "data.bin"
    path.write_bytes(raw)
    with pytest.raises(NotTextError) as info:
        read_data_file(path)
    assert info.value.reason == reason


@pytest.fixture(scope="module")
def big_data_file(tmp_path_factory):
    """A 10 000-sphere data file with Velocities, like bench/data/bed_10000.data (which is
    git-ignored, so a clean clone does not have it)."""
    rng = np.random.default_rng(3)
    n = 10000
    x = rng.uniform(-0.02, 0.02, (n, 3))
    v = rng.normal(0.0, 0.01, (n, 6))
    lines = ["bench-like bed", "", f"{n} atoms", "1 atom types", "", "-0.03 0.03 xlo xhi",
             "-0.03 0.03 ylo yhi", "-0.03 0.03 zlo zhi", "", "Atoms", ""]
    lines += [f"{i + 1} 1 0.002 2500 {x[i, 0]:.17g} {x[i, 1]:.17g} {x[i, 2]:.17g}" for i in range(n)]
    lines += ["", "Velocities", ""]
    lines += [" ".join([str(i + 1)] + [f"{c:.17g}" for c in v[i]]) for i in range(n)]
    path = tmp_path_factory.mktemp("big") / "bed_10000.data"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_bulk_append_fills_exact_capacity_with_the_per_atom_values(tmp_path, big_data_file):
    data = parse_data(GOOD)
    state = ParticleState()
    assert append_atoms(state, Domain(data.lo.copy(), data.hi.copy()), data) == 3
    assert len(state.arrays["tag"]) == state.n == 3  # not 16, not a doubled capacity
    r = state.radius
    assert r.tolist() == [0.05, 0.1, 0.0]
    assert state.rmass[1] == 4.0 * math.pi / 3.0 * 0.1 * 0.1 * 0.1 * 2500.5
    assert state.rmass[2] == 7.0  # a point particle's mass is its "density"
    assert state.v[0].tolist() == [-1e-3, 0.0, 0.0] and state.omega[2].tolist() == [4.0, 5.0, 6.0]
    assert state.type.tolist() == [0, 1, 0] and state.mask.tolist() == [1, 1, 1]
    big = read_data_file(big_data_file)
    state = ParticleState()
    append_atoms(state, Domain(big.lo.copy(), big.hi.copy()), big)
    assert len(state.arrays["x"]) == state.n == 10000


def test_velocities_by_tag_last_row_wins():
    text = (HEAD.format(n=3) + "Atoms\n\n" + "\n".join(ROWS) + "\n\nVelocities\n\n"
            "2 1 1 1 1 1 1\n3 5 5 5 5 5 5\n2 2 2 2 2 2 2\n")
    data = parse_data(text)
    assert data.n_velocities == 2
    state = ParticleState()
    append_atoms(state, Domain(data.lo.copy(), data.hi.copy()), data)
    assert state.v.tolist() == [[0, 0, 0], [2, 2, 2], [5, 5, 5]]
    assert state.omega.tolist() == [[0, 0, 0], [2, 2, 2], [5, 5, 5]]


def wrap_reference(x, image, lo, hi):
    """LAMMPS's per-atom remap, one box length at a time, in Python floats."""
    length = hi - lo
    while x < lo:
        x += length
        image -= 1
    while x >= hi:
        x -= length
        image += 1
    return max(x, lo), image


def test_periodic_wrap_matches_per_atom_remap():
    rng = np.random.default_rng(7)
    n = 300
    data = datafile.DataFile(natoms=n, ntypes=1, lo=np.array([-0.3, 0.0, 0.1]), hi=np.array([0.7, 1.0, 0.2]))
    data.tag = np.arange(1, n + 1)
    data.type = np.ones(n, np.int32)
    data.diameter = np.full(n, 0.01)
    data.density = np.full(n, 2500.0)
    data.x = rng.uniform(-1, 1, (n, 3)) * rng.choice([0.5, 3.0, 40.0], (n, 3))
    data.x[:5, 0] = [-0.3, 0.7, -1e-17, 0.7 - 1e-17, -30.3]
    data.x[:, 1] = rng.uniform(0.0, 1.0, n)  # inside along the fixed axis
    data.image = rng.integers(-2, 3, (n, 3)).astype(np.int32)
    domain = Domain(data.lo, data.hi, (("p", "p"), ("f", "f"), ("p", "p")))
    state = ParticleState()
    assert append_atoms(state, domain, data) == state.n == n and state.tag.tolist() == data.tag.tolist()
    for k in range(n):
        i = k
        for d in (0, 2):
            x, image = wrap_reference(float(data.x[i, d]), int(data.image[i, d]), data.lo[d], data.hi[d])
            assert (state.x[k, d], state.image[k, d]) == (x, image)


def test_unwrappable_coordinate_is_an_error_not_a_hang():
    data = parse_data(GOOD.replace("0.25 0.5 0.5", "inf 0.5 0.5"))
    with pytest.raises(DataFileError, match="atom 1 has x = inf, too far outside the periodic box"):
        append_atoms(ParticleState(), Domain(data.lo, data.hi, (("p", "p"),) * 3), data)


def test_peak_memory_stays_near_the_final_arrays(big_data_file):
    path = big_data_file
    read_data_file(path)  # warm imports
    tracemalloc.start()
    try:
        data = read_data_file(path)
        state = ParticleState()
        append_atoms(state, Domain(data.lo.copy(), data.hi.copy()), data)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    final = sum(a.nbytes for a in state.arrays.values())
    assert final == 172 * state.n
    assert (peak - final) / state.n < 250, (peak - final) / state.n
