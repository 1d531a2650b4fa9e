"""The interpreter's declared state: `clear` resets every DeckState field and keeps every
SessionState field; write_restart/read_restart carry exactly the `saved` DeckState fields and
the variables. Each test walks the declared fields, so a field added to interp/state.py and
not handled here (set by the deck below, reset, stored) fails."""

from __future__ import annotations

import dataclasses
import io
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.runstate import RunState
from pyliggghts.engine.system import System
from pyliggghts.interp.interpreter import Interpreter
from pyliggghts.interp.state import DeckState, SessionState, restart_fields, state_fields

ROOT = Path(__file__).resolve().parents[2]

# every DeckState field set away from its default by deck commands (the line that does it)
SETUP = """variable a equal 3
units si
atom_style granular
atom_modify map array
boundary f f p
newton off
communicate single vel yes cutoff 0.01
soft_particles yes
hard_particles yes
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 1 reg
lattice sc 0.02
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
fix w all wall/gran model hertz tangential history primitive type 1 zplane -0.09
fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.0015
fix pdd1 all particledistribution/discrete 15485867 1 pts1 1.0
timestep 1e-6
create_atoms 1 single 0 0 0 units box
create_atoms 1 single 0.0995 0 0.05 units box
set atom 1 diameter 0.004 density 2500
set atom 2 diameter 0.004 density 2500 vx 1000
fix integr all nve/sphere
compute rke all erotate/sphere
thermo_style custom step atoms ke c_rke spcpu
thermo 5
thermo_modify lost ignore norm no
dump d all custom 5 dump.state id x y z
restart 5 r.*
run 10
timestep 2e-6
"""

HOW = {  # DeckState field → what in SETUP sets it
    "system": "create_box, create_atoms, the fixes, run",
    "boundary": "boundary f f p",
    "comm_cutoff": "communicate ... cutoff 0.01",
    "regions": "region reg",
    "computes": "compute rke",
    "properties": "fix m1..m4 property/global",
    "property_fix_ids": "fix m1..m4 property/global",
    "insert_objects": "fix pts1 particletemplate/sphere, fix pdd1",
    "wall_spans": "fix w wall/gran",
    "pair_command": "pair_style gran",
    "pair_coeffs": "pair_coeff * *",
    "units_span": "units si",
    "neigh_modify_span": "neigh_modify delay 0",
    "lattice": "lattice sc 0.02",
    "soft_particles": "soft_particles yes",
    "hard_particles": "hard_particles yes",
    "dt_set": "timestep",
    "atime": "timestep 2e-6 after 10 steps",
    "atimestep": "timestep 2e-6 after 10 steps",
    "has_run": "run 10",
    "dumps": "dump d",
    "thermo_style": "thermo_style, thermo, thermo_modify",
    "periodic_restart": "restart 5 r.*",
    "foreign_restart": "read_restart of a LIGGGHTS file (tests/io/test_liggghts_restart.py): set directly",
    "lost": "atom 2 leaves the box through x (boundary f)",
    "run_bounds_steps": "run 10",
    "run_ramp_steps": "run 10",
    "run_started": "run 10",
    "in_run": "true only inside a run: set directly",
    "in_thermo_row": "true only while a thermo row is evaluated: set directly",
    "last_stats": "run 10",
    "compute_invoked": "c_rke in the thermo rows of the run",
    "thermo_ke": "ke in the thermo rows",
    "thermo_per_cpu": "spcpu in the thermo rows",
}
SET_DIRECTLY = ("in_run", "in_thermo_row", "foreign_restart")


def same(a, b, old_sim=None, new_sim=None, seen=None) -> bool:
    """Structural equality: dataclasses and other objects field by field, arrays by value (NaN
    equal to NaN), an object met twice compared once; `old_sim` must map to `new_sim`."""
    seen = set() if seen is None else seen
    if old_sim is not None and a is old_sim:
        return b is new_sim
    if isinstance(a, (int, float, str, bool, type(None))) or isinstance(b, (int, float, str, bool, type(None))):
        return type(a) is type(b) and (a == b or a != a and b != b)
    if (id(a), id(b)) in seen:
        return True
    seen.add((id(a), id(b)))
    if type(a) is not type(b):
        return False
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b, equal_nan=a.dtype.kind in "fc")
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y, old_sim, new_sim, seen) for x, y in zip(a, b))
    if isinstance(a, dict):
        return list(a) == list(b) and all(same(a[k], b[k], old_sim, new_sim, seen) for k in a)
    if dataclasses.is_dataclass(a):
        return all(same(getattr(a, f.name), getattr(b, f.name), old_sim, new_sim, seen) for f in dataclasses.fields(a))
    slots = [name for cls in type(a).__mro__ for name in getattr(cls, "__slots__", ())]
    if hasattr(a, "__dict__") or slots:
        return same(_attributes(a, slots), _attributes(b, slots), old_sim, new_sim, seen)
    return a == b


def _attributes(obj, slots) -> dict:
    return {**getattr(obj, "__dict__", {}), **{name: getattr(obj, name, None) for name in slots}}


def without_engine(system: System) -> System:
    """The System but its engine's carried data (lists, histories, kernels), which the continued
    runs of tests/io/test_restart.py compare through their dumps."""
    return dataclasses.replace(system, run_state=RunState())


def deck_defaults(threads: int) -> dict:
    fresh = DeckState(system=System(threads=threads))
    return {f.name: getattr(fresh, f.name) for f in dataclasses.fields(DeckState)}


def set_up(tmp_path) -> Interpreter:
    sim = Interpreter(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    sim.commands(SETUP)
    return sim


def test_the_interpreters_attributes_are_the_declared_fields():
    assert Interpreter.__slots__ == state_fields()
    assert set(HOW) == {f.name for f in dataclasses.fields(DeckState)}, "a DeckState field has no deck line in SETUP"
    sim = Interpreter(log_file=None, screen=io.StringIO())
    assert not hasattr(sim, "__dict__")
    with pytest.raises(AttributeError):
        sim.restart_every = 5  # an undeclared field cannot be created on the fly
    # and nothing in the interpreter reads a named attribute that may not exist
    pattern = re.compile(r"\b(getattr|hasattr)\((sim|self), *[\"']")
    for path in (ROOT / "src" / "pyliggghts" / "interp").glob("*.py"):
        hits = [line for line in path.read_text().splitlines() if pattern.search(line)]
        assert not hits, f"{path.name}: {hits}"


def test_clear_resets_every_deck_field_and_keeps_the_session(tmp_path):
    sim = set_up(tmp_path)
    for name in SET_DIRECTLY:
        setattr(sim, name, True)
    defaults = deck_defaults(sim.threads)
    for name, default in defaults.items():
        assert not same(getattr(sim, name), default), f"SETUP leaves {name} at its default ({HOW[name]})"
    assert sim.lost.count == 1 and sim.atime == pytest.approx(1e-5) and sim.atimestep == 10
    session = {f.name: getattr(sim, f.name) for f in dataclasses.fields(SessionState)}
    sim.command("clear")
    for name, default in defaults.items():
        assert same(getattr(sim, name), default), f"clear leaves {name} as the deck set it"
    for name, value in session.items():
        if name != "current_span":  # the command being executed: `clear` itself now
            assert getattr(sim, name) is value or getattr(sim, name) == value, f"clear changed {name}"
    # LIGGGHTS 3.8 keeps the variables across a clear
    sim.command('print "a is ${a}"')
    assert sim.out.screen.getvalue().endswith("a is 3\n")


def test_restart_setting_does_not_survive_clear(tmp_path):
    """`restart 5 r.*`, clear, a new box and `run 17`: LIGGGHTS 3.8 writes r.5 and r.10 in the
    first run and nothing in the second."""
    second = SETUP.split("run 10\n")[0].split("\n", 1)[1]  # without the variable
    second = second.replace("restart 5 r.*\n", "").replace("dump d all custom 5 dump.state id x y z\n", "")
    sim = Interpreter(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    sim.commands(SETUP + "clear\n" + second + "run 17\n")
    assert sim.system.step == 17
    assert sorted(p.name for p in tmp_path.glob("r.*")) == ["r.10", "r.5"]


BOX = """units si
atom_style granular
communicate single vel yes
newton off
neigh_modify delay 0
region reg block 0 1 0 1 0 1 units box
create_box 1 reg
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
create_atoms 1 single 0.5 0.5 0.5 units box
set atom 1 diameter 0.01 density 2500
fix integr all nve/sphere
thermo_style custom step atoms dt
"""
ACROSS_CLEAR = ("variable a equal 3\n" + BOX + "timestep 1e-5\nrestart 5 r.*\nrun 10\nclear\n"
                'print "a after clear = ${a}"\n' + BOX + "run 17\n")


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs Debian's liggghts binary")
def test_what_survives_clear_is_what_liggghts_keeps(tmp_path):
    """The variable survives, the `restart` setting and the timestep do not: the same restart
    file names and the same log lines as LIGGGHTS 3.8."""
    ours, theirs = tmp_path / "ours", tmp_path / "theirs"
    for folder in (ours, theirs):
        folder.mkdir()
        (folder / "in.clear").write_text(ACROSS_CLEAR)
    subprocess.run(["liggghts", "-in", "in.clear", "-log", "log.clear"], cwd=theirs, check=True,
                   capture_output=True, timeout=120)
    sim = Interpreter(log_file="log.clear", screen=io.StringIO(), cwd=str(ours))
    sim.push_file(str(ours / "in.clear"))
    sim.drive()
    sim.close()
    names = [sorted(p.name for p in folder.glob("r.*")) for folder in (ours, theirs)]
    assert names[0] == names[1] == ["r.10", "r.5"]
    lines = []
    for folder in (ours, theirs):
        log = (folder / "log.clear").read_text()
        lines.append([l for l in log.splitlines() if l.startswith("a after clear") or re.match(r"\s+17\s", l)])
    assert lines[0] == lines[1] == ["a after clear = 3", "      17        1          1e-08 "]


def test_restart_round_trip_stores_exactly_the_saved_fields(tmp_path):
    sim = set_up(tmp_path)
    sim.command("write_restart state.restart")
    saved = restart_fields()
    assert "system" in saved and "property_fix_ids" in saved and "periodic_restart" not in saved
    defaults = deck_defaults(sim.threads)
    back = Interpreter(log_file=None, screen=io.StringIO(), cwd=str(tmp_path), variables={"a": "7"})
    back.commands("variable b equal 2\nread_restart state.restart\n")
    for name in defaults:
        old, new = getattr(sim, name), getattr(back, name)
        if name == "system":
            old, new = without_engine(old), without_engine(new)
        if name in saved:
            assert not same(old, defaults[name]), f"SETUP leaves {name} at its default ({HOW[name]})"
            assert same(old, new, sim, back), f"read_restart does not restore {name}"
        else:  # not in the file: the new deck's own value (here the default)
            assert same(new, defaults[name]), f"read_restart changed {name}, which a restart file does not hold"
    # variables: the new deck's own win, the others come from the file
    assert back.variables.text("a", back) == "7" and back.variables.text("b", back) == "2"
    assert set(back.variables.variables) == {"a", "b"}


def test_unfix_after_read_restart_removes_the_property(tmp_path):
    sim = set_up(tmp_path)
    sim.command("write_restart state.restart")
    back = Interpreter(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    back.commands("read_restart state.restart\nunfix m1\n")
    assert "youngsModulus" not in back.properties and "m1" not in back.property_fix_ids
    assert set(back.properties) == {"poissonsRatio", "coefficientRestitution", "coefficientFriction"}
    with pytest.raises(DeckError, match="youngsModulus"):
        back.command("run 1")
