"""Many-body runs against Debian's `liggghts`: the engine's sort, stencil order, history
carry-over, ghosts and lost atoms must reproduce the binary's dumps bit for bit.

The deck is written from the same numbers the test gives the engine directly (no
interpreter involved), so only the engine is under test here.
"""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

from engine_helpers import sphere_mass
from pyliggghts.config.contact import (CohesionModel, ContactSpec, NormalModel, RollingModel,
                                       TangentialModel)
from pyliggghts.config.materials import MaterialTable
from pyliggghts.engine import loop
from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.engine.fixes import GravityFix, NveSphereFix, WallGranFix
from pyliggghts.engine.system import NeighborSettings, SortSettings, System

pytestmark = [pytest.mark.liggghts,
              pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs liggghts")]

COLUMNS = "id x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz"
PROPS = {
    "youngsModulus": ("peratomtype", [5.0e6, 8.0e6]),
    "poissonsRatio": ("peratomtype", [0.45, 0.3]),
    "coefficientRestitution": ("peratomtypepair", [0.5, 0.6, 0.6, 0.7]),
    "coefficientFriction": ("peratomtypepair", [0.5, 0.3, 0.3, 0.4]),
    "coefficientRollingFriction": ("peratomtypepair", [0.05, 0.04, 0.04, 0.03]),
    "cohesionEnergyDensity": ("peratomtypepair", [30000.0, 20000.0, 20000.0, 10000.0]),
}
PAIR = ("model hertz tangential history cohesion sjkr2 rolling_friction epsd2",
        ContactSpec(NormalModel.HERTZ, TangentialModel.HISTORY, CohesionModel.SJKR2, RollingModel.EPSD2))
WALL_HERTZ = ("model hertz tangential history", ContactSpec(NormalModel.HERTZ, TangentialModel.HISTORY))
WALL_CDT = ("model hertz tangential history rolling_friction cdt",
            ContactSpec(NormalModel.HERTZ, TangentialModel.HISTORY, rolling=RollingModel.CDT))


def _atoms(n, seed, half, zlo, zhi):
    """n spheres (r = 3 or 4 mm) on a jittered cubic grid of pitch 8.5 mm, random v and ω."""
    rng = np.random.default_rng(seed)
    pitch = 0.0085
    axis_xy = np.arange(-half + pitch / 2, half - pitch / 2 + 1e-12, pitch)
    axis_z = np.arange(zlo + pitch / 2, zhi - pitch / 2 + 1e-12, pitch)
    sites = np.array([(a, b, c) for c in axis_z for b in axis_xy for a in axis_xy])
    assert len(sites) >= n, len(sites)
    sites = sites[rng.permutation(len(sites))[:n]]
    x = np.round(sites + rng.uniform(-2e-4, 2e-4, sites.shape), 6)
    r = rng.choice([0.003, 0.004], n)
    v = np.round(rng.normal(0.0, 0.5, (n, 3)), 4)
    om = np.round(rng.normal(0.0, 20.0, (n, 3)), 3)
    types = np.where(r == 0.003, 1, 2)
    return x, r, v, om, types


def _f(value) -> str:
    return repr(float(value))


def _deck(case, x, r, v, om, types, dump):
    lines = ["atom_style granular", "atom_modify map array", f"boundary {case['boundary']}",
             "newton off", "communicate single vel yes", "units si",
             "region reg block {} {} {} {} {} {} units box".format(*np.ravel(list(zip(case['lo'], case['hi'])))),
             "create_box 2 reg", f"neighbor {_f(case['skin'])} bin", "neigh_modify delay 0 every 1 check yes"]
    for k, (name, (style, values)) in enumerate(PROPS.items()):
        extra = "2 " if style == "peratomtypepair" else ""
        lines.append(f"fix p{k} all property/global {name} {style} {extra}" + " ".join(map(_f, values)))
    lines += [f"pair_style gran {PAIR[0]}", "pair_coeff * *", f"timestep {_f(case['dt'])}"]
    for i in range(len(x)):
        lines.append(f"create_atoms {types[i]} single {_f(x[i, 0])} {_f(x[i, 1])} {_f(x[i, 2])} units box")
    for i in range(len(x)):
        lines.append(f"set atom {i + 1} diameter {_f(2 * r[i])} density 2500.0 vx {_f(v[i, 0])} "
                     f"vy {_f(v[i, 1])} vz {_f(v[i, 2])} omegax {_f(om[i, 0])} omegay {_f(om[i, 1])} "
                     f"omegaz {_f(om[i, 2])}")
    lines.append("fix gravi all gravity 9.81 vector 0.0 0.0 -1.0")
    for k, ((model, _), geom, wtype) in enumerate(case["walls"]):
        lines.append(f"fix wall{k} all wall/gran {model} primitive type {wtype} {geom}")
    lines.append("fix integr all nve/sphere")
    fmt = "%d" + " %.17g" * 15
    lines.append(f"dump d all custom {case['every']} {dump} {COLUMNS}")
    lines.append(f'dump_modify d sort id format "{fmt}"')
    for steps, pre in case["runs"]:
        lines.append(f"run {steps}" + ("" if pre else " pre no"))
    return "\n".join(lines) + "\n"


def _read_dump(path, boxes=None):
    frames = {}
    lines = open(path).read().split("\n")
    k = 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            n = int(lines[k + 3])
            rows = [list(map(float, lines[k + 9 + a].split())) for a in range(n)]
            frames.setdefault(step, np.array(rows).reshape(n, 16))
            if boxes is not None:
                boxes.setdefault(step, [lines[k + 5 + a] for a in range(3)])
            k += 9 + n
        else:
            k += 1
    return frames


def _system(case, x, r, v, om, types):
    st = ParticleState()
    n = len(x)
    st.append(n, tag=np.arange(1, n + 1), type=types - 1, mask=1, x=x, v=v, omega=om, radius=r,
              rmass=[sphere_mass(rad, 2500.0) for rad in r], density=2500.0)
    bnd = tuple((b, b) for b in case["boundary"].split())
    arrays = {}
    for name, (style, values) in PROPS.items():
        a = np.array(values, float)
        arrays[name] = a.reshape(2, 2) if style == "peratomtypepair" else a
    mat = MaterialTable.from_properties(2, arrays)
    system = System(units="si", atom_style="granular", state=st,
                    domain=Domain(np.array(case["lo"], float), np.array(case["hi"], float), bnd),
                    n_types=2, pair=PAIR[1], materials=mat, dt=case["dt"],
                    neighbor=NeighborSettings(skin=case["skin"], delay=0, every=1, check=True),
                    sort=SortSettings(every=1000))
    system.fixes.append(GravityFix("gravi", "all", 9.81, (0.0, 0.0, -1.0)))
    for k, ((_, spec), geom, wtype) in enumerate(case["walls"]):
        words = geom.split()
        system.fixes.append(WallGranFix(f"wall{k}", "all", spec, (words[0], *map(float, words[1:])), wtype - 1))
    system.fixes.append(NveSphereFix("integr", "all"))
    return system


def _ours(system, case, boxes=None):
    frames = {}

    def grab(step):
        if step % case["every"] == 0 and step not in frames:
            if boxes is not None:
                lo, hi = system.domain.lo, system.domain.hi
                boxes[step] = [f"{lo[k]:g} {hi[k]:g}" for k in range(3)]
            st = system.state
            o = np.argsort(st.tag)
            frames[step] = np.column_stack([st.tag[o], st.x[o], st.v[o], st.f[o], st.omega[o], st.torque[o]])

    stats = []
    for steps, pre in case["runs"]:
        stats.append(loop.run(system, steps, pre=pre, on_step=grab))
    return frames, stats


CASES = {
    # fill = (half width, top) of the initial grid of particles
    "closed_box": dict(boundary="f f f", lo=(-0.025, -0.025, 0.0), hi=(0.025, 0.025, 0.05), skin=0.001,
                       dt=2e-6, every=250, runs=[(3000, True), (2000, False)], n=110, seed=4,
                       fill=(0.025, 0.05),
                       walls=[(WALL_HERTZ, "zplane 0.0", 1), (WALL_CDT, "xplane -0.025", 2),
                              (WALL_HERTZ, "xplane 0.025", 2), (WALL_CDT, "yplane -0.025", 1),
                              (WALL_HERTZ, "yplane 0.025", 2), (WALL_HERTZ, "zplane 0.05", 1)]),
    "periodic_xy": dict(boundary="p p f", lo=(-0.025, -0.025, 0.0), hi=(0.025, 0.025, 0.05), skin=0.001,
                        dt=2e-6, every=250, runs=[(2500, True), (2500, True)], n=110, seed=9,
                        fill=(0.025, 0.05), walls=[(WALL_HERTZ, "zplane 0.0", 1), (WALL_CDT, "zplane 0.05", 2)]),
    "cylinder_lost": dict(boundary="f f f", lo=(-0.03, -0.03, 0.0), hi=(0.03, 0.03, 0.06), skin=0.0015,
                          dt=2e-6, every=250, runs=[(5000, True)], n=75, seed=12, fill=(0.018, 0.05),
                          walls=[(WALL_HERTZ, "zplane 0.0", 1), (WALL_CDT, "zcylinder 0.028 0.0 0.0", 2)]),
    # shrink-wrapped box: atoms fly out of the initial box through the top and the sides
    "shrink_wrapped": dict(boundary="m m m", lo=(-0.025, -0.025, 0.0), hi=(0.025, 0.025, 0.05), skin=0.001,
                           dt=2e-6, every=250, runs=[(2500, True), (2500, True)], n=110, seed=21,
                           fill=(0.025, 0.05), walls=[(WALL_HERTZ, "zplane 0.0", 1)]),
}


@pytest.mark.parametrize("name", list(CASES))
def test_many_body_run_is_bit_identical_to_liggghts(name, tmp_path):
    case = CASES[name]
    x, r, v, om, types = _atoms(case["n"], case["seed"], case["fill"][0], 0.0, case["fill"][1])
    if name in ("cylinder_lost", "shrink_wrapped"):
        v[:10, 2] += 6.0  # these leave through the open top
    (tmp_path / "in.deck").write_text(_deck(case, x, r, v, om, types, "dump.txt"))
    proc = subprocess.run(["liggghts", "-in", "in.deck", "-log", "log.txt", "-screen", "none"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    ref_boxes, our_boxes = {}, {}
    ref = _read_dump(tmp_path / "dump.txt", ref_boxes)
    ours, stats = _ours(_system(case, x, r, v, om, types), case, our_boxes)
    assert sorted(ref) == sorted(ours)
    assert ref_boxes == our_boxes
    log = (tmp_path / "log.txt").read_text()
    builds = [int(line.split("=")[1]) for line in log.splitlines() if line.startswith("Neighbor list builds")]
    danger = [int(line.split("=")[1]) for line in log.splitlines() if line.startswith("Dangerous builds")]
    assert builds == [s.neighbor_builds for s in stats]
    assert danger == [s.dangerous_builds for s in stats]
    worst = 0.0
    for step in sorted(ref):
        a, b = ref[step], ours[step]
        assert a.shape == b.shape, f"step {step}: {len(a)} vs {len(b)} atoms"
        assert (a[:, 0] == b[:, 0]).all()
        scale = np.maximum(np.abs(a[:, 1:]).max(axis=0), 1e-300)
        worst = max(worst, float((np.abs(a[:, 1:] - b[:, 1:]) / scale).max()))
        if worst > 0:
            pytest.fail(f"{name}: first difference at step {step}, normalised {worst:.3g}")
    assert sum(s.neighbor_builds for s in stats) > 5


def test_negative_control_without_the_spatial_sort_the_dumps_differ(tmp_path):
    """The comparison above is sensitive to the many-body order: switching off the default sort
    (and nothing else) breaks the bit equality within 750 steps."""
    case = dict(CASES["closed_box"], runs=[(1500, True)])
    x, r, v, om, types = _atoms(case["n"], case["seed"], case["fill"][0], 0.0, case["fill"][1])
    (tmp_path / "in.deck").write_text(_deck(case, x, r, v, om, types, "dump.txt"))
    subprocess.run(["liggghts", "-in", "in.deck", "-log", "log.txt", "-screen", "none"], cwd=tmp_path,
                   capture_output=True, timeout=300, check=True)
    ref = _read_dump(tmp_path / "dump.txt")
    system = _system(case, x, r, v, om, types)
    system.sort.every = 0
    ours, _ = _ours(system, case)
    assert any((ref[s] != ours[s]).any() for s in ref)
