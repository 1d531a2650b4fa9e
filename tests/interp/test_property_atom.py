"""fix property/atom, set property/atom and heat/gran at the interpreter: defaults, the values
3.8's set writes, its refusals (message text), unfix, restart of the temperatures."""

from __future__ import annotations

import io
import pathlib
import shutil

import numpy as np
import pytest

from pyliggghts.api import run_file, run_text
from pyliggghts.deck.errors import DeckError

ROOT = pathlib.Path(__file__).resolve().parents[2]

HEAD = """\
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_box 1 reg
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.7
fix m4 all property/global coefficientFriction peratomtypepair 1 0.05
pair_style gran model hertz tangential history
pair_coeff * *
timestep 0.00001
create_atoms 1 single -0.003 0 0 units box
create_atoms 1 single 0.003 0 0 units box
set group all diameter 0.002 density 2500
"""


def values(sim, name):
    from pyliggghts.engine.property_atom import array_name

    st = sim.interpreter.system.state
    return st.arrays[array_name(name)][: st.n].copy()


def test_property_atom_defaults_then_set_values_per_atom():
    sim = run_text(HEAD + "fix s all property/atom mass2 scalar yes no no 1.5\n"
                          "fix v all property/atom dirs vector yes no no 0.25 -2.0 7.0\n"
                          "run 0\n"
                          "set atom 2 property/atom mass2 -4.5e1\n"
                          "set atom 1 property/atom dirs 1 2 3\n", screen=io.StringIO())
    assert values(sim, "mass2").tolist() == [1.5, -45.0]
    assert values(sim, "dirs").tolist() == [[1.0, 2.0, 3.0], [0.25, -2.0, 7.0]]


@pytest.mark.parametrize("lines, message", [
    ("fix s all property/atom p scalar yes no no 1.5\nset atom 1 property/atom p 2.0\n",
     "May not use the set command right after fix property/atom without a prior run"),
    ("fix s all property/atom p vector yes no no 1 2\nrun 0\nset atom 1 property/atom p 2.0\n",
     "The number of values for the set property/atom does not match the number needed (1 given, 2 needed)"),
    ("run 0\nset atom 1 property/atom Temp 2.0\n", "Could not identify the per-atom property you want to set"),
    ("fix s all property/atom p scalar yes no no 1 2\n", "Number of default values provided not consistent with "
                                                         "scalar style"),
    ("fix s all property/atom p scalar yes no no 1\nfix t all property/atom p scalar yes no no 2\n",
     "there is already a fix that registers a variable of the same name"),
    ("fix h all heat/gran initial_temperature 300.\nrun 0\n",
     "Could not locate a fix/property storing value(s) for thermalConductivity as requested by heat/gran."),
    ("fix h all heat/gran/conduction initial_temperature 300. contact_area projection area_correction yes\n",
     "can use 'area_correction' only for 'contact_area = overlap'"),
    ("fix h all heat/gran/conduction initial_temperature 300. wrong 1\n", "unknown keyword 'wrong'"),
])
def test_refusals_name_the_problem(lines, message):
    with pytest.raises(DeckError) as err:
        run_text(HEAD + lines, screen=io.StringIO())
    assert message in str(err.value)


def test_unfix_property_atom_removes_its_values():
    sim = run_text(HEAD + "fix s all property/atom p scalar yes no no 1.5\nrun 0\nunfix s\n", screen=io.StringIO())
    from pyliggghts.engine.property_atom import array_name

    assert array_name("p") not in sim.interpreter.system.state.arrays


def test_heat_gran_creates_3_8s_property_fixes_in_its_order():
    sim = run_text(HEAD + "fix ftco all property/global thermalConductivity peratomtype 10.\n"
                          "fix ftca all property/global thermalCapacity peratomtype 500.\n"
                          "fix heattransfer all heat/gran initial_temperature 293.15\n"
                          "fix integr all nve/sphere\n", screen=io.StringIO())
    ids = [f.id for f in sim.interpreter.system.fixes]
    assert ids[ids.index("heattransfer"):] == ["heattransfer", "directionalHeatFlux", "ste_heattransfer", "Temp",
                                               "heatFlux", "heatSource", "integr"]
    assert values(sim, "Temp").tolist() == [293.15, 293.15]


def test_restart_continues_the_temperatures_exactly(tmp_path):
    """heat_wall (spheres on a hot wall) split by write_restart and `run N pre no` equals the
    unbroken run with `pre no` bit for bit: temperatures and fluxes are in the restart file."""
    deck = (ROOT / "inputs" / "heat_wall" / "in.heat_wall").read_text()
    whole = deck.replace("run\t\t3000\n", "run\t\t3000 pre no\n")
    split = deck.replace("run\t\t3000\n", "write_restart r.bin\n")
    resumed = ("read_restart r.bin\nthermo 500\n"
               "dump d all custom 500 dump.b id x y z vz f_Temp f_heatFlux\n"
               'dump_modify d format "%d %.17g %.17g %.17g %.17g %.17g %.17g"\nrun 3000 pre no\n')
    for name, text in (("in.whole", whole), ("in.split", split), ("in.resumed", resumed)):
        (tmp_path / name).write_text(text)
        if name == "in.whole":
            run_file(name, cwd=str(tmp_path), screen=io.StringIO())
            shutil.move(tmp_path / "dump.heat_wall", tmp_path / "dump.whole")
        else:
            run_file(name, cwd=str(tmp_path), screen=io.StringIO())
    last = (tmp_path / "dump.whole").read_text().split("ITEM: TIMESTEP")[-1]
    assert (tmp_path / "dump.b").read_text().split("ITEM: TIMESTEP")[-1] == last
    assert "\n7000\n" in last
