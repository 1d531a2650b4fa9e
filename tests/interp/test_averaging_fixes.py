"""The averaging and storing fixes (fix print, store/force, store/state, ave/atom, ave/spatial,
ave/histo) outside their reference cases (reference_outputs/fix_*: files, dumps and thermo
bit-identical with LIGGGHTS 3.8): `--check` accepts those decks and writes nothing; bad
options stop the run and the check at the same line with 3.8's message; the bin and histogram
arithmetic against hand values."""

from __future__ import annotations

import io
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

from pyliggghts.checker.analyse import analyse
from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file
from pyliggghts.output.histogram import Histogram
from pyliggghts.output.spatial_average import Axis, SpatialAverage, layers

ROOT = pathlib.Path(__file__).resolve().parents[2]
CASES = ["fix_print", "fix_store_force", "fix_store_state", "fix_ave_atom", "fix_ave_spatial", "fix_ave_histo",
         "fix_ave_spatial_deform"]


@pytest.mark.parametrize("case", CASES)
def test_check_accepts_the_reference_decks_and_writes_nothing(tmp_path, case):
    shutil.copy(ROOT / "inputs" / case / f"in.{case}", tmp_path)
    report = analyse(f"in.{case}", cwd=str(tmp_path))
    assert report.ok, [d.message for d in report.errors]
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"in.{case}"]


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
compute ke all ke/atom
compute dsp all displace/atom
variable s string abc
variable e equal 1.0
variable a atom vx
fix c all check/timestep/gran 7 0.1 0.1
fix sf all store/force
"""


# each line's error as LIGGGHTS 3.8 prints it (ours starts with it and says more); 3.8's
# "Cannot open" goes to the MPI abort, not the screen
ERROR_LINES = [
    ('fix a all print 0 "x"', 'Illegal fix print command'),
    ('fix a all print 10 "x" screen maybe', 'Illegal fix print command'),
    ('fix a all print 10 "x" bogus 1', 'Illegal fix print command'),
    ('fix a all print 10 "x" file /nonexistent/dir/f.txt', 'Cannot open fix print file'),
    ('fix a all print 10', 'Illegal fix print command'),
    ('fix a all ave/atom 10 2 25 x', 'Illegal fix ave/atom command'),
    ('fix a all ave/atom 0 1 10 x', 'Illegal fix ave/atom command'),
    ('fix a all ave/atom 10 1 10 q', 'Illegal fix ave/atom command'),
    ('fix a all ave/atom 10 1 10 c_nope', 'Compute ID for fix ave/atom does not exist'),
    ('fix a all ave/atom 10 1 10 c_t', 'Fix ave/atom compute does not calculate per-atom values'),
    ('fix a all ave/atom 10 1 10 c_dsp', 'Fix ave/atom compute does not calculate a per-atom vector'),
    ('fix a all ave/atom 10 1 10 c_ke[1]', 'Fix ave/atom compute does not calculate a per-atom array'),
    ('fix a all ave/atom 10 1 10 c_dsp[5]', 'Fix ave/atom compute array is accessed out-of-range'),
    ('fix a all ave/atom 10 1 10 f_c', 'Fix ave/atom fix does not calculate per-atom values'),
    ('fix a all ave/atom 10 1 10 f_sf', 'Fix ave/atom fix does not calculate a per-atom vector'),
    ('fix a all ave/atom 10 1 10 v_e', 'Fix ave/atom variable is not atom-style variable'),
    ('fix a all ave/atom 10 1 10 v_nope', 'Variable name for fix ave/atom does not exist'),
    ('fix a all ave/spatial 10 1 10 vx', 'Illegal fix ave/spatial command'),
    ('fix a all ave/spatial 10 1 10 z lower 0.1 z lower 0.2 vx', 'Same dimension twice in fix ave/spatial'),
    ('fix a all ave/spatial 10 1 10 z lower -0.1 vx', 'Illegal fix ave/spatial command'),
    ('fix a all ave/spatial 10 2 15 z lower 0.1 vx', 'Illegal fix ave/spatial command'),
    ('fix a all ave/spatial 10 1 10 z lower 0.1 vx norm bogus', 'Illegal fix ave/spatial command'),
    ('fix a all ave/spatial 10 1 10 z lower 0.1 vx region nope', 'Region ID for fix ave/spatial does not exist'),
    ('fix a all ave/spatial 10 1 10 z lower 0.1 vx ave one overwrite', 'Illegal fix ave/spatial command'),
    ('fix a all ave/spatial 10 1 10 z lower 0.1 c_t', 'Fix ave/spatial compute does not calculate per-atom values'),
    ('fix a all ave/spatial 10 1 10 z lower 0.1 v_e', 'Fix ave/spatial variable is not atom-style variable'),
    ('fix a all ave/spatial 10 1 10 z lower 0.1 vx file /nonexistent/dir/f.txt', 'Cannot open fix ave/spatial file'),
    ('fix a all ave/spatial 10 1 10 z lower 0.1 vx bogus', 'Illegal fix ave/spatial command'),
    ('fix a all ave/histo 10 1 10 0 1 5 vx', 'Fix ave/histo cannot input per-atom values in scalar mode'),
    ('fix a all ave/histo 10 1 10 1 0 5 vx mode vector', 'Illegal fix ave/histo command'),
    ('fix a all ave/histo 10 1 10 0 1 0 vx mode vector', 'Illegal fix ave/histo command'),
    ('fix a all ave/histo 10 1 10 0 1 5 c_t c_ke mode vector', 'Fix ave/histo compute does not calculate a global vector'),
    ('fix a all ave/histo 10 1 10 0 1 5 c_t[9]', 'Fix ave/histo compute vector is accessed out-of-range'),
    ('fix a all ave/histo 10 1 10 0 1 5 v_s', 'Fix ave/histo input is invalid variable'),
    ('fix a all ave/histo 10 1 10 0 1 5 c_t beyond bogus', 'Illegal fix ave/histo command'),
    ('fix a all ave/histo 10 1 10 0 1 5 c_t ave one overwrite', 'Illegal fix ave/histo command'),
    ('fix a all ave/histo 10 1 10 0 1 5 c_t file /nonexistent/dir/f.txt', 'Cannot open fix ave/histo file'),
    ('fix a all ave/histo 10 1 10 0 1 5 f_c', 'Fix ave/histo fix does not calculate a global scalar'),
    ('fix a all store/state -1 x', 'Illegal fix store/state command'),
    ('fix a all store/state 10 q', "Fix store/state for atom property that isn't allocated"),
    ('fix a all store/state 10 x bogus', 'Illegal fix store/state command'),
    ('fix a all store/state 10 x com maybe', 'Illegal fix store/state command'),
    ('fix a all store/state 10 c_t', 'Fix store/state compute does not calculate per-atom values'),
    ('fix a all store/state 10 v_e', 'Fix store/state variable is not atom-style variable'),
    ('fix a all store/state 10 f_nope', 'Fix ID for fix store/state does not exist'),
    # the global arrays f_ID[i][j] of ave/spatial (1 + dims + values columns) and ave/histo (Nbin x 3)
    ("fix a all ave/spatial 1 1 1 z lower 0.5 vx\nthermo_style custom step f_a[1][4]\nrun 0",
     "Thermo fix array is accessed out-of-range"),
    ("fix a all ave/histo 1 1 1 0 1 3 vx mode vector\nthermo_style custom step f_a[4][1]\nrun 0",
     "Thermo fix array is accessed out-of-range"),
    ("fix a all ave/histo 1 1 1 0 1 3 vx mode vector\nvariable q equal f_a[1][4]\nprint ${q}",
     "Variable formula fix array is accessed out-of-range"),
    # refused rather than reproduced
    ("fix a all ave/spatial 10 1 10 z lower 0.1 vx std 1 5", "Illegal fix ave/spatial command"),
    ("fix a all ave/histo 10 1 10 0 1 5 x c_ke mode vector", "not supported yet: fix ave/histo with a c_ input"),
    ("fix a all ave/histo 10 1 10 0 1 5 f_sf[1] mode vector", "not supported yet: a per-atom fix array column"),
    ("fix a all store/state 10 angmomx", "Fix store/state for atom property that isn't allocated"),
    ("fix a all ave/euler nevery 10 cell_size_relative 3 parallel no", "not supported yet: fix ave/euler"),
]
# the binary takes about a second per deck: one line per style unless PYLIGGGHTS_ALL_CASES is set
BINARY_LINES = ERROR_LINES if os.environ.get("PYLIGGGHTS_ALL_CASES") else \
    [next(row for row in ERROR_LINES if row[0].split()[3] == style and not row[1].startswith("Cannot"))
     for style in ("print", "ave/atom", "ave/spatial", "ave/histo", "store/state")]


@pytest.mark.parametrize("line, message", ERROR_LINES)
def test_errors_in_run_and_check(tmp_path, line, message):
    (tmp_path / "in.deck").write_text(BASE + line + "\n")
    with pytest.raises(DeckError) as exc:
        run_file(str(tmp_path / "in.deck"), log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    assert message in str(exc.value)
    first = BASE.count(chr(10)) + 1  # at one of the snippet's lines
    assert any(f"in.deck:{first + k}:" in str(exc.value) for k in range(line.count(chr(10)) + 1))
    assert any(message in d.message for d in analyse(tmp_path / "in.deck", cwd=str(tmp_path)).errors)


@pytest.mark.liggghts
@pytest.mark.parametrize("line, message", BINARY_LINES)
def test_liggghts_stops_with_these_messages(tmp_path, line, message):
    if shutil.which("liggghts") is None:
        pytest.skip("liggghts not installed")
    if message.startswith(("not supported yet", "Cannot open")):
        pytest.skip("pyliggghts's own message (3.8 crashes, reads garbage or aborts without one)")
    (tmp_path / "in.deck").write_text(BASE + line + "\n")
    proc = subprocess.run(["liggghts", "-in", "in.deck", "-log", "none"], cwd=tmp_path, capture_output=True)
    assert f"ERROR: {message}" in proc.stdout.decode("latin-1")


def test_per_atom_values_are_not_global(tmp_path):
    (tmp_path / "in.deck").write_text(BASE + "fix a all ave/atom 1 1 1 vx\nvariable q equal f_a\nprint ${q}\n")
    with pytest.raises(DeckError, match="computes per-atom values"):
        run_file(str(tmp_path / "in.deck"), log_file=None, screen=io.StringIO(), cwd=str(tmp_path))


@pytest.mark.parametrize("origin, lo, hi, delta, expected", [
    ("lower", 0.0, 0.06, 0.01, (0.0, 6)),
    ("center", -0.03, 0.03, 0.015, (-0.03, 4)),      # bins grow both ways from the centre
    (-0.01, -0.02, 0.02, 0.012, (-0.022, 4)),        # a coordinate origin: the layers cover the box
    ("upper", 0.0, 1.0, 0.3, (-0.2, 4)),
])
def test_layers_cover_the_box_from_the_origin(origin, lo, hi, delta, expected):
    first, count = layers(Axis(0, origin, delta), lo, hi)
    assert count == expected[1]
    assert first == pytest.approx(expected[0], abs=1e-15)
    assert first <= lo and first + count * delta >= hi - 1e-15


def test_norm_all_divides_sums_by_counts_and_densities_by_volume():
    av = SpatialAverage([Axis(2, "lower", 0.5)], ["vx", "density/number", "density/mass"])
    av.setup_bins(np.zeros(3), np.ones(3), np.ones(3), 1.0)
    av.start_period()
    for sample in ([1.0, 3.0], [5.0, 7.0]):  # two atoms in bin 0, two samples
        av.add_sample(np.array([0, 0]), [np.array(sample), np.ones(2), np.array([2.0, 4.0])])
    av.finish_period(2, 1.0)
    assert av.count_total.tolist() == [2.0, 0.0]
    assert av.values_total[0].tolist() == [16.0 / 4.0, 2.0 / 0.5, 6.0 / 0.5]  # bin volume 1 x 0.5
    assert av.file_text(10, True) == "10 2\n  1 0.25 2 4 4 12\n  2 0.75 0 0 0 0\n"


def test_histogram_counts_missing_and_extremes():
    h = Histogram(0.0, 1.0, 4)
    h.start_period()
    h.add(np.array([-0.5, 0.1, 0.3, 0.3, 1.0, 2.0]))
    h.finish_period()
    assert h.stats_total == [4.0, 2.0, -0.5, 2.0]
    assert h.counts_total.tolist() == [1.0, 2.0, 0.0, 1.0]  # 1.0 is the last bin's


def test_histogram_extra_bins_take_the_values_outside():
    h = Histogram(0.0, 1.0, 6, beyond="extra")
    h.start_period()
    h.add(np.array([-0.5, 0.1, 1.0, 2.0]))
    h.finish_period()
    assert h.coord.tolist() == [0.0, 0.125, 0.375, 0.625, 0.875, 1.0]
    assert h.counts_total.tolist() == [1.0, 1.0, 0.0, 0.0, 0.0, 2.0]  # hi itself goes past the last inner bin
    assert h.stats_total[0] == 4.0


# a fix ave/atom has values on its Nfreq steps only; 3.8 stops a reader at another step
@pytest.mark.parametrize("lines, message", [
    ("dump d all custom 100 dump.x id f_a\nrun 10", "Dump custom and fix not computed at compatible times"),
    ("compute r all reduce sum f_a\nthermo_style custom step c_r\nthermo 100\nrun 10",
     "Fix used in compute reduce not computed at compatible time"),
    ("compute r all reduce sum f_a\nvariable q equal c_r\nfix p all print 100 \"${q}\"\nrun 200",
     "Fix used in compute reduce not computed at compatible time"),
])
def test_readers_of_ave_atom_at_other_steps_stop(tmp_path, lines, message):
    deck = BASE.replace("fix c all check/timestep/gran 7 0.1 0.1\n", "atom_modify sort 0 0\n")
    (tmp_path / "in.deck").write_text(deck + "fix nve all nve/sphere\nfix a all ave/atom 10 1 200 vx\n" + lines + "\n")
    with pytest.raises(DeckError, match=message):
        run_file(str(tmp_path / "in.deck"), log_file=None, screen=io.StringIO(), cwd=str(tmp_path))


def test_restart_keeps_the_fixes_and_their_values(tmp_path):
    deck = BASE.replace("fix c all check/timestep/gran 7 0.1 0.1\n", "atom_modify sort 0 0\n") + """
velocity all set 0.1 0 0
fix nve all nve/sphere
fix aa all ave/atom 10 1 100 x vx
fix ss all store/state 0 x
fix sp all ave/spatial 10 1 100 x lower 0.5 vx file sp.txt
fix hi all ave/histo 10 1 100 -1 1 4 vx mode vector file hi.txt
fix pr all print 100 "x ${e}" screen no file pr.txt
run 100
write_restart r.restart
clear
read_restart r.restart
run 100
variable x1 equal f_hi[1]
print "total ${x1}"
"""
    (tmp_path / "in.deck").write_text(deck)
    screen = io.StringIO()
    sim = run_file(str(tmp_path / "in.deck"), log_file=None, screen=screen, cwd=str(tmp_path))
    state = sim.system.state
    x = state.x[0, 0]
    fixes = {f.id: f for f in sim.system.fixes}
    assert fixes["ss"].per_atom(state, None)[0] == 0.0  # stored at definition, before the first run
    assert fixes["aa"].per_atom(state, 1)[0] == x  # Nrepeat 1: the position on step 200 itself
    assert "total 1" in screen.getvalue()
    assert (tmp_path / "pr.txt").read_text().count("x 1") == 2
    assert (tmp_path / "sp.txt").read_text().count("\n100 4\n") == 1


@pytest.mark.parametrize("fix", ["ave/atom 10 1 100 vx", "ave/spatial 10 1 100 x lower 0.5 vx",
                                 "ave/histo 10 1 100 -1 1 4 vx mode vector", "ave/time 10 1 100 c_t"])
def test_reset_timestep_past_the_next_sample_stops(tmp_path, fix):
    deck = BASE.replace("fix c all check/timestep/gran 7 0.1 0.1\n", "atom_modify sort 0 0\n")
    (tmp_path / "in.deck").write_text(deck + f"fix nve all nve/sphere\nfix a all {fix}\nrun 20\n"
                                      "reset_timestep 50\nreset_timestep 1000\n")
    with pytest.raises(DeckError, match=f"Fix {fix.split()[0]} missed timestep") as exc:
        run_file(str(tmp_path / "in.deck"), log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    assert f"in.deck:{deck.count(chr(10)) + 5}:" in str(exc.value)  # the second reset_timestep


def test_running_bin_averages_need_reduced_units_when_the_box_changes(tmp_path):
    deck = ROOT / "inputs" / "fix_ave_spatial_deform" / "in.fix_ave_spatial_deform"
    text = deck.read_text().replace("vz units reduced ave running", "vz ave running")
    (tmp_path / "in.deck").write_text(text)
    with pytest.raises(DeckError, match="Fix ave/spatial settings invalid with changing box size"):
        run_file(str(tmp_path / "in.deck"), log_file=None, screen=io.StringIO(), cwd=str(tmp_path))


def test_std_statistics_of_the_bins():
    av = SpatialAverage([Axis(0, "lower", 0.25)], ["vx"])
    av.setup_bins(np.zeros(3), np.ones(3), np.ones(3), 1.0)
    av.start_period()
    av.add_sample(np.array([0, 0, 1, 3]), [np.array([1.0, 3.0, 4.0, 8.0])])
    av.finish_period(1, 1.0)
    # bins: counts 2, 1, 0, 1 with means 2, 4, -, 8; N1..N2 = 1..1 keeps bins 1 and 3
    line = av.std_text(7, 1, 1).split()
    assert line[:9] == ["7", "4", "4", "2", "1", "0", "1", "2", "1"]
    assert [float(v) for v in line[9:]] == pytest.approx([4.0, 6.0, np.sqrt(((4.0 - 4.0) ** 2 + (8.0 - 4.0) ** 2) / 2)],
                                                         rel=1e-5)  # %g
