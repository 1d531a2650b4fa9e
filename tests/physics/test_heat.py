"""Heat conduction laws (physics/heat.py), the compiled conduction loop (engine/heat_kernels.py)
against hand calculations, and the heat engine's loading: only decks with a heat fix import it."""

from __future__ import annotations

import math
import os
import pathlib
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import pyliggghts
from pyliggghts.physics import heat

SOURCE = pathlib.Path(pyliggghts.__file__).resolve().parents[1]  # the package tested (a worktree's src/)


def test_contact_area_of_equal_spheres_is_the_circle_where_they_intersect():
    """Equal radii R at distance r: the intersection circle has radius² = R² − (r/2)²."""
    r, radius = 0.0038013155617496426, 0.002
    assert heat.overlap_contact_area(r, radius, radius) == pytest.approx(math.pi * (radius ** 2 - (r / 2) ** 2),
                                                                         rel=1e-12)
    # r² = 0.0038² + 0.0001² = 1.445e-5 m²: A = π·(4e-6 − 3.6125e-6) = π·3.875e-7 m²
    assert heat.overlap_contact_area(r, radius, radius) == pytest.approx(math.pi * 3.875e-7, rel=1e-12)


def test_contact_area_of_unequal_spheres_and_of_a_centre_inside_the_other():
    """R_i = 2 mm, R_j = 0.75 mm at r = 2.5 mm: a² = R_i² − ((r² + R_i² − R_j²)/2r)²; a centre
    inside the other sphere (r < max R) takes the smaller sphere's cross-section."""
    ri, rj, r = 0.002, 0.00075, 0.0025
    d = (r * r + ri * ri - rj * rj) / (2 * r)
    assert heat.overlap_contact_area(r, ri, rj) == pytest.approx(math.pi * (ri * ri - d * d), rel=1e-10)
    assert heat.overlap_contact_area(0.0015, ri, rj) == math.pi * rj * rj
    assert heat.projection_contact_area(ri, rj) == math.pi * ri * ri


def test_conductance_is_twice_the_harmonic_mean_times_root_area():
    """k = 100 and 40 W/(m K), A = 1e-6 m²: h = 4·100·40/140·1e-3 = 0.1142857... W/K; an
    insulating material (k < 1e-6) conducts nothing."""
    assert heat.contact_conductance(100.0, 40.0, 1.0e-6) == pytest.approx(16000.0 / 140.0 * 1.0e-3, rel=1e-15)
    assert heat.contact_conductance(100.0, 5e-7, 1.0e-6) == 0.0
    assert heat.wall_conductance(50.0, 50.0, 4.0e-6) == pytest.approx(100.0 * 2.0e-3, rel=1e-15)


def test_wall_contact_area_is_the_cap_base_of_the_overlap():
    """R = 2 mm cut by a wall at overlap δ = 0.1 mm: A = π(R² − (R − δ)²) = π·δ·(2R − δ)."""
    assert heat.wall_contact_area(0.002, 0.0001) == pytest.approx(math.pi * 0.0001 * 0.0039, rel=1e-12)


def test_temperature_step_turns_heat_into_temperature_through_mass_and_capacity():
    """Q̇ = −21.58 W into 2.68e-4 kg of c = 10 J/(kg K) for dt = 1e-5 s: ΔT = Q̇·dt/(m·c); a
    heat source adds to the flux; |c| ≤ 1e-8 leaves T alone."""
    m = 8000.0 * 4.0 / 3.0 * math.pi * 0.002 ** 3
    assert heat.temperature_step(800.0, -21.584318442844445, 0.0, 1e-5, m, 10.0) == pytest.approx(
        800.0 - 21.584318442844445 * 1e-5 / (m * 10.0), rel=1e-15)
    assert heat.temperature_step(300.0, 1.0, 0.5, 2.0, 3.0, 0.5) == 300.0 + 1.5 * 2.0 / 1.5
    assert heat.temperature_step(300.0, 1.0, 0.5, 2.0, 3.0, 1e-9) == 300.0


def test_area_correction_ratio_scales_overlap_to_the_original_moduli():
    """Hertz: δ ∝ Y*^(−2/3), so the overlap with the original moduli is δ·(Y*/Y*_orig)^(2/3);
    unchanged moduli give 1."""
    table = heat.overlap_ratio_table([5e6, 1e7], [0.45, 0.3], [5e6, 1e7], 1.5)
    assert table == [[1.0, 1.0], [1.0, 1.0]]
    same_nu = heat.overlap_ratio_table([1e7], [0.3], [1e9], 1.5)
    assert same_nu[0][0] == pytest.approx(0.01 ** (2.0 / 3.0), rel=1e-14)


def test_conduction_loop_moves_heat_from_hot_to_cold_with_opposite_fluxes():
    """Two touching spheres (the reference deck heat_two_spheres at step 1): the hot one loses
    what the cold one gains, Q̇ = (T_j − T_i)·h; 3.8 gave −21.584318442844445 W at its dump."""
    from pyliggghts.engine import heat_kernels as hk

    x = np.array([[-0.0019, 0.0, 0.0], [0.0019, 0.0001, 0.0]])
    radius = np.array([0.002, 0.002])
    first = np.array([0, 1, 1], np.int64)
    neighbors = np.array([1], np.int64)
    flux, directional = np.zeros(2), np.zeros((2, 3))
    hk.conduct_pairs(x, radius, np.array([0, 1], np.int32), np.ones(2, np.int32), np.int32(1), 2, first, neighbors,
                     np.array([800.0, 300.0]), np.array([100.0, 40.0]), np.ones((2, 2)), 0, 0.0, False, flux,
                     directional)
    r = math.sqrt(0.0038 ** 2 + 0.0001 ** 2)
    h = 4.0 * 100.0 * 40.0 / 140.0 * math.sqrt(math.pi * (0.002 ** 2 - (r / 2) ** 2))
    assert flux[0] == pytest.approx(-500.0 * h, rel=1e-12) and flux[1] == -flux[0]
    assert directional[0, 0] == directional[1, 0] == pytest.approx(0.5 * flux[0] * -0.0038, rel=1e-12)
    # 3.8's dump of heat_two_spheres at step 200: T after that step's integration and the step's
    # flux Q̇ (computed from the temperatures one step earlier, T − ΔT with ΔT = ±Q̇·dt/(m·c))
    m = np.array([8000.0, 2500.0]) * (4.0 / 3.0 * math.pi * 0.002 ** 3)
    c = np.array([10.0, 25.0])
    q = np.array([-21.584318442844445, 21.584318442844445])
    t_before = np.array([655.69717678573386, 484.70761371426164]) - q * 1e-5 / (m * c)
    flux[:] = 0.0
    hk.conduct_pairs(x, radius, np.array([0, 1], np.int32), np.ones(2, np.int32), np.int32(1), 2, first, neighbors,
                     t_before, np.array([100.0, 40.0]), np.ones((2, 2)), 0, 0.0, False, flux, directional)
    assert flux == pytest.approx(q, rel=1e-12)


def test_sphere_deck_without_heat_loads_no_heat_engine(tmp_path):
    """A sphere deck compiles and imports none of the heat code; a heat deck does."""
    deck = textwrap.dedent("""\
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
        create_atoms 1 single 0 0 0 units box
        set atom 1 diameter 0.004 density 2500
        {heat}
        fix integr all nve/sphere
        run 10
        """)
    heat_lines = ("fix ftco all property/global thermalConductivity peratomtype 1.\n"
                  "fix ftca all property/global thermalCapacity peratomtype 1.\n"
                  "fix ht all heat/gran initial_temperature 300.")
    (tmp_path / "in.plain").write_text(deck.format(heat=""))
    (tmp_path / "in.heat").write_text(deck.format(heat=heat_lines))
    code = ("import sys, io; from pyliggghts.interp.interpreter import run_file\n"
            "for name in ('in.plain', 'in.heat'):\n"
            "    run_file(name, cwd='.', log_file='log', screen=io.StringIO())\n"
            "    print('pyliggghts.engine.heat_kernels' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": str(SOURCE)})
    assert out.stdout.split() == ["False", "True"]
