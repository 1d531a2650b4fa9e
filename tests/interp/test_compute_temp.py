"""`compute temp`, the default `thermo_temp` and `compute_modify` as LIGGGHTS 3.8 computes them.

data/temp/golden holds the thermo header, rows and the final print of LIGGGHTS 3.8 for
data/temp/in.temp: c_thermo_temp (dynamic yes), a static `compute t all temp`, one with
`dynamic yes extra 0`, one on a group with `extra 1`, vector elements (extensive: divided by the
atom count under `norm yes`), variables of them, `format float %20.15g`, and 50 atoms lost at
step 125, after which the static computes keep the dof of the run's setup.

    T = Σ m·((vx² + vy²) + vz²) · mvv2e / (dof·k_B),   dof = 3·N − extra (extra = 3 by default)
"""

from __future__ import annotations

import io
import pathlib
import re
import shutil
import subprocess

import pytest

from pyliggghts.checker.analyse import analyse
from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file

DATA = pathlib.Path(__file__).parent / "data" / "temp"
LINES = re.compile(r"^( +\d+ +\d+ .*|after .*| +Step .*)$", re.M)


def table(log: str) -> list[str]:
    return [m.group(0) for m in LINES.finditer(log)]


def test_temperatures_are_liggghts_bits(tmp_path):
    shutil.copy(DATA / "in.temp", tmp_path)
    run_file(str(tmp_path / "in.temp"), log_file=str(tmp_path / "log"), screen=io.StringIO(), cwd=str(tmp_path))
    assert table((tmp_path / "log").read_text()) == (DATA / "golden").read_text().splitlines()


@pytest.mark.liggghts
def test_golden_is_current(tmp_path):
    if shutil.which("liggghts") is None:
        pytest.skip("liggghts not installed")
    shutil.copy(DATA / "in.temp", tmp_path)
    subprocess.run(["liggghts", "-in", "in.temp", "-log", "log"], cwd=tmp_path, capture_output=True, check=True)
    assert table((tmp_path / "log").read_text()) == (DATA / "golden").read_text().splitlines()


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
"""


# each line stops LIGGGHTS 3.8 with the error quoted (the binary's messages, checked by hand)
@pytest.mark.parametrize("line, message", [
    ("thermo_style custom step c_t[7]", "Thermo compute vector is accessed out-of-range"),
    ("thermo_style custom step temp", "Invalid keyword 'temp' in thermo_style custom command"),
    ("compute t2 all temp extra", "Illegal compute temp command"),
    ("compute thermo_temp all temp", "Reuse of compute ID"),
    ("variable a equal c_t[7]\nprint ${a}", "Variable formula compute vector is accessed out-of-range"),
    ("compute_modify t dynamic maybe", "unknown compute_modify dynamic value 'maybe'"),
    ("compute_modify t update_on_run_end yes", "Illegal compute_modify command"),
    ("compute_modify t dynamic/dof yes", "Illegal compute_modify command"),
    ("compute_modify t extra", "Illegal compute_modify command"),
    ("thermo_modify temp t", "Illegal thermo_modify command"),
    ("thermo_modify press t", "Illegal thermo_modify command"),
])
def test_errors_in_run_and_check(tmp_path, line, message):
    (tmp_path / "in.deck").write_text(BASE + line + "\n")
    with pytest.raises(DeckError) as exc:
        run_file(str(tmp_path / "in.deck"), log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    assert message in str(exc.value)
    assert any(message in d.message for d in analyse(tmp_path / "in.deck", cwd=str(tmp_path)).errors)


def test_compute_temp_update_on_run_end_is_a_compute_option(tmp_path):
    (tmp_path / "in.deck").write_text(BASE.replace("compute t all temp", "compute t all temp update_on_run_end yes")
                                      + "compute_modify t dynamic yes extra 0 thermo no\n")
    sim = run_file(str(tmp_path / "in.deck"), log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    assert sim.computes["t"].dynamic and sim.computes["t"].extra_dof == 0
    assert set(sim.computes) == {"thermo_temp", "thermo_kin_eng", "t"}
