"""Clump decks through the interpreter: the energies of a freshly inserted clump, and the clear
errors for what is not supported (or not allowed) with fix multisphere."""

from __future__ import annotations

import io

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file

HEAD = """atom_style sphere
atom_modify map array sort 0 0
boundary {boundary}
newton off
communicate single vel yes
units si
region reg block -0.1 0.1 -0.1 0.1 0. 0.2 units box
create_box 1 reg
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 1.e7
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.3
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 0.00001
fix pts1 all particletemplate/multisphere 15485863 atom_type 1 density constant 2500 nspheres 2 ntry 20000 &
    spheres -0.004 0. 0. 0.005 0.004 0.001 0. 0.004 type 1
fix pdd1 all particledistribution/discrete 15485867 1 pts1 1.0
region bc block -0.02 0.02 -0.02 0.02 0.08 0.12 units box
"""
PACK = ("fix ins all insert/pack seed 32452843 distributiontemplate pdd1 vel constant 0.5 0. -1. "
        "omega constant 3. -2. 7. insert_every once overlapcheck yes region bc particles_in_region 1\n")


def run(tmp_path, text: str, boundary: str = "m m m"):
    deck = tmp_path / "in.deck"
    deck.write_text(HEAD.format(boundary=boundary) + text)
    return run_file(str(deck), log_file=str(tmp_path / "log.p"), screen=io.StringIO(), cwd=str(tmp_path))


def test_inserted_clump_energies(tmp_path):
    sim = run(tmp_path, PACK + "fix integr all multisphere\ncompute k all ke/multisphere\n"
              "compute r all erotate/multisphere\nthermo_style custom step atoms ke c_k c_r\nrun 1\n")
    clumps = next(f for f in sim.system.fixes if type(f).__name__ == "FixMultisphere")
    b = clumps.bodies
    assert b.n == 1 and sim.system.state.n == 2
    assert np.array_equal(sim.system.state.arrays["molecule"][:2], [1, 1])
    # inserted after the first half kick; no force acts, so vcm is still the insertion velocity
    m = b.masstotal[0]
    assert clumps.kinetic_energy() == 0.5 * (m * float(b.vcm[0] @ b.vcm[0]))
    assert clumps.kinetic_energy() == pytest.approx(0.5 * m * 1.25, rel=1e-14)
    w_body = np.array([b.angmom[0] @ b.ex[0], b.angmom[0] @ b.ey[0], b.angmom[0] @ b.ez[0]]) / b.inertia[0]
    assert clumps.rotational_energy() == pytest.approx(0.5 * float(b.inertia[0] @ (w_body * w_body)), rel=1e-12)
    assert np.allclose(b.omega[0], [3.0, -2.0, 7.0], rtol=1e-12)
    # every member moves as the rigid body: v = vcm + ω × (x − xcm)
    st = sim.system.state
    for i in range(2):
        assert np.allclose(st.v[i], b.vcm[0] + np.cross(b.omega[0], st.x[i] - b.xcm[0]), rtol=0, atol=1e-14)


@pytest.mark.parametrize("tail,message", [
    (PACK + "fix integr all multisphere allow_group_and_set yes\n", "not supported yet: fix multisphere keyword"),
    (PACK + "fix integr all multisphere\nfix again all multisphere\n", "only one fix multisphere"),
    ("compute k all ke/multisphere\n", "fix multisphere does not exist"),
    ("fix integr all multisphere\nunfix integr\n", "may not be unfixed"),
])
def test_refused_at_the_line(tmp_path, tail, message):
    with pytest.raises(DeckError) as err:
        run(tmp_path, tail)
    assert message in str(err.value)


@pytest.mark.parametrize("boundary,tail,message", [
    ("p p m", PACK + "fix integr all multisphere\nrun 1\n", "periodic box"),
    ("m m m", PACK + "run 1\n", "You have to use exactly one fix multisphere"),
    ("m m m", PACK + "fix integr all multisphere\nrun 1\nwrite_restart r.bin\n", "Multisphere write_restart"),
])
def test_refused_at_the_run(tmp_path, boundary, tail, message):
    with pytest.raises(Exception) as err:
        run(tmp_path, tail, boundary)
    assert message in str(err.value)
