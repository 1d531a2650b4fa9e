"""dump xyz and the dump_modify keywords: what 3.8 refuses, refused with its words [obs: each
line run by the 3.8.0 binary]; the files themselves are the reference case xyz_dump_modify."""

from __future__ import annotations

import io

import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import Interpreter

SETUP = """atom_style granular
region box block 0 1 0 1 0 1
create_box 2 box
region r block 0 0.5 0 1 0 1
dump d all custom 1 a.txt id x
dump x all xyz 1 a.xyz
"""


def error_of(line: str) -> str:
    sim = Interpreter(log_file=None, screen=io.StringIO(), echo="none", dry_run=True)
    try:
        sim.commands(SETUP + line + "\n")
    except DeckError as exc:
        return str(exc)
    finally:
        sim.close()
    return ""


@pytest.mark.parametrize("line, message", [
    # 3.8: Illegal dump_modify command (./src/dump.cpp:632): LAMMPS keywords 3.8 lacks
    ("dump_modify d scale yes", "LIGGGHTS 3.8 has no dump_modify 'scale'"),
    ("dump_modify d image yes", "LIGGGHTS 3.8 has no dump_modify 'image'"),
    ("dump_modify d unwrap yes", "LIGGGHTS 3.8 has no dump_modify 'unwrap'"),
    ("dump_modify d precision 100", "LIGGGHTS 3.8 has no dump_modify 'precision'"),
    ("dump_modify d acolor 1 red", "'acolor' is a dump image/movie keyword"),
    ("dump_modify d sort 0", "Illegal dump_modify command: sort 0"),
    ("dump_modify d sort 3", "sort column 3 of a dump with 2 columns"),
    ("dump_modify d thresh element > 1", "Invalid dump_modify threshhold operator"),
    ("dump_modify d thresh x >> 1", "Invalid dump_modify threshhold operator"),
    ("dump_modify d thresh v_nope > 1", "Could not find dump modify variable name"),
    ("dump_modify d thresh c_nope > 1", "Could not find dump modify compute ID"),
    ("dump_modify d thresh f_nope > 1", "Could not find dump modify fix ID"),
    ("dump_modify d fileper 1", "Cannot use dump_modify fileper without % in dump file name"),
    ("dump_modify d element A", "Dump modify element names do not match atom types"),
    ("dump_modify d region nope", "Dump_modify region ID does not exist"),
    ("dump_modify x region r", "dump xyz has no 'region'"),
    ("dump_modify x label L", "dump xyz has no 'label'"),
    ("dump_modify x thresh x > 0", "dump xyz has no 'thresh'"),
    ("dump_modify x format \"%d\"", "is not a printf format of the four values type x y z"),
    ("dump y all xyz 1 b.xyz id", "Illegal dump xyz command"),
    ("dump y all xyz 1 b%.xyz", "Invalid dump xyz filename"),
    ("dump y all image 1 b.jpg type type", "not supported yet: dump image (use dump custom/vtk and a viewer"),
    ("dump y all movie 1 b.mpg type type", "not supported yet: dump movie (use dump custom/vtk and a viewer"),
])
def test_dump_modify_refuses_what_liggghts_refuses(line, message):
    assert message in error_of(line)


@pytest.mark.parametrize("line", [
    "dump_modify d buffer no flush yes pad 4 first yes append no",
    "dump_modify x sort 2 element Si Fe sort off",
    "dump_modify d sort -2 region r region none thresh x > 0.1 thresh none label SOME element A B",
])
def test_dump_modify_accepts_what_liggghts_accepts(line):
    assert error_of(line) == ""
