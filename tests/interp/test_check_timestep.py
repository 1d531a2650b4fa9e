"""`fix check/timestep/gran`: its vector in thermo and its WARNING/ERROR lines against logs of the
real LIGGGHTS 3.8 (data/log.check_timestep.vmax*, written by `liggghts -in in.check_timestep
-var vmax V`)."""

from __future__ import annotations

import io
import math
import pathlib
import re
import shutil
import subprocess

import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.check_timestep import hertz_time, rayleigh_time
from pyliggghts.interp.interpreter import run_file

DATA = pathlib.Path(__file__).parent / "data"
DECK = DATA / "in.check_timestep"


def _run(tmp_path, vmax: str, deck_text: str | None = None) -> str:
    deck = tmp_path / "in.check_timestep"
    deck.write_text(deck_text if deck_text is not None else DECK.read_text())
    log = tmp_path / "log.liggghts"
    run_file(str(deck), variables={"vmax": [vmax]}, cwd=str(tmp_path), log_file=str(log), screen=io.StringIO())
    return log.read_text()


def _run_block(log: str) -> list[str]:
    lines = log.splitlines()
    start = next(k for k, line in enumerate(lines) if line.lstrip().startswith("Step"))
    end = next(k for k, line in enumerate(lines) if line.startswith("Loop time"))
    return lines[start:end]


def test_formulas_match_hand_values():
    # r = 5 mm, rho = 2500, Y = 5 MPa, nu = 0.45 at dt 1e-5 [obs: ts[1] 0.015882448]
    assert 1e-5 / rayleigh_time(0.005, 2500.0, 5e6, 0.45) == pytest.approx(0.015882448, rel=1e-8)
    m = 4.0 / 3.0 * math.pi * 0.005 ** 3 * 2500.0
    # v_rel = 6 (vmax 3) at dt 5e-4 [obs: 42.463387 %]
    assert 5e-4 / hertz_time(0.005, m, 5e6, 0.45, 6.0) == pytest.approx(0.42463387, rel=1e-8)
    assert hertz_time(0.005, m, 5e6, 0.45, 0.0) == math.inf


@pytest.mark.parametrize("vmax", ["3.0", "0.0"])
def test_thermo_vector_and_warnings_equal_liggghts(tmp_path, vmax):
    ours = _run_block(_run(tmp_path, vmax))
    ref = _run_block((DATA / f"log.check_timestep.vmax{vmax[0]}").read_text())
    assert [l for l in ours if l.startswith("WARNING")] == [l for l in ref if l.startswith("WARNING")]
    rows = lambda block: [[float(x) for x in l.split()] for l in block if re.match(r"\s+\d", l)]
    ours_rows, ref_rows = rows(ours), rows(ref)
    assert len(ours_rows) == len(ref_rows) == 3
    for a, b in zip(ours_rows, ref_rows):
        assert a == pytest.approx(b, rel=2e-7, abs=0.0)
    assert ours_rows[0][3:] == [0.0, 0.0, 0.0]  # no check at setup
    if vmax == "3.0":
        assert ours_rows[1][5] == 1.5  # 2 * 3 m/s * 5e-4 s / 2 mm


def test_error_yes_stops_at_the_run_line(tmp_path):
    text = DECK.read_text().replace("vmax ${vmax}", "error yes")
    with pytest.raises(DeckError) as info:
        _run(tmp_path, "0.0", text)
    msg = str(info.value)
    assert "Fix check/timestep/gran (id ts): time-step is 79.412240 % of rayleigh time" in msg
    assert "in.check_timestep:30" in msg


def test_bad_keyword_is_a_deck_error(tmp_path):
    text = DECK.read_text().replace("vmax ${vmax}", "vmx 2")
    with pytest.raises(DeckError) as info:
        _run(tmp_path, "0.0", text)
    assert "unknown keyword 'vmx'" in str(info.value) and "in.check_timestep:27" in str(info.value)


@pytest.mark.liggghts
def test_reference_logs_are_current(tmp_path):
    if shutil.which("liggghts") is None:
        pytest.skip("liggghts not installed")
    for vmax in ("3.0", "0.0"):
        shutil.copy(DECK, tmp_path / DECK.name)
        subprocess.run(["liggghts", "-in", DECK.name, "-var", "vmax", vmax, "-log", "log.ref"], cwd=tmp_path,
                       check=True, capture_output=True)
        ref = _run_block((DATA / f"log.check_timestep.vmax{vmax[0]}").read_text())
        now = _run_block((tmp_path / "log.ref").read_text())
        assert [l for l in now if not l.startswith("Loop")] == ref


def test_thermo_interval_must_be_a_multiple_of_nevery(tmp_path):
    # the real program: "ERROR: Thermo and fix not computed at compatible times" before the run
    text = DECK.read_text().replace("thermo 10", "thermo 5")
    with pytest.raises(DeckError) as info:
        _run(tmp_path, "0.0", text)
    assert "Thermo and fix not computed at compatible times" in str(info.value)
    assert "in.check_timestep:30" in str(info.value)
    _run(tmp_path, "0.0", DECK.read_text().replace("thermo 10", "thermo 20"))  # a multiple is fine
