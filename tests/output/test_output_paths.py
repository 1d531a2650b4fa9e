"""Outputs that cannot be written: a folder where a file should be, a read-only place, a full
disk, a screen that is a full disk or a closed pipe, an output named like the deck. Each is a
clear message naming the path (at the deck line where it is met), never a traceback, and the
files already written stay whole."""

from __future__ import annotations

import errno
import io
import os
import subprocess
import sys
from pathlib import Path

import pytest

from pyliggghts.output.log import Output, OutputFileError

from tests.fuzz.hostile import assert_dump_complete, main

ROOT = Path(__file__).resolve().parents[2]
DECK = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 1 reg
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-06
create_atoms 1 single -0.0045 0 0 units box
create_atoms 1 single 0.0045 0 0 units box
set atom * diameter 0.008 density 2000
fix integr all nve/sphere
thermo 10
dump d all custom 10 {dump} id x y z
dump v all custom/vtk 50 {vtk} id x y z
log {log}
run {steps}
write_data {data}
"""
NAMES = dict(dump="dump.x", vtk="post/p_*.vtk", log="log.run", data="data.out", steps=100)


def deck(tmp_path, monkeypatch, **names):
    (tmp_path / "post").mkdir(exist_ok=True)
    (tmp_path / "taken").mkdir(exist_ok=True)
    if names.get("vtk") == "post/p_*.vtk!":  # '!': the file of step 50 is taken by a folder
        (tmp_path / "post" / "p_50.vtk").mkdir(exist_ok=True)
    (tmp_path / "in.deck").write_text(DECK.format(**{**NAMES, **names}).replace(".vtk!", ".vtk"))
    monkeypatch.chdir(tmp_path)


@pytest.mark.parametrize("names, line, message", [
    (dict(dump="taken"), 26, "cannot open dump file '{tmp}/taken': Is a directory"),
    (dict(dump="/sys/dump.x"), 26, "cannot open dump file '/sys/dump.x': Permission denied"),
    (dict(vtk="post/p_*.vtk!"), 26, "cannot open VTK dump file '{tmp}/post/p_50.vtk': Is a directory"),
    (dict(log="taken"), 25, "cannot open log file '{tmp}/taken': Is a directory"),
    (dict(data="taken"), 27, "cannot open data file '{tmp}/taken': Is a directory"),
    (dict(dump="/dev/full"), 26, "cannot write dump file '/dev/full' at step 0: No space left on device"),
    (dict(data="/dev/full"), 27, "cannot write data file '/dev/full' at step 100: No space left on device"),
])
def test_unwritable_output_is_an_error_at_its_line(tmp_path, monkeypatch, names, line, message):
    deck(tmp_path, monkeypatch, **names)
    rc, out, err = main(["-in", "in.deck", "-screen", "none"])
    assert "Traceback" not in err
    assert rc == 2 and err.splitlines()[0].startswith(f"in.deck:{line}:")
    assert message.format(tmp=tmp_path) in err.splitlines()[0], err
    if "log" not in names:  # the error closes the log that is open
        assert (tmp_path / "log.run").read_text().splitlines()[-1].startswith("ERROR: cannot ")
    if names.get("data") == "taken" or "vtk" in names:  # the dump written before the failure is whole
        assert assert_dump_complete(tmp_path / "dump.x") == (11 if "data" in names else 6)


@pytest.mark.parametrize("flag", ["-log", "-screen"])
def test_command_line_output_that_is_a_folder(tmp_path, monkeypatch, flag):
    deck(tmp_path, monkeypatch)
    rc, out, err = main(["-in", "in.deck", flag, "taken"])
    assert rc == 2 and "Traceback" not in err
    what = "log file" if flag == "-log" else "screen file"
    assert err.startswith(f"pyliggghts: error: cannot open {what} '") and "taken': Is a directory" in err


def test_log_on_a_full_disk_stops_with_the_log_named(tmp_path, monkeypatch):
    deck(tmp_path, monkeypatch, log="/dev/full")
    rc, out, err = main(["-in", "in.deck", "-screen", "none"])
    assert rc == 2 and "Traceback" not in err
    assert "cannot write log file '/dev/full': No space left on device" in err.splitlines()[0]


@pytest.mark.parametrize("argv", [["-log", "in.deck", "in.deck"], ["-in", "in.deck", "-log", "./in.deck"],
                                  ["-screen", "in.deck", "-in", "in.deck"]])
def test_output_named_like_the_deck_is_refused_before_anything_is_opened(tmp_path, monkeypatch, argv):
    deck(tmp_path, monkeypatch)
    before = (tmp_path / "in.deck").read_text()
    rc, out, err = main(argv)
    assert rc == 2 and "is the input deck in.deck: writing it would destroy the deck" in err
    assert (tmp_path / "in.deck").read_text() == before
    assert not (tmp_path / "log.liggghts").exists()


def test_log_command_naming_the_deck_is_refused(tmp_path, monkeypatch):
    deck(tmp_path, monkeypatch, log="in.deck")
    before = (tmp_path / "in.deck").read_text()
    rc, out, err = main(["-in", "in.deck", "-screen", "none"])
    assert rc == 2 and err.startswith("in.deck:25:5: error: log in.deck is an input deck being read")
    assert (tmp_path / "in.deck").read_text() == before


def test_log_that_cannot_be_written_is_closed_with_what_it_holds(tmp_path):
    class Full(io.StringIO):
        def write(self, text):
            if "boom" in text:
                raise OSError(errno.ENOSPC, "No space left on device")
            return super().write(text)

    out = Output(screen=io.StringIO(), log=Full(), log_path="log.x", _owned_log=True)
    out.both("kept\n")
    with pytest.raises(OutputFileError) as info:
        out.both("boom\n")
    assert info.value.strerror == "cannot write log file 'log.x': No space left on device"
    assert out.log is None and out.screen.getvalue() == "kept\nboom\n"


def test_screen_that_cannot_be_written_is_dropped_and_the_run_goes_on():
    class Gone(io.StringIO):
        def write(self, text):
            raise BrokenPipeError(errno.EPIPE, "Broken pipe")

    log = io.StringIO()
    out = Output(screen=Gone(), log=log)
    out.both("a\n")
    out.both("b\n")
    assert out.screen is None and isinstance(out.screen_error, BrokenPipeError)
    assert log.getvalue() == "a\nb\n"


def run_cli(tmp_path, stdout, steps=3000):
    (tmp_path / "in.deck").write_text(DECK.format(**{**NAMES, "steps": steps}))
    (tmp_path / "post").mkdir(exist_ok=True)
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    return subprocess.Popen([sys.executable, "-m", "pyliggghts", "-in", "in.deck"], cwd=tmp_path, env=env,
                            stdout=stdout, stderr=subprocess.PIPE, text=True)


def assert_run_finished(tmp_path, steps=3000):
    assert assert_dump_complete(tmp_path / "dump.x") == steps // 10 + 1
    assert (tmp_path / "log.run").read_text().endswith("write_data data.out\n")
    assert (tmp_path / "data.out").read_text().count("\n") > 10


def test_stdout_on_a_full_disk(tmp_path):
    with open("/dev/full", "w") as full:
        proc = run_cli(tmp_path, full)
        _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0 and "Traceback" not in err
    assert "the screen output could not be written (No space left on device)" in err
    assert_run_finished(tmp_path)


def test_stdout_piped_into_head_the_run_goes_on(tmp_path):
    proc = run_cli(tmp_path, subprocess.PIPE)
    first = proc.stdout.readline()
    proc.stdout.close()  # `| head -1` exits
    err = proc.stderr.read()
    proc.wait(timeout=300)
    assert first.startswith("LIGGGHTS (") and proc.returncode == 0 and err == ""
    assert_run_finished(tmp_path)
