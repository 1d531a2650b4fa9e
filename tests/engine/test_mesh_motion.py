"""fix move/mesh: the incremental movers of LIGGGHTS 3.8 (engine/mesh_motion.py), driven
directly (no interpreter). The same scenarios run against the binary in
test_mesh_motion_liggghts.py."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from pyliggghts.engine import mesh_motion as mm
from pyliggghts.engine.runstate import RunState
from pyliggghts.geometry.mesh import TriMesh, refresh_geometry, triangle_centers
from pyliggghts.geometry.mesh_transform import rotate_vectors, rotation_quaternion

TRI = [[[0.1, 0.2, 0.05], [0.7, 0.15, 0.1], [0.3, 0.8, -0.05]],
       [[0.7, 0.15, 0.1], [0.9, 0.75, 0.0], [0.3, 0.8, -0.05]]]


@dataclass
class Scene:
    """What a mover reads of the System: the meshes, the fixes, dt."""

    fixes: list
    dt: float = 0.001
    meshes: dict = field(default_factory=lambda: {"cad": TriMesh(np.array(TRI), [3, 10])})


def run_steps(scene: Scene, run: RunState, n: int) -> TriMesh:
    """`run n` for the movers: setup, then n steps of initial_integrate in fix order."""
    for f in scene.fixes:
        f.setup(scene, run)
    for _ in range(n):
        for f in scene.fixes:
            f.initial_integrate(scene, run)
    return scene.meshes["cad"]


def mover(fid: str, motion, first: bool = True) -> mm.MoveMeshFix:
    return mm.MoveMeshFix(fid, "all", "cad", motion, first)


def test_linear_adds_v_dt_each_step():
    scene = Scene([mover("mv", mm.Linear((0.3, -0.2, 0.1)))])
    m = run_steps(scene, RunState(), 400)
    nodes, center = np.array(TRI), triangle_centers(np.array(TRI))
    d = np.array([0.3, -0.2, 0.1]) * 0.001
    for _ in range(400):
        nodes, center = nodes + d, center + d
    assert np.array_equal(m.nodes, nodes) and np.array_equal(m.center, center)
    assert m.nodes[0, 0].tolist() == [0.2199999999999979, 0.11999999999999772, 0.09000000000000115]
    # the binary's centroid (confirmed bit for bit in test_mesh_motion_liggghts.py)
    assert m.center[0].tolist() == [0.4866666666666756, 0.3033333333333421, 0.07333333333333449]
    assert np.array_equal(m.node_velocity, np.broadcast_to([0.3, -0.2, 0.1], (2, 3, 3)))


def test_quarter_turn_about_z_is_the_incremental_float_sequence():
    omega = mm.angular_frequency(1.0)
    scene = Scene([mover("mv", mm.Rotate((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), omega))])
    m = run_steps(scene, RunState(), 250)  # ω·t = π/2
    # closed form
    assert m.nodes[0, 0] == pytest.approx([-0.2, 0.1, 0.05], abs=1e-12)
    # the same 250 quaternion steps in plain floats
    q = rotation_quaternion(omega * 0.001, (0.0, 0.0, 1.0))
    v = np.array(TRI)
    for _ in range(250):
        v = rotate_vectors(v, q)
    assert np.array_equal(m.nodes, v)
    assert not np.array_equal(m.nodes[0, 0], [-0.2, 0.1, 0.05])
    assert m.nodes[0, 0].tolist() == [-0.20000000000000445, 0.10000000000000221, 0.05]
    assert m.center[0].tolist() == [-0.3833333333333422, 0.366666666666675, 0.03333333333333334]  # the binary's
    # v_node = (â ω) × (node − origin)
    r = m.nodes[0, 1]
    assert m.node_velocity[0, 1].tolist() == [0.0 * r[2] - omega * r[1], omega * r[0] - 0.0 * r[2],
                                              0.0 * r[1] - 0.0 * r[0]]


def test_rotation_rotates_normals_and_edge_vectors_without_recomputing():
    scene = Scene([mover("mv", mm.Rotate((0.2, 0.1, 0.0), (0.1, 0.2, 1.0), mm.angular_frequency(0.7)))])
    m = run_steps(scene, RunState(), 400)
    rotated = (m.surface_norm.copy(), m.edge_vec.copy(), m.edge_norm.copy(), m.edge_len.copy())
    assert np.array_equal(m.center, triangle_centers(m.nodes))
    refresh_geometry(m)  # what a neighbour-rebuild step does
    assert np.allclose(rotated[0], m.surface_norm, atol=1e-14) and not np.array_equal(rotated[0], m.surface_norm)
    assert np.allclose(rotated[1], m.edge_vec, atol=1e-14) and not np.array_equal(rotated[1], m.edge_vec)
    assert np.allclose(rotated[3], m.edge_len, atol=1e-14)


def test_wiggle_velocity_is_the_analytic_one_and_the_motion_its_euler_steps():
    omega = mm.angular_frequency(0.3)
    scene = Scene([mover("mv", mm.Wiggle((0.1, 0.2, -0.1), omega))])
    m = run_steps(scene, RunState(), 75)
    t = 0.0
    for _ in range(75):
        t += 0.001
    assert m.node_velocity[1, 2].tolist() == (np.array([0.1, 0.2, -0.1]) * (omega * math.cos(omega * t))).tolist()
    # Euler steps of A sin(ωt): close to the analytic displacement, not equal to it
    assert m.nodes[0, 0] - np.array(TRI[0][0]) == pytest.approx(np.array([0.1, 0.2, -0.1]) * math.sin(omega * t),
                                                               abs=3e-3)


def test_a_rotate_after_a_linear_turns_about_the_travelling_origin():
    omega = mm.angular_frequency(1.0)
    run = RunState()
    scene = Scene([mover("lin", mm.Linear((1.0, 0.0, 0.0))),
                   mover("rot", mm.Rotate((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), omega), first=False)])
    m = run_steps(scene, run, 400)
    ref = run.mesh_movers["rot"].reference_point
    x = 0.0
    for _ in range(400):
        x += 0.001
    assert ref.tolist() == [x, 0.0, 0.0]
    # the node velocities add up: v_lin + ω × (node − moving origin)
    r = m.nodes[0, 0] - ref
    assert m.node_velocity[0, 0] == pytest.approx([1.0 - omega * r[1], omega * r[0], 0.0], abs=1e-12)


def test_a_linear_after_a_rotate_leaves_the_rotation_origin_in_place():
    run = RunState()
    scene = Scene([mover("rot", mm.Rotate((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), mm.angular_frequency(1.0))),
                   mover("lin", mm.Linear((1.0, 0.0, 0.0)), first=False)])
    run_steps(scene, run, 400)
    assert run.mesh_movers["rot"].reference_point.tolist() == [0.0, 0.0, 0.0]


def test_a_rotate_after_a_rotate_has_its_origin_turned():
    run = RunState()
    w1, w2 = mm.angular_frequency(2.0), mm.angular_frequency(0.5)
    scene = Scene([mover("a", mm.Rotate((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), w1)),
                   mover("b", mm.Rotate((0.5, 0.0, 0.0), (0.0, 0.0, 1.0), w2), first=False)])
    run_steps(scene, run, 500)  # a: a quarter turn
    assert run.mesh_movers["b"].reference_point == pytest.approx([0.0, 0.5, 0.0], abs=1e-12)
    assert run.mesh_movers["a"].reference_point.tolist() == [0.0, 0.0, 0.0]


def test_riggle_and_vibrot_keep_their_origin_fixed():
    run = RunState()
    scene = Scene([mover("lin", mm.Linear((1.0, 0.0, 0.0))),
                   mover("rig", mm.Riggle((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), mm.angular_frequency(0.5),
                                          math.pi * 30.0 / 180.0), first=False)])
    m = run_steps(scene, run, 1)
    assert run.mesh_movers["rig"].reference_point is None
    omega = mm.angular_frequency(0.5) * (math.pi * 30.0 / 180.0) * math.cos(mm.angular_frequency(0.5) * 0.001)
    r = m.nodes[1, 1]
    assert m.node_velocity[1, 1].tolist() == [1.0 + (0.0 * r[2] - omega * r[1]), 0.0 + (omega * r[0] - 0.0 * r[2]),
                                              0.0 + (0.0 * r[1] - 0.0 * r[0])]


def test_only_the_first_mover_zeroes_the_node_velocities():
    scene = Scene([mover("a", mm.Linear((1.0, 0.0, 0.0))), mover("b", mm.Linear((0.0, 2.0, 0.0)), first=False)])
    m = run_steps(scene, RunState(), 3)
    assert np.array_equal(m.node_velocity, np.broadcast_to([1.0, 2.0, 0.0], (2, 3, 3)))
    lone = Scene([mover("b", mm.Linear((0.0, 2.0, 0.0)), first=False)])
    m = run_steps(lone, RunState(), 3)
    assert np.array_equal(m.node_velocity, np.broadcast_to([0.0, 6.0, 0.0], (2, 3, 3)))


def test_the_clock_runs_on_across_runs_and_restarts_for_a_new_fix():
    omega = mm.angular_frequency(0.3)
    one, two = Scene([mover("mv", mm.Wiggle((0.1, 0.2, -0.1), omega))]), None
    run = RunState()
    run_steps(one, run, 200)
    m = run_steps(one, run, 200)
    two = Scene([mover("mv", mm.Wiggle((0.1, 0.2, -0.1), omega))])
    assert np.array_equal(m.nodes, run_steps(two, RunState(), 400).nodes)
    assert run.mesh_movers["mv"].time == pytest.approx(0.4, abs=1e-12)
    again = mover("mv", mm.Wiggle((0.1, 0.2, -0.1), omega))  # `fix mv ...` given again
    assert mm.mover_state(run, again).time == 0.0


def test_variable_styles_read_their_variables_every_step():
    class Variables:
        calls: list = []

        def value(self, name):
            self.calls.append(name)
            return {"vx": 0.5, "vy": 0.1, "vz": -0.2, "w": 2.0}[name]

        def require(self, name, message):
            assert name in ("vx", "vy", "vz", "w"), message

    var = Variables()
    scene = Scene([mm.MoveMeshFix("mv", "all", "cad", mm.LinearVariable(("vx", "vy", "vz")), True, var),
                   mm.MoveMeshFix("mv2", "all", "cad", mm.RotateVariable((0.1, 0.0, 0.0), (0.0, 0.0, 1.0), "w"),
                                  False, var)])
    run_steps(scene, RunState(), 2)
    assert var.calls == ["vx", "vy", "vz"] + ["vx", "vy", "vz", "w"] * 2


def test_moved_since_rebuild_is_more_than_half_the_skin():
    m = TriMesh(np.array(TRI), [3, 10])
    stored = m.nodes.copy()
    stored[1, 2, 0], m.nodes[1, 2, 0] = 0.5, 0.5078125  # exactly half of a 2^-6 skin
    assert not mm.moved_since_rebuild(m, stored, 0.015625)
    m.nodes[1, 2, 0] = np.nextafter(0.5078125, 1.0)
    assert mm.moved_since_rebuild(m, stored, 0.015625)


def test_mesh_is_moving_while_a_mover_acts_on_it():
    fixes = [mover("a", mm.Linear((1.0, 0.0, 0.0)))]
    assert mm.mesh_is_moving(fixes, "cad") and not mm.mesh_is_moving(fixes, "other")
    assert not mm.mesh_is_moving([], "cad")
