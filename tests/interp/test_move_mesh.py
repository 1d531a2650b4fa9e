"""`fix move/mesh` in the interpreter: 3.8's words, messages and WARNINGs (fix_move_mesh.cpp,
mesh_mover_*.cpp), the unfix rules, and a run moving the mesh."""

from __future__ import annotations

import io

import numpy as np
import pytest

from pyliggghts.api import Simulation
from pyliggghts.deck.errors import DeckError
from pyliggghts.engine import mesh_motion as mm

HEAD = """atom_style granular
atom_modify map array
boundary m m m
newton off
communicate single vel yes
units si
region reg block -2 2 -2 2 -2 2 units box
create_box 1 reg
neighbor 0.01 bin
neigh_modify delay 0
timestep 0.001
"""
TRI = [[[0.1, 0.2, 0.05], [0.7, 0.15, 0.1], [0.3, 0.8, -0.05]],
       [[0.7, 0.15, 0.1], [0.9, 0.75, 0.0], [0.3, 0.8, -0.05]]]


def stl(tri) -> str:
    facets = "".join("facet normal 0 0 1\nouter loop\n" + "".join(f"vertex {x!r} {y!r} {z!r}\n" for x, y, z in t)
                     + "endloop\nendfacet\n" for t in tri)
    return f"solid t\n{facets}endsolid t\n"


def with_mesh(tmp_path):
    (tmp_path / "tri.stl").write_text(stl(TRI))
    screen = io.StringIO()
    sim = Simulation(log_file=None, screen=screen, cwd=str(tmp_path))
    sim.commands(HEAD + "fix cad all mesh/surface file tri.stl type 1\n")
    return sim, screen


@pytest.fixture
def mesh_sim(tmp_path):
    return with_mesh(tmp_path)[0]


def error_of(sim, text: str) -> str:
    with pytest.raises(DeckError) as info:
        sim.commands(text)
    return info.value.diagnostics[0].message


def test_the_styles_become_movers(mesh_sim):
    sim = mesh_sim
    sim.commands("""variable w equal 2
fix a all move/mesh mesh cad linear 1 0 0
fix b all move/mesh mesh cad rotate origin 0 0 0 axis 0 0 2 period 0.5
fix c all move/mesh mesh cad riggle origin 0 0 0 axis 1 0 0 period 0.5 amplitude 30
fix d all move/mesh mesh cad rotate/variable origin 0 0 0 axis 0 0 1 omega v_w
""")
    a, b, c, d = sim.system.fixes[1:]
    assert a == mm.MoveMeshFix("a", "all", "cad", mm.Linear((1.0, 0.0, 0.0)), True)
    assert b.motion == mm.Rotate((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 2.0 * np.pi / 0.5) and not b.first
    assert c.motion.amplitude == np.pi * 30.0 / 180.0
    assert d.motion == mm.RotateVariable((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), "w")


@pytest.mark.parametrize("text, message", [
    ("fix m all move/mesh mesh cad", "Illegal fix move/mesh command, you need to specify a mesh"),
    ("fix m all move/mesh meshes cad linear 1 0 0", "Illegal fix move/mesh command, expecting keyword 'mesh'"),
    ("fix m all move/mesh mesh nope linear 1 0 0", "Illegal fix move/mesh command, illegal mesh ID provided"),
    ("fix m all move/mesh mesh cad slide 1 0 0", "Mesh movement type not available"),
    ("fix m all move/mesh mesh cad linear 1 0", "Not enough arguments for movement type linear"),
    ("fix m all move/mesh mesh cad linear 1 0 v_x", "Expected floating point parameter in input script or data file"),
    ("fix m all move/mesh mesh cad wiggle amp 1 0 0 period 1", "Expected keyword 'amplitude'"),
    ("fix m all move/mesh mesh cad rotate origin 0 0 0 axis 0 0 1 omega 1", "Expected keyword 'period'"),
    ("fix m all move/mesh mesh cad linear/variable v_a v_b v_c",
     "Variable name 1 for fix move/mesh linear/variable does not exist"),
    ("fix m all move/mesh mesh cad rotate/variable origin 0 0 0 axis 0 0 1 omega v_w",
     "Variable name 1 for fix move/mesh rotate/variable does not exist"),
    ("fix m all move/mesh mesh cad viblin axis 1 0 0 order 0 amplitude phase period",
     "order can be at most 30 and must be greater 0"),
    ("fix m all move/mesh mesh cad viblin axis 1 0 0 order 2 amplitude 0.1",
     "Not enough arguments for movement type viblin"),
    ("fix m all move/mesh mesh cad vibrot origin 0 0 0 axis 0 0 1 order 31 amplitude 1 phase 0 period 1",
     "order can be at most 30 and must be greater 0"),
    ("fix m all move/mesh mesh cad viblin axis 1 0 0 order 1 amplitude 0.1 phase 0 period",
     "Not enough arguments for movement type viblin"),
])
def test_bad_commands_get_the_messages_of_liggghts(mesh_sim, text, message):
    assert error_of(mesh_sim, text) == message


def test_extra_words_give_the_warnings_of_liggghts(tmp_path):
    sim, screen = with_mesh(tmp_path)
    sim.commands("""fix mv1 all move/mesh mesh cad viblin axis 1 0 0 order 1 amplitude 0.1 phase 0 period 0.5
fix mv2 all move/mesh mesh cad vibrot origin 0 0 0 axis 0 0 1 order 1 amplitude 0.1 phase 0 period 0.5
fix mv3 all move/mesh mesh cad linear 1 0 0 5
""")
    # as the binary prints them (a correct viblin/vibrot warns too: 3.8 counts 2·order numbers)
    assert screen.getvalue().splitlines()[-3:] == [
        "WARNING: Movement type wiggle requires only (10 + 2*$order) arguments, excess arguments will be ignored "
        "(./src/mesh_mover_linear.cpp:303)",
        "WARNING: Movement type vibrot requires only (14 + 2*$order) arguments, excess arguments will be ignored "
        "(./src/mesh_mover_rotation.cpp:347)",
        "WARNING: Movement type linear requires only 4 arguments, excess arguments will be ignored "
        "(./src/mesh_mover_linear.cpp:73)"]


def test_unfix_rules(mesh_sim):
    sim = mesh_sim
    sim.commands("""fix a all move/mesh mesh cad linear 1 0 0
fix b all move/mesh mesh cad linear 0 1 0
run 5
""")
    mesh = sim.system.meshes["cad"]
    assert np.array_equal(mesh.node_velocity, np.broadcast_to([1.0, 1.0, 0.0], (2, 3, 3)))
    with pytest.raises(DeckError, match="Superposed fix move/mesh commands must be unfixed in reverse order"):
        sim.commands("unfix a")
    with pytest.raises(DeckError, match=r"Fix mesh/surface \(id cad\): illegal unfix command, may not unfix a "
                                        r"moving mesh while a fix move is applied to it. Unfix the fix "
                                        r"move/mesh first \(id: a\)"):
        sim.commands("unfix cad")
    nodes = mesh.nodes.copy()
    sim.commands("unfix b")  # the mesh stays where it is, its node velocities are zero
    assert np.array_equal(mesh.nodes, nodes) and not mesh.node_velocity.any()
    sim.commands("unfix a\nrun 5")
    assert np.array_equal(mesh.nodes, nodes) and not mesh.node_velocity.any()


def test_a_run_moves_the_mesh_and_the_clock_survives_between_runs(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    sim, _ = with_mesh(tmp_path / "a")
    sim.commands("""fix mv all move/mesh mesh cad wiggle amplitude 0.1 0.2 -0.1 period 0.3
run 100
run 100
""")
    other, _ = with_mesh(tmp_path / "b")
    other.commands("""fix mv all move/mesh mesh cad wiggle amplitude 0.1 0.2 -0.1 period 0.3
run 200
""")
    assert np.array_equal(sim.system.meshes["cad"].nodes, other.system.meshes["cad"].nodes)
    assert not np.array_equal(sim.system.meshes["cad"].nodes, np.array(TRI))


def test_variables_are_evaluated_every_step(mesh_sim):
    sim = mesh_sim
    sim.commands("""variable vx equal 0.5*time
variable z equal 0
fix mv all move/mesh mesh cad linear/variable v_vx v_z v_z
run 3
""")
    x, t = 0.1, 0.0
    for step in range(1, 4):
        t = step * 0.001  # the thermo keyword time at the step being made
        x += (0.5 * t) * 0.001
    assert sim.system.meshes["cad"].nodes[0, 0, 0] == pytest.approx(x, abs=1e-15)


def test_a_surface_velocity_mesh_cannot_move(tmp_path):
    (tmp_path / "tri.stl").write_text(stl(TRI))
    sim = Simulation(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    sim.commands(HEAD + "fix cad all mesh/surface file tri.stl type 1 surface_vel 1 0 0\n")
    assert error_of(sim, "fix m all move/mesh mesh cad linear 1 0 0") == (
        "Illegal fix move/mesh command, cannot apply move to a mesh using keywords 'velocity' or 'angular_velocity'")


def test_a_restart_keeps_the_movers_clock_and_reference_point(tmp_path):
    movers = """fix a all move/mesh mesh cad linear 1 0 0
fix b all move/mesh mesh cad rotate origin 0 0 0 axis 0 0 1 period 1
fix c all move/mesh mesh cad wiggle amplitude 0.1 0 0 period 0.3
"""
    (tmp_path / "a").mkdir()
    whole, _ = with_mesh(tmp_path / "a")
    whole.commands(movers + "run 200\nwrite_restart r.file\nrun 200\n")
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "r.file").write_bytes((tmp_path / "a" / "r.file").read_bytes())
    cont = Simulation(log_file=None, screen=io.StringIO(), cwd=str(tmp_path / "b"))
    cont.commands("read_restart r.file\nrun 200\n")
    assert np.array_equal(whole.system.meshes["cad"].nodes, cont.system.meshes["cad"].nodes)
    ref = cont.system.run_state.mesh_movers["b"].reference_point
    assert ref.tolist() == whole.system.run_state.mesh_movers["b"].reference_point.tolist()
    assert ref[0] == pytest.approx(0.4, abs=1e-12)


def test_import_rotate_refuses_a_tiny_axis(tmp_path):
    (tmp_path / "tri.stl").write_text(stl(TRI))
    sim = Simulation(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    assert error_of(sim, HEAD + "fix cad all mesh/surface file tri.stl type 1 rotate axis 0 0 0.000001 angle 3") == (
        "Fix mesh/surface (id cad): illegal magnitude of rotation axis")


def test_a_mesh_leaving_a_fixed_box_stops_the_run_where_liggghts_does(tmp_path):
    from pathlib import Path

    case = Path(__file__).resolve().parents[2] / "inputs" / "mesh_linear"
    (tmp_path / "plate.stl").write_text((case / "plate.stl").read_text())
    deck = (case / "in.mesh_linear").read_text().replace("linear 0.05 0.02 0.001", "linear 5 0 0")
    deck = deck.replace("run 5000", "run 3000").replace("dump", "#dump")
    sim = Simulation(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    with pytest.raises(DeckError, match=r"step 1619: Mesh \(id cad\): Mesh elements have been lost / left the "
                                        r"domain. Please use 'boundary m m m'"):
        sim.commands(deck)  # LIGGGHTS 3.8: the ERROR after the thermo line of step 1618
