"""Reading LIGGGHTS 3.8's binary restart files (io/liggghts_restart.py), on the files LIGGGHTS
wrote for the reference cases: the header, the fix sections and every atom value against the
`write_data` file LIGGGHTS wrote at the same step; truncated and edited files give one
LiggghtsRestartError line naming the file; `read_restart` routes such a file to this reader
and hands each redefined fix its state."""

from __future__ import annotations

import gzip
import io
import pathlib
import random
import struct

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import Interpreter
from pyliggghts.io.data import read_data_file
from pyliggghts.io.liggghts_restart import LiggghtsRestartError, is_liggghts_restart, read_liggghts_restart

ROOT = pathlib.Path(__file__).resolve().parents[2]
WALLS = ROOT / "inputs" / "restart_liggghts_walls" / "restart.walls"
WALLS_DATA = ROOT / "tests" / "io" / "data" / "data.walls_3000"
STREAM = ROOT / "reference_outputs" / "tutorials_insert_stream_reset_timestep" / "liggghts.restart.gz"


@pytest.fixture(scope="module")
def walls():
    return read_liggghts_restart(str(WALLS))


def test_header_of_the_walls_file(walls):
    assert walls.version.startswith("Version LIGGGHTS-PUBLIC 3.8.0")
    assert (walls.units, walls.step, walls.dimension, walls.nprocs) == ("si", 3000, 3, 1)
    assert walls.boundary == (("f", "f"),) * 3 and walls.atom_style == "granular"
    assert (walls.natoms, walls.ntypes, walls.newton_pair) == (147, 3, 0)
    assert walls.lo.tolist() == [-0.015, -0.015, 0.0] and walls.hi.tolist() == [0.015, 0.015, 0.04]
    assert walls.groups == ["all"] and walls.masses is None
    assert walls.pair_style == "gran" and walls.pair_hash == 131  # hertz + tangential history


def test_fix_sections_of_the_walls_file(walls):
    ids = [f"history_w{k}" for k in range(5)]
    assert [(f.id, f.style) for f in walls.global_fixes] == \
        [(i, "property/atom") for i in ids] + [("contacthistory", "contacthistory")]
    assert [f.values.tolist() for f in walls.global_fixes] == [[3.0]] * 5 + [[3.0, 1.0]]
    assert [(f.id, f.maxsize) for f in walls.peratom_fixes] == [(i, 4) for i in ids] + [("contacthistory", 6)]
    for fix in walls.peratom_fixes[:5]:  # three shear components per atom and wall
        assert np.all(np.diff(fix.start) == 3)
    history = walls.peratom_fix("contacthistory", "contacthistory")
    npartner = np.array([history.of_atom(k)[:1].view(np.int64)[0] for k in range(walls.natoms)])
    assert np.array_equal(np.diff(history.start), 1 + 4 * npartner)
    assert npartner.max() == 1 and npartner.sum() == 16
    # each of the 8 contacts is in both partners' lists, the shear negated in the second
    entries = {}
    for k in range(walls.natoms):
        rec = history.of_atom(k)
        if npartner[k]:
            entries[(int(walls.tag[k]), int(rec[1:2].view(np.int64)[0]))] = rec[2:5]
    assert len(entries) == 16
    for (a, b), shear in entries.items():
        assert np.array_equal(entries[(b, a)], -shear) and np.any(shear != 0)
    floor = walls.peratom_fix("history_w0", "property/atom").values.reshape(-1, 3)
    assert np.count_nonzero(np.abs(floor).sum(axis=1)) > 0  # atoms resting on the floor


def test_every_atom_value_equals_liggghts_write_data_at_the_same_step(walls):
    data = read_data_file(str(WALLS_DATA))
    assert np.array_equal(walls.tag, data.tag)  # the same (local) order
    assert np.array_equal(walls.type, data.type)
    assert np.array_equal(walls.x, data.x) and np.array_equal(walls.image, data.image)
    assert np.array_equal(2.0 * walls.radius, data.diameter) and np.array_equal(walls.density, data.density)
    assert np.array_equal(data.vel_tag, walls.tag)
    assert np.array_equal(walls.v, data.vel[:, :3]) and np.array_equal(walls.omega, data.vel[:, 3:])
    assert np.all(walls.mask == 1) and np.all(walls.rmass > 0)


def test_the_stream_tutorials_file(tmp_path):
    path = tmp_path / "liggghts.restart"
    path.write_bytes(gzip.decompress(STREAM.read_bytes()))
    r = read_liggghts_restart(str(path))
    assert (r.step, r.natoms, r.boundary) == (100001, 1200, (("m", "m"),) * 3)
    assert r.groups == ["all", "nve_group"] and set(np.unique(r.mask)) <= {1, 3}
    ins = r.global_fix("ins", "insert/stream").values
    assert ins[1:4].tolist() == [1200.0, 1.0, 120001.0]  # inserted, first and next insertion step
    assert r.global_fix("pts1", "particletemplate/sphere").values.tolist() == [1.0, 15485863.0, 15485863.0]
    release = r.peratom_fix("release_fix_insert_stream", "property/atom")
    assert np.all(np.diff(release.start) == 14)
    assert r.global_fix("ins_mesh", "mesh/surface").values[:3].tolist()[1:] == [10.0, 0.0]


def test_detection_by_the_opening_bytes(tmp_path):
    assert is_liggghts_restart(str(WALLS))
    ours = tmp_path / "ours.npz"
    ours.write_bytes(b"PK\x03\x04" + bytes(60))
    assert not is_liggghts_restart(str(ours)) and not is_liggghts_restart(str(tmp_path / "missing"))


# ---- hostile files --------------------------------------------------------------------------

def _error(tmp_path, data: bytes) -> str:
    path = tmp_path / "edited.restart"
    path.write_bytes(data)
    with pytest.raises(LiggghtsRestartError) as info:
        read_liggghts_restart(str(path))
    message = str(info.value)
    assert "\n" not in message and str(path) in message
    return message


@pytest.mark.parametrize("keep", [3, 20, 600, 1000, 1600, 30000, 47532])
def test_truncated_files(tmp_path, keep):
    message = _error(tmp_path, WALLS.read_bytes()[:keep])
    assert "truncated" in message or "bad" in message


def test_a_huge_atom_chunk_size_is_refused_before_allocating(tmp_path):
    data = bytearray(WALLS.read_bytes())
    chunk = len(data) - 8 * 5797 - 4  # the one chunk: int32 size, then its doubles
    assert struct.unpack_from("<i", data, chunk)[0] == 5797
    struct.pack_into("<i", data, chunk, 2**31 - 1)
    assert "truncated: an atom chunk needs 17179869176 bytes" in _error(tmp_path, bytes(data))
    struct.pack_into("<i", data, chunk, -5)
    assert "negative size -5 of an atom chunk" in _error(tmp_path, bytes(data))


def test_edited_counts_and_lengths(tmp_path):
    data = WALLS.read_bytes()
    natoms = data.index(struct.pack("<i", 23)) + 4  # NATOMS entry: code 23, int64 value
    edited = data[:natoms] + struct.pack("<q", 148) + data[natoms + 8:]
    assert "the header says 148 atoms, the file holds 147" in _error(tmp_path, edited)
    version_length = data[:4] + struct.pack("<i", 10**9) + data[8:]
    assert "bad length 1000000000 of header entry 0" in _error(tmp_path, version_length)
    first_atom = len(data) - 8 * 5797
    record = data[:first_atom] + struct.pack("<d", 1e300) + data[first_atom + 8:]
    assert "atom record 1 has a bad size" in _error(tmp_path, record)
    assert "bytes after the last atom chunk" in _error(tmp_path, data + b"\0" * 8)


def test_wrong_opening_and_byte_order(tmp_path):
    assert "not a LIGGGHTS restart file" in _error(tmp_path, struct.pack("<i", 7) + WALLS.read_bytes()[4:])
    big = WALLS.read_bytes()[:4] + struct.pack(">i", 90) + WALLS.read_bytes()[8:]
    assert "big-endian" in _error(tmp_path, big)


def test_random_corruptions_never_escape_as_other_errors(tmp_path):
    data = WALLS.read_bytes()
    rng = random.Random(21)
    path = tmp_path / "corrupt.restart"
    for _ in range(150):
        edited = bytearray(data)
        for _ in range(rng.randint(1, 4)):
            edited[rng.randrange(0, 2000) if rng.random() < 0.7 else rng.randrange(len(data))] = rng.randrange(256)
        path.write_bytes(bytes(edited[: rng.choice([len(edited), rng.randrange(len(edited))])]))
        try:
            read_liggghts_restart(str(path))
        except LiggghtsRestartError as exc:
            assert "\n" not in str(exc)


# ---- through read_restart ---------------------------------------------------------------------

DECK = (ROOT / "inputs" / "restart_liggghts_walls" / "in.restart_liggghts_walls").read_text()


def _deck_until_run(tmp_path) -> Interpreter:
    (tmp_path / "restart.walls").write_bytes(WALLS.read_bytes())
    log = tmp_path / "log.liggghts"
    sim = Interpreter(log_file=str(log), screen=io.StringIO(), cwd=str(tmp_path))
    sim.commands(DECK.split("\nrun ")[0])
    return sim


def test_read_restart_sets_box_atoms_and_hands_the_walls_their_histories(tmp_path):
    sim = _deck_until_run(tmp_path)
    s, data = sim.system, read_liggghts_restart(str(WALLS))
    assert s.step == 3000 and s.n_types == 3 and s.domain.boundary == (("f", "f"),) * 3
    assert np.array_equal(s.state.tag, data.tag) and np.array_equal(s.state.x, data.x)
    assert np.array_equal(s.state.type, data.type - 1) and s.dt == 5e-06
    tags, rows = s.run_state.wall_store["w0"]
    assert np.array_equal(tags, data.tag) and rows.shape == (147, 3)
    assert np.array_equal(rows.ravel(), data.peratom_fix("history_w0", "property/atom").values)
    sim.out.flush()
    log = (tmp_path / "log.liggghts").read_text()
    assert "  orthogonal box = (-0.015 -0.015 0) to (0.015 0.015 0.04)\n  1 by 1 by 1 MPI processor grid\n" \
           "  147 atoms\n" in log
    assert log.count("from restart file info\n") == 10  # global and per-atom, five walls
    assert "Resetting per-atom state of Fix history_w4 Style property/atom from restart file info" in log
    assert sim.foreign_restart is not None  # the pair's history waits for the run


def test_a_file_that_is_neither_kind(tmp_path):
    (tmp_path / "junk").write_bytes(b"not a restart file at all\n")
    sim = Interpreter(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    with pytest.raises(DeckError) as info:
        sim.commands("atom_style granular\nread_restart junk\n")
    assert "is neither a pyliggghts restart file nor one of LIGGGHTS 3.8" in str(info.value)


def test_a_wall_with_another_history_width_is_refused(tmp_path):
    text = DECK.replace("fix w0 all wall/gran model hertz tangential history primitive",
                        "fix w0 all wall/gran model hertz tangential history rolling_friction epsd2 primitive")
    (tmp_path / "restart.walls").write_bytes(WALLS.read_bytes())
    sim = Interpreter(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    with pytest.raises(DeckError) as info:
        sim.commands(text.split("\nrun ")[0])
    assert "Fix property/atom (id history_w0): restarted fix has incompatible data size" in str(info.value)


MESH_CASE = ROOT / "inputs" / "restart_liggghts_mesh"


def test_mesh_wall_contacts_of_the_mesh_file():
    from pyliggghts.io.liggghts_restart import mesh_contact_slots, stored_triangles

    r = read_liggghts_restart(str(MESH_CASE / "restart.mesh"))
    assert r.tag.tolist() == [3, 4, 1, 2] and r.step == 6000
    triangles = stored_triangles(r.global_fix("cad", "mesh/surface").values)
    assert triangles.shape == (2, 3, 3)
    nneighs, partner, history = mesh_contact_slots(r, r.peratom_fix("n_neighs_mesh_cad", "property/atom"),
                                                   r.peratom_fix("tracker_cad", "contacthistory/mesh"), 3)
    assert nneighs.tolist() == [0, 2, 1, 0]  # triangles listed for each atom
    assert partner.tolist() == [[-1, -1], [0, -1], [1, -1], [-1, -1]]  # the triangle each contact is with
    assert history[1, 0, 0] == pytest.approx(3.45019576e-05) and not history[[0, 3]].any()


def test_a_mesh_that_differs_from_the_stored_one_is_refused(tmp_path):
    for name in ("restart.mesh", "mesh.stl"):
        (tmp_path / name).write_bytes((MESH_CASE / name).read_bytes())
    deck = (MESH_CASE / "in.restart_liggghts_mesh").read_text()
    deck = deck.replace("file mesh.stl type 2", "file mesh.stl type 2 scale 1.0001")
    sim = Interpreter(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    with pytest.raises(DeckError) as info:
        sim.commands(deck.split("\nrun ")[0])
    assert "fix cad's triangles in the LIGGGHTS restart file differ from those of mesh.stl" in str(info.value)


def test_a_file_written_on_two_processes(tmp_path):
    """Two atom chunks, read in order (the atoms as one process of LIGGGHTS holds them after
    read_restart), with 3.8's warning in screen and log."""
    case = ROOT / "inputs" / "restart_liggghts_two_procs"
    r = read_liggghts_restart(str(case / "restart.two_procs"))
    assert (r.nprocs, r.natoms, r.step) == (2, 147, 3000)
    assert sorted(r.tag.tolist()) == sorted(read_liggghts_restart(str(WALLS)).tag.tolist())
    (tmp_path / "restart.two_procs").write_bytes((case / "restart.two_procs").read_bytes())
    sim = Interpreter(log_file=str(tmp_path / "log.liggghts"), screen=io.StringIO(), cwd=str(tmp_path))
    sim.commands((case / "in.restart_liggghts_two_procs").read_text().split("\nneighbor")[0])
    sim.out.flush()
    assert ("WARNING: Restart file used different # of processors (./src/read_restart.cpp:574)\n"
            "  orthogonal box") in (tmp_path / "log.liggghts").read_text()


def test_release_steps_are_rescaled_as_liggghts_does_after_read_restart():
    """Atom 1141 of the full-length insert_stream tutorial's restart file (step 100001): stored
    release step 100133; 3.8 re-measures dt from its travel (a ratio just below 1) and truncates,
    so after `reset_timestep 0` and `reset_timestep 50000` its release step reads 50131 in
    LIGGGHTS's own dump of f_release_fix_insert_stream[5] (not 50132)."""
    from pyliggghts.insert.stream import rescale_release_steps

    rd = np.array([[-0.052975361984881175, 0.19418046438506523, 2.4176583579870212, 90001.0, 100133.0, -0.0, 0.0,
                    -1.9999999999999996, 0.0, -0.5, -2.0, 0.0, 0.0, 0.0],
                   [0.0, 0.0, 1.0, 90001.0, 95000.0, 0.0, 0.0, -2.0, 0.0, -0.5, -2.0, 0.0, 0.0, 0.0]])
    x = np.array([[-0.052975361984881175, 0.19418046438506523, 2.2176583579870215], [0.0, 0.0, 0.5]])
    rescale_release_steps(rd, x, 100001, 1e-5)
    assert rd[0, 4] - 100001 + 50000 == 50131.0
    assert rd[1, 4] == 95000.0  # released before the restart: untouched
