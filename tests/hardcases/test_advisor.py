"""The time-step advisor: Rayleigh and Hertz times against hand-computed values, the 20 % warning,
the skin check, and --check printing them (no numba needed)."""

import math

from pyliggghts.advisor import advise
from pyliggghts.checker import analyse


def test_rayleigh_time_is_the_smallest_over_particles_and_types():
    # type 2: r = 4 mm, rho = 2000, Y = 1e7, nu = 0.3 → G = 1e7/2.6
    a = advise(1e-6, [0.005, 0.004], [2500, 2000], [0, 1], [5e6, 1e7], [0.45, 0.3])
    g = 1e7 / 2.6
    t_r = math.pi * 0.004 * math.sqrt(2000 / g) / (0.1631 * 0.3 + 0.8766)
    assert math.isclose(a.rayleigh_time, t_r, rel_tol=1e-14) and abs(t_r - 3.0961e-4) < 1e-8
    assert a.rayleigh_atom == 1 and a.warnings() == []
    assert a.hertz_time is None  # nothing moves: no impact speed, no Hertz time


def test_hertz_time_of_a_particle_hitting_its_twin():
    r, rho, y, nu, v = 0.005, 2500.0, 5e6, 0.45, 2.0
    a = advise(1e-6, [r], [rho], [0], [y], [nu], speed=[1.0])
    m = 4.0 / 3.0 * math.pi * r ** 3 * rho
    y_eff = y / (2 * (1 - nu * nu))
    t_h = 2.87 * ((m / 2) ** 2 / (r / 2 * y_eff ** 2 * v)) ** 0.2
    assert a.impact_speed == v and math.isclose(a.hertz_time, t_h, rel_tol=1e-12)


def test_warnings_above_20_percent_of_rayleigh_and_for_a_small_skin():
    a = advise(1e-4, [0.004], [2000], [0], [1e7], [0.3], speed=[5.0], skin=0.001, every=1, delay=0)
    assert math.isclose(a.rayleigh_fraction, 1e-4 / 3.0961e-4, rel_tol=1e-4)
    w = a.warnings()
    assert any("32.3 % of the Rayleigh time" in m for m in w)
    # half skin 5e-4 over 5 m/s * 1e-4 s = 5e-4 per check: ratio 1 is the edge; 2 steps between checks
    assert math.isclose(a.skin_ratio, 1.0)
    b = advise(1e-4, [0.004], [2000], [0], [1e7], [0.3], speed=[5.0], skin=0.001, every=2, delay=0)
    assert math.isclose(b.skin_ratio, 0.5) and any("half the neighbour skin" in m for m in b.warnings())


def test_free_fall_over_the_box_sets_the_impact_speed():
    a = advise(1e-6, [0.005], [2500], [0], [5e6], [0.45], speed=[0.0], gravity=9.81, drop_height=0.2)
    assert math.isclose(a.impact_speed, math.sqrt(2 * 9.81 * 0.2)) and a.hertz_time > 0


def test_unknown_materials_give_no_times_but_no_error():
    a = advise(1e-6, [0.005], [2500], [0], None, None)
    assert a.rayleigh_time is None and "no Rayleigh time" in a.line()
    a = advise(1e-6, [0.0], [float("nan")], [0], [5e6], [0.45])
    assert a.rayleigh_time is None


DECK = """units si
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 2 reg
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6 1.e7
fix m2 all property/global poissonsRatio peratomtype 0.45 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.9 0.9 0.9 0.9
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep {dt}
create_atoms 1 single -0.0045 0 0 units box
create_atoms 2 single 0.0045 0 0 units box
set atom 1 diameter 0.01 density 2500 vx 0.5
set atom 2 diameter 0.008 density 2000 vx -0.5
fix integr all nve/sphere
run 10
"""


def test_check_warns_at_the_run_line_when_dt_exceeds_20_percent_of_rayleigh():
    report = analyse("in.dt", text=DECK.format(dt="1e-4"))
    assert report.ok
    warnings = [d for d in report.diagnostics if d.severity == "warning"]
    assert warnings and all(d.span.line == 23 for d in warnings)
    assert "32.3 % of the Rayleigh time 0.0003096 s" in warnings[0].message
    # atom 2 is type 2 (Y = 1e7): the summary names it
    assert report.summary[-1] == ("time step 0.0001 s = 32.3 % of the Rayleigh time 0.0003096 s of the smallest "
                                  "particle (r = 0.004, density 2000, type 2)")
    assert report.summary[-2].startswith("Hertz time ") and "impact speed 1" in report.summary[-2]


def test_check_is_quiet_for_a_safe_time_step():
    report = analyse("in.dt", text=DECK.format(dt="1e-6"))
    assert report.ok and not report.diagnostics


def test_check_uses_a_free_fall_over_the_box_as_impact_speed():
    text = DECK.format(dt="1e-6").replace(" vx 0.5", "").replace(" vx -0.5", "")
    text = text.replace("fix integr all nve/sphere", "fix grav all gravity 9.81 vector 0.0 0.0 -1.0\nfix integr all nve/sphere")
    report = analyse("in.fall", text=text)
    assert report.ok and not report.diagnostics
    # box height 0.2 m along gravity: v = sqrt(2 * 9.81 * 0.2) = 1.98 m/s
    assert report.summary[-2].startswith("Hertz time ") and "at impact speed 1.98 " in report.summary[-2]
