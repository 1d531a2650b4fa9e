"""The chunked, compiled placement equals the plain one-draw-at-a-time loop it replaces
(same candidates, same tries, same generator states), on dense events with existing atoms,
distributed radii, Gaussian velocities and exhausted tries."""

import numpy as np
import pytest

from deckutil import BlockRegion, CylinderRegion, command_from_line
from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.insert import build_fix
from pyliggghts.insert.pack import existing_partners


def plain_event(fix, state, domain, n, maxtry):
    """One event the slow way: every draw in Python, overlap against every partner."""
    o = fix.options
    which, radius, density = fix.distribution.generate(n, o.exact)
    lo = np.maximum(fix.region.bounding_box()[0], domain.lo)
    hi = np.minimum(fix.region.bounding_box()[1], domain.hi)
    xs, rs = existing_partners(state, domain, 2.0 * fix.distribution.max_radius)
    xs, rs = list(xs), list(rs)
    rng, tries, out = fix.region_rng, 0, []
    for r in radius:
        found = None
        while tries < maxtry and found is None:
            while True:
                while True:  # the region generator call
                    p = np.array([lo[k] + rng.uniform() * (hi[k] - lo[k]) for k in range(3)])
                    if fix.region.inside(p[None])[0] and not (
                            o.all_in and fix.region.near_surface(p[None], r)[0]):
                        break
                tries += 1
                border = min(min(abs(p - domain.lo)), min(abs(domain.hi - p))) < r
                if tries >= maxtry or not (o.overlapcheck and border):
                    break
            if tries >= maxtry:
                break
            v = fix.velocity()
            if o.overlapcheck and any(((xo[0] - p[0]) ** 2 + (xo[1] - p[1]) ** 2 + (xo[2] - p[2]) ** 2)
                                      <= (ro + r) ** 2 for xo, ro in zip(xs, rs)):
                continue
            found = (p, v)
        if found is None:
            break
        out.append((found[0], found[1], r))
        xs.append(found[0])
        rs.append(r)
    return out


DECK = [
    "fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.003",
    "fix pts2 all particletemplate/sphere 15485867 atom_type 2 density constant 2600 radius constant 0.006",
    "fix pts3 all particletemplate/sphere 15485917 atom_type 1 density constant 2500 radius constant 0.0045",
    "fix pdd1 all particledistribution/discrete 32452843 3 pts1 0.4 pts2 0.3 pts3 0.3",
]


@pytest.mark.parametrize("region, extra", [
    (BlockRegion("reg", (-0.03, -0.03, 0.0), (0.03, 0.03, 0.04)),
     "maxattempt 4 all_in yes vel gaussian 0 0 -1 0.3 0.3 0.3"),
    (CylinderRegion("reg", 2, 0.0, 0.0, 0.03, 0.0, 0.05), "all_in no vel uniform 0 0 0 1 1 1"),
])
def test_compiled_placement_equals_plain_loop(region, extra):
    def build():
        fixes = {}
        line = f"fix ins all insert/pack seed 49979687 distributiontemplate pdd1 {extra} particles_in_region 300 region reg"
        for text in DECK + [line]:
            cmd = command_from_line(text)
            fixes[cmd.args[0].text] = build_fix(cmd, fixes=fixes, regions={"reg": region})
        return fixes["ins"]

    domain = Domain(np.array([-0.05, -0.05, 0.0]), np.array([0.05, 0.05, 0.1]), (("m", "m"),) * 3)
    old = ParticleState()  # a few existing atoms, partly inside the region
    rng = np.random.default_rng(7)
    old.append(40, tag=np.arange(1, 41), x=rng.uniform([-0.04, -0.04, 0.0], [0.04, 0.04, 0.06], (40, 3)),
               radius=np.full(40, 0.004), rmass=1.0)
    fast, slow = build(), build()
    fast.prepare(domain, 0)
    slow.prepare(domain, 0)
    state = ParticleState()
    state.append(old.n, **{k: getattr(old, k) for k in old.names})
    report = fast.maybe_insert(1, state, domain)
    # the slow twin: same count and MC redo, then the plain loop
    count = int(np.count_nonzero(slow.region.inside(old.x)))
    n = 300 - count
    ratio = count / 300
    maxtry = int(float(n * slow.options.maxattempt) / (1.0 - ratio))
    slow.compute_volume(domain)
    expect = plain_event(slow, old, domain, n, maxtry)
    assert report.requested == n and report.inserted == len(expect) > 20
    assert report.inserted < n  # the tries ran out: the discard path is covered too
    new = slice(old.n, state.n)
    assert np.array_equal(state.x[new], np.array([e[0] for e in expect]))
    assert np.array_equal(state.v[new], np.array([e[1] for e in expect]))
    assert np.array_equal(state.radius[new], np.array([e[2] for e in expect]))
    assert fast.region_rng.get_state() == slow.region_rng.get_state()
    assert fast.rng.get_state() == slow.rng.get_state()
