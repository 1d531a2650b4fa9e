"""Bad `fix mesh/surface/stress/servo` decks: the settings 3.8 refuses stop --check and the run
at the fix line with 3.8's message; the velocity limit against the skin stops the run's setup
at the `run` line (3.8 checks it when the run starts)."""

from __future__ import annotations

import io

import pytest

from pyliggghts.checker import analyse
from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file

from tests.interp.test_mesh_errors import BASE, FILES, WALL

SERVO = "fix plate all mesh/surface/stress/servo file square.stl type 1 {}\n"
GOOD = "com 0.5 0.5 0 ctrlPV force axis 0 0 1 target_val 10 vel_max 0.1 kp 1"

CASES = {
    "no ctrlPV": ("com 0.5 0.5 0 axis 0 0 1 target_val 10 vel_max 0.1", "Bad registration of upcoming move."),
    "bad ctrlPV": (GOOD.replace("ctrlPV force", "ctrlPV shear"),
                   "only 'force', 'torque' are valid arguments for ctrlPV"),
    "no com": (GOOD.replace("com 0.5 0.5 0 ", ""), "please define 'com' for the mesh"),
    "zero target": (GOOD.replace("target_val 10", "target_val 0"),
                    "'target_val' (desired force/torque) has to be != 0.0"),
    "negative vel_max": (GOOD.replace("vel_max 0.1", "vel_max -1"), "vel_max > 0 required"),
    "all gains zero": (GOOD.replace("kp 1", "kp 0"),
                       "kp, ki, and kd are zero. Please set a valid configuration"),
    "auto without ratio": (GOOD + " mode auto", "please define 'ratio' for the mesh, since you use the auto mode"),
    "stress off": ("stress off " + GOOD, "stress = 'on' required"),
    "servo keyword before a stress keyword": (GOOD + " reference_point 0 0 0",
                                              "unknown keyword or wrong keyword order: reference_point"),
}


def _write(tmp_path, body: str):
    for name, text in FILES.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "in.deck").write_text(BASE + body + "run 10\n")
    return tmp_path / "in.deck"


@pytest.mark.parametrize("name", sorted(CASES))
def test_check_and_run_stop_at_the_servo_line(name, tmp_path):
    words, message = CASES[name]
    deck = _write(tmp_path, SERVO.format(words) + WALL.format("plate"))
    errors = analyse(deck.name, cwd=str(tmp_path)).errors
    assert errors, name
    assert errors[0].span.line == 20 and message in errors[0].message, errors[0].message
    assert errors[0].message.startswith("Fix mesh/surface/stress/servo (id plate): ")
    with pytest.raises(DeckError) as exc:
        run_file(deck.name, cwd=str(tmp_path), log_file=None, screen=io.StringIO())
    d = exc.value.diagnostics[0]
    assert d.span.line == 20 and d.message == errors[0].message


def test_a_velocity_limit_beyond_half_the_skin_per_step_stops_the_run(tmp_path):
    # skin 0.02, dt 1e-5: vel_max must stay below 0.02/(2·1e-5) = 1000
    deck = _write(tmp_path, SERVO.format(GOOD.replace("vel_max 0.1", "vel_max 1000")) + WALL.format("plate"))
    assert not analyse(deck.name, cwd=str(tmp_path)).errors
    with pytest.raises(DeckError) as exc:
        run_file(deck.name, cwd=str(tmp_path), log_file=None, screen=io.StringIO())
    d = exc.value.diagnostics[0]
    assert d.span.line == 22
    assert "Fix mesh/surface/stress/servo (id plate): vel_max < skin/(2.*dt) required" in d.message


def test_a_servo_without_a_wall_stops_the_run(tmp_path):
    deck = _write(tmp_path, SERVO.format(GOOD))
    with pytest.raises(DeckError) as exc:
        run_file(deck.name, cwd=str(tmp_path), log_file=None, screen=io.StringIO())
    assert "The servo-wall requires a contact model" in exc.value.diagnostics[0].message


def test_just_below_the_limit_runs_and_the_plate_moves_along_its_axis(tmp_path):
    deck = _write(tmp_path, SERVO.format(GOOD.replace("vel_max 0.1", "vel_max 999")) + WALL.format("plate")
                  + "thermo_style custom step f_plate[12]\nthermo_modify format float %.17g\nthermo 10\n")
    out = io.StringIO()
    run_file(deck.name, cwd=str(tmp_path), log_file=None, screen=out)
    rows = [line.split() for line in out.getvalue().splitlines() if line.strip().startswith("10 ")]
    # no contact: full speed along +z from the first step on (kp·|e|/|sp| = 1 ≥ the limit),
    # the first step moves with the setup's zero velocity: 9 steps of 999·1e-5
    assert rows and float(rows[-1][1]) == pytest.approx(9 * 999 * 1e-5, rel=1e-12)
