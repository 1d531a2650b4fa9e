"""10^5-step cases with few particles: a static pile held with each rolling-friction model, a
frictionless elastic gas conserving energy (error falling ~dt^2), and a 1:10 polydisperse bed."""

import math
import random

import numpy as np
import pytest

from .decks import advance, atoms, head, kinetic_energy, max_overlap_ratio, prepare

R = 0.005


def pile(model):
    """Three spheres on a floor (1 % gaps) and one on top, under gravity: settle 10^4 steps, then
    hold 10^5 steps. Returns (KE samples every 1000 steps of the hold, drift in its second half)."""
    c = 2 * R / math.sqrt(3) * 1.02
    rows = [(c * math.cos(a), c * math.sin(a), R, 2 * R, 2500.0, 0.0, 0.0, 0.0) for a in (0.0, 2.0944, 4.18879)]
    rows.append((0.0, 0.0, R + 2 * R * math.sqrt(2.0 / 3.0) * 0.99, 2 * R, 2500.0, 0.0, 0.0, 0.0))
    roll = "" if model is None else f" rolling_friction {model}"
    text = (head(rolling=model, box=(-0.03, 0.03, -0.03, 0.03, -0.001, 0.05)) + atoms(rows) +
            "fix grav all gravity 9.81 vector 0.0 0.0 -1.0\n"
            f"fix floor all wall/gran model hertz tangential history{roll} primitive type 1 zplane 0.0\n"
            "fix integr all nve/sphere\nrun 0\n")
    sim = prepare(text)
    advance(sim, 10000)
    ke = []
    advance(sim, 50000, every=1000, probe=lambda s: ke.append(kinetic_energy(s)))
    x_mid = sim.system.state.x[:4].copy()
    advance(sim, 50000, every=1000, probe=lambda s: ke.append(kinetic_energy(s)))
    drift = float(np.sqrt(((sim.system.state.x[:4] - x_mid) ** 2).sum(axis=1)).max())
    assert sim.system.state.n == 4
    return np.array(ke), drift


@pytest.mark.parametrize("model", ["cdt", "epsd", "epsd2", "epsd3"])
def test_static_pile_holds_for_1e5_steps(model):
    ke, drift = pile(model)
    assert np.isfinite(ke).all() and len(ke) == 100
    assert ke[50:].max() <= ke[:50].max()  # the kinetic energy never grows back
    if model == "cdt":
        # cdt creeps: its constant torque flips direction every step around rest, so the kinetic
        # energy stays on a plateau near 1e-13 J (m g r = 3e-5 J) and the top moves ~10 nm in 0.5 s
        assert 1e-15 < ke[-1] < 1e-12 and drift < 5e-8
    else:
        # the epsd models damp the rolling spring: the pile comes to rest
        assert ke[-1] < 1e-20 and drift < 1e-10


def gas_deck(dt):
    rng = random.Random(3)
    rows = []
    for k in range(8):  # a 2 x 2 x 2 lattice, spacing 0.02 m, in a periodic 0.04 m box
        x, y, z = 0.01 + 0.02 * (k % 2), 0.01 + 0.02 * (k // 2 % 2), 0.01 + 0.02 * (k // 4)
        rows.append((x, y, z, 0.008, 2500.0, *(round(rng.uniform(-1, 1), 4) for _ in range(3))))
    return (head(restitution="1.0", friction="0.0", pair="hertz tangential no_history", boundary="p p p",
                 box=(0, 0.04, 0, 0.04, 0, 0.04), dt=repr(dt)) + atoms(rows) + "fix integr all nve/sphere\nrun 0\n")


def gas_energy(system) -> float:
    """Kinetic + Hertz elastic energy U = 8/15 Y* sqrt(R*) delta^(5/2) (minimum image)."""
    st = system.state
    n = st.n
    x, r = st.x[:n], st.radius[:n]
    box = system.domain.hi - system.domain.lo
    y_star = 5e6 / (2 * (1 - 0.45 ** 2))
    energy = kinetic_energy(system)
    for i in range(n - 1):
        d = x[i + 1:] - x[i]
        d -= box * np.round(d / box)
        delta = r[i] + r[i + 1:] - np.sqrt((d * d).sum(axis=1))
        r_star = r[i] * r[i + 1:] / (r[i] + r[i + 1:])
        touch = delta > 0
        energy += float((8.0 / 15.0 * y_star * np.sqrt(r_star[touch]) * delta[touch] ** 2.5).sum())
    return energy


def test_elastic_gas_conserves_energy_to_1e5_over_1e5_steps_error_falling_with_dt2():
    worst = {}
    for dt in (2e-5, 1e-5, 5e-6):  # the same 0.5 s each; dt = 5e-6 is 10^5 steps
        sim = prepare(gas_deck(dt))
        e0 = gas_energy(sim.system)
        errors = []
        every = int(round(1e-4 / dt))
        stats = advance(sim, int(round(0.5 / dt)), every=every,
                        probe=lambda s: errors.append(abs(gas_energy(s) - e0) / e0))
        assert stats.nsteps == int(round(0.5 / dt)) and sim.system.state.n == 8
        worst[dt] = max(errors)
    assert worst[5e-6] < 1e-5  # measured 6.7e-6 over 10^5 steps
    # halving dt divides the error by ~4-6 (measured 5.6 and 5.3: dt^2.4)
    for big, small in ((2e-5, 1e-5), (1e-5, 5e-6)):
        assert 3.5 < worst[big] / worst[small] < 8.0, worst


def test_polydisperse_bed_1_to_10_settles_without_interpenetration():
    big, small = 0.01, 0.001  # radius ratio 1:10
    rows = [(0.0, 0.0, big, 2 * big, 2500.0, 0.0, 0.0, 0.0)]
    for k in range(12):  # a ring of small spheres just above the big one's top
        a = 2 * math.pi * k / 12
        rows.append((0.004 * math.cos(a), 0.004 * math.sin(a), 2 * big + 0.004, 2 * small, 2500.0, 0.0, 0.0, 0.0))
    text = (head(box=(-0.03, 0.03, -0.03, 0.03, -0.001, 0.05), boundary="p p f", dt="1e-5") + atoms(rows) +
            "fix grav all gravity 9.81 vector 0.0 0.0 -1.0\n"
            "fix floor all wall/gran model hertz tangential history primitive type 1 zplane 0.0\n"
            "fix integr all nve/sphere\nrun 0\n")
    sim = prepare(text)
    worst = []
    advance(sim, 30000, every=100, probe=lambda s: worst.append(max_overlap_ratio(s)))
    st = sim.system.state
    assert st.n == 13
    order = np.argsort(st.tag[: st.n])
    x, r = st.x[: st.n][order], st.radius[: st.n][order]
    d = x[1:] - x[0]
    d[:, :2] -= 0.06 * np.round(d[:, :2] / 0.06)  # periodic in x and y
    centre = np.sqrt((d ** 2).sum(axis=1))
    assert (centre > big + small * 0.95).all()  # no small sphere inside the big one
    assert (x[:, 2] > r * 0.95).all()  # none through the floor
    assert max(worst) < 0.05  # overlaps stay below 5 % of the smaller radius
    # no energy from nowhere: below the potential energy the small spheres had above the floor
    m_small = 4.0 / 3.0 * math.pi * small ** 3 * 2500.0
    assert kinetic_energy(sim.system) < 12 * m_small * 9.81 * (2 * big + 0.004)
