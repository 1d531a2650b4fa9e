"""compute ke/atom and erotate/sphere/atom: per-atom values (the reference case
compute_energy_atom checks them against LIGGGHTS); thermo refuses them unreduced."""

import io
import pathlib

import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_text

ROOT = pathlib.Path(__file__).resolve().parents[2]
DECK = (ROOT / "inputs" / "compute_energy_atom" / "in.compute_energy_atom").read_text()


def _deck(tail: str) -> str:
    head = DECK[:DECK.index("thermo_style")]
    return head + tail


def test_the_values_are_half_m_v2_and_the_sphere_spin_energy(tmp_path):
    sim = run_text(_deck("run 0\n"), cwd=str(tmp_path), screen=io.StringIO())
    from pyliggghts.interp.fixes import compute_scalar_or_vector

    st = sim.system.state
    ke, _ = compute_scalar_or_vector(sim, sim.computes["ke"], True)
    rot, _ = compute_scalar_or_vector(sim, sim.computes["rot"], True)
    m, v, w, r = st.rmass, st.v, st.omega, st.radius
    assert ke.tolist() == (0.5 * m * (v ** 2).sum(axis=1)).tolist()
    assert rot[2:].tolist() == [0.0, 0.0]  # atoms 3 and 4 are not in the group
    assert rot[0] == pytest.approx(0.2 * m[0] * r[0] ** 2 * 25.0, rel=1e-15) and rot[0] > 0.0


@pytest.mark.parametrize("tail, message", [
    ("thermo_style custom step c_ke\nrun 0\n", "is per-atom; thermo needs a global value"),
    ("compute bad all ke/atom 1\n", "Illegal compute ke/atom command"),
])
def test_misuse_is_one_clear_error(tmp_path, tail, message):
    with pytest.raises(DeckError, match=message):
        run_text(_deck(tail), cwd=str(tmp_path), screen=io.StringIO())
