"""Thermo table and run-summary text in LIGGGHTS 3.8's layout (lines taken from real logs)."""

from __future__ import annotations

import re

import numpy as np

from pyliggghts.output import log, thermo


def test_custom_header_drops_prefixes_and_pads_like_liggghts():
    keys = ("step", "atoms", "ke", "c_rke", "v_vv", "vol")
    assert thermo.header_line(keys) == "    Step    Atoms         KinEng            rke             vv         Volume "


def test_row_uses_8d_and_14_8g_with_trailing_space():
    keys = ("step", "atoms", "ke", "c_rke", "v_vv", "vol")
    values = (0, 2, 0.00016362462, 2.9314829e-08, 0.0, 0.008)
    assert thermo.row_line(keys, values) == "       0        2  0.00016362462  2.9314829e-08              0          0.008 "


def test_default_style_is_step_atoms_ke_cpu():
    assert thermo.header_line(thermo.DEFAULT_KEYWORDS) == "    Step    Atoms         KinEng            CPU "


def test_kinetic_energy_is_half_the_mass_weighted_speed_sum():
    # the two-atom deck of the log above: atom 1 (m = 0.001309, vz = -0.5), atom 2 at rest
    m1 = 4.0 * np.pi / 3.0 * 0.005 * 0.005 * 0.005 * 2500.0
    v = np.array([[0.0, 0.0, -0.5], [0.0, 0.0, 0.0]])
    ke = thermo.translational_ke(v, np.array([m1, 1.0]), "si")
    assert "%14.8g" % ke == " 0.00016362462"
    assert ke == (m1 * 0.25 + 0.0) * 0.5
    # one moving atom: no degrees of freedom enter (compute ke), KinEng is 0.5·m·v² (cyl_x reference log)
    m = 0.001308996938995747
    one = thermo.translational_ke(np.array([[0.1, 0.2, 1.0]]), np.array([m]), "si")
    assert "%14.8g" % one == " 0.00068722339"


def test_thermo_modify_float_format_keeps_the_header_width():
    keys = ("step", "atoms", "ke", "c_k")
    row = thermo.row_line(keys, (0, 3, 0.0018714524041192867, 0.0018714524041192867), float_format="%25.17g")
    # the row LIGGGHTS printed for data/in.ke-like deck with `thermo_modify format float %25.17g`
    assert row == "       0        3     0.0018714524041192867     0.0018714524041192867 "


def test_run_summary_has_liggghts_block_structure():
    text = log.run_summary(0.5, 2000, 20, pair_time=0.1, neigh_time=0.05, nghost=3, neighbors=40,
                           builds=2, dangerous=0)
    lines = text.split("\n")
    assert re.fullmatch(r"Loop time of 0.5 on 1 procs for 2000 steps with 20 atoms, finish time "
                        r"\w{3} \w{3} [ \d]\d \d\d:\d\d:\d\d \d{4}", lines[0])
    assert lines[1:3] == ["", ""]
    assert lines[3] == "Pair  time (%) = 0.1 (20)"
    assert lines[4] == "Neigh time (%) = 0.05 (10)"
    assert lines[7] == "Other time (%) = 0.35 (70)"
    assert lines[9:15] == ["Nlocal:    20 ave 20 max 20 min", "Histogram: 1 0 0 0 0 0 0 0 0 0",
                           "Nghost:    3 ave 3 max 3 min", "Histogram: 1 0 0 0 0 0 0 0 0 0",
                           "Neighs:    40 ave 40 max 40 min", "Histogram: 1 0 0 0 0 0 0 0 0 0"]
    assert lines[16:20] == ["Total # of neighbors = 40", "Ave neighs/atom = 2", "Neighbor list builds = 2",
                            "Dangerous builds = 0"]


def test_post_no_prints_only_the_loop_line_and_a_blank_line():
    text = log.run_summary(0.1, 10, 2, post=False)
    assert text.startswith("Loop time of 0.1 on 1 procs for 10 steps with 2 atoms") and text.endswith("\n\n")
    assert text.count("\n") == 2


def test_lost_line_says_how_many_and_when():
    assert log.lost_line(3, 120, 450) == "Lost atoms: 3 particles left the domain between steps 120 and 450\n"
    assert log.lost_line(1, 7, 7) == "Lost atoms: 1 particle left the domain at step 7\n"


def test_echo_modes_route_lines(tmp_path):
    import io

    screen = io.StringIO()
    out = log.Output.open(str(tmp_path / "log"), screen, "log")
    out.echo("units si")
    out.echo_mode = "both"
    out.echo("atom_style granular")
    out.screen_only("Setting atom values ...\n")
    out.close()
    assert (tmp_path / "log").read_text() == "units si\natom_style granular\n"
    assert screen.getvalue() == "atom_style granular\nSetting atom values ...\n"
