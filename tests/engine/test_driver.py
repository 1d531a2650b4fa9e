"""The compiled step driver (engine/driver.py) against the Python loop: same bits, same
errors at the same step, true timings, and the Python loop for scenes it does not cover.

Every driven run here uses one fix set (gravity, two plane walls, freeze, viscous,
wall/reflect, hertz + history), so the suite compiles one driver."""

from types import SimpleNamespace

import numpy as np
import pytest

from engine_helpers import by_tag, make_system, random_gas
from pyliggghts.engine import driver, loop
from pyliggghts.engine.fix import Fix
from pyliggghts.engine.fixes import FreezeFix, GravityFix, ViscousFix, WallGranFix, WallReflectFix
from pyliggghts.engine.plan import contact_coefficients
from pyliggghts.interp.runner import next_output_step

from engine_helpers import HERTZ_HISTORY, materials

FIELDS = ("x", "v", "omega", "f", "torque")


def _scene(x, v, *, dt=2e-6, skin=0.0008):
    """Spheres in a box periodic in y (ghosts), a floor and an x wall, gravity; atom 1
    frozen, atom 2 damped, atoms 3 reflected at a low x face."""
    system = make_system(x, 0.002, v, lo=(-0.02, -0.01, 0.0), hi=(0.02, 0.01, 0.04),
                         boundary=("f", "p", "f"), dt=dt, skin=skin, sort_every=400)
    system.groups.update(frozen=1, slow=2, bounce=3)
    mask = system.state.mask
    mask[0] |= 1 << 1
    mask[1] |= 1 << 2
    mask[2] |= 1 << 3
    system.fixes += [
        GravityFix("g", "all", 9.81, (0.0, 0.0, -1.0)),
        WallGranFix("floor", "all", HERTZ_HISTORY, ("zplane", 0.0015), 0),
        FreezeFix("fr", "frozen"),
        WallGranFix("side", "all", HERTZ_HISTORY, ("xplane", -0.008), 0),
        ViscousFix("vi", "slow", 1e-4),
        WallReflectFix("re", "bounce", ((0, "lo", -0.0075),)),
    ]
    return system


def _settling(seed=3):
    x, v = random_gas(16, 0.018, 0.002, 1.5, seed)
    x[:, 2] += 0.011  # inside the box: z in [0.002, 0.02]
    return _scene(x, v)


def _run(system, nsteps, mode, monkeypatch, every=37):
    monkeypatch.setenv("PYLIGGGHTS_STEP_DRIVER", mode)
    seen = []
    stats = loop.run(system, nsteps, on_step=seen.append, next_output=lambda step: (step // every + 1) * every)
    return stats, seen


def test_driven_run_equals_the_python_loop_bit_for_bit(monkeypatch):
    a, b = _settling(), _settling()
    sa, seen_a = _run(a, 1500, "0", monkeypatch)
    sb, seen_b = _run(b, 1500, "1", monkeypatch)
    assert sb.neighbor_builds > 5 and sb.n_ghosts > 0  # rebuilds and ghosts happened
    assert (sa.neighbor_builds, sa.dangerous_builds, sa.n_neighbors) == (sb.neighbor_builds, sb.dangerous_builds,
                                                                         sb.n_neighbors)
    assert a.step == b.step == 1500
    for name in FIELDS:
        assert (by_tag(a, name) == by_tag(b, name)).all(), name
    for fid in ("floor", "side"):
        wa, wb = a.run_state.walls[fid], b.run_state.walls[fid]
        assert (a.state.tag[wa.atoms] == b.state.tag[wb.atoms]).all() and (wa.history == wb.history).all()
    assert np.abs(b.run_state.walls["floor"].history).max() > 0.0  # atoms rest on the floor
    # the Python loop calls on_step every step; the driven one at least at each output step
    assert seen_a == list(range(0, 1501))
    assert set(range(0, 1501, 37)) | {1500} <= set(seen_b) <= set(seen_a)


def test_driven_run_continues_with_pre_no_bit_for_bit(monkeypatch):
    a, b = _settling(5), _settling(5)
    _run(a, 900, "0", monkeypatch)
    _run(b, 400, "1", monkeypatch)
    monkeypatch.setenv("PYLIGGGHTS_STEP_DRIVER", "1")
    loop.run(b, 500, pre=False, on_step=lambda s: None, next_output=lambda s: s + 100)
    for name in FIELDS:
        assert (by_tag(a, name) == by_tag(b, name)).all(), name


def test_driven_run_keeps_its_timing_breakdown_true(monkeypatch):
    system = _settling()
    stats, _ = _run(system, 600, "1", monkeypatch, every=300)
    t = stats.timings
    assert t["pair"] > 0.0 and t["neigh"] > 0.0 and t["comm"] > 0.0
    assert t["pair"] + t["neigh"] + t["comm"] + t["output"] <= stats.loop_time
    assert t["other"] > 0.0  # walls, gravity and integration


def test_driven_blow_up_stops_at_the_python_loops_step_with_its_message(monkeypatch):
    def head_on():  # atom 5 runs into atom 4 at 40 m/s: a deep overlap within ~60 steps
        x = np.array([[-0.015, 0.0, 0.03], [0.015, 0.0, 0.03], [-0.01, 0.0, 0.01], [0.0, 0.0, 0.02],
                      [0.0075, 0.0, 0.02]])
        v = np.zeros((5, 3))
        v[4, 0] = -40.0
        return _scene(x, v, dt=2e-6, skin=0.0002)

    errors = []
    for mode in ("0", "1"):
        system = head_on()
        with pytest.raises(loop.RunError) as err:
            _run(system, 400, mode, monkeypatch)
        errors.append((err.value.step, sorted(err.value.atom_ids), err.value.message))
    assert errors[0] == errors[1]
    assert "overlap" in errors[0][2] and errors[0][1] == [4, 5]


class _EndOfStep(Fix):
    id, group = "probe", "all"

    def end_of_step(self, system, run):
        pass


def test_scenes_with_other_fix_hooks_stay_on_the_python_loop(monkeypatch):
    monkeypatch.setenv("PYLIGGGHTS_STEP_DRIVER", "1")
    system = _settling()
    loop.run(system, 0)
    assert driver.covers(system, system.run_state)
    assert driver.plan_driver(system, system.run_state, 10).may_compile
    system.fixes.append(_EndOfStep())
    loop.run(system, 0)
    assert not driver.covers(system, system.run_state)
    monkeypatch.setenv("PYLIGGGHTS_STEP_DRIVER", "0")
    system.fixes.pop()
    loop.run(system, 0)
    assert driver.plan_driver(system, system.run_state, 10) is None
    monkeypatch.setenv("PYLIGGGHTS_STEP_DRIVER", "auto")
    assert not driver.plan_driver(system, system.run_state, driver.AUTO_MIN_STEPS - 1).may_compile
    assert driver.plan_driver(system, system.run_state, driver.AUTO_MIN_STEPS).may_compile


def test_walls_share_the_pairs_coefficient_tables_when_they_are_equal():
    mat = materials()
    pair = contact_coefficients(HERTZ_HISTORY, mat)
    other = contact_coefficients(HERTZ_HISTORY, materials(restitution=0.9))
    tables = []
    assert driver._table_slot(contact_coefficients(HERTZ_HISTORY, mat), pair, tables) == 0
    assert driver._table_slot(other, pair, tables) == 1
    assert driver._table_slot(contact_coefficients(HERTZ_HISTORY, materials(restitution=0.9)), pair, tables) == 1
    assert len(tables) == 1


def test_next_output_step_is_the_first_dump_thermo_restart_or_energy_sample():
    dump = SimpleNamespace(every=30, every_var=None, next_step=None)
    varied = SimpleNamespace(every=1, every_var="v_next", next_step=77)
    restart = SimpleNamespace(single=(45, "r.*"), toggle=None)
    sim = SimpleNamespace(thermo_style=SimpleNamespace(every=100), dumps={"d": dump}, periodic_restart=None)
    assert next_output_step(sim, 0, 1000) == 30
    assert next_output_step(sim, 30, 1000) == 50  # kinetic-energy sample (KE_SAMPLE_EVERY)
    assert next_output_step(sim, 90, 95) == 95  # the end of the run
    sim.periodic_restart = restart
    assert next_output_step(sim, 30, 1000) == 45
    sim.dumps["v"] = varied
    assert next_output_step(sim, 60, 1000) == 77
    varied.next_step = 60  # written this step, not yet told the next one: every step
    assert next_output_step(sim, 60, 1000) == 61
