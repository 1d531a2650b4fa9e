"""model hooke/hysteresis: the force of each branch by hand, through the real pair kernel."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pyliggghts.config.contact import ContactSpec
from pyliggghts.config.materials import MaterialTable
from pyliggghts.config.registry import required_properties
from pyliggghts.engine.history import save_pair_history
from pyliggghts.engine.kernels import PairKernel

RADIUS = 1e-3
MASS = 1e-5
Y, NU, V_CHAR = 5e6, 0.45, 2.0
K2_RATIO, KC_RATIO, PHI = 2.0, 0.2, 0.05


def table(**extra):
    one = lambda v: np.array([[v]])  # noqa: E731
    return MaterialTable.from_properties(1, {
        "youngsModulus": np.array([Y]), "poissonsRatio": np.array([NU]), "coefficientRestitution": one(0.9),
        "characteristicVelocity": np.array(V_CHAR), "coefficientFriction": one(0.5),
        "coefficientMaxElasticStiffness": one(K2_RATIO), "coefficientAdhesionStiffness": one(KC_RATIO),
        "coefficientPlasticityDepth": one(PHI), **extra})


# hand values: R* = R/2, m* = m/2, Y* = Y / (2 (1 − ν²)), hooke's k_n
R_EFF = RADIUS / 2
M_EFF = MASS / 2
Y_EFF = Y / (2 * (1 - NU**2))
KN = 16 / 15 * math.sqrt(R_EFF) * Y_EFF * (15 * M_EFF * V_CHAR**2 / (16 * math.sqrt(R_EFF) * Y_EFF)) ** 0.2
K2_MAX = K2_RATIO * KN
KC = KC_RATIO * KN
DELTA_LIM = K2_MAX / (K2_MAX - KN) * PHI * 2 * R_EFF  # = 0.2 R* = 1e-4


def normal_force(kernel, overlap, max_overlap, approach_speed=0.0, update=True):
    """(F_n, δ_max after the step) of two spheres overlapping by `overlap` whose history holds
    `max_overlap`; i at the origin, j on +x (n = −x, so F_n = −f_x of i)."""
    r = 2 * RADIUS - overlap
    x = np.array([[0.0, 0.0, 0.0], [r, 0.0, 0.0]])
    v = np.array([[approach_speed, 0.0, 0.0], [0.0, 0.0, 0.0]])
    history = np.zeros((1, kernel.history_size))
    history[0, 0] = max_overlap
    f = np.zeros((2, 3))
    kernel.compute(x, v, np.zeros((2, 3)), np.full(2, RADIUS), np.full(2, MASS), np.zeros(2, np.int32),
                   np.zeros(2, np.uint8), 2, np.array([0, 1, 1]), np.array([1]), history, np.zeros(1, np.uint8),
                   1e-6, update, f, np.zeros((2, 3)))
    assert f[1, 0] == -f[0, 0]
    return -f[0, 0], history[0, 0]


@pytest.fixture(scope="module")
def kernel():
    return PairKernel(ContactSpec("hooke/hysteresis"), table())


def test_declared_properties_and_history():
    assert required_properties(ContactSpec("hooke/hysteresis", "history")) == [
        ("youngsModulus", "model hooke"), ("poissonsRatio", "model hooke"),
        ("coefficientRestitution", "model hooke viscous"), ("characteristicVelocity", "model hooke"),
        ("coefficientMaxElasticStiffness", "model hooke/hysteresis"),
        ("coefficientAdhesionStiffness", "model hooke/hysteresis"),
        ("coefficientPlasticityDepth", "model hooke/hysteresis"),
        ("coefficientFriction", "tangential_model history")]
    assert PairKernel(ContactSpec("hooke/hysteresis", "history"), table()).history_signs.tolist() == [
        1.0, -1.0, -1.0, -1.0]  # δ_max is symmetric, the shear displacement is not


def test_first_loading_follows_the_hooke_spring_and_records_the_overlap(kernel):
    assert DELTA_LIM == pytest.approx(1e-4, rel=1e-12)
    f, max_overlap = normal_force(kernel, 0.5e-4, 0.0)
    assert f == pytest.approx(KN * 0.5e-4, rel=1e-13)
    assert max_overlap == pytest.approx(0.5e-4, rel=1e-12)  # δ from the positions: 2R − r


def test_unloading_takes_the_stiffer_branch_and_turns_attractive(kernel):
    k2 = KN + (K2_MAX - KN) * 0.5e-4 / DELTA_LIM  # = 1.5 k_n
    f, max_overlap = normal_force(kernel, 0.3e-4, 0.5e-4)
    assert f == pytest.approx(k2 * (0.3e-4 - 0.5e-4) + KN * 0.5e-4, rel=1e-12)  # 0.2e-4 k_n
    assert f == pytest.approx(0.2e-4 * KN, rel=1e-9)
    f, max_overlap = normal_force(kernel, 0.15e-4, 0.5e-4)
    assert f == pytest.approx(-0.025e-4 * KN, rel=1e-9) and f > -KC * 0.15e-4
    assert max_overlap == 0.5e-4  # unloading keeps δ_max


def test_adhesion_caps_the_pull_at_kc_and_moves_the_maximum_overlap(kernel):
    delta = 0.05e-4
    f, max_overlap = normal_force(kernel, delta, 0.5e-4)
    assert f == pytest.approx(-KC * delta, rel=1e-13)
    expected = 0.5 * (delta + math.sqrt(delta**2 + 4 * (KN + KC) * delta * DELTA_LIM / (K2_MAX - KN)))
    assert max_overlap == pytest.approx(expected, rel=1e-13) and expected == pytest.approx(2.7122e-5, rel=1e-4)
    # a force evaluation that does not advance the history keeps δ_max (only loading updates it)
    assert normal_force(kernel, delta, 0.5e-4, update=False) == (f, 0.5e-4)
    assert normal_force(kernel, 0.6e-4, 0.5e-4, update=False)[1] == pytest.approx(0.6e-4, rel=1e-12)


def test_beyond_the_plastic_limit_the_branch_is_linear_in_k2_max(kernel):
    f, _ = normal_force(kernel, 1.1e-4, 1.2e-4)
    assert f == pytest.approx(K2_MAX * (1.1e-4 - DELTA_LIM) + KN * DELTA_LIM, rel=1e-12)


def test_the_dashpot_uses_hookes_damping(kernel):
    speed = 0.1  # i moves towards j: v_n = v_rel · n = −0.1
    log_e = math.log(0.9)
    gamma_n = math.sqrt(4 * M_EFF * KN / (1 + (math.pi / log_e) ** 2))
    f, _ = normal_force(kernel, 0.5e-4, 0.0, approach_speed=speed)
    assert f == pytest.approx(KN * 0.5e-4 + gamma_n * speed, rel=1e-12)


def test_the_maximum_overlap_is_not_negated_for_the_partner():
    first, neighbors = np.array([0, 1, 1]), np.array([1])
    history = np.array([[2.5e-5, 1.0, -2.0, 3.0]])
    signs = PairKernel(ContactSpec("hooke/hysteresis", "history"), table()).history_signs
    _, partner, values = save_pair_history(first, neighbors, history, np.array([1], np.uint8),
                                           np.array([1, 2]), 2, signs)
    assert partner.tolist() == [2, 1]
    assert values.tolist() == [[2.5e-5, 1.0, -2.0, 3.0], [2.5e-5, -1.0, 2.0, -3.0]]


@pytest.mark.slow
def test_tutorial_with_two_threads_matches_liggghts_bit_for_bit(tmp_path, monkeypatch):
    """The threaded pair and wall loops carry the δ_max history like the serial ones."""
    import io
    import json
    import pathlib
    import shutil

    from pyliggghts.tools.compare import compare_dumps
    from pyliggghts.engine import loop
    from pyliggghts.interp.interpreter import run_file

    root = pathlib.Path(__file__).resolve().parents[2]
    refs = root / "reference_outputs" / "tutorial_hysteresis"
    case = json.loads((refs / "case.json").read_text())
    work = tmp_path / "tutorial_hysteresis"
    shutil.copytree(root / pathlib.Path(case["deck"]).parent, work)
    monkeypatch.setattr(loop, "THREADED_MIN_ATOMS", 0)
    screen = io.StringIO()
    sim = run_file(pathlib.Path(case["deck"]).name, cwd=str(work), log_file=None, screen=screen, threads=2)
    assert sim.system.run_state.ops is loop._THREADED and "pyliggghts: 2 threads for" in screen.getvalue()
    for dump in case["dumps"]:
        rep = compare_dumps(refs / dump, work / dump.removesuffix(".gz"), rtol=0.0, atol=0.0)
        assert rep.ok, rep.table()
