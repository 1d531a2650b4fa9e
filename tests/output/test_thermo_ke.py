"""Thermo `ke` to the last bit: KinEng = Σ m·((vx² + vy²) + vz²) · (0.5·mvv2e) in local order.

Golden values are what LIGGGHTS 3.8 printed with `thermo_modify format float %.20g` for the decks
in data/ke/ (see data/README.md). The unit tests feed translational_ke the atoms exactly as
LIGGGHTS held them (its unsorted run-0 dumps, local storage order); the deck tests run pyliggghts
end to end. The old temperature route (T·½·dof·k_B with dof = 3N) differs from these values in
the last bits for the 3-d and 2-d states and for 8 of the 26 ke_dyn rows.
"""

from __future__ import annotations

import pathlib
import re
import shutil
import subprocess

import numpy as np
import pytest

from pyliggghts.output import thermo

DATA = pathlib.Path(__file__).parent / "data" / "ke"


def local_dump(name: str) -> tuple[np.ndarray, np.ndarray]:
    """(v[n, 3], mass[n]) of a LIGGGHTS `id mass vx vy vz` frame, in its row (local) order."""
    rows = np.loadtxt(DATA / name, skiprows=1)
    return np.ascontiguousarray(rows[:, 2:5]), np.ascontiguousarray(rows[:, 1])


def g20(x: float) -> str:
    return "%.20g" % x


# ---- the formula on LIGGGHTS's own state ---------------------------------------------------


@pytest.mark.parametrize("units", ["si", "cgs", "micro", "nano", "lj"])
def test_ke_of_the_3d_state_equals_liggghts_for_every_unit_with_mvv2e_1(units):
    v, m = local_dump("dump.ke_rand3d_local")
    # LIGGGHTS printed this for si, cgs, micro and nano (mvv2e = 1); lj has the same formula
    assert g20(thermo.translational_ke(v, m, units)) == "0.38968529173099486496"


def test_ke_with_norm_divides_the_sum_by_the_atom_count():
    v, m = local_dump("dump.ke_rand3d_local")
    assert g20(thermo.translational_ke(v, m, "si") / len(m)) == "0.0024355330733187179927"


def test_ke_in_electron_units_scales_by_half_mvv2e():
    v, m = local_dump("dump.ke_rand3d_local")
    assert g20(thermo.translational_ke(v, m, "electron")) == "0.41562756125881572533"
    assert g20(thermo.translational_ke(v, m, "electron") / len(m)) == "0.0025976722578675984568"


def test_ke_in_2d_sums_the_same_way_and_ignores_the_dimension():
    v, m = local_dump("dump.ke_rand2d_local")
    for dim in (2, 3):
        assert g20(thermo.translational_ke(v, m, "si", dimension=dim)) == "107.45762114193749426"
    assert g20(thermo.translational_ke(v, m, "electron", dimension=2)) == "114.61132858134217827"


def test_summation_order_matters_and_local_order_is_the_one():
    v, m = local_dump("dump.ke_rand3d_local")
    ke = thermo.translational_ke(v, m, "si")
    orders = [np.argsort(np.loadtxt(DATA / "dump.ke_rand3d_local", skiprows=1)[:, 0]), np.arange(len(m))[::-1]]
    sums = {g20(thermo.translational_ke(v[o].copy(), m[o].copy(), "si")) for o in orders}
    assert g20(ke) == "0.38968529173099486496"
    assert sums != {g20(ke)}  # by tag or reversed rounds differently: the order is not free


def test_kernel_matches_a_plain_python_loop_bit_for_bit():
    rng = np.random.default_rng(7)
    v = rng.normal(size=(5000, 3)) * rng.uniform(1e-3, 1e3, (5000, 1))
    m = rng.uniform(1e-9, 1e-3, 5000)
    total = 0.0
    for i in range(len(m)):
        total += m[i] * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2])
    assert thermo.translational_ke(v, m, "si") == total * 0.5
    assert thermo.translational_ke(v, m, "real") == total * (0.5 * thermo.MVV2E["real"])


def test_group_ke_sums_only_the_group_in_local_order():
    v, m = local_dump("dump.ke_rand3d_local")
    mask = np.ones(len(m), dtype=np.int32)
    mask[::3] |= 2
    assert thermo.group_ke(v, m, mask, 1, "si") == thermo.translational_ke(v, m, "si")
    sel = (mask & 2) != 0
    assert thermo.group_ke(v, m, mask, 2, "si") == thermo.translational_ke(v[sel].copy(), m[sel].copy(), "si")
    assert thermo.group_ke(v, m, mask, 4, "si") == 0.0


def test_empty_state_has_zero_ke():
    assert thermo.translational_ke(np.zeros((0, 3)), np.zeros(0), "si") == 0.0


def test_keywords_liggghts_3_8_rejects_are_not_offered():
    # `thermo_style custom step temp` (and pe, press, etotal, ...) is an invalid keyword in 3.8 [obs]
    for kw in ("temp", "press", "pe", "etotal", "enthalpy", "evdwl", "epair", "emol"):
        assert kw not in thermo.HEADERS and kw not in thermo.LIGGGHTS_KEYWORDS
    assert set(thermo.HEADERS) <= thermo.LIGGGHTS_KEYWORDS
    assert thermo.EXTENSIVE == frozenset({"ke"})


# ---- whole decks through pyliggghts ----------------------------------------------------------

# KinEng at step 0 of in.ke_rand as LIGGGHTS 3.8 printed it: (units, normkw, normval) -> value
RAND_GOLDEN = {
    ("si", "norm", "no"): "0.38968529173099486496",
    ("si", "norm", "yes"): "0.0024355330733187179927",
    ("cgs", "lost", "ignore"): "0.38968529173099486496",
    ("lj", "norm", "no"): "0.38968529173099480944",
    ("lj", "lost", "ignore"): "0.002435533073318717559",  # lj normalises by default
    ("nano", "norm", "yes"): "0.0024355330733187179927",
}

# in.ke_dyn (collisions, `atom_modify sort 40`, lost atoms, then `thermo_modify norm yes`)
DYN_GOLDEN = [
    (0, 180, "0.014962080143796638657"), (25, 180, "0.013381795238294210901"),
    (50, 180, "0.011131344921399144096"), (75, 180, "0.010051575939191960407"),
    (100, 180, "0.0086940227359345693958"), (125, 179, "0.0068372858164751941154"),
    (150, 179, "0.0065231439835939895866"), (175, 179, "0.0064501186106917674651"),
    (200, 178, "0.0056247986956954399221"), (225, 178, "0.0053509628678541139996"),
    (250, 177, "0.004024498711839887867"), (275, 177, "0.0039604019953273774876"),
    (300, 177, "0.0039149712629593666838"), (325, 176, "0.0034517243570876799362"),
    (350, 176, "0.0034417619424289224404"), (375, 176, "0.0033965861724848732221"),
    (400, 176, "0.0034016137921941344557"),
    (400, 176, "1.9327351092012128513e-05"), (425, 176, "1.8962228215282896164e-05"),
    (450, 174, "1.6842449513304521289e-05"), (475, 174, "1.6748765015068704841e-05"),
    (500, 173, "1.6326320571355057627e-05"), (525, 171, "1.4427505226262673854e-05"),
    (550, 171, "1.441105591831277575e-05"), (575, 170, "1.2784976417800313883e-05"),
    (600, 169, "1.1340151441838173621e-05"),
]

ROW = re.compile(r"^\s*(\d+)\s+(\d+)\s+(\S+)\s*$")


def thermo_rows(log_text: str) -> list[tuple[int, int, str]]:
    return [(int(a), int(b), c) for a, b, c in (ROW.match(l).groups() for l in log_text.splitlines() if ROW.match(l))]


def run_pyliggghts(tmp_path, deck: str, variables=None) -> list[tuple[int, int, str]]:
    import io

    from pyliggghts.interp.interpreter import run_file

    work = tmp_path / "work"
    shutil.copytree(DATA, work)
    run_file(str(work / deck), variables=variables, log_file=str(work / "log.p"), screen=io.StringIO(), cwd=str(work))
    return thermo_rows((work / "log.p").read_text())


@pytest.mark.parametrize("key", list(RAND_GOLDEN), ids=["-".join(k) for k in RAND_GOLDEN])
def test_run0_deck_prints_liggghts_ke(tmp_path, key):
    units, normkw, normval = key
    variables = {"units": [units], "dim": ["3"], "zb": ["f"], "normkw": [normkw], "normval": [normval]}
    rows = run_pyliggghts(tmp_path, "in.ke_rand", variables)
    assert rows == [(0, 160, RAND_GOLDEN[key])]


def test_colliding_sorted_lossy_deck_prints_liggghts_ke_at_every_thermo_step(tmp_path):
    assert run_pyliggghts(tmp_path, "in.ke_dyn") == DYN_GOLDEN


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs the liggghts binary")
def test_live_liggghts_and_pyliggghts_print_the_same_ke(tmp_path):
    work = tmp_path / "live"
    shutil.copytree(DATA, work)
    subprocess.run(["liggghts", "-in", "in.ke_dyn", "-screen", "/dev/null", "-log", "log.l"], cwd=work,
                   check=True, capture_output=True, timeout=300)
    live = thermo_rows((work / "log.l").read_text(errors="replace"))
    assert live == DYN_GOLDEN
    assert run_pyliggghts(tmp_path, "in.ke_dyn") == live
    # and the random state in local order, read back from LIGGGHTS's own dump
    subprocess.run(["liggghts", "-in", "in.ke_rand", "-screen", "/dev/null", "-log", "log.r", "-var", "units", "si",
                    "-var", "dim", "3", "-var", "zb", "f", "-var", "normkw", "norm", "-var", "normval", "no"],
                   cwd=work, check=True, capture_output=True, timeout=300)
    rows = np.loadtxt(work / "dump.ke_rand", skiprows=9)
    ke = thermo.translational_ke(np.ascontiguousarray(rows[:, 2:5]), np.ascontiguousarray(rows[:, 1]), "si")
    assert thermo_rows((work / "log.r").read_text(errors="replace")) == [(0, 160, g20(ke))]
