"""dump custom text: byte-identical to LIGGGHTS 3.8 for a given state (reference in data/)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.io.data import sphere_mass
from pyliggghts.output.dump import DumpCustom, frame_text

DATA = Path(__file__).parent / "data"

# the three atoms of data/in.dump, in the local order LIGGGHTS had after its setup sort (3, 2, 1)
ATOMS = [
    # tag, type, x, v, omega, diameter, density
    (3, 1, (0.03, -0.04, 0.001), (-3.3333333333, 0.0, 0.0), (0.0, 0.0, 12345.678), 0.0123, 1500.5),
    (2, 1, (-0.01, 0.02, 0.05), (0.0, 0.0, -0.0980509), (0.0, 0.0, 0.0), 0.008, 2000.0),
    (1, 2, (0.0274034, 0.00956449, 0.128732), (0.1, -0.25, 1.5e-7), (3.0, -1.0, 0.123456789), 0.01, 2500.0),
]


def make_state() -> tuple[ParticleState, Domain]:
    state = ParticleState()
    for tag, typ, x, v, w, d, rho in ATOMS:
        r = 0.5 * d
        state.append(1, tag=tag, type=typ - 1, mask=1, x=x, v=v, omega=w, radius=r,
                     rmass=sphere_mass(r, rho), density=rho)
    domain = Domain(np.array([-0.05, -0.05, 0.0]), np.array([0.05, 0.05, 0.15]))
    return state, domain


def write(tmp_path, columns, **options) -> str:
    state, domain = make_state()
    dump = DumpCustom("d", "all", 1, str(tmp_path / "dump.txt"), tuple(columns.split()), **options)
    dump.write(0, state, domain, np.ones(state.n, bool))
    dump.close()
    return (tmp_path / "dump.txt").read_text()


def test_default_format_dump_is_byte_identical_to_liggghts(tmp_path):
    columns = ("id type x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz radius diameter "
               "mass density xs ys zs ix iy iz")
    assert write(tmp_path, columns, sort_id=True) == (DATA / "dump.default.txt").read_text()


def test_one_string_format_dump_is_byte_identical_to_liggghts(tmp_path):
    fmt = "%d %d " + " ".join(["%.17g"] * 11)
    text = write(tmp_path, "id type x y z vx vy vz omegax omegay omegaz radius mass", user_format=fmt)
    assert text == (DATA / "dump.exact.txt").read_text()


def test_every_line_has_a_trailing_space():
    state, domain = make_state()
    text = frame_text(5, domain, ("id", "x"), [state.tag, state.x[:, 0]], ("%d", "%g"))
    lines = text.splitlines()
    assert lines[1] == "5" and lines[3] == "3"
    assert lines[4] == "ITEM: BOX BOUNDS ff ff ff"
    assert lines[8] == "ITEM: ATOMS id x "
    assert lines[9:] == ["3 0.03 ", "2 -0.01 ", "1 0.0274034 "]


def test_wildcard_writes_one_file_per_frame_and_skips_already_written_steps(tmp_path):
    state, domain = make_state()
    dump = DumpCustom("d", "all", 10, str(tmp_path / "dump.*.txt"), ("id",), pad=4)
    mask = np.array([True, False, True])
    for step in (0, 10, 10, 20):
        if dump.due(step):
            dump.write(step, state, domain, mask)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dump.0000.txt", "dump.0010.txt", "dump.0020.txt"]
    assert (tmp_path / "dump.0010.txt").read_text().endswith("ITEM: ATOMS id \n3 \n1 \n")


def test_short_format_string_is_rejected():
    dump = DumpCustom("d", "all", 1, "x", ("id", "x", "y"), user_format="%d %g")
    with pytest.raises(ValueError, match="too short: 2 formats for 3 columns"):
        dump.formats()


def test_frames_are_complete_on_disk_after_each_write(tmp_path):
    state, domain = make_state()
    dump = DumpCustom("d", "all", 1, str(tmp_path / "d.txt"), ("id", "z"))
    dump.write(0, state, domain, np.ones(3, bool))
    # the file is still open, yet the whole frame is already readable
    assert (tmp_path / "d.txt").read_text().count("ITEM: TIMESTEP") == 1
    dump.write(1, state, domain, np.ones(3, bool))
    assert (tmp_path / "d.txt").read_text().count("\n") == 2 * (9 + 3)
    dump.close()
