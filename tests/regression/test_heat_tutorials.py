"""The LIGGGHTS heat-transfer tutorials (heatTransfer_1: half the bed set to 800 K; heatTransfer_2:
±1.5 W heat sources), decks unmodified, with shortened runs (scripts/heat_tutorials.py): every
VTK frame the real program wrote (temperatures, heat fluxes and sources of 890 particles) is
reproduced byte for byte, and the thermo table (thermal energy f_heattransfer) value for value."""

from __future__ import annotations

import importlib.util
import pathlib

import pytest

from pyliggghts.tools.compare import compare_logs

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHIPPED = pathlib.Path("/usr/share/doc/liggghts/examples/LIGGGHTS/Tutorials_public")
_spec = importlib.util.spec_from_file_location("heat_tutorials", ROOT / "scripts" / "heat_tutorials.py")
tut = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tut)


@pytest.mark.parametrize("name", sorted(tut.SHORTEN))
def test_heat_tutorial_equals_liggghts_file_by_file(name, tmp_path):
    ref = tut.base.REFS / f"tutorials_{name}"
    assert sorted(p.name for p in (ref / "post").iterdir()) == [
        "heatGran_2000.vtk.gz", "heatGran_4000.vtk.gz", "heatGran_boundingBox_2000.vtk",
        "heatGran_boundingBox_4000.vtk"]
    work = tmp_path / name
    tut.base.run_pyliggghts(name, work)
    assert tut.base.compare(name, work) == []
    rep = compare_logs(ref / "log.liggghts", work / "log.liggghts", rtol=0.0)
    assert rep.ok, rep.table()


def test_heat_tutorial_thermal_energy_jumps_by_the_heated_half_then_is_conserved():
    """heatTransfer_1 (the real program's thermo): 890 spheres of 1.908748 kg in all, c = 10
    J/(kg K), at 300 K hold 5726.2438 J; setting x > 0 to 800 K at step 2000 adds 500 K·c·m of
    about half the bed; conduction between the particles then conserves the sum exactly."""
    log = (tut.base.REFS / "tutorials_heatTransfer_1" / "log.liggghts").read_text()
    energy = [float(line.split()[4]) for line in log.splitlines() if line.strip().startswith(("2000 ", "4000 "))]
    assert len(energy) == 3  # end of settling, setup after `set`, end
    assert energy[0] == pytest.approx(1.908748 * 10.0 * 300.0, rel=1e-7)
    assert 0.45 < (energy[1] - energy[0]) / (1.908748 * 10.0 * 500.0) < 0.55
    assert energy[2] == energy[1] == 10465.944


@pytest.mark.parametrize("name", sorted(tut.SHORTEN))
def test_heat_tutorial_inputs_are_the_shipped_ones(name):
    if not SHIPPED.is_dir():
        pytest.skip("liggghts-doc not installed")
    deck = tut.SHORTEN[name][0]
    assert (tut.base.TUTORIALS / name / deck).read_bytes() == (SHIPPED / name / deck).read_bytes()
