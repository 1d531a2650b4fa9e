"""Limits a deck or a script can run into: finite jump loops however long together, a nan box
bound, an atom type out of range, a closed Simulation, ids and shapes given to the setters, two
runs writing one dump, and a blow-up that throws atoms out of the box at a time step above the
Rayleigh time (stopped with its cause, as the other blow-ups)."""

from __future__ import annotations

import fcntl
import io

import pytest

from fuzz.hostile import main
from pyliggghts import api
from pyliggghts.api import Simulation
from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import Interpreter, run_file

HEAD = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 2 reg
neighbor 0.01 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6 1.e7
fix m2 all property/global poissonsRatio peratomtype 0.45 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.7 0.7 0.9
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.3 0.3 0.4
pair_style gran model hertz tangential history
pair_coeff * *
timestep 2e-06
create_atoms 1 single 0 0 0.00499 units box
create_atoms 2 single 0.002694 0.000898 0.01352 units box
create_atoms 1 single 0.0095 0.001 0.00449 units box
set atom 1 diameter 0.01 density 2500 omegay 10
set atom 2 diameter 0.008 density 2000 vx 0.05 vz -0.01
set atom 3 diameter 0.009 density 2500 vx -0.05 omegay -5
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix wall0 all wall/gran model hertz tangential history primitive type 2 zplane 0.0
fix integr all nve/sphere
thermo_modify lost ignore norm no
"""


def _cli(tmp_path, monkeypatch, text: str, *extra):
    (tmp_path / "in.t").write_text(text)
    monkeypatch.chdir(tmp_path)
    return main(["-in", "in.t", "-log", "none", *extra])


def test_finite_loops_count_their_jumps_each(tmp_path, monkeypatch):
    monkeypatch.setattr(Interpreter, "max_jumps", 200)
    loop = "variable {v} loop 150\nlabel {v}l\nnext {v}\njump SELF {v}l\n"
    # three loops of 150 jumps each (450 in all), and one loop file included three times
    (tmp_path / "in.inner").write_text("variable k loop 150\nlabel kl\nnext k\njump in.inner kl\n")
    text = "".join(loop.format(v=v) for v in "abc") + "include in.inner\n" * 3 + "print done\n"
    rc, out, err = _cli(tmp_path, monkeypatch, text)
    assert rc == 0 and "done" in out, err
    rc, out, err = _cli(tmp_path, monkeypatch, "label top\njump SELF top\n")
    assert rc == 2 and "jump taken more than 200 times: the loop never ends" in err


def test_nan_box_bound_and_atom_type_out_of_range_are_errors(tmp_path, monkeypatch):
    rc, out, err = _cli(tmp_path, monkeypatch, "atom_style granular\nregion reg block nan 0.1 -0.1 0.1 -0.1 0.1 "
                                               "units box\ncreate_box 1 reg\n")
    # 3.8: ERROR: Expected floating point parameter in input script or data file
    assert rc == 2 and err.startswith("in.t:2:18: error: Expected floating point parameter")
    rc, out, err = _cli(tmp_path, monkeypatch, HEAD.replace("pair_coeff * *", "pair_coeff 1 5"))
    # 3.8: ERROR: Numeric index is out of bounds
    assert rc == 2 and "pair_coeff atom type 5 is outside 1..2" in err


def test_a_closed_simulation_refuses_commands_and_keeps_its_dump(tmp_path):
    deck = tmp_path / "in.api"
    deck.write_text(HEAD + "dump d all custom 10 dump.api id x y z\nrun 30\n")
    sim = Simulation.from_deck(deck, cwd=str(tmp_path), log_file=None)
    sim.close()
    for call in (lambda: sim.run(10), lambda: sim.command("run 10"), lambda: sim.commands("run 10"),
                 lambda: sim.set_velocities(None, 0.0)):
        with pytest.raises(RuntimeError, match="closed"):
            call()
    assert (tmp_path / "dump.api").read_text().count("ITEM: TIMESTEP") == 4  # steps 0..30, not reopened
    assert sim.natoms == 3 and sim.x.shape == (3, 3)  # the views still read
    with api.Simulation.from_deck(deck, cwd=str(tmp_path), log_file=None) as again:
        pass
    with pytest.raises(RuntimeError, match="closed"):
        again.run(10)


def test_setters_refuse_ids_that_are_not_whole_and_shapes_that_do_not_fit(tmp_path):
    deck = tmp_path / "in.api"
    deck.write_text(HEAD + "run 0\n")
    with Simulation.from_deck(deck, cwd=str(tmp_path), log_file=None) as sim:
        before = sim.x.copy()
        with pytest.raises(ValueError, match="whole numbers"):
            sim.set_positions([1.5], [0.0, 0.0, 0.01])
        with pytest.raises(ValueError, match="shape"):
            sim.set_positions([1], [1.5])
        with pytest.raises(ValueError, match="shape"):
            sim.set_positions([1, 2], [[0.0, 0.0, 0.01]])
        assert (sim.x == before).all()
        sim.set_positions([1.0], [0.0, 0.0, 0.006])  # a whole number given as a float is an id
        assert sim.x[sim.order_by_id()][0].tolist() == [0.0, 0.0, 0.006]


def test_two_runs_writing_one_dump_are_refused(tmp_path, monkeypatch):
    two = HEAD + "dump a all custom 10 dump.one id x\ndump b all custom 10 dump.one id y\nrun 20\n"
    rc, out, err = _cli(tmp_path, monkeypatch, two)
    assert rc == 2 and "another run is writing it" in err
    # another process holds the file: it is neither truncated nor written
    (tmp_path / "dump.busy").write_text("frames of the other run\n")
    with open(tmp_path / "dump.busy", "a") as other:
        fcntl.flock(other.fileno(), fcntl.LOCK_EX)
        rc, out, err = _cli(tmp_path, monkeypatch, HEAD + "dump a all custom 10 dump.busy id x\nrun 20\n")
    assert rc == 2 and "another run is writing it" in err
    assert (tmp_path / "dump.busy").read_text() == "frames of the other run\n"
    rc, out, err = _cli(tmp_path, monkeypatch, HEAD + "dump a all custom 10 dump.busy id x\nrun 20\n")
    assert rc == 0 and (tmp_path / "dump.busy").read_text().startswith("ITEM: TIMESTEP\n0\n")


def test_atoms_thrown_out_above_the_rayleigh_time_stop_the_run(tmp_path):
    # dt = 200 % of the Rayleigh time: each contact step gains energy; the kinetic energy grows
    # ~35x over 1000 steps (no step moves an atom by half the skin) until an atom leaves the box
    (tmp_path / "in.hard").write_text(HEAD.replace("timestep 2e-06", "timestep 6.2e-4")
                                      + "thermo 500\nrun 3000\n")
    with pytest.raises(DeckError) as info:
        run_file("in.hard", cwd=str(tmp_path), log_file="none", screen=io.StringIO())
    text = str(info.value)
    assert "run stopped: step" in text and "atom thrown out of the box after the kinetic energy grew" in text
    assert "% of the Rayleigh time" in text and "reduce the time step" in text
