"""fix_modify: the keywords 3.8 takes for the fixes pyliggghts has, and its refusals [obs: each
line run by the 3.8.0 binary after this setup]. What the servo keywords do to a run is the
reference case mesh_servo_fix_modify (bit-identical)."""

from __future__ import annotations

import io
import pathlib

import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import Interpreter

CASE = pathlib.Path(__file__).parents[2] / "inputs" / "mesh_servo_fix_modify"
SETUP = "\n".join(line for line in (CASE / "in.mesh_servo_fix_modify").read_text().splitlines()[:23]
                  if not line.startswith("#")) + "\nfix 2 all gravity 9.81 vector 0 0 -1\n"


def outcome(line: str) -> tuple[str, str, object]:
    """(error or '', screen text, the interpreter) after the setup and `line`."""
    screen = io.StringIO()
    sim = Interpreter(log_file=None, screen=screen, echo="none", dry_run=True, cwd=str(CASE))
    try:
        sim.commands(SETUP + line + "\n")
    except DeckError as exc:
        return str(exc), screen.getvalue(), sim
    finally:
        sim.close()
    return "", screen.getvalue(), sim


def servo_of(sim):
    return next(f for f in sim.system.fixes if f.id == "plate").servo


@pytest.mark.parametrize("line, message", [
    ("fix_modify 2 virial yes", "Illegal fix_modify command: 'virial'"),  # fix.cpp:167
    ("fix_modify 2 temp t", "Illegal fix_modify command: 'temp'"),
    ("fix_modify nope energy yes", "Could not find fix_modify ID 'nope'"),
    ("fix_modify 2", "Illegal fix_modify command"),  # modify.cpp:928
    ("fix_modify 2 energy maybe", "Illegal fix_modify command: energy yes|no"),  # fix.cpp:163
    ("fix_modify plate foo/integrate stop",
     "Fix mesh/surface/stress/servo (id plate): Could not find appropriate mesh module \"foo\" in modify_param"),
    ("fix_modify floor integrate stop", "Illegal fix_modify command: 'integrate'"),
    ("fix_modify floor servo/integrate stop",
     "Fix mesh/surface (id floor): Could not find appropriate mesh module \"servo\" in modify_param"),
    ("fix_modify plate servo/integrate maybe", "wrong argument for fix_modify 'integrate'"),
    ("fix_modify plate servo/vel_max -1", "vel_max > 0 required"),
    ("fix_modify plate servo/target_val v_nope", "Variable name does not exist"),
    ("fix_modify plate servo/ctrlParam 1 2", "not enough arguments for fix_modify 'ctrlParam'"),
    ("fix_modify m1 file x.txt", "not supported yet: fix_modify file of fix property/global"),
])
def test_fix_modify_refuses_what_liggghts_refuses(line, message):
    assert message in outcome(line)[0]


def test_servo_keywords_set_the_controller_and_reset_its_error_sum():
    error, screen, sim = outcome("variable f equal 12\nfix_modify plate servo/integrate stop servo/vel_max 0.3 "
                                 "servo/ctrlParam 2 0.5 0.001 target_val v_f energy yes")
    assert error == ""
    s = servo_of(sim)
    assert (s.integrate, s.vel_max, s.kp, s.ki, s.kd, s.target_name, s.sum_err) == \
        (False, 0.3, 2.0, 0.5, 0.001, "f", 0.0)
    # the bare keyword works and warns, as 3.8's fix_mesh_surface.cpp:1102 does
    assert 'WARNING: Using deprecated modify_param for attribute "target_val". Consider using ' \
           "servo/target_val in your input file" in screen
    error, _, sim = outcome("fix_modify plate servo/target_val 20 servo/ratio 0.1")
    assert error == "" and servo_of(sim).set_point == -20.0 and servo_of(sim).target_name is None
