"""Insertions bit-identical to LIGGGHTS 3.8 (id, type, radius, mass, x, v).

Every deck under data/ was run with Debian's `liggghts`; dump.<name> holds its frames of the
insertion steps (%.17g). The test builds the insertion fixes from the deck's own commands and
inserts with our API. For repeated events the atoms already present are taken from the
reference frame of the event step (their motion in between is the engine's business), and the
reference velocities of new atoms include the final half-kick of gravity where the deck has it.
"""

import numpy as np
import pytest

from deckutil import DATA, load_deck, read_dump, state_from_rows, state_rows
from pyliggghts.engine.state import ParticleState

GRAVITY = {"periodic": 9.81, "allinno": 9.81, "volrep": 9.81, "fewrep": 9.81, "cohesion": 9.81, "cohesion500": 9.81, "rate": 9.81, "rate2": 9.81}


def kicked(rows: np.ndarray, dt: float, g: float) -> np.ndarray:
    """v_z after nve/sphere's final half-kick with only gravity acting: v + (dtf/m)·(m·g_z)."""
    out = rows.copy()
    m = out[:, 3]
    out[:, 9] = out[:, 9] + (0.5 * dt / m) * (m * (g * -1.0))
    return out


def replay(name: str):
    """Yield (step, ours, reference) for the new atoms of each dumped insertion step."""
    deck = load_deck(DATA / f"in.{name}")
    frames = read_dump(DATA / f"dump.{name}")
    fix = deck.inserters[0]
    fix.prepare(deck.domain, 0)
    previous_max = 0
    for step in sorted(frames):
        ref = frames[step]
        state = state_from_rows(ref[ref[:, 0] <= previous_max]) if previous_max else ParticleState()
        # the steps in between are not events: nothing happens and nothing is drawn
        assert fix.maybe_insert(step - 1, state, deck.domain) is None or step == 1
        report = fix.maybe_insert(step, state, deck.domain)
        got = state_rows(state)
        new = got[:, 0] > previous_max
        ours = got[new]
        if name in GRAVITY:
            ours = kicked(ours, deck.dt, GRAVITY[name])
        yield step, ours, ref[ref[:, 0] > previous_max], report
        previous_max = int(ref[:, 0].max()) if len(ref) else 0


SINGLE = {
    # name: atoms inserted by LIGGGHTS
    "one": 20,        # one template, block region, all_in, overlap check
    "two": 20,        # two templates 0.4/0.6 (exact split 11 + 9, large first)
    "three": 37,      # three templates, vel uniform
    "orient": 37,     # the same with orientation random (3 insertion draws per try after the velocity)
    "numberbased": 37,  # the same with particledistribution/discrete/numberbased
    "uncorr": 36,     # random_distribute uncorrelated
    "cyly": 64,       # cylinder along y, volumefraction_region, vel gaussian, ntry_mc 20000
    "cylzm": 96,      # cylinder along z, boundary m m m (MC volume redone at the event)
    "massno": 36,     # mass_in_region, all_in no, region on two box faces (border redraw)
    "nocheck": 60,    # overlapcheck no
    "nocheckface": 60,  # overlapcheck no, all_in no, region on three box faces (no border redraw)
    "outsidecyl": 19,  # m m m, cylinder x sticking out of the box, uncorrelated, all_in no
    "sphere": 53,     # sphere region, all_in (closer than r: R − ρ < r), volumefraction_region
    "packing": 338,   # Tutorials_public/packing, first insertion
}


@pytest.mark.parametrize("name", sorted(SINGLE))
def test_single_event_is_bit_identical(name):
    (step, ours, ref, report), = list(replay(name))
    assert step == 1
    assert len(ref) == SINGLE[name]
    assert report.inserted == len(ref)
    assert np.array_equal(ours, ref)


@pytest.mark.parametrize("name, counts", [
    ("cohesion", {1: 250, 3001: 250, 6001: 250}),   # the cohesion tutorial, insert_every 3000
    ("cohesion500", {1: 250, 501: 0, 1001: 50}),    # insert_every 500: refill only what fell out
    # insert/pack short of tries at every event (maxattempt 3), partly filled region later
    ("fewrep", {1: 54, 201: 14, 401: 9, 601: 4}),
    # volumefraction_region refills with m m m (MC redo per event), vel gaussian
    ("volrep", {1: 107, 301: 16, 601: 22, 901: 25}),
    # all_in no with settled atoms just outside the region's bottom face as overlap partners
    ("allinno", {1: 45, 601: 11, 1201: 8, 1801: 6}),
    # boundary p p f, region spanning the periodic box: overlap with periodic images
    ("periodic", {1: 80, 501: 15, 1001: 17, 1501: 15}),
    ("rate", {1: 12, 101: 12, 201: 12, 301: 4, 401: 2, 501: 1, 601: 1, 701: 1}),
    ("rate2", {1: 21, 151: 7, 301: 0, 451: 0, 601: 0, 751: 0, 901: 0}),
])
def test_repeated_events_are_bit_identical(name, counts):
    seen = {}
    for step, ours, ref, report in replay(name):
        seen[step] = len(ref)
        assert np.array_equal(ours, ref), f"step {step}"
        assert (report.inserted if report else 0) == len(ref)
    assert seen == counts


def test_packing_tutorial_info_line_and_volume():
    deck = load_deck(DATA / "in.packing")
    fix = deck.inserters[0]
    assert fix.prepare(deck.domain, 0) == [
        "INFO: Resetting random generator for region reg",
        "INFO: Particle insertion ins: inserting every 0 steps",
    ]
    assert fix.volume_region == 0.0015000000000000002  # region = whole box: n_in = ntry_mc
    report = fix.maybe_insert(1, ParticleState(), deck.domain)
    assert report.lines == [
        "INFO: Particle insertion ins: inserted 338 particle templates (mass 9.409175e-01) at step 1",
        " - a total of 338 particle templates (mass 9.409175e-01) inserted so far.",
    ]
    assert fix.prepare(deck.domain, 1) == []  # a later run resets nothing


def test_shortfall_reports_why():
    reports = {step: rep for step, _, _, rep in replay("rate")}
    assert reports[301].inserted == 4 and reports[301].requested == 12
    assert reports[301].lines[2].startswith("WARNING: Particle insertion: Less insertions than requested (4 of 12")
    assert "600 tries" in reports[301].lines[2]


def test_without_the_mc_redo_the_positions_differ():
    # negative control: with m m m the event redoes the MC volume; skipping it shifts the stream
    deck = load_deck(DATA / "in.cylzm")
    fix = deck.inserters[0]
    fix.prepare(deck.domain, 0)
    fix.box_can_change = lambda domain: False
    state = ParticleState()
    fix.maybe_insert(1, state, deck.domain)
    ref = read_dump(DATA / "dump.cylzm")[1]
    got = state_rows(state)
    n = min(len(got), len(ref))
    assert not np.array_equal(got[:n, 4:7], ref[:n, 4:7])


def test_start_keyword_delays_the_only_event():
    deck = load_deck(DATA / "in.start")
    fix = deck.inserters[0]
    fix.prepare(deck.domain, 0)
    state = ParticleState()
    assert [fix.maybe_insert(s, state, deck.domain) is None for s in (1, 2)] == [True, True]
    report = fix.maybe_insert(3, state, deck.domain)
    assert report.inserted == 30 and fix.maybe_insert(4, state, deck.domain) is None
    assert np.array_equal(state_rows(state), read_dump(DATA / "dump.start")[3])


def test_saved_generator_states_continue_bit_identically():
    # cohesion500: save after the first event, rebuild every fix from the deck, restore, go on
    deck = load_deck(DATA / "in.cohesion500")
    frames = read_dump(DATA / "dump.cohesion500")
    fix = deck.inserters[0]
    fix.prepare(deck.domain, 0)
    fix.maybe_insert(1, ParticleState(), deck.domain)
    saved = {k: f.get_state() for k, f in deck.fixes.items()}
    fresh = load_deck(DATA / "in.cohesion500")
    for k, f in fresh.fixes.items():
        f.set_state(saved[k])
    assert fresh.inserters[0].prepare(fresh.domain, 1) == []  # restored as already set up
    for step in (501, 1001):
        ref = frames[step]
        state = state_from_rows(ref[ref[:, 0] <= 250])
        fresh.inserters[0].maybe_insert(step, state, fresh.domain)
        new = state_rows(state)[250:]
        assert np.array_equal(kicked(new, deck.dt, 9.81), ref[250:])
    assert fresh.inserters[0].n_inserted == 300


@pytest.mark.parametrize("name", ["cylzm", "sphere", "massno"])
def test_regions_of_the_interpreter_work_through_the_fallback(name):
    # geometry/regions.py offers extent()/contains() and a shape: the packing deck with it
    regions = pytest.importorskip("pyliggghts.geometry.regions")
    deck = load_deck(DATA / f"in.{name}")
    fix = deck.inserters[0]
    r = deck.regions["ins"]
    shape = {
        "cylzm": lambda: regions.Cylinder(r.axis, r.c1, r.c2, r.radius, r.lo, r.hi),
        "sphere": lambda: regions.Sphere(r.centre, r.radius),
        "massno": lambda: regions.Block(r.lo, r.hi),
    }[name]()
    from pyliggghts.insert.pack import RegionView
    fix.region = RegionView(regions.Region("ins", shape))
    fix.prepare(deck.domain, 0)
    state = ParticleState()
    fix.maybe_insert(1, state, deck.domain)
    assert np.array_equal(state_rows(state), read_dump(DATA / f"dump.{name}")[1])


def test_rate_region_setup_line_matches_liggghts():
    deck = load_deck(DATA / "in.rate2")
    fix = deck.inserters[0]
    screen, log = fix.prepare(deck.domain, 0)[1]
    assert screen == ("INFO: Particle insertion ins: 21.695063 particles every 150 steps - particle rate "
                      "14463.375491  (mass rate 2.000000e+01)")
    assert log == screen.replace("  (mass rate", ", (mass rate")
    assert int(fix.total_particles) == 28  # mass 0.04 / expected particle mass


def test_distribution_summary_lines_match_liggghts():
    deck = load_deck(DATA / "in.three")
    assert deck.fixes["pdd1"].info_lines() == [
        "Fix particledistribution/discrete (id pdd1): distribution based on mass%:",
        "    pts1: d=8.000000e-03 (max. bounding sphere) mass%=20.000000%",
        "    pts2: d=1.200000e-02 (max. bounding sphere) mass%=50.000000%",
        "    pts3: d=1.000000e-02 (max. bounding sphere) mass%=30.000000%",
        "Fix particledistribution/discrete (id pdd1): distribution based on number%:",
        "    pts1: d=8.000000e-03 (max. bounding sphere) number%=41.264989%",
        "    pts2: d=1.200000e-02 (max. bounding sphere) number%=29.391018%",
        "    pts3: d=1.000000e-02 (max. bounding sphere) number%=29.343992%",
    ]
    assert load_deck(DATA / "in.numberbased").fixes["pdd1"].info_lines()[0] == (
        "Fix particledistribution/discrete (id pdd1): distribution based on number%:")


def test_event_schedule():
    cohesion = load_deck(DATA / "in.cohesion").inserters[0]  # insert_every 3000, defined at step 0
    assert [cohesion.is_event(s) for s in (0, 1, 2, 3000, 3001, 6001)] == [False, True, False, False, True, True]
    assert [cohesion.next_event_step(s) for s in (0, 1, 2, 3001, 3002)] == [1, 1, 3001, 3001, 6001]
    once = load_deck(DATA / "in.one").inserters[0]
    assert once.next_event_step(1) == 1 and once.next_event_step(2) is None
    assert load_deck(DATA / "in.start").inserters[0].next_event_step(0) == 3


def test_without_periodic_images_the_refill_differs(monkeypatch):
    # negative control for the periodic deck: ignoring images changes the event at step 1001
    import pyliggghts.insert.pack as pack
    monkeypatch.setattr(pack, "existing_partners",
                        lambda state, domain, extra: (np.array(state.x).reshape(-1, 3), np.array(state.radius)))
    same = {step: np.array_equal(ours, ref) for step, ours, ref, _ in replay("periodic")}
    assert same == {1: True, 501: True, 1001: False, 1501: True}
