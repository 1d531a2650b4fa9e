"""Hard two-particle cases: very stiff materials at the largest advised time step, e = 0.06 with and
without limitForce, a head-on impact whose overlap reaches 0.9 radius, and the ones that must stop
with a clear message (too large a time step, an impact too fast, two particles at one position)."""

import math

import pytest

from pyliggghts.advisor import advise_system
from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.errors import RunError
from pyliggghts.interp.interpreter import run_text

from .decks import advance, atoms, head, max_overlap_ratio, prepare

R = 0.005


def headon(v, *, youngs="5e6", e="0.9", pair="hertz tangential history", extra="", fraction=0.2, skin="0.002"):
    """Two spheres (r = 5 mm, rho = 2500) approaching at ±v along x with dt = fraction·t_R;
    runs until the gap closes plus four Hertz times. Returns (e_eff, max overlap / r, max attractive force on atom 1, advice)."""
    rows = [(-R * 1.05, 0.0, 0.0, 2 * R, 2500.0, v, 0.0, 0.0), (R * 1.05, 0.0, 0.0, 2 * R, 2500.0, -v, 0.0, 0.0)]
    sim = prepare(head(youngs=youngs, restitution=e, pair=pair, extra=extra, dt="1e-7", skin=skin,
                       box=(-1, 1, -1, 1, -1, 1)) + atoms(rows) + "fix integr all nve/sphere\nrun 0\n")
    s = sim.system
    s.dt = fraction * advise_system(s).rayleigh_time
    advice = advise_system(s)
    seen = {"overlap": 0.0, "attraction": 0.0}

    def probe(system):
        seen["overlap"] = max(seen["overlap"], max_overlap_ratio(system))
        seen["attraction"] = max(seen["attraction"], float(system.state.f[0, 0]))  # > 0 pulls atom 1 to +x

    closing = 0.1 * R / (2 * v)  # the gap closes, then four Hertz times for the contact
    advance(sim, int(round((closing + 4 * advice.hertz_time) / s.dt)), every=1, probe=probe)
    v_out = s.state.v[1, 0] - s.state.v[0, 0]
    return v_out / (2 * v), seen["overlap"], seen["attraction"], advice


def test_youngs_modulus_1e9_at_20_percent_of_rayleigh_keeps_the_restitution():
    e_eff, overlap, _, advice = headon(1.0, youngs="1e9")
    assert math.isclose(advice.rayleigh_fraction, 0.2) and math.isclose(advice.rayleigh_time, 4.452e-5, rel_tol=1e-3)
    assert abs(e_eff - 0.9) < 2e-3 and 0.01 < overlap < 0.03  # measured 0.9004, 0.0173


def test_youngs_modulus_2e11_needs_hard_particles_and_then_runs_at_20_percent():
    rows = [(-R * 1.05, 0.0, 0.0, 2 * R, 2500.0, 1.0, 0.0, 0.0), (R * 1.05, 0.0, 0.0, 2 * R, 2500.0, -1.0, 0.0, 0.0)]
    with pytest.raises(DeckError, match="hard_particles"):
        run_text(head(youngs="2e11") + atoms(rows) + "fix integr all nve/sphere\nrun 0\n")
    e_eff, overlap, _, advice = headon(1.0, youngs="2e11", extra="hard_particles yes")
    assert math.isclose(advice.rayleigh_time, 3.148e-6, rel_tol=1e-3)
    assert abs(e_eff - 0.9) < 4e-3 and overlap < 0.003  # measured 0.9019, 0.0021


def test_restitution_006_with_and_without_limit_force():
    e_free, overlap, pull, _ = headon(1.0, e="0.06", fraction=0.1)
    e_limit, overlap_limit, pull_limit, _ = headon(1.0, e="0.06", fraction=0.1,
                                                   pair="hertz tangential history limitForce on")
    # without limitForce the damping pulls the spheres together at the end of the contact and
    # eats part of the rebound; with it the force is never attractive (measured 0.0469 / 0.2075)
    assert pull > 0.2 and pull_limit == 0.0
    assert 0.03 < e_free < 0.06 and 0.19 < e_limit < 0.22
    assert overlap == overlap_limit and 0.07 < overlap < 0.08


def test_head_on_at_10_m_s_reaches_0_9_radius_overlap_and_still_rebounds():
    e_eff, overlap, _, _ = headon(10.0, fraction=0.05)
    assert 0.88 < overlap < 0.95 and abs(e_eff - 0.9) < 5e-3  # measured 0.912, 0.8979


def test_head_on_at_30_m_s_stops_when_the_overlap_exceeds_the_radius():
    with pytest.raises(RunError, match="overlap larger than the smaller particle radius") as err:
        headon(30.0, fraction=0.05)
    assert err.value.atom_ids == (1, 2)


def test_time_step_above_stability_stops_with_rayleigh_fraction_and_atom_ids(tmp_path):
    rows = [(-R * 1.05, 0.0, 0.0, 2 * R, 2500.0, 1.0, 0.0, 0.0), (R * 1.05, 0.0, 0.0, 2 * R, 2500.0, -1.0, 0.0, 0.0)]
    # t_R = 6.296e-4 s; dt = 2e-3 s is 318 % of it: the first contact step overlaps far past a radius
    text = (head(dt="2e-3", skin="0.03", box=(-1, 1, -1, 1, -1, 1)) + atoms(rows) +
            "fix integr all nve/sphere\ndump d all custom 1 dump.blow id x vx\nrun 100\n")
    with pytest.raises(RunError) as err:
        run_text(text, cwd=str(tmp_path), log_file="log.liggghts")
    message = str(err.value)
    assert "318 % of the Rayleigh time 0.0006296 s" in message and "reduce the time step" in message
    assert err.value.atom_ids and set(err.value.atom_ids) <= {1, 2}
    assert isinstance(err.value, DeckError) and err.value.diagnostics[0].span.line == text.count("\n")
    log = (tmp_path / "log.liggghts").read_text()
    assert log.splitlines()[-1].startswith("ERROR: run stopped: step ") and "% of the Rayleigh time" in log
    frames = (tmp_path / "dump.blow").read_text().split("ITEM: TIMESTEP\n")[1:]
    assert frames and all(len(f.splitlines()) == 10 and f.endswith(" \n") for f in frames)  # whole frames only
    assert "nan" not in (tmp_path / "dump.blow").read_text()


def test_two_particles_at_the_same_position_stop_at_setup_with_their_ids():
    rows = [(0.0, 0.0, 0.0, 2 * R, 2500.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 2 * R, 2500.0, 0.0, 0.0, 0.0)]
    with pytest.raises(RunError) as err:
        run_text(head() + atoms(rows) + "fix integr all nve/sphere\nrun 10\n")
    # the normal direction of a zero distance is 0/0: LIGGGHTS gets NaN forces too; here the scan stops it
    assert err.value.step == 0 and err.value.atom_ids and set(err.value.atom_ids) <= {1, 2}
    assert "non-finite force" in str(err.value)
    assert "time step 1e-05 s = 1.59 % of the Rayleigh time" in str(err.value)
    assert "not the cause" in str(err.value)
