"""After an insertion fix has inserted its total it schedules no further event: no forced
neighbour rebuild (3.8 sets its next insertion step to 0), so the build counts of a run match
LIGGGHTS 3.8's. The reference cases are run against the binary's output in tests/regression;
here their `Neighbor list builds` lines are compared too."""

from __future__ import annotations

import io
import pathlib
import re
import shutil

import pytest

from deckutil import load_deck

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = pathlib.Path(__file__).parent / "data"
BUILDS = re.compile(r"^Neighbor list builds = (\d+)", re.M)


def _builds(log: pathlib.Path) -> list[int]:
    return [int(n) for n in BUILDS.findall(log.read_text())]


@pytest.mark.parametrize("case", ["insert_rate_exhausted", "insert_rate_reset_timestep", "insert_stream_reset_timestep"])
def test_neighbour_builds_match_liggghts_after_the_total_is_reached(case, tmp_path):
    from pyliggghts.interp.interpreter import run_file

    work = tmp_path / case
    shutil.copytree(ROOT / "inputs" / case, work)
    run_file(f"in.{case}", cwd=str(work), log_file=str(work / "log.liggghts"), screen=io.StringIO())
    ours = _builds(work / "log.liggghts")
    assert ours == _builds(ROOT / "reference_outputs" / case / "log.liggghts")
    if case == "insert_rate_exhausted":
        assert ours == [1, 13, 13]  # forcing a rebuild at each exhausted fix's next step gave 15, 16


def test_a_finished_rate_region_has_no_events_left():
    fix = load_deck(DATA / "in.rate").inserters[0]  # nparticles 70, insert_every 100 from step 1
    assert fix.is_event(801) and fix.next_event_step(750) == 801
    fix.finished = True
    assert not fix.is_event(801) and not fix.forces_reneighbor(801)
    assert fix.next_event_step(0) is None
    saved = fix.get_state()
    fresh = load_deck(DATA / "in.rate").inserters[0]
    fresh.set_state(saved)
    assert fresh.finished and not fresh.forces_reneighbor(901)


def test_reset_timestep_moves_the_event_schedule():
    fix = load_deck(DATA / "in.rate").inserters[0]
    fix.reset_timestep(None, 1000, 250)  # events at 1, 101, ... move by 750
    assert fix.next_event_step(800) == 851 and fix.is_event(951) and not fix.is_event(901)
