"""Two-body and particle-wall scenarios run both by Debian `liggghts` 3.8 and by the
test driver, compared value by value (x, v, f, ω, τ of every dumped step).

`python tests/physics/liggghts_cases.py [case ...]` prints the max normalised difference
per case (|ours − liggghts| / max |liggghts| of that column over the run).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field

import numpy as np

from pyliggghts.config.contact import CohesionModel, ContactSpec, NormalModel, RollingModel, TangentialModel
from pyliggghts.config.materials import MaterialTable
from pyliggghts.engine.kernels import PairKernel, WallKernel

if __package__:
    from .driver import Bodies, Gravity, Simulation
else:  # run as a script
    from driver import Bodies, Gravity, Simulation

NAMES = {
    "normal": {"hooke": NormalModel.HOOKE, "hertz": NormalModel.HERTZ,
               "hooke/stiffness": NormalModel.HOOKE_STIFFNESS, "hertz/stiffness": NormalModel.HERTZ_STIFFNESS},
    "tangential": {"off": TangentialModel.OFF, "no_history": TangentialModel.NO_HISTORY,
                   "history": TangentialModel.HISTORY},
    "cohesion": {"off": CohesionModel.OFF, "sjkr": CohesionModel.SJKR, "sjkr2": CohesionModel.SJKR2},
    "rolling_friction": {"off": RollingModel.OFF, "cdt": RollingModel.CDT, "epsd": RollingModel.EPSD,
                         "epsd2": RollingModel.EPSD2, "epsd3": RollingModel.EPSD3},
}
FLAGS = {"tangential_damping": "tangential_damping", "limitForce": "limit_force", "ktToKnUser": "kt_to_kn_user",
         "viscous": "viscous", "absolute_damping": "absolute_damping", "tangential_reduce": "tangential_reduce",
         "torsionTorque": "torsion_torque"}


def parse_model(words: str) -> ContactSpec:
    """A 3.x `model ... keyword on|off` string → ContactSpec (test helper, no validation)."""
    tokens = words.split()
    values = {}
    options = {}
    for key, value in zip(tokens[::2], tokens[1::2]):
        if key == "model":
            values["normal"] = NAMES["normal"][value]
        elif key in ("tangential", "cohesion", "rolling_friction"):
            values["rolling" if key == "rolling_friction" else key] = NAMES[key][value]
        elif key in FLAGS:
            options[FLAGS[key]] = value == "on"
    return ContactSpec(**values, **options)


BASE_PROPERTIES = {
    "youngsModulus": ("peratomtype", [5e6, 1e7]),
    "poissonsRatio": ("peratomtype", [0.45, 0.3]),
    "coefficientRestitution": ("peratomtypepair", [0.5, 0.7, 0.7, 0.9]),
    "coefficientFriction": ("peratomtypepair", [0.5, 0.3, 0.3, 0.4]),
    "characteristicVelocity": ("scalar", [1.0]),
    "coefficientRollingFriction": ("peratomtypepair", [0.05, 0.04, 0.04, 0.03]),
    "coefficientRollingViscousDamping": ("peratomtypepair", [0.3, 0.2, 0.2, 0.1]),
    "rollingStiffness": ("scalar", [3.0]),
    "cohesionEnergyDensity": ("peratomtypepair", [300000.0, 200000.0, 200000.0, 100000.0]),
    "kn": ("peratomtypepair", [20000.0, 30000.0, 30000.0, 40000.0]),
    "kt": ("peratomtypepair", [10000.0, 15000.0, 15000.0, 20000.0]),
    "gamman": ("peratomtypepair", [500.0, 400.0, 400.0, 300.0]),
    "gammat": ("peratomtypepair", [250.0, 200.0, 200.0, 150.0]),
    "gamman_abs": ("peratomtypepair", [0.3, 0.25, 0.25, 0.2]),
    "gammat_abs": ("peratomtypepair", [0.15, 0.1, 0.1, 0.05]),
    "FluidViscosity": ("peratomtypepair", [0.001, 0.001, 0.001, 0.001]),
    "CriticalStokes": ("peratomtypepair", [10.0, 8.0, 8.0, 12.0]),
    "MaximumRestitution": ("peratomtypepair", [0.9, 0.85, 0.85, 0.8]),
}


@dataclass
class Atom:
    type: int  # 1-based, as in the deck
    x: tuple
    diameter: float
    density: float
    v: tuple = (0.0, 0.0, 0.0)
    omega: tuple = (0.0, 0.0, 0.0)


@dataclass
class Case:
    name: str
    atoms: list
    pair: str | None = "model hertz tangential history"
    walls: list = field(default_factory=list)  # (model words, "zplane 0.0", extra keywords, type)
    gravity: tuple | None = None  # (g, (dx, dy, dz)); placed before the walls
    properties: dict = field(default_factory=dict)  # overrides of BASE_PROPERTIES
    steps: int = 3000
    dt: float = 1e-6
    every: int = 10
    integrate: tuple | None = None  # 1-based ids in the nve/sphere group (default all)

    def property_table(self) -> dict:
        table = dict(BASE_PROPERTIES)
        table.update(self.properties)
        return table

    def deck(self) -> str:
        lines = [
            "atom_style granular", "atom_modify map array", "boundary f f f", "newton off",
            "communicate single vel yes", "units si",
            "region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box", "create_box 2 reg",
            "neighbor 0.002 bin", "neigh_modify delay 0 every 1 check yes",
        ]
        for k, (name, (style, values)) in enumerate(self.property_table().items()):
            count = " 2" if style == "peratomtypepair" else ""
            lines.append(f"fix p{k} all property/global {name} {style}{count} " + " ".join(repr(float(v)) for v in values))
        if self.pair is not None:
            lines += [f"pair_style gran {self.pair}", "pair_coeff * *"]
        else:
            lines += ["pair_style gran model hertz tangential history", "pair_coeff * *"]
        lines.append(f"timestep {self.dt!r}")
        for a in self.atoms:
            lines.append(f"create_atoms {a.type} single {a.x[0]!r} {a.x[1]!r} {a.x[2]!r} units box")
        for k, a in enumerate(self.atoms):
            lines.append(
                f"set atom {k + 1} diameter {a.diameter!r} density {a.density!r} vx {a.v[0]!r} vy {a.v[1]!r} "
                f"vz {a.v[2]!r} omegax {a.omega[0]!r} omegay {a.omega[1]!r} omegaz {a.omega[2]!r}")
        if self.gravity is not None:
            g, (dx, dy, dz) = self.gravity
            lines.append(f"fix gravi all gravity {g!r} vector {dx!r} {dy!r} {dz!r}")
        for k, (model, geometry, extra, wall_type) in enumerate(self.walls):
            lines.append(f"fix wall{k} all wall/gran {model} primitive type {wall_type} {geometry} {extra}")
        if self.integrate is not None:
            lines.append("group integ id " + " ".join(str(i) for i in self.integrate))
            lines.append("fix integr integ nve/sphere")
        else:
            lines.append("fix integr all nve/sphere")
        columns = "id x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz"
        fmt = "%d" + " %.17g" * 15
        lines.append(f"dump d all custom {self.every} dump.txt {columns}")
        lines.append(f'dump_modify d sort id format "{fmt}"')
        lines.append(f"run {self.steps}")
        return "\n".join(lines) + "\n"

    # ---- our side ----------------------------------------------------------------------
    def materials(self) -> MaterialTable:
        arrays = {}
        for name, (style, values) in self.property_table().items():
            a = np.array(values, dtype=np.float64)
            arrays[name] = a.reshape(2, 2) if style == "peratomtypepair" else (a if style == "peratomtype" else a[0])
        return MaterialTable.from_properties(2, arrays)

    def simulate(self) -> np.ndarray:
        """Our frames: float64[n_frames, n_atoms, 15], like the dump (sorted by id)."""
        mat = self.materials()
        bodies = Bodies.spheres([a.x for a in self.atoms], [a.v for a in self.atoms],
                                [a.omega for a in self.atoms], [a.diameter for a in self.atoms],
                                [a.density for a in self.atoms], [a.type - 1 for a in self.atoms])
        pair = PairKernel(parse_model(self.pair or "model hertz tangential history"), mat)
        fixes = []
        if self.gravity is not None:
            g, direction = self.gravity
            fixes.append(Gravity(g, direction))
        for model, geometry, extra, wall_type in self.walls:
            words = geometry.split()
            geom = (words[0], *map(float, words[1:]))
            shear = None
            extra_words = extra.split()
            if "shear" in extra_words:
                k = extra_words.index("shear")
                shear = ("xyz".index(extra_words[k + 1]), float(extra_words[k + 2]))
                del extra_words[k:k + 3]
            spec = parse_model(model + " " + " ".join(extra_words))
            fixes.append(WallKernel(spec, mat, geom, wall_type - 1, shear))
        integrate = None
        if self.integrate is not None:
            integrate = np.array([k + 1 in self.integrate for k in range(len(self.atoms))])
        sim = Simulation(bodies, self.dt, pair=pair, fixes=fixes, integrate=integrate)
        frames = []
        self.contact_frames = 0  # dumped frames with a contact force on some atom

        def record(s):
            b = s.bodies
            frames.append(np.hstack([b.x, b.v, b.f, b.omega, b.torque]).copy())
            body_force = np.zeros_like(b.f)
            for fix in fixes:
                if isinstance(fix, Gravity):
                    fix.apply(Bodies(b.x, b.v, b.omega, b.radius, b.rmass, b.type_, body_force, None))
            self.contact_frames += bool(np.any(b.f != body_force))

        sim.run(self.steps, self.every, record)
        return np.array(frames)

    # ---- liggghts side -----------------------------------------------------------------
    def reference(self, workdir: str) -> np.ndarray:
        os.makedirs(workdir, exist_ok=True)
        with open(os.path.join(workdir, "in.deck"), "w") as fh:
            fh.write(self.deck())
        subprocess.run(["liggghts", "-in", "in.deck"], cwd=workdir, check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        return read_dump(os.path.join(workdir, "dump.txt"))


def read_dump(path: str) -> np.ndarray:
    frames = []
    with open(path) as fh:
        lines = fh.read().splitlines()
    k = 0
    while k < len(lines):
        if lines[k].startswith("ITEM: NUMBER OF ATOMS"):
            n = int(lines[k + 1])
            k += 2
            while not lines[k].startswith("ITEM: ATOMS"):
                k += 1
            rows = [list(map(float, lines[k + 1 + m].split()[1:])) for m in range(n)]
            frames.append(rows)
            k += 1 + n
        else:
            k += 1
    return np.array(frames)


def normalised_difference(ours: np.ndarray, ref: np.ndarray) -> float:
    if ours.shape != ref.shape:
        return float("inf")
    scale = np.max(np.abs(ref), axis=(0, 1))
    scale[scale == 0.0] = 1.0
    return float(np.max(np.abs(ours - ref) / scale))


def bare(**kw):
    return kw


# ---- the scenarios ---------------------------------------------------------------------
D1, D2 = 0.01, 0.012
OBLIQUE = [Atom(1, (0.0, 0.0, 0.0), D1, 2500.0, (0.5, 0.0, 0.0), (0.0, 0.0, 20.0)),
           Atom(2, (0.0115, 0.002, 0.001), D2, 2000.0, (-0.3, 0.02, 0.0), (5.0, -3.0, 0.0))]


def pair_case(name, model, **kw):
    return Case(name, OBLIQUE, pair=model, **kw)


def wall_atom(**kw):
    base = dict(type=1, x=(0.001, 0.002, 0.0052), diameter=D1, density=2500.0, v=(0.3, 0.1, -0.4),
                omega=(10.0, -5.0, 3.0))
    base.update(kw)
    return Atom(**base)


def wall_case(name, model, geometry="zplane 0.0", extra="", **kw):
    return Case(name, [wall_atom()], pair="model hertz tangential history",
                walls=[(model, geometry, extra, 2)], gravity=(9.81, (0.0, 0.0, -1.0)), **kw)


CASES = {c.name: c for c in [
    pair_case("hertz_history", "model hertz tangential history"),
    pair_case("hertz_tdamp_off", "model hertz tangential history tangential_damping off"),
    pair_case("hertz_limitForce", "model hertz tangential history limitForce on",
              properties={"coefficientRestitution": ("peratomtypepair", [0.1, 0.1, 0.1, 0.1])}),
    pair_case("hooke_history", "model hooke tangential history"),
    pair_case("hooke_ktToKnUser", "model hooke tangential history ktToKnUser on",
              properties={"characteristicVelocity": ("scalar", [0.5])}),
    pair_case("hooke_viscous", "model hooke tangential history viscous on",
              properties={"FluidViscosity": ("peratomtypepair", [1.0, 1.0, 1.0, 1.0])}),
    pair_case("hooke_stiffness", "model hooke/stiffness tangential history"),
    pair_case("hooke_stiffness_absdamp", "model hooke/stiffness tangential history absolute_damping on"),
    pair_case("hertz_stiffness", "model hertz/stiffness tangential history"),
    pair_case("hertz_no_history", "model hertz tangential no_history"),
    pair_case("hertz_tangential_off", "model hertz"),
    pair_case("hertz_sjkr", "model hertz tangential history cohesion sjkr"),
    pair_case("hertz_sjkr2", "model hertz tangential history cohesion sjkr2"),
    pair_case("hertz_sjkr_treduce", "model hertz tangential history cohesion sjkr tangential_reduce on"),
    pair_case("hertz_cdt", "model hertz tangential history rolling_friction cdt"),
    pair_case("hertz_epsd", "model hertz tangential history rolling_friction epsd"),
    pair_case("hertz_epsd2", "model hertz tangential history rolling_friction epsd2"),
    pair_case("hertz_epsd3", "model hertz tangential history rolling_friction epsd3"),
    pair_case("hertz_epsd_torsion", "model hertz tangential history rolling_friction epsd torsionTorque on"),
    pair_case("pair_initial_overlap_epsd", "model hertz tangential history rolling_friction epsd",
              atoms=None) if False else None,
    wall_case("wall_hertz", "model hertz tangential history"),
    wall_case("wall_hooke_cdt", "model hooke tangential history rolling_friction cdt"),
    wall_case("wall_hooke_stiffness_abs", "model hooke/stiffness tangential history",
              extra="absolute_damping on"),
    wall_case("wall_hertz_stiffness", "model hertz/stiffness tangential no_history"),
    wall_case("wall_limit_tdoff", "model hertz tangential history", extra="limitForce on tangential_damping off"),
    wall_case("wall_epsd", "model hertz tangential history rolling_friction epsd"),
    wall_case("wall_epsd2", "model hertz tangential history rolling_friction epsd2"),
    wall_case("wall_epsd3", "model hertz tangential history rolling_friction epsd3"),
    wall_case("wall_sjkr", "model hertz tangential history cohesion sjkr"),
    wall_case("wall_sjkr2", "model hertz tangential history cohesion sjkr2"),
    wall_case("wall_xplane", "model hertz tangential history", geometry="xplane 0.0",
              steps=3000) if False else None,
    wall_case("wall_shear", "model hertz tangential history", extra="shear x 0.2"),
] if c is not None}

# a particle on the inside mantle of a z cylinder and one outside a thin post
CASES["cylinder_inside"] = Case(
    "cylinder_inside", [wall_atom(x=(0.015, 0.002, 0.01), v=(0.4, 0.1, 0.0))], pair="model hertz tangential history",
    walls=[("model hertz tangential history rolling_friction epsd2", "zcylinder 0.02 0.0 0.0", "", 2)],
    gravity=(9.81, (0.0, 0.3, -1.0)), steps=4000)
CASES["cylinder_outside_y"] = Case(
    "cylinder_outside_y", [wall_atom(x=(0.0075, 0.0, 0.003), v=(-0.5, 0.05, -0.1))],
    pair="model hertz tangential history",
    walls=[("model hooke tangential history cohesion sjkr", "ycylinder 0.002 0.001 0.0", "", 2)], steps=4000)
CASES["wall_initial_overlap_epsd"] = Case(
    "wall_initial_overlap_epsd", [wall_atom(x=(0.0, 0.0, 0.0049))], pair="model hertz tangential history",
    walls=[("model hertz tangential history rolling_friction epsd", "zplane 0.0", "", 2)],
    gravity=(9.81, (0.0, 0.0, -1.0)), steps=2000)
CASES["pair_initial_overlap_epsd"] = Case(
    "pair_initial_overlap_epsd",
    [Atom(1, (0.0, 0.0, 0.0), D1, 2500.0, (0.1, 0.0, 0.0), (0.0, 3.0, 20.0)),
     Atom(2, (0.0108, 0.001, 0.0), D2, 2000.0, (-0.1, 0.0, 0.0), (5.0, -3.0, 0.0))],
    pair="model hertz tangential history rolling_friction epsd", steps=2000)
CASES["cylinder_shear_axis"] = Case(
    "cylinder_shear_axis", [wall_atom(x=(0.0152, 0.0, 0.0), v=(0.3, 0.05, 0.0), omega=(0.0, 0.0, 30.0))],
    pair="model hertz tangential history",
    walls=[("model hertz tangential history rolling_friction cdt", "zcylinder 0.02 0.0 0.0", "shear z 0.3", 2)],
    steps=3000)
CASES["cylinder_spin_x"] = Case(  # an x cylinder turning about its axis (shear across it)
    "cylinder_spin_x", [wall_atom(x=(0.003, 0.0101, 0.0143), v=(0.1, 0.2, 0.3), omega=(5.0, 0.0, -8.0))],
    pair="model hertz tangential history",
    walls=[("model hertz tangential history", "xcylinder 0.02 -0.002 0.001", "shear z 2.5", 2)],
    gravity=(9.81, (0.0, 0.6, 0.8)), steps=3000)
CASES["cylinder_spin_z"] = Case(  # the z cylinder, shear along y
    "cylinder_spin_z", [wall_atom(x=(-0.0112, 0.0121, 0.002), v=(-0.2, 0.25, 0.05))],
    pair="model hertz tangential history",
    walls=[("model hertz tangential history", "zcylinder 0.02 0.001 0.0", "shear y -3.0", 2)],
    gravity=(9.81, (-0.6, 0.8, 0.0)), steps=3000)
CASES["cylinder_on_axis_then_plane"] = Case(  # a degenerate on-axis "contact", then a floor
    "cylinder_on_axis_then_plane", [wall_atom(x=(0.0, 0.0, 0.0052), v=(0.0, 0.0, -0.2), omega=(0.0, 0.0, 5.0))],
    pair="model hertz tangential history",
    walls=[("model hertz tangential history rolling_friction epsd2", "zcylinder 0.02 0.0 0.0", "", 2),
           ("model hertz tangential history", "zplane 0.0", "", 2)],
    gravity=(9.81, (0.0, 0.0, -1.0)), steps=3000)
CASES["wall_hooke_viscous"] = Case(
    "wall_hooke_viscous", [wall_atom()], pair="model hertz tangential history",
    walls=[("model hooke tangential history", "zplane 0.0", "viscous on ktToKnUser on", 2)],
    gravity=(9.81, (0.0, 0.0, -1.0)), properties={"FluidViscosity": ("peratomtypepair", [1.0, 1.0, 1.0, 1.0])})
CASES["wall_epsd_torsion_treduce"] = Case(
    "wall_epsd_torsion_treduce", [wall_atom(omega=(10.0, -5.0, 40.0))], pair="model hertz tangential history",
    walls=[("model hertz tangential history cohesion sjkr rolling_friction epsd", "zplane 0.0",
            "torsionTorque on tangential_reduce on", 2)], gravity=(9.81, (0.0, 0.0, -1.0)))
CASES["hooke_no_history"] = pair_case("hooke_no_history", "model hooke tangential no_history")
CASES["hooke_stiffness_tdoff_limit"] = pair_case(
    "hooke_stiffness_tdoff_limit", "model hooke/stiffness tangential history tangential_damping off limitForce on")
CASES["hertz_stiffness_tdoff"] = pair_case("hertz_stiffness_tdoff",
                                           "model hertz/stiffness tangential history tangential_damping off")
CASES["three_bodies_wall_gravity_first"] = Case(
    "three_bodies_wall_gravity_first",
    [Atom(1, (0.0, 0.0, 0.0052), D1, 2500.0, (0.05, 0.0, -0.1), (0.0, 0.0, 0.0)),
     Atom(2, (0.0108, 0.0005, 0.0064), D2, 2000.0, (-0.05, 0.0, -0.1), (0.0, 5.0, 0.0)),
     Atom(1, (0.005, 0.0002, 0.0165), D1, 2500.0, (0.0, 0.0, -0.3), (1.0, 0.0, 0.0))],
    pair="model hertz tangential history rolling_friction epsd2",
    walls=[("model hertz tangential history rolling_friction epsd2", "zplane 0.0", "", 2)],
    gravity=(9.81, (0.0, 0.0, -1.0)), steps=4000)
CASES["wall_xplane"] = Case(
    "wall_xplane", [wall_atom(x=(0.0052, 0.0, 0.0), v=(-0.4, 0.1, 0.2))], pair="model hertz tangential history",
    walls=[("model hertz tangential history", "xplane 0.0", "", 2)], gravity=(9.81, (-1.0, 0.0, -0.3)))


def main(names: list[str]) -> int:
    if shutil.which("liggghts") is None:
        print("liggghts not installed")
        return 1
    root = tempfile.mkdtemp(prefix="h2cases-", dir="/tmp/h2" if os.path.isdir("/tmp/h2") else None)
    worst = 0.0
    for name in names or list(CASES):
        case = CASES[name]
        ref = case.reference(os.path.join(root, name))
        ours = case.simulate()
        diff = normalised_difference(ours, ref)
        worst = max(worst, diff)
        print(f"{name:28s} frames={len(ref):4d} with contact={case.contact_frames:4d}  "
              f"max normalised diff = {diff:.3g}", flush=True)
    print("worst", worst)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
