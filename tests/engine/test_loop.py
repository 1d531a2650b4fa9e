"""The run loop: step order, history lifetime, `pre no`, blow-ups, fixes, shrink-wrapped box."""

import math

import numpy as np
import pytest

from engine_helpers import HERTZ_ELASTIC, HERTZ_HISTORY, by_tag, make_system, materials, random_gas, sphere_mass
from pyliggghts.engine import loop
from pyliggghts.engine.fix import Fix
from pyliggghts.engine.fixes import FreezeFix, GravityFix, ViscousFix, WallGranFix, WallReflectFix


def _grazing_pair(skin):
    """Two spheres that touch obliquely, slide and separate (history builds up)."""
    x = [[0.0, 0.0, 0.0], [0.0075, 0.004, 0.0]]
    v = [[0.0, 0.0, 0.0], [-0.5, -0.05, 0.0]]
    return make_system(x, 0.004, v, skin=skin, dt=1e-6, sort_every=0)


def test_history_survives_separation_until_the_next_rebuild():
    system = _grazing_pair(skin=0.05)  # huge skin: no rebuild during the run
    stats = loop.run(system, 4000)
    eng = system.run_state
    assert stats.neighbor_builds == 0
    d = system.state.x[1] - system.state.x[0]
    assert np.sqrt(d @ d) > 0.008  # separated
    assert np.abs(eng.history).max() > 1e-7  # frozen, not reset on separation
    assert eng.touch.tolist() == [1]  # still flagged: it is saved at the next rebuild
    # a new run's setup rebuilds the list: the separated pair loses its history
    loop.run(system, 0)
    assert np.abs(system.run_state.history).max() == 0.0


def test_history_is_restored_at_a_rebuild_while_the_pair_overlaps():
    system = _grazing_pair(skin=0.05)
    loop.run(system, 1700)  # contact from step ~1090 to ~2390
    eng = system.run_state
    d = system.state.x[1] - system.state.x[0]
    assert np.sqrt(d @ d) < 0.008
    before = eng.history.copy()
    assert np.abs(before).max() > 0.0
    loop.run(system, 0)  # setup: save → rebuild → restore (no history update in setup)
    assert (system.run_state.history == before).all()


def test_small_skin_rebuilds_during_contact_give_the_big_skin_trajectory():
    # history carried through rebuilds while touching: same result as without rebuilds
    a = _grazing_pair(skin=0.05)
    b = _grazing_pair(skin=0.0002)
    loop.run(a, 1500)
    sb = loop.run(b, 1500)
    assert sb.neighbor_builds > 5
    for name in ("x", "v", "omega", "f", "torque"):
        assert (by_tag(a, name) == by_tag(b, name)).all(), name


def test_swapping_the_atom_order_between_runs_negates_the_history_bit_for_bit():
    a = _grazing_pair(skin=0.05)
    b = _grazing_pair(skin=0.05)
    loop.run(a, 1300)
    loop.run(b, 1300)
    b.state.take(np.array([1, 0]))  # tag 2 becomes atom 0: every pair flips its (i, j) order
    loop.run(a, 1200)
    loop.run(b, 1200)
    hb = b.run_state.history
    ha = a.run_state.history
    assert (hb == -ha).all() and np.abs(ha).max() > 0
    for name in ("x", "v", "omega", "f", "torque"):
        assert (by_tag(a, name) == by_tag(b, name)).all(), name


def _box_of_grains(n=40, seed=2, sort_every=1000):
    x, v = random_gas(n, 0.06, 0.004, 0.3, seed)
    system = make_system(x, 0.004, v, lo=(-0.03,) * 3, hi=(0.03,) * 3, skin=0.001,
                         sort_every=sort_every, dt=2e-6)
    system.fixes.append(GravityFix("g", "all", 9.81, (0.0, 0.0, -1.0)))
    for k, (geom, pos) in enumerate([("zplane", -0.03), ("xplane", -0.03), ("xplane", 0.03),
                                     ("yplane", -0.03), ("yplane", 0.03)]):
        system.fixes.append(WallGranFix(f"w{k}", "all", HERTZ_HISTORY, (geom, pos), 0))
    return system


def test_run_pre_no_equals_one_run_bit_for_bit():
    one = _box_of_grains()
    split = _box_of_grains()
    s1 = loop.run(one, 2400)
    loop.run(split, 1100)
    s2 = loop.run(split, 1300, pre=False)
    assert s1.neighbor_builds > 3
    assert s2.neighbor_builds == s1.neighbor_builds  # LIGGGHTS counts on through `pre no`
    for name in ("x", "v", "omega", "f", "torque"):
        assert (by_tag(one, name) == by_tag(split, name)).all(), name
    assert one.step == split.step == 2400


def test_run_pre_yes_recomputes_setup_forces_and_changes_the_trajectory():
    one = _box_of_grains()
    split = _box_of_grains()
    loop.run(one, 2400)
    loop.run(split, 1100)
    loop.run(split, 1300)
    assert not (by_tag(one, "x") == by_tag(split, "x")).all()


def test_on_step_sees_every_step_and_the_setup_step():
    system = _box_of_grains(n=10)
    system.step = 100
    seen = []
    loop.run(system, 5, on_step=seen.append)
    loop.run(system, 3, pre=False, on_step=seen.append)
    assert seen == [100, 101, 102, 103, 104, 105, 105, 106, 107, 108]


def test_dump_step_forces_come_from_half_step_velocities():
    # a free atom under gravity: v(n) = v(n-1) + dt·g exactly in two half kicks
    system = make_system([[0.0, 0.0, 0.0]], 0.004, [[0.0, 0.0, 0.0]], dt=1e-4)
    system.fixes.append(GravityFix("g", "all", 9.81, (0.0, 0.0, -2.0)))
    frames = []
    loop.run(system, 10, on_step=lambda s: frames.append(
        (system.state.x[0, 2], system.state.v[0, 2], system.state.f[0, 2])))
    m = system.state.rmass[0]
    assert frames[0] == (0.0, 0.0, m * (9.81 * (-2.0 / 2.0)))
    # LIGGGHTS's arithmetic, step by step
    z, vz, f = 0.0, 0.0, m * (9.81 * -1.0)
    dtf = 0.5 * 1e-4
    for k in range(1, 11):
        vz += (dtf / m) * f
        z += 1e-4 * vz
        vz += (dtf / m) * f
        assert frames[k] == (z, vz, f)


def test_freeze_and_viscous_and_reflect():
    x = [[0.0, 0.0, 0.0], [0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]]
    v = [[0.1, 0.0, 0.0], [0.2, 0.0, 0.0], [-0.3, 0.0, 0.0]]
    system = make_system(x, 0.004, v, dt=1e-3, skin=0.05)
    system.groups["frozen"] = 1
    system.groups["slow"] = 2
    system.groups["bounce"] = 3
    m = system.state.mask
    m[0] |= 1 << 1
    m[1] |= 1 << 2
    m[2] |= 1 << 3
    system.fixes += [GravityFix("g", "all", 9.81, (0.0, 0.0, -1.0)), FreezeFix("fr", "frozen"),
                     ViscousFix("vi", "slow", 0.01), WallReflectFix("re", "bounce", ((0, "lo", -0.0505),))]
    system.state.v[0] = 0.0
    loop.run(system, 20)
    v, x, f = by_tag(system, "v"), by_tag(system, "x"), by_tag(system, "f")
    assert (v[0] == 0.0).all() and (x[0] == 0.0).all() and (f[0] == 0.0).all()
    assert 0.0 < v[1, 0] < 0.2  # damped
    m1 = system.state.rmass[0]
    assert v[1, 0] == pytest.approx(0.2 * math.exp(-0.01 / m1 * 0.02), rel=5e-3)
    assert v[2, 0] > 0.0 and x[2, 0] >= -0.0505  # reflected


def test_blow_up_reports_step_and_atoms_after_the_previous_step_was_output():
    x = [[0.0, 0.0, 0.0], [0.0075, 0.0, 0.0], [0.02, 0.0, 0.0]]
    v = [[0.0, 0.0, 0.0], [-50.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    system = make_system(x, 0.004, v, dt=2e-6, skin=0.0005)
    system.step = 10
    seen = []
    with pytest.raises(loop.RunError) as err:
        loop.run(system, 100, on_step=seen.append)
    e = err.value
    assert set(e.atom_ids) == {1, 2}
    assert "overlap" in e.message
    assert seen == list(range(10, e.step))
    assert str(e).startswith(f"step {e.step}:")


def test_fast_particle_and_nan_are_blow_ups():
    system = make_system([[0.0, 0.0, 0.0]], 0.004, [[300.0, 0.0, 0.0]], dt=1e-5, skin=0.001)
    with pytest.raises(loop.RunError, match="half the neighbour skin") as err:
        loop.run(system, 5)
    assert err.value.atom_ids == (1,) and err.value.step == 1
    system = make_system([[0.0, 0.0, 0.0], [0.05, 0, 0]], 0.004, [[np.nan, 0.0, 0.0], [0, 0, 0]])
    with pytest.raises(loop.RunError, match="non-finite") as err:
        loop.run(system, 5)
    assert err.value.atom_ids == (1,)


def test_lost_atoms_are_deleted_at_reneighbouring_and_reported():
    x = [[0.0, 0.0, 0.0], [0.09, 0.0, 0.0], [0.0, 0.05, 0.0]]
    v = [[0.0, 0.0, 0.0], [20.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    system = make_system(x, 0.004, v, dt=1e-5, skin=0.001)
    stats = loop.run(system, 100)
    assert system.state.n == 2
    assert stats.lost_count == 1 and stats.lost_tags == [2]
    step, _ = stats.lost[0]
    assert 0.09 + 20.0 * 1e-5 * (step - 1) < 0.1 <= 0.09 + 20.0 * 1e-5 * step + 0.001
    assert sorted(system.state.tag.tolist()) == [1, 3]


def test_shrink_wrapped_box_follows_the_atoms_but_not_inside_the_initial_box():
    x = [[0.0, 0.0, 0.0], [0.09, 0.0, 0.0]]
    v = [[0.0, 0.0, 0.0], [20.0, 0.0, 0.0]]
    system = make_system(x, 0.004, v, dt=1e-5, skin=0.001, boundary=("m", "m", "m"))
    loop.run(system, 100)
    assert system.state.n == 2
    xmax = system.run_state.xhold[:, 0].max()
    assert system.domain.hi[0] == xmax + 1e-4 * 0.2
    assert system.domain.lo[0] == -0.1 and system.domain.hi[1] == 0.1


def test_frictionless_elastic_gas_in_a_periodic_box_conserves_energy():
    n = 60
    x, v = random_gas(n, 0.05, 0.003, 0.5, 7)
    mat = materials(restitution=1.0)
    system = make_system(x, 0.003, v, lo=(-0.025,) * 3, hi=(0.025,) * 3, boundary=("p", "p", "p"),
                         spec=HERTZ_ELASTIC, mat=mat, dt=1e-6, skin=0.001, integrate=True)
    y_eff = mat.y_eff[0, 0]

    def energy():
        st = system.state
        ke = 0.5 * np.sum(st.rmass * np.sum(st.v ** 2, axis=1))
        pe = 0.0
        r_eff = 0.003 / 2
        for i in range(n):  # minimum image: the box is much larger than a contact
            d = st.x - st.x[i]
            d -= 0.05 * np.round(d / 0.05)
            dist = np.sqrt(np.sum(d ** 2, axis=1))
            dist[i] = 1.0
            overlap = np.clip(0.006 - dist, 0.0, None)
            pe += 0.5 * np.sum((8.0 / 15.0) * y_eff * math.sqrt(r_eff) * overlap ** 2.5)
        return ke + pe

    e0 = energy()
    stats = loop.run(system, 6000)
    assert stats.n_ghosts > 0 and stats.neighbor_builds > 10
    assert abs(energy() - e0) / e0 < 1e-5
    assert system.state.n == n
    # wrapped only at reneighbouring: every stored coordinate within skin/2 of the box
    assert (np.abs(system.state.x) <= 0.025 + 0.0005).all()


class _GrowRadius(Fix):
    """A stand-in for the interpreter's `fix adapt`: radius += dr at setup and every step."""

    id, group = "grow", "all"

    def __init__(self, dr, varies_radius=True):
        self.dr = dr
        self.varies_radius = varies_radius
        self.calls = []

    def pre_force(self, system, run):
        self.calls.append((system.step, run.in_setup))
        system.state.radius[:] += self.dr


def test_pre_force_fixes_and_the_radius_aware_rebuild_trigger():
    x = [[0.0, 0.0, 0.0], [0.0125, 0.0, 0.0]]  # 4.5 mm gap, nothing moves
    for aware in (True, False):
        system = make_system(x, 0.004, skin=0.001, integrate=False, sort_every=0)
        grow = _GrowRadius(1e-4, varies_radius=aware)
        system.fixes.append(grow)
        builds = []
        stats = loop.run(system, 30, on_step=lambda s: builds.append(system.run_state.ago))
        assert grow.calls == [(0, True)] + [(k, False) for k in range(1, 31)]
        if aware:
            # LIGGGHTS's radius-aware trigger by hand: δ² = 0.25·skin·skin, δ = √δ²; radii at a build are
            # those before that step's growth
            deltasq = 0.25 * 0.001 * 0.001
            delta = math.sqrt(deltasq)
            r, rhold, ago, expected = 0.004 + 1e-4, 0.004, 0, [0]
            for _ in range(30):
                ago += 1
                d = r - rhold
                if d * d > deltasq or 0.0 > deltasq - 2.0 * d * delta + d * d:
                    rhold, ago = r, 0
                expected.append(ago)
                r += 1e-4
            assert builds == expected
            assert stats.neighbor_builds == expected.count(0) - 1 >= 4
            assert np.abs(system.state.f).max() > 0.0
        else:
            assert stats.neighbor_builds == 0
            assert np.abs(system.state.f).max() == 0.0  # the stale list never sees the contact


class _DropOne(Fix):
    """A stand-in insertion fix: one sphere appended at each event step (every 7 steps)."""

    id, group = "drop", "all"

    def __init__(self):
        self.setups = []

    def setup(self, system, run):
        self.setups.append(system.step)
        run.emit([f"INFO: setup at {system.step}"])

    def forces_reneighbor(self, step):
        return step % 7 == 0

    def pre_exchange(self, system, run):
        step, state = system.step, system.state
        if not self.forces_reneighbor(step):
            return
        tag = state.max_tag() + 1
        state.append(1, tag=tag, type=0, mask=1, x=[-0.03 + 0.02 * (tag - 2), 0.0, -0.0965], radius=0.004,
                     rmass=sphere_mass(0.004, 2500.0), density=2500.0)
        run.emit([f"INFO: inserted 1 at {step}"])


def test_insertion_events_force_a_rebuild_and_new_atoms_start_without_wall_history():
    system = make_system([[0.03, 0.0, -0.0965]], 0.004, [[0.0, 0.0, 0.0]], skin=0.01, sort_every=0)
    system.fixes.append(WallGranFix("floor", "all", HERTZ_HISTORY, ("zplane", -0.1), 0))
    drop = _DropOne()
    system.fixes.append(drop)
    messages = []
    system.run_state.on_message = messages.append
    agos, fz = [], {}

    def on_step(step):
        agos.append(system.run_state.ago)
        fz[step] = dict(zip(system.state.tag.tolist(), system.state.f[:, 2].tolist()))

    stats = loop.run(system, 20, on_step=on_step)
    assert drop.setups == [0]
    assert messages == ["INFO: setup at 0", "INFO: inserted 1 at 7", "INFO: inserted 1 at 14"]
    assert system.state.n == 3 and stats.neighbor_builds == 2
    # big skin: only the events rebuild, and `ago` restarts there
    assert agos == [0, 1, 2, 3, 4, 5, 6, 0, 1, 2, 3, 4, 5, 6, 0, 1, 2, 3, 4, 5, 6]
    # each sphere starts at rest 0.5 mm deep in the floor: the same wall force at its first step
    assert fz[0][1] == fz[7][2] == fz[14][3] > 0.0
