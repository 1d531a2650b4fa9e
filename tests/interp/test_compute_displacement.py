"""compute com, displace/atom and msd (the reference cases compute_com, compute_displace_atom
and compute_msd check them against LIGGGHTS): references follow the atoms, misuse is one error."""

import io
import pathlib

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_text

ROOT = pathlib.Path(__file__).resolve().parents[2]
DECK = (ROOT / "inputs" / "compute_msd" / "in.compute_msd").read_text()


def _deck(tail: str) -> str:
    return DECK[:DECK.index("compute m ")] + tail


def test_displacement_is_zero_at_creation_and_msd_its_mean_square(tmp_path):
    sim = run_text(_deck("compute d all displace/atom\ncompute m all msd\ncompute cm all com\nrun 0\n"),
                   cwd=str(tmp_path), screen=io.StringIO())
    from pyliggghts.interp.fixes import compute_scalar_or_vector, compute_vector

    d, _ = compute_scalar_or_vector(sim, sim.computes["d"], True)
    assert d.shape == (5, 4) and not d.any()
    assert compute_vector(sim, sim.computes["m"])[0].tolist() == [0.0] * 4
    st = sim.system.state
    cm, extensive = compute_vector(sim, sim.computes["cm"])
    assert not extensive
    assert cm == pytest.approx((st.x * st.rmass[:, None]).sum(axis=0) / st.rmass.sum(), rel=1e-14)
    st.x[0, 0] += 0.001
    d, _ = compute_scalar_or_vector(sim, sim.computes["d"], True)
    assert d[0].tolist() == pytest.approx([0.001, 0.0, 0.0, 0.001], abs=1e-15)
    assert np.count_nonzero(d[1:]) == 0


@pytest.mark.parametrize("tail, message", [
    ("compute m all msd com maybe\n", "compute msd com value"),
    ("compute m all msd average yes\n", "Illegal compute msd command"),
    ("compute c all com 1\n", "Illegal compute com command"),
    ("compute c all com\nthermo_style custom step c_c\nrun 0\n", "computes a global vector"),
    ("compute c all com\nthermo_style custom step c_c[4]\nrun 0\n", "out-of-range"),
    ("compute d all displace/atom\nthermo_style custom step c_d\nrun 0\n", "is per-atom"),
])
def test_misuse_is_one_clear_error(tmp_path, tail, message):
    with pytest.raises(DeckError, match=message):
        run_text(_deck(tail), cwd=str(tmp_path), screen=io.StringIO())


@pytest.mark.parametrize("tail, message", [
    ("compute c all contact/atom cutoff 1\n", "expecting keyword 'skin'"),
    ("compute c all contact/atom/gran skin x\n", "contact/atom skin must be a number"),
    ("compute c all coord/atom\n", "needs a cutoff"),
    ("compute c all coord/atom 0.01 mix maybe\n", "coord/atom mix value"),
    ("compute c all coord/atom 0.01 1 3\n", "type range out of bounds"),
    ("compute c all coord/atom 0.5\ndump d all custom 1 d.txt c_c\nrun 0\n", "longer than neigh cutoff"),
    ("compute c all contact/atom skin\n", "skin takes one value"),
    ("compute c all contact/atom\nthermo_style custom step c_c\nrun 0\n", "is per-atom"),
])
def test_contact_atom_misuse_is_one_clear_error(tmp_path, tail, message):
    with pytest.raises(DeckError, match=message):
        run_text(_deck(tail), cwd=str(tmp_path), screen=io.StringIO())


def test_contact_counts_between_runs_use_the_last_list(tmp_path):
    sim = run_text(_deck("compute c all contact/atom\ncompute g all contact/atom/gran\nrun 0\n"),
                   cwd=str(tmp_path), screen=io.StringIO())
    from pyliggghts.interp.fixes import compute_scalar_or_vector
    from pyliggghts.output.displacement import contact_counts

    st, d = sim.system.state, sim.system.domain
    listed, _ = compute_scalar_or_vector(sim, sim.computes["c"], True)
    direct = contact_counts(st.x, st.radius, np.ones(st.n, bool), d.hi - d.lo, d.periodic, 0.0)
    assert listed.tolist() == direct.tolist()
    assert compute_scalar_or_vector(sim, sim.computes["g"], True)[0].tolist() == direct.tolist()
