"""`fix ave/time` against LIGGGHTS 3.8: data/ave_time/in.ave runs seven of them (ave one, running
with `off`, window with `start`, vector mode with window, f_ID inputs with a title, a vector-mode
running average with overwrite, an extensive c_ke) through two runs in which 50 atoms are lost.
ave1.txt ... ave6.txt are the files the binary wrote and golden its thermo table (f_ID columns,
norm yes then no) and the final print of f_ID values in variables."""

from __future__ import annotations

import io
import pathlib
import re
import shutil
import subprocess

import pytest

from pyliggghts.checker.analyse import analyse
from pyliggghts.deck.errors import DeckError
from pyliggghts.output.time_average import next_valid
from pyliggghts.interp.interpreter import run_file

DATA = pathlib.Path(__file__).parent / "data" / "ave_time"
FILES = [f"ave{k}.txt" for k in range(1, 7)]
LINES = re.compile(r"^( +\d+ +\d+ .*|after .*| +Step .*)$", re.M)


def table(log: str) -> list[str]:
    return [m.group(0) for m in LINES.finditer(log)]


def test_files_and_thermo_are_liggghts_bits(tmp_path):
    shutil.copy(DATA / "in.ave", tmp_path)
    run_file(str(tmp_path / "in.ave"), log_file=str(tmp_path / "log"), screen=io.StringIO(), cwd=str(tmp_path))
    for name in FILES:
        assert (tmp_path / name).read_bytes() == (DATA / name).read_bytes(), name
    assert table((tmp_path / "log").read_text()) == (DATA / "golden").read_text().splitlines()


def test_check_writes_no_file(tmp_path):
    shutil.copy(DATA / "in.ave", tmp_path)
    assert analyse("in.ave", cwd=str(tmp_path)).ok
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.ave"]


@pytest.mark.liggghts
def test_references_are_current(tmp_path):
    if shutil.which("liggghts") is None:
        pytest.skip("liggghts not installed")
    shutil.copy(DATA / "in.ave", tmp_path)
    subprocess.run(["liggghts", "-in", "in.ave", "-log", "log"], cwd=tmp_path, capture_output=True, check=True)
    for name in FILES:
        assert (tmp_path / name).read_bytes() == (DATA / name).read_bytes(), name
    assert table((tmp_path / "log").read_text()) == (DATA / "golden").read_text().splitlines()


@pytest.mark.parametrize("step, args, expected", [
    (0, (10, 1, 100, 0), 0),      # a multiple of Nfreq with Nrepeat 1: this step
    (0, (10, 5, 100, 0), 60),     # Nrepeat samples ending at 100
    (100, (10, 5, 100, 0), 160),
    (65, (10, 5, 100, 0), 160),   # 60 has passed
    (0, (10, 1, 10, 50), 50),     # start
])
def test_next_valid(step, args, expected):
    assert next_valid(step, *args) == expected


BASE = """units si
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
region box block -1 1 -1 1 -1 1 units box
create_box 1 box
create_atoms 1 single 0 0 0
compute t all temp
compute p all property/atom vx
variable s string abc
fix c all check/timestep/gran 7 0.1 0.1
"""


# the errors LIGGGHTS 3.8 stops with for the same lines (its messages start ours), but the last
@pytest.mark.parametrize("line, message", [
    ("fix a all ave/time 10 2 25 c_t", "Illegal fix ave/time command"),
    ("fix a all ave/time 10 4 30 c_t", "Illegal fix ave/time command"),
    ("fix a all ave/time 0 1 10 c_t", "Illegal fix ave/time command"),
    ("fix a all ave/time 10 1 10 c_t ave one overwrite", "Illegal fix ave/time command"),
    ("fix a all ave/time 10 1 10 c_nope", "Compute ID for fix ave/time does not exist"),
    ("fix a all ave/time 10 1 10 c_p", "Fix ave/time compute does not calculate a scalar"),
    ("fix a all ave/time 10 1 10 c_t[7]", "Fix ave/time compute vector is accessed out-of-range"),
    ("fix a all ave/time 10 1 10 c_t[1] mode vector", "Fix ave/time compute does not calculate an array"),
    ("fix a all ave/time 10 1 10 f_c", "Fix ave/time fix does not calculate a scalar"),
    ("fix a all ave/time 10 1 10 f_c[2]", "Fix for fix ave/time not computed at compatible time"),
    ("fix a all ave/time 10 1 10 v_s", "Fix ave/time variable is not equal-style variable"),
    ("fix a all ave/time 10 1 10 v_nope", "Variable name for fix ave/time does not exist"),
    ("fix a all ave/time 10 1 10 c_t off 2", "Invalid fix ave/time off column"),
    ("fix a all ave/time 10 1 10 c_t ave window 0", "Illegal fix ave/time command"),
    ("fix a all ave/time 10 1 10 c_t bogus 1", "Illegal fix ave/time command"),
    ("fix a all ave/time 10 1 10 c_t file /nonexistent/dir/f.txt", "Cannot open fix ave/time file"),
    # 3.8 accepts array elements; pyliggghts says it has none yet
    ("fix a all ave/time 1 1 1 c_t c_t mode vector\nthermo_style custom step f_a[1][2]",
     "not supported yet: array element 'f_a[1][2]'"),
])
def test_errors_in_run_and_check(tmp_path, line, message):
    (tmp_path / "in.deck").write_text(BASE + line + "\n")
    with pytest.raises(DeckError) as exc:
        run_file(str(tmp_path / "in.deck"), log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    assert message in str(exc.value)
    assert any(message in d.message for d in analyse(tmp_path / "in.deck", cwd=str(tmp_path)).errors)
