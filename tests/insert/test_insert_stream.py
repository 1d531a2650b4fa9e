"""`fix insert/stream` against LIGGGHTS 3.8 through the insert API, with the face mesh read
by a small ASCII STL reader here.

data/stream/in.stream1 (run with Debian's liggghts in that folder; dump.stream1 = steps 0 and
1, dump.stream1_later = steps 100 and 200, log.stream1 its log): one crowded event at step 1
from the tilted 2-triangle face, overlap check, maxattempt 3 (fewer insertions than asked),
vel gaussian. The whole-deck runs are the regression cases insert_stream,
insert_stream_reset_timestep and the insert_stream tutorial.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from deckutil import command_from_line, read_dump
from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.geometry.mesh import TriMesh
from pyliggghts.insert import Distribution, ParticleTemplate
from pyliggghts.insert.stream import RELEASE, InsertStream, mesh_generator, release_array

DATA = Path(__file__).parent / "data" / "stream"
TUTORIAL = Path(__file__).resolve().parents[2] / "inputs" / "tutorials" / "insert_stream"
DT = 2e-5


def read_ascii_stl(path: Path, scale: float = 1.0) -> TriMesh:
    triangles, lines, line_no = [], [], 0
    for k, line in enumerate(path.read_text().splitlines(), 1):
        w = line.split()
        if w and w[0] == "facet":
            line_no, corners = k, []
        elif w and w[0] == "vertex":
            corners.append([float(t) for t in w[1:4]])
        elif w and w[0] == "endfacet":
            triangles.append(corners)
            lines.append(line_no)
    return TriMesh(np.array(triangles) * scale, np.array(lines))


def build(fix_line: str, mesh: TriMesh, templates=((15485863, 0.01), (15485867, 0.015)), weights=(0.4, 0.6),
          dt: float = DT, density: float = 2500.0) -> InsertStream:
    fixes = {}
    for k, (seed, r) in enumerate(templates, 1):
        fixes[f"pts{k}"] = ParticleTemplate.from_command(command_from_line(
            f"fix pts{k} all particletemplate/sphere {seed} atom_type 1 density constant {density:g} "
            f"radius constant {r:g}"))
    parts = " ".join(f"pts{k} {w:g}" for k, w in enumerate(weights, 1))
    fixes["pdd1"] = Distribution.from_command(command_from_line(
        f"fix pdd1 all particledistribution/discrete 32452843 {len(weights)} {parts}"), fixes)
    return InsertStream.from_command(command_from_line(fix_line), fixes, {"face": mesh}, step=0,
                                     groups={"all": 0}, dt=dt)


STREAM1 = ("fix ins all insert/stream seed 32452867 distributiontemplate pdd1 nparticles 500 maxattempt 3 "
           "vel gaussian 0.3 0.1 -1.5 0.05 0.05 0.1 particlerate 12000 overlapcheck yes insertion_face face "
           "extrude_length 0.06")
BOX = Domain(np.array([-0.5, -0.5, 0.0]), np.array([0.5, 0.5, 0.5]), (("f", "f"),) * 3)


def log_lines(name: str) -> list[str]:
    return (DATA / name).read_text().splitlines()


def test_crowded_event_equals_liggghts():
    fix = build(STREAM1, read_ascii_stl(DATA / "stream_face.stl"))
    log = log_lines("log.stream1")
    screen, logged = fix.prepare(BOX, 0)[0]
    assert logged in log and screen.replace("  (mass", ", (mass") == logged
    assert fix.insert_every == 1970 and fix.ninsert_per == pytest.approx(472.8)
    assert fix.maybe_insert(0, ParticleState(), BOX) is None
    state = ParticleState()
    report = fix.maybe_insert(1, state, BOX)
    assert (report.requested, report.inserted) == (473, 348)
    for line in report.lines:
        assert line in log, line
    assert report.lines[-1] == "WARNING: Particle insertion: Less insertions than requested (./src/fix_insert.cpp:814)"
    ref = read_dump(DATA / "dump.stream1")[1]
    assert state.n == len(ref) == 348
    assert np.array_equal(state.tag, ref[:, 0].astype(np.int64))
    assert np.array_equal(state.radius, ref[:, 2]) and np.array_equal(state.rmass, ref[:, 3])
    assert np.array_equal(state.x, ref[:, 4:7])
    assert np.array_equal(state.v, ref[:, 7:10])  # v_n until the release
    assert np.array_equal(state.v[0], fix.v_normal)
    # nothing else is due until 1 + 1970
    assert fix.next_step == 1971 and fix.maybe_insert(2, state, BOX) is None


def test_carried_positions_equal_liggghts():
    """Atoms not yet released sit at x_ins + v_n·((step − 1)·dt) (the formula, not the
    integration)."""
    fix = build(STREAM1, read_ascii_stl(DATA / "stream_face.stl"))
    fix.prepare(BOX, 0)
    state = ParticleState()
    fix.maybe_insert(1, state, BOX)
    rd = release_array(state)[:state.n]
    assert np.array_equal(rd[:, 3], np.ones(state.n)) and np.all(rd[:, 4] >= 1.0)
    assert np.array_equal(rd[:, 5:8], np.broadcast_to(fix.v_normal, (state.n, 3)))
    frames = read_dump(DATA / "dump.stream1_later")
    system = SimpleNamespace(state=state, dt=DT, step=0)
    for step in (100, 200):
        system.step = step
        fix.end_of_step(system, None)
        carried = rd[:, 4] > step
        assert carried.all()  # the shallowest starts r = 0.01 above the face: 333 steps away
        ref = frames[step]
        assert np.array_equal(state.x[carried], ref[carried, 4:7])
        assert np.array_equal(state.v[carried], ref[carried, 7:10])
        assert not np.any(state.omega[carried]) and not np.any(state.f[carried])


def test_tutorial_schedule_and_counts():
    """The insert_stream tutorial's face: 86 triangles, scale 0.005, v = (0, −0.5, −2), L = 0.6."""
    mesh = read_ascii_stl(TUTORIAL / "meshes" / "face.stl", 0.005)
    fix = build("fix ins all insert/stream seed 32452867 distributiontemplate pdd1 nparticles 5000 "
                "vel constant 0. -0.5 -2. particlerate 1000 overlapcheck yes insertion_face face "
                "extrude_length 0.6", mesh, templates=((15485863, 0.015), (15485867, 0.025)), weights=(0.3, 0.7),
                dt=1e-5)
    box = Domain(np.array([-1.0, -1.0, -0.05]), np.array([1.0, 1.0, 2.85]), (("m", "m"),) * 3)
    head, counts = fix.prepare(box, 0)
    assert head[0] == ("INFO: Particle insertion ins: 300.000000 particles every 30000 steps - particle rate "
                       "1000.000000  (mass rate 7.833093e+01)")
    assert counts == "      5000 particles (mass 3.916547e+02) within 480000 steps"
    # the STL normal is ignored: triangle 0's unit normal (up, |n_z| one ulp below 1) turned downwards
    assert fix.normal.tolist() == [0.0, 0.0, -0.9999999999999999]
    assert fix.v_normal.tolist() == [0.0, 0.0, -1.9999999999999996]  # n·(v·n), both rounded
    state = ParticleState()
    report = fix.maybe_insert(1, state, box)
    assert report.lines[0] == ("INFO: Particle insertion ins: inserted 300 particle templates (mass 2.355933e+01) "
                               "at step 1")
    # positions start between r and L + r above the face plane z = 2.215
    z, r = state.x[:, 2], state.radius
    assert np.all(z - r >= 2.215 - 1e-12) and np.all(z <= 2.215 + 0.6 + r)
    # the insertion fraction drew 10^5 points from both generators; the mesh generator is the face's
    assert mesh_generator(mesh) is mesh.insertion_random and mesh.insertion_random.seed != 179424799


@pytest.mark.parametrize("extra, message", [
    ("extrude_length 0.06 insert_every 100", "unknown keyword or wrong keyword order"),
    ("", "must define an insertion face"),
    ("insertion_face nowhere extrude_length 0.06", "Could not find fix mesh/surface id"),
    ("insertion_face face extrude_length -1", "invalid extrude_length"),
    ("insertion_face face ntry_mc 10", "ntry_mc must be > 1000"),
])
def test_bad_commands_are_reported_at_their_word(extra, message):
    line = ("fix ins all insert/stream seed 32452867 distributiontemplate pdd1 nparticles 10 "
            f"vel constant 0 0 -1 particlerate 100 {extra}")
    with pytest.raises(DeckError, match=message):
        build(line, read_ascii_stl(DATA / "stream_face.stl"))


@pytest.mark.parametrize("extra, message", [
    ("insertion_face face", "must define either 'insert_every' or 'extrude_length'"),
    ("insertion_face face extrude_length 0.001", "'extrude_length' is too small"),
    ("insert_every 10 insertion_face face", "'insert_every' or 'vel' is too small"),
])
def test_inconsistent_settings_are_refused_at_the_setup(extra, message):
    line = ("fix ins all insert/stream seed 32452867 distributiontemplate pdd1 nparticles 10 "
            f"vel constant 0 0 -1 particlerate 100 {extra}")
    fix = build(line, read_ascii_stl(DATA / "stream_face.stl"))
    with pytest.raises(DeckError, match=message):
        fix.prepare(BOX, 0)


def test_release_data_follows_the_atoms():
    state = ParticleState()
    state.append(2, tag=np.array([1, 2]))
    rd = release_array(state)
    rd[:2, 4] = [5.0, 7.0]
    state.append(30)
    state.take(np.array([1, 0]))
    assert state.arrays[RELEASE][:2, 4].tolist() == [7.0, 5.0]


def test_restart_in_the_middle_of_a_stream_continues_bit_identically(tmp_path):
    """pyliggghts's own restart keeps the fix (schedule, both generators, the face mesh's
    included) and the per-atom release data: 4000 steps + restart + 8000 = 12000 steps."""
    import io
    import shutil

    from pyliggghts.interp.interpreter import run_file
    from pyliggghts.tools.compare import compare_dumps

    case = Path(__file__).resolve().parents[2] / "inputs" / "insert_stream"
    for name in ("face.stl", "in.insert_stream"):
        shutil.copy(case / name, tmp_path / name)
    deck = (case / "in.insert_stream").read_text()
    head = deck.replace("run 1\nrun 3999\nrun 4000\nrun 4000\n", "run 1\nrun 3999\nwrite_restart r.restart\n")
    (tmp_path / "in.head").write_text(head.replace("dump.insert_stream", "dump.head"))
    dump = deck[deck.index("dump d all"):deck.index("\nrun 1")].replace("dump.insert_stream", "dump.tail")
    (tmp_path / "in.tail").write_text(f"read_restart r.restart\n{dump}\nrun 4000 pre no\nrun 4000\n")
    for name in ("in.insert_stream", "in.head", "in.tail"):
        run_file(name, cwd=str(tmp_path), log_file=str(tmp_path / f"log.{name}"), screen=io.StringIO())
    rep = compare_dumps(tmp_path / "dump.insert_stream", tmp_path / "dump.tail", rtol=0.0, atol=0.0)
    # the tail's frames 4000..12000 (17) are all in the full run's, bit for bit
    assert len(rep.frames) == 17 and rep.first_bad_frame is None and not rep.frames_only_in_b, rep.table()
    assert rep.frames_only_in_a == list(range(0, 4000, 500))


def test_unfix_of_the_last_stream_drops_the_release_data():
    from pyliggghts.insert.stream import forget_release_data

    state = ParticleState()
    state.append(3)
    release_array(state)[:3, 4] = 9.0
    system = SimpleNamespace(state=state, fixes=[])
    forget_release_data(system)
    assert RELEASE not in state.arrays


def test_whole_deck_with_the_fix_vector_in_thermo(tmp_path):
    """in.stream1 through the interpreter (fix mesh/surface included): the log's thermo table
    (f_ins[1], f_ins[2]: particles and mass inserted) and both dumps equal LIGGGHTS's."""
    import io
    import shutil

    from pyliggghts.interp.interpreter import run_file
    from pyliggghts.tools.compare import compare_dumps, compare_logs

    for name in ("in.stream1", "stream_face.stl"):
        shutil.copy(DATA / name, tmp_path / name)
    run_file("in.stream1", cwd=str(tmp_path), log_file=str(tmp_path / "log.liggghts"), screen=io.StringIO())
    assert compare_logs(DATA / "log.stream1", tmp_path / "log.liggghts", rtol=0.0).ok
    for name in ("dump.stream1", "dump.stream1_later"):
        assert compare_dumps(DATA / name, tmp_path / name, rtol=0.0, atol=0.0).ok, name
    log = (tmp_path / "log.liggghts").read_text()
    assert "WARNING: Particle insertion: Less insertions than requested (./src/fix_insert.cpp:814)" in log


def test_all_in_needs_a_planar_mesh_fix():
    line = ("fix ins all insert/stream seed 32452867 distributiontemplate pdd1 nparticles 10 vel constant 0 0 -1 "
            "particlerate 100 all_in yes insertion_face face extrude_length 0.06")
    fix = build(line, read_ascii_stl(DATA / "stream_face.stl"))
    with pytest.raises(DeckError, match="using all_in yes requires you to use a fix mesh/surface/planar"):
        fix.prepare(BOX, 0)
