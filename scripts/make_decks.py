#!/usr/bin/env python3
"""Write the regression decks inputs/<case>/in.<case> (and the many-body data files).

Every deck is written in LIGGGHTS 3.8 syntax except the `*_2x` cases, which use the seed's
LIGGGHTS 2.x syntax (rejected by 3.8) and name, in their header, the 3.x case whose reference
they must reproduce. Each deck starts with a few `# key: value` header lines that
scripts/make_references.py copies into the case manifest:

    # case: <name>
    # exercises: <what the case tests>
    # tolerance: <max normalised difference>      (1e-12 for exact cases)
    # reference: <3.x case>                       (2.x decks only)

The numbers (positions, velocities, spins, materials) are chosen so that each option's branch
is actually visited (sliding and sticking, clipped forces, limited rolling torque, ...).
Run from the repository root:  python scripts/make_decks.py
"""

from __future__ import annotations

import pathlib
from dataclasses import dataclass, field

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
INPUTS = ROOT / "inputs"

COLUMNS = "id type mass radius x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz"
# one C format for the whole line: ids and types as %d, every float at full precision
LINE_FORMAT = " ".join(["%d", "%d"] + ["%.17g"] * (len(COLUMNS.split()) - 2))
EXACT = 1e-12

# ---------------------------------------------------------------------------------------------
# material blocks (2 types: type 1 particle, type 2 second particle or wall)

HERTZ_MATS = [
    "fix m1 all property/global youngsModulus peratomtype 5.e6 1.e7",
    "fix m2 all property/global poissonsRatio peratomtype 0.45 0.3",
    "fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.7 0.7 0.9",
    "fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.3 0.3 0.4",
]
VC = ["fix m5 all property/global characteristicVelocity scalar 1.0"]
VISCOUS_WEAK = [
    "fix m6 all property/global FluidViscosity peratomtypepair 2 0.001 0.001 0.001 0.001",
    "fix m7 all property/global CriticalStokes peratomtypepair 2 10.0 8.0 8.0 12.0",
    "fix m8 all property/global MaximumRestitution peratomtypepair 2 0.9 0.85 0.85 0.8",
]
VISCOUS_STRONG = [VISCOUS_WEAK[0].replace("0.001 0.001 0.001 0.001", "1.0 1.0 1.0 1.0")] + VISCOUS_WEAK[1:]
STIFF_MATS = [
    "fix m1 all property/global kn peratomtypepair 2 20000.0 30000.0 30000.0 40000.0",
    "fix m2 all property/global kt peratomtypepair 2 10000.0 15000.0 15000.0 20000.0",
    "fix m3 all property/global gamman peratomtypepair 2 500.0 400.0 400.0 300.0",
    "fix m4 all property/global gammat peratomtypepair 2 250.0 200.0 200.0 150.0",
    "fix m5 all property/global coefficientFriction peratomtypepair 2 0.5 0.3 0.3 0.4",
]
STIFF_ABS_MATS = STIFF_MATS[:2] + [
    "fix m3 all property/global gamman_abs peratomtypepair 2 0.3 0.25 0.25 0.2",
    "fix m4 all property/global gammat_abs peratomtypepair 2 0.15 0.1 0.1 0.05",
] + STIFF_MATS[4:]
HERTZ_STIFF_MATS = [  # hertz/stiffness multiplies kn, kt by sqrt(R* delta): larger values
    "fix m1 all property/global kn peratomtypepair 2 1.e6 1.5e6 1.5e6 2.e6",
    "fix m2 all property/global kt peratomtypepair 2 5.e5 7.5e5 7.5e5 1.e6",
    "fix m3 all property/global gamman peratomtypepair 2 5000.0 4000.0 4000.0 3000.0",
    "fix m4 all property/global gammat peratomtypepair 2 2500.0 2000.0 2000.0 1500.0",
    "fix m5 all property/global coefficientFriction peratomtypepair 2 0.5 0.3 0.3 0.4",
]
COHESION = ["fix m9 all property/global cohesionEnergyDensity peratomtypepair 2 300000.0 200000.0 200000.0 100000.0"]
ROLLING = [
    "fix m10 all property/global coefficientRollingFriction peratomtypepair 2 0.05 0.04 0.04 0.03",
    "fix m11 all property/global coefficientRollingViscousDamping peratomtypepair 2 0.3 0.2 0.2 0.1",
    "fix m12 all property/global rollingStiffness scalar 3.0",
]


def with_value(lines: list[str], name: str, values: str) -> list[str]:
    """The material block with the peratomtypepair table of `name` replaced by `values`."""
    out = []
    for line in lines:
        words = line.split()
        if words[4] == name:  # fix ID all property/global NAME peratomtypepair N v11 ...
            line = " ".join(words[:7]) + " " + values
        out.append(line)
    return out


# ---------------------------------------------------------------------------------------------
# atoms of the small scenarios: (type, x, y, z, diameter, density, v, omega)

@dataclass(frozen=True)
class Atom:
    type: int
    pos: tuple
    diameter: float
    density: float
    v: tuple = (0.0, 0.0, 0.0)
    omega: tuple = (0.0, 0.0, 0.0)


HEADON = (
    Atom(1, (-0.005, 0.0, 0.0), 0.01, 2500.0, (0.5, 0.0, 0.0)),
    Atom(2, (0.005, 0.0, 0.0), 0.008, 2000.0, (-0.5, 0.0, 0.0)),
)
OBLIQUE = (
    Atom(1, (-0.0045, -0.002, 0.001), 0.01, 2500.0, (0.5, 0.1, -0.05), (20.0, -30.0, 50.0)),
    Atom(2, (0.0045, 0.002, -0.001), 0.008, 2000.0, (-0.5, -0.05, 0.02), (-10.0, 40.0, 15.0)),
)
SLOW_OBLIQUE = (  # slow enough for cohesion to hold the pair together
    Atom(1, (-0.00455, -0.0003, 0.0), 0.01, 2500.0, (0.05, 0.01, 0.0), (0.0, 0.0, 5.0)),
    Atom(2, (0.00455, 0.0003, 0.0), 0.008, 2000.0, (-0.05, 0.0, 0.005), (2.0, 0.0, 0.0)),
)
SAME_TYPE = (
    Atom(1, (-0.0055, -0.001, 0.0), 0.01, 2500.0, (0.5, 0.0, 0.0), (0.0, 0.0, 20.0)),
    Atom(1, (0.0055, 0.001, 0.0), 0.01, 2500.0, (-0.5, 0.0, 0.0)),
)
OVERLAP = (  # 0.2 mm overlap at step 0, at rest
    Atom(1, (-0.0044, 0.0, 0.0), 0.01, 2500.0, (0.0, 0.0, 0.0), (0.0, 0.0, 10.0)),
    Atom(2, (0.0044, 0.0003, 0.0), 0.008, 2000.0),
)
WALL_DROP = (Atom(1, (0.0, 0.0, 0.0055), 0.01, 2500.0, (0.3, -0.1, -0.5), (10.0, 20.0, -5.0)),)
WALL_SLOW = (Atom(1, (0.0, 0.0, 0.00502), 0.01, 2500.0, (0.05, 0.02, -0.05), (0.0, 5.0, 0.0)),)
WALL_OVERLAP = (Atom(1, (0.0, 0.0, 0.0049), 0.01, 2500.0, (0.1, 0.0, 0.0)),)
WALL_X = (Atom(1, (0.0055, 0.0, 0.0), 0.01, 2500.0, (-0.5, 0.2, 0.1), (0.0, 10.0, -20.0)),)
SLIDE = (Atom(1, (0.0, 0.0, 0.00499), 0.01, 2500.0, (0.1, 0.0, 0.0)),)  # ~ static overlap
THREE = (  # a resting stack: atom 1 on the wall carries atom 2, atom 3 rolls against atom 1
    Atom(1, (0.0, 0.0, 0.00499), 0.01, 2500.0, (0.0, 0.0, 0.0), (0.0, 10.0, 0.0)),
    Atom(2, (0.002694, 0.000898, 0.01352), 0.008, 2000.0, (0.05, 0.0, -0.01)),
    Atom(1, (0.0095, 0.001, 0.00449), 0.009, 2500.0, (-0.05, 0.0, 0.0), (0.0, -5.0, 0.0)),
)
BOUNCE_ON_STATIC = (  # atom 1 falls on atom 2 (not integrated) and bounces several times
    Atom(1, (0.001, 0.0005, 0.009031), 0.01, 2500.0, (0.02, 0.0, -0.05), (0.0, 0.0, 3.0)),
    Atom(2, (0.0, 0.0, 0.0), 0.008, 2000.0),
)
SORT_FLIP = (  # y = 0 is a sort-bin boundary: atom 1 crosses it during the contact, the sort at the
    # first rebuild after step 1000 then puts atom 2 first (the pair's i/j order flips mid-contact)
    Atom(1, (0.00455, -0.0003, 0.0), 0.01, 2500.0, (-0.1, 0.5, 0.0), (0.0, 0.0, 20.0)),
    Atom(2, (-0.00455, 0.0007, 0.0), 0.008, 2000.0, (0.1, 0.5, 0.0), (5.0, 0.0, 0.0)),
)
FREEZE_HIT = (
    Atom(1, (-0.0045, -0.002, 0.0), 0.01, 2500.0, (0.5, 0.05, 0.0), (0.0, 0.0, 20.0)),
    Atom(2, (0.0045, 0.0, 0.0), 0.008, 2000.0),
)
CYL_INSIDE = (Atom(1, (0.014, 0.001, 0.0), 0.01, 2500.0, (1.0, 0.3, 0.05), (0.0, 0.0, 30.0)),)
CYL_OUTSIDE = (Atom(1, (0.0155, 0.002, 0.0), 0.01, 2500.0, (-0.5, 0.0, 0.1), (5.0, 0.0, 0.0)),)
CYL_X = (Atom(1, (0.0, 0.002, 0.014), 0.01, 2500.0, (0.1, 0.2, 1.0)),)
CYL_Y = (Atom(1, (0.011, 0.0, 0.002), 0.01, 2500.0, (1.0, 0.1, 0.2), (0.0, 10.0, 0.0)),)  # axis at z=0.001, x=-0.002
CYL_THREE = (
    Atom(1, (0.0125, 0.001, 0.0052), 0.01, 2500.0, (0.6, 0.2, -0.1), (0.0, 0.0, 10.0)),
    Atom(2, (-0.012, 0.003, 0.0042), 0.008, 2000.0, (-0.5, 0.3, 0.0)),
    Atom(1, (0.0, -0.013, 0.0047), 0.009, 2500.0, (0.1, -0.8, 0.0)),
)


@dataclass
class Deck:
    name: str
    exercises: str
    pair: str = "pair_style gran model hertz tangential history"
    mats: list = field(default_factory=lambda: list(HERTZ_MATS))
    atoms: tuple = HEADON
    fixes: list = field(default_factory=list)   # post-force fixes in deck order (gravity, walls)
    runs: list = field(default_factory=lambda: ["run 3000"])
    dt: str = "1e-06"
    skin: str = "0.002"
    neigh: str = "neigh_modify delay 0 every 1 check yes"
    integrate: str = "fix integr all nve/sphere"
    every: int = 100
    tolerance: float = EXACT
    reference: str | None = None
    groups: list = field(default_factory=list)
    dump_name: str | None = None   # default dump.<name>; a 2.x twin writes its reference's name

    def text(self) -> str:
        out = [f"# case: {self.name}", f"# exercises: {self.exercises}", f"# tolerance: {self.tolerance:g}"]
        if self.reference:
            out.append(f"# reference: {self.reference}")
        out += [
            "",
            "atom_style granular",
            "atom_modify map array",
            "boundary f f f",
            "newton off",
            "communicate single vel yes",
            "units si",
            "",
            "region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box",
            "create_box 2 reg",
            f"neighbor {self.skin} bin",
            self.neigh,
            "",
            *self.mats,
            "",
            self.pair,
            "pair_coeff * *",
            f"timestep {self.dt}",
            "",
        ]
        for k, a in enumerate(self.atoms, start=1):
            out.append(f"create_atoms {a.type} single {a.pos[0]:g} {a.pos[1]:g} {a.pos[2]:g} units box")
        for k, a in enumerate(self.atoms, start=1):
            out.append(
                f"set atom {k} diameter {a.diameter:g} density {a.density:g} "
                f"vx {a.v[0]:g} vy {a.v[1]:g} vz {a.v[2]:g} "
                f"omegax {a.omega[0]:g} omegay {a.omega[1]:g} omegaz {a.omega[2]:g}"
            )
        out.append("")
        out += self.groups
        out += self.fixes
        out.append(self.integrate)
        out += [
            "",
            "thermo 1000",
            "thermo_style custom step atoms ke",
            "thermo_modify lost ignore norm no",
            f"dump d all custom {self.every} dump.{self.dump_name or self.name} {COLUMNS}",
            f'dump_modify d sort id format "{LINE_FORMAT}"',
            "",
            *self.runs,
        ]
        return "\n".join(out) + "\n"


GRAVITY = "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0"
WALL = "fix wall0 all wall/gran model hertz tangential history primitive type 2 zplane 0.0"


def wall(models: str, geometry: str = "zplane 0.0", keywords: str = "", fid: str = "wall0") -> str:
    line = f"fix {fid} all wall/gran model {models} primitive type 2 {geometry}"
    return line + (f" {keywords}" if keywords else "")


def two_body_cases() -> list[Deck]:
    hooke = HERTZ_MATS + VC
    c = [
        Deck("hertz_headon", "hertz + history, head-on collision of unequal spheres (F_n<0 at the end)"),
        Deck("hertz_same_type", "hertz + history, equal spheres of one type, slightly oblique", atoms=SAME_TYPE),
        Deck("hertz_oblique_history", "hertz + history, oblique 3-D collision with spin (stick and slip)",
             atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hertz_oblique_slip", "hertz + history, mu=0.05: sliding branch of the Coulomb limit",
             mats=with_value(HERTZ_MATS, "coefficientFriction", "0.05 0.05 0.05 0.05"), atoms=OBLIQUE,
             runs=["run 4000"]),
        Deck("hertz_tdamp_off", "hertz + history, tangential_damping off",
             pair="pair_style gran model hertz tangential history tangential_damping off", atoms=OBLIQUE,
             runs=["run 4000"]),
        Deck("hertz_limitForce", "hertz + history, limitForce on with e=0.1 (clipped attraction)",
             pair="pair_style gran model hertz tangential history limitForce on",
             mats=with_value(HERTZ_MATS, "coefficientRestitution", "0.1 0.1 0.1 0.1")),
        Deck("hertz_e1", "hertz + history, e=1 (beta=0, no damping)",
             mats=with_value(HERTZ_MATS, "coefficientRestitution", "1.0 1.0 1.0 1.0"), atoms=OBLIQUE,
             runs=["run 4000"]),
        Deck("hooke_history", "hooke + history, characteristicVelocity 1", pair=
             "pair_style gran model hooke tangential history", mats=hooke, atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hooke_ktToKnUser", "hooke + history, ktToKnUser on, characteristicVelocity 0.5",
             pair="pair_style gran model hooke tangential history ktToKnUser on",
             mats=HERTZ_MATS + ["fix m5 all property/global characteristicVelocity scalar 0.5"],
             atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hooke_tdamp_off_limit", "hooke + history, tangential_damping off + limitForce on",
             pair="pair_style gran model hooke tangential history tangential_damping off limitForce on",
             mats=with_value(hooke, "coefficientRestitution", "0.1 0.1 0.1 0.1"), atoms=OBLIQUE,
             runs=["run 4000"]),
        Deck("hooke_viscous", "hooke + history, viscous on, weak (FluidViscosity 1e-3)",
             pair="pair_style gran model hooke tangential history viscous on", mats=hooke + VISCOUS_WEAK,
             atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hooke_viscous_strong", "hooke + history, viscous on, strong (FluidViscosity 1 Pa s)",
             pair="pair_style gran model hooke tangential history viscous on", mats=hooke + VISCOUS_STRONG),
        Deck("hooke_stiffness", "hooke/stiffness + history (kn, kt, gamman, gammat)",
             pair="pair_style gran model hooke/stiffness tangential history", mats=STIFF_MATS,
             atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hooke_stiffness_uniform", "hooke/stiffness + history, one coefficient set for all type pairs",
             pair="pair_style gran model hooke/stiffness tangential history", atoms=OBLIQUE, runs=["run 4000"],
             mats=[f"fix m{k} all property/global {n} peratomtypepair 2 {v} {v} {v} {v}" for k, (n, v) in
                   enumerate([("kn", "20000.0"), ("kt", "10000.0"), ("gamman", "500.0"), ("gammat", "250.0"),
                              ("coefficientFriction", "0.5")], start=1)]),
        Deck("hooke_stiffness_no_history", "hooke/stiffness + tangential no_history",
             pair="pair_style gran model hooke/stiffness tangential no_history", mats=STIFF_MATS,
             atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hooke_stiffness_absdamp", "hooke/stiffness + history, absolute_damping on (gamman_abs, gammat_abs)",
             pair="pair_style gran model hooke/stiffness tangential history absolute_damping on",
             mats=STIFF_ABS_MATS, atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hooke_stiffness_tdoff_limit", "hooke/stiffness, tangential_damping off + limitForce on",
             pair="pair_style gran model hooke/stiffness tangential history tangential_damping off limitForce on",
             mats=STIFF_MATS, atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hertz_stiffness", "hertz/stiffness + history",
             pair="pair_style gran model hertz/stiffness tangential history", mats=HERTZ_STIFF_MATS,
             atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hertz_stiffness_tdoff", "hertz/stiffness + history, tangential_damping off",
             pair="pair_style gran model hertz/stiffness tangential history tangential_damping off",
             mats=HERTZ_STIFF_MATS, atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hertz_no_history", "hertz + tangential no_history (Coulomb-capped viscous friction)",
             pair="pair_style gran model hertz tangential no_history", atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hooke_no_history", "hooke + tangential no_history",
             pair="pair_style gran model hooke tangential no_history", mats=hooke, atoms=OBLIQUE,
             runs=["run 4000"]),
        Deck("hertz_tangential_off", "hertz without a tangential model",
             pair="pair_style gran model hertz", atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hertz_sjkr", "hertz + history + cohesion sjkr (the pair sticks)",
             pair="pair_style gran model hertz tangential history cohesion sjkr", mats=HERTZ_MATS + COHESION,
             atoms=SLOW_OBLIQUE, runs=["run 5000"]),
        Deck("hertz_sjkr2", "hertz + history + cohesion sjkr2",
             pair="pair_style gran model hertz tangential history cohesion sjkr2", mats=HERTZ_MATS + COHESION,
             atoms=SLOW_OBLIQUE, runs=["run 5000"]),
        Deck("hertz_sjkr_treduce", "hertz + history + sjkr + tangential_reduce on (cohesion in the Coulomb limit)",
             pair="pair_style gran model hertz tangential history cohesion sjkr tangential_reduce on",
             mats=HERTZ_MATS + COHESION, atoms=SLOW_OBLIQUE, runs=["run 5000"]),
        Deck("hertz_cdt", "hertz + history + rolling_friction cdt",
             pair="pair_style gran model hertz tangential history rolling_friction cdt",
             mats=HERTZ_MATS + ROLLING, atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hertz_cdt_torsion", "hertz + history + cdt + torsionTorque on",
             pair="pair_style gran model hertz tangential history rolling_friction cdt torsionTorque on",
             mats=HERTZ_MATS + ROLLING, atoms=OBLIQUE, runs=["run 4000"]),
        Deck("hooke_stiff_cdt", "hooke/stiffness + history + rolling_friction cdt",
             pair="pair_style gran model hooke/stiffness tangential history rolling_friction cdt",
             mats=STIFF_MATS + ROLLING, atoms=OBLIQUE, runs=["run 4000"]),
    ]
    for model in ("epsd", "epsd2", "epsd3"):
        c.append(Deck(f"hertz_{model}", f"hertz + history + rolling_friction {model}",
                      pair=f"pair_style gran model hertz tangential history rolling_friction {model}",
                      mats=HERTZ_MATS + ROLLING, atoms=OBLIQUE, runs=["run 4000"]))
    c.append(Deck("hertz_epsd_torsion", "hertz + history + epsd + torsionTorque on",
                  pair="pair_style gran model hertz tangential history rolling_friction epsd torsionTorque on",
                  mats=HERTZ_MATS + ROLLING, atoms=OBLIQUE, runs=["run 4000"]))
    return c


def wall_cases() -> list[Deck]:
    hooke = HERTZ_MATS + VC
    W = dict(atoms=WALL_DROP)
    c = [
        Deck("wall_hertz", "zplane wall, hertz + history, gravity, oblique impact with spin",
             fixes=[GRAVITY, wall("hertz tangential history")], **W),
        Deck("wall_hooke", "zplane wall, hooke + history", mats=hooke,
             fixes=[GRAVITY, wall("hooke tangential history")], **W),
        Deck("wall_hooke_stiffness", "zplane wall, hooke/stiffness + history", mats=STIFF_MATS,
             pair="pair_style gran model hooke/stiffness tangential history",
             fixes=[GRAVITY, wall("hooke/stiffness tangential history")], **W),
        Deck("wall_hooke_stiffness_abs", "zplane wall, hooke/stiffness + absolute_damping on", mats=STIFF_ABS_MATS,
             pair="pair_style gran model hooke/stiffness tangential history absolute_damping on",
             fixes=[GRAVITY, wall("hooke/stiffness tangential history", keywords="absolute_damping on")], **W),
        Deck("wall_hertz_stiffness", "zplane wall, hertz/stiffness + history", mats=HERTZ_STIFF_MATS,
             pair="pair_style gran model hertz/stiffness tangential history",
             fixes=[GRAVITY, wall("hertz/stiffness tangential history")], **W),
        Deck("wall_hertz_limit_tdoff", "zplane wall, hertz, limitForce on + tangential_damping off on the wall",
             mats=with_value(HERTZ_MATS, "coefficientRestitution", "0.1 0.1 0.1 0.1"),
             fixes=[GRAVITY, wall("hertz tangential history", keywords="limitForce on tangential_damping off")], **W),
        Deck("wall_no_history", "zplane wall, hertz + no_history",
             fixes=[GRAVITY, wall("hertz tangential no_history")], **W),
        Deck("wall_hooke_viscous_strong", "zplane wall, hooke viscous on, strong", mats=hooke + VISCOUS_STRONG,
             pair="pair_style gran model hooke tangential history viscous on",
             fixes=[GRAVITY, wall("hooke tangential history", keywords="viscous on")], **W),
        Deck("wall_sjkr", "zplane wall, hertz + sjkr (sticks to the wall)", mats=HERTZ_MATS + COHESION,
             pair="pair_style gran model hertz tangential history cohesion sjkr",
             fixes=[GRAVITY, wall("hertz tangential history cohesion sjkr")], atoms=WALL_SLOW),
        Deck("wall_sjkr2", "zplane wall, hertz + sjkr2", mats=HERTZ_MATS + COHESION,
             pair="pair_style gran model hertz tangential history cohesion sjkr2",
             fixes=[GRAVITY, wall("hertz tangential history cohesion sjkr2")], atoms=WALL_SLOW),
        Deck("wall_xplane_hertz", "xplane wall, hertz + history, tilted gravity", atoms=WALL_X,
             fixes=["fix gravi all gravity 9.81 vector -1.0 0.3 -0.5", wall("hertz tangential history", "xplane 0.0")]),
        Deck("wall_initial_overlap", "particle overlapping the wall at step 0 (setup forces)",
             atoms=WALL_OVERLAP, fixes=[GRAVITY, wall("hertz tangential history")]),
        Deck("wall_two_runs_pre_yes", "wall contact split over run 1300 + run 1700 (new setup during contact)",
             fixes=[GRAVITY, wall("hertz tangential history")], runs=["run 1300", "run 1700"], **W),
        Deck("wall_keywords_not_inherited", "pair keywords (limitForce, tangential_damping off) not copied to the wall",
             pair="pair_style gran model hertz tangential history tangential_damping off limitForce on",
             mats=with_value(HERTZ_MATS, "coefficientRestitution", "0.1 0.1 0.1 0.1"),
             fixes=[GRAVITY, wall("hertz tangential history")], **W),
        Deck("wall_model_differs_from_pair", "pair hertz, wall hooke + cdt", mats=hooke + ROLLING,
             fixes=[GRAVITY, wall("hooke tangential history rolling_friction cdt")], **W),
        Deck("wall_dump_series", "as wall_hertz, dumped as a `*` series (one file per dumped step)",
             fixes=[GRAVITY, wall("hertz tangential history")], every=500, dump_name="wall_series.*", **W),
        Deck("wall_shear", "moving zplane wall (shear x 0.5) drags a resting sphere",
             atoms=(Atom(1, (0.0, 0.0, 0.00499), 0.01, 2500.0),), dt="2e-06",
             fixes=[GRAVITY, wall("hertz tangential history", keywords="shear x 0.5")]),
    ]
    for model in ("cdt", "epsd", "epsd2", "epsd3"):
        c.append(Deck(f"wall_{model}", f"zplane wall, hertz + history + rolling_friction {model}",
                      mats=HERTZ_MATS + ROLLING, atoms=WALL_DROP,
                      pair=f"pair_style gran model hertz tangential history rolling_friction {model}",
                      fixes=[GRAVITY, wall(f"hertz tangential history rolling_friction {model}")]))
    for model in ("off", "cdt", "epsd2"):
        roll = "" if model == "off" else f" rolling_friction {model}"
        c.append(Deck(f"wall_slide_roll_{model}", f"slide-to-roll transition on a zplane wall, rolling {model}",
                      mats=HERTZ_MATS + ROLLING, atoms=SLIDE, dt="4e-06", runs=["run 5000"], every=250,
                      pair=f"pair_style gran model hertz tangential history{roll}",
                      fixes=[GRAVITY, wall(f"hertz tangential history{roll}")]))
    return c


def cylinder_cases() -> list[Deck]:
    tilted = "fix gravi all gravity 9.81 vector 0.3 -0.2 -1.0"
    return [
        Deck("cyl_inside_z", "inside a zcylinder wall (R 0.02), hertz + history, tilted gravity",
             atoms=CYL_INSIDE, fixes=[tilted, wall("hertz tangential history", "zcylinder 0.02 0.0 0.0")]),
        Deck("cyl_outside_z", "outside a zcylinder post (R 0.01), hertz + history",
             atoms=CYL_OUTSIDE, fixes=[wall("hertz tangential history", "zcylinder 0.01 0.0 0.0")]),
        Deck("cyl_x", "inside an xcylinder (c1 = y, c2 = z centre), hooke + history", mats=HERTZ_MATS + VC,
             atoms=CYL_X, fixes=[tilted, wall("hooke tangential history", "xcylinder 0.02 0.0 0.0")]),
        Deck("cyl_y", "inside a ycylinder (c1 = z centre 0.001, c2 = x centre -0.002), hertz + epsd2",
             mats=HERTZ_MATS + ROLLING, atoms=CYL_Y,
             fixes=[tilted, wall("hertz tangential history rolling_friction epsd2", "ycylinder 0.02 0.001 -0.002")]),
        Deck("cyl_three", "3 spheres on a zplane inside a zcylinder and outside a post, epsd2, tilted gravity",
             mats=HERTZ_MATS + ROLLING, atoms=CYL_THREE, dt="2e-06", runs=["run 5000"],
             pair="pair_style gran model hertz tangential history rolling_friction epsd2",
             fixes=[tilted, wall("hertz tangential history rolling_friction epsd2"),
                    wall("hertz tangential history", "zcylinder 0.018 0.0 0.0", fid="wall1"),
                    wall("hertz tangential history", "zcylinder 0.004 0.0 0.0", fid="wall2")]),
    ]


def history_and_run_cases() -> list[Deck]:
    return [
        Deck("history_bigskin_norebuild", "repeated bounces on a static sphere, skin 0.05 (no rebuild: history kept)",
             atoms=BOUNCE_ON_STATIC, skin="0.05", dt="5e-06", runs=["run 5000"], every=250,
             groups=["group integ id 1"], integrate="fix integr integ nve/sphere", fixes=[GRAVITY]),
        Deck("history_smallskin_bounce", "repeated bounces on a static sphere, skin 2e-4: rebuilds while apart "
             "drop the history before the next contact",
             atoms=BOUNCE_ON_STATIC, skin="0.0002", dt="5e-06", runs=["run 5000"], every=250,
             groups=["group integ id 1"], integrate="fix integr integ nve/sphere", fixes=[GRAVITY]),
        Deck("history_sort_flip", "oblique contact across a sort that swaps the pair's local order "
             "(history of i/j stored negated), hertz + history + epsd, skin 5e-4",
             atoms=SORT_FLIP, skin="0.0005", mats=HERTZ_MATS + ROLLING, runs=["run 3000"],
             pair="pair_style gran model hertz tangential history rolling_friction epsd"),
        # contact 1 is steps 357-942, contact 2 starts at 3066 (see history_bigskin_norebuild)
        Deck("history_rebuild_at_recontact", "forced rebuild (every 3066 check no) exactly at the re-contact "
             "step: the pair's contact flag is still set from contact 1, so its frozen history is saved and "
             "restored (the pair overlaps at the rebuild)",
             atoms=BOUNCE_ON_STATIC, skin="0.05", dt="5e-06", runs=["run 5000"], every=250,
             neigh="neigh_modify delay 0 every 3066 check no",
             groups=["group integ id 1"], integrate="fix integr integ nve/sphere", fixes=[GRAVITY]),
        Deck("history_rebuild_while_apart", "forced rebuild (every 3000 check no) between the two contacts: "
             "the history is dropped and contact 2 starts from zero",
             atoms=BOUNCE_ON_STATIC, skin="0.05", dt="5e-06", runs=["run 5000"], every=250,
             neigh="neigh_modify delay 0 every 3000 check no",
             groups=["group integ id 1"], integrate="fix integr integ nve/sphere", fixes=[GRAVITY]),
        Deck("history_smallskin_rebuilds", "oblique collision with skin 1e-4 (rebuilds during contact)",
             atoms=OBLIQUE, skin="0.0001", runs=["run 4000"]),
        Deck("history_smallskin_delay9_every3", "skin 1e-4 with neigh_modify delay 9 every 3",
             atoms=OBLIQUE, skin="0.0001", neigh="neigh_modify delay 9 every 3 check yes", runs=["run 4000"]),
        # the order of gravity and wall forces changes f at ~1e-14: only a bit-exact check sees it
        Deck("three_particles_wall", "3 spheres + zplane wall + gravity, hertz + history + epsd",
             mats=HERTZ_MATS + ROLLING, atoms=THREE, dt="2e-06", runs=["run 5000"], tolerance=0.0,
             pair="pair_style gran model hertz tangential history rolling_friction epsd",
             fixes=[GRAVITY, wall("hertz tangential history rolling_friction epsd")]),
        Deck("three_particles_wall_before_gravity", "as three_particles_wall, wall fix defined before gravity "
             "(post-force fixes add in deck order)",
             mats=HERTZ_MATS + ROLLING, atoms=THREE, dt="2e-06", runs=["run 5000"], tolerance=0.0,
             pair="pair_style gran model hertz tangential history rolling_friction epsd",
             fixes=[wall("hertz tangential history rolling_friction epsd"), GRAVITY]),
        Deck("pair_initial_overlap", "pair overlapping at step 0 (setup forces without history update)",
             atoms=OVERLAP),
        Deck("two_runs_pre_yes", "oblique collision split into run 1300 + run 2700 (new setup during contact)",
             atoms=OBLIQUE, runs=["run 1300", "run 2700"]),
        Deck("two_runs_pre_no", "run 1300 + run 2700 pre no (identical to one run)",
             atoms=OBLIQUE, runs=["run 1300", "run 2700 pre no"]),
        Deck("freeze", "fix freeze on the struck sphere (m_eff = partner mass)", atoms=FREEZE_HIT,
             groups=["group frozen id 2"], fixes=["fix fr frozen freeze"]),
    ]


VTK_FORM_DUMPS = """dump vp all custom/vtk 1000 vtp_*.vtp id type x y z vx vy vz fx fy fz omegax omegay omegaz radius mass
dump vu all custom/vtk 1000 vtu_*.vtu id type x y z vx vy vz radius ix iy iz
dump_modify vu binary yes
dump pp all custom/vtk 1000 pvtp_*.pvtp id x y z vx vy vz tqx tqy tqz radius
dump_modify pp compressor zlib
dump pu all custom/vtk 1000 pvtu_*.pvtu id type x y z fx fy fz density
dump lb all custom/vtk 1000 legacy_*.vtk id type x y z vx vy vz radius
dump_modify lb binary yes
dump vm all custom/vtm 1000 vtm_*.vtm particle_properties id type x y z vx vy vz radius
dump_modify vm binary yes
"""


def vtk_forms_deck() -> str:
    """A resting stack on a wall dumped in every form 3.8's dump custom/vtk writes (compared byte for byte)."""
    deck = Deck("vtk_forms", "three_particles_wall dumped as .vtp (ASCII), .vtu (binary), .pvtp (zlib), "
                "the .pvtu summary + piece (ASCII), binary legacy .vtk, each with its bounding box, and a "
                "custom/vtm multiblock (binary)",
                atoms=THREE, fixes=[GRAVITY, WALL], runs=["run 2000"], every=1000).text()
    return deck.replace("\nrun 2000\n", "\n" + VTK_FORM_DUMPS + "\nrun 2000\n")


def legacy_cases(by_name: dict[str, Deck]) -> list[Deck]:
    """2.x-syntax twins of 3.x cases: same deck except the style lines."""
    def twin(ref: str, pair: str, fixes: list | None = None, what: str = "", mats: list | None = None,
             name: str | None = None) -> Deck:
        base = by_name[ref]
        return Deck(name or f"{ref}_2x", f"2.x syntax ({what or pair}) must reproduce the 3.8 case {ref}",
                    pair=pair, mats=base.mats if mats is None else mats, atoms=base.atoms, fixes=fixes if fixes is not None else base.fixes,
                    runs=base.runs, dt=base.dt, skin=base.skin, neigh=base.neigh, integrate=base.integrate,
                    every=base.every, reference=ref, groups=base.groups, dump_name=ref)
    return [
        twin("hertz_headon", "pair_style gran/hertz/history"),
        twin("hertz_tdamp_off", "pair_style gran/hertz/history tangential_damping off"),
        twin("hooke_history", "pair_style gran/hooke/history"),
        twin("hooke_no_history", "pair_style gran/hooke"),
        twin("hooke_viscous", "pair_style gran/hooke/history viscous stokes"),
        twin("hooke_stiffness", "pair_style gran/hooke/history/stiffness"),
        twin("hooke_stiffness_absdamp", "pair_style gran/hooke/history/stiffness absolute_damping on"),
        twin("hertz_stiffness", "pair_style gran/hertz/history/stiffness"),
        twin("hertz_cdt", "pair_style gran/hertz/history rolling_friction cdt"),
        twin("hertz_epsd2", "pair_style gran/hertz/history rolling_friction epsd2"),
        twin("wall_hertz", "pair_style gran/hertz/history",
             [GRAVITY, "fix wall0 all wall/gran/hertz/history primitive type 2 zplane 0.0"],
             "gran/hertz/history, wall/gran/hertz/history"),
        twin("wall_cdt", "pair_style gran/hertz/history rolling_friction cdt",
             [GRAVITY, "fix wall0 all wall/gran/hertz/history primitive type 2 zplane 0.0 rolling_friction cdt"],
             "wall/gran/hertz/history ... rolling_friction cdt"),
        twin("hertz_oblique_history", "pair_style gran/hertz/history rolling_friction off cohesion off "
             "tangential_damping on absolute_damping off"),
        twin("hertz_sjkr", "pair_style gran/hertz/history cohesion sjkr"),
        twin("hooke_stiffness_no_history", "pair_style gran/hooke/stiffness"),
        twin("hooke_history", "pair_style gran/hooke/history viscous off tangential_damping on",
             name="hooke_history_viscous_off_2x"),
        twin("hertz_sjkr2", "pair_style gran/hertz/history cohesion sjkr2"),
        twin("hertz_epsd", "pair_style gran/hertz/history rolling_friction epsd"),
        twin("wall_sjkr", "pair_style gran/hertz/history cohesion sjkr",
             [GRAVITY, "fix wall0 all wall/gran/hertz/history primitive type 2 zplane 0.0 cohesion sjkr"],
             "wall/gran/hertz/history ... cohesion sjkr"),
        twin("wall_hooke_stiffness", "pair_style gran/hooke/history/stiffness",
             [GRAVITY, "fix wall0 all wall/gran/hooke/history/stiffness primitive type 2 zplane 0.0"],
             "gran/hooke/history/stiffness, wall/gran/hooke/history/stiffness"),
        # LAMMPS positional form Kn Kt gamma_n gamma_t xmu dampflag: the stiffness model with the
        # same coefficients for every type pair, so no kn/kt/gamman/gammat/friction properties
        twin("hooke_stiffness_uniform", "pair_style gran/hooke/history 20000.0 10000.0 500.0 250.0 0.5 1",
             what="LAMMPS positional gran/hooke/history Kn Kt gamma_n gamma_t xmu dampflag", mats=[],
             name="hooke_stiffness_positional_2x"),
    ]


# ---------------------------------------------------------------------------------------------
# many-body decks (read_data)

def lattice_packing(rng, n, lo, hi, dmax, diameters):
    """n non-overlapping sphere centres: a jittered cubic lattice of pitch > dmax, shuffled."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    pitch = dmax * 1.05
    counts = np.floor((hi - lo) / pitch).astype(int)
    grid = np.stack(np.meshgrid(*[np.arange(k) for k in counts], indexing="ij"), -1).reshape(-1, 3)
    if len(grid) < n:
        raise SystemExit(f"lattice too small: {len(grid)} < {n}")
    sites = grid[rng.permutation(len(grid))[:n]]
    slack = (pitch - diameters[:, None]) / 2.0           # jitter keeps every pair apart
    centres = lo + pitch / 2 + sites * pitch + rng.uniform(-1, 1, (n, 3)) * slack * 0.9
    d = centres[:, None, :] - centres[None, :, :]
    dist = np.sqrt((d * d).sum(-1)) + np.eye(n)
    assert (dist > (diameters[:, None] + diameters[None, :]) / 2).all()
    return centres


def write_data(path, rng, n, n_types, box, fill_lo, fill_hi, diam_by_type, dens_by_type, vscale, vz=0.0):
    """A read_data file; particle types 1..len(diam_by_type), n_types declared (walls may use the rest)."""
    types = rng.integers(1, len(diam_by_type) + 1, n)
    diameters = np.array([diam_by_type[t - 1] for t in types])
    centres = lattice_packing(rng, n, fill_lo, fill_hi, max(diam_by_type), diameters)
    v = rng.normal(0.0, vscale, (n, 3))
    v[:, 2] += vz
    w = rng.normal(0.0, 20.0, (n, 3))
    lines = [f"LIGGGHTS data file written by scripts/make_decks.py (numpy seeded)", "",
             f"{n} atoms", f"{n_types} atom types", "",
             f"{box[0]} {box[1]} xlo xhi", f"{box[2]} {box[3]} ylo yhi", f"{box[4]} {box[5]} zlo zhi",
             "", "Atoms", ""]
    for k in range(n):
        x, y, z = centres[k]
        lines.append(f"{k + 1} {types[k]} {float(diameters[k])!r} {float(dens_by_type[types[k] - 1])!r} {x:.17g} {y:.17g} {z:.17g}")
    lines += ["", "Velocities", ""]
    for k in range(n):
        lines.append(f"{k + 1} " + " ".join(f"{q:.17g}" for q in (*v[k], *w[k])))
    path.write_text("\n".join(lines) + "\n")


def many_body_deck(name, exercises, data, n_types, boundary, mats, pair, walls, dt, steps, every,
                   skin="0.0005", extra=()):
    out = [f"# case: {name}", f"# exercises: {exercises}", f"# tolerance: {EXACT:g}", "",
           "atom_style granular", "atom_modify map array", f"boundary {boundary}", "newton off",
           "communicate single vel yes", "units si", "",
           f"read_data {data}", "", f"neighbor {skin} bin", "neigh_modify delay 0 every 1 check yes", "",
           *mats, "", pair, "pair_coeff * *", f"timestep {dt}", "",
           "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0", *walls, *extra,
           "fix integr all nve/sphere", "",
           "thermo 1000", "thermo_style custom step atoms ke", "thermo_modify lost ignore norm no",
           f"dump d all custom {every} dump.{name} {COLUMNS}",
           f'dump_modify d sort id format "{LINE_FORMAT}"', "", f"run {steps}"]
    return "\n".join(out) + "\n"


def three_type_mats(extra=()):
    return [
        "fix m1 all property/global youngsModulus peratomtype 5.e6 1.e7 2.e7",
        "fix m2 all property/global poissonsRatio peratomtype 0.45 0.3 0.25",
        "fix m3 all property/global coefficientRestitution peratomtypepair 3 0.5 0.6 0.7 0.6 0.8 0.75 0.7 0.75 0.9",
        "fix m4 all property/global coefficientFriction peratomtypepair 3 0.5 0.4 0.3 0.4 0.3 0.35 0.3 0.35 0.2",
        *extra,
    ]


def box_walls(models_by_wall, lo, hi):
    """Six plane walls on the box faces, wall material type 3; models_by_wall: 6 model strings."""
    geoms = [f"xplane {lo[0]}", f"xplane {hi[0]}", f"yplane {lo[1]}", f"yplane {hi[1]}",
             f"zplane {lo[2]}", f"zplane {hi[2]}"]
    return [f"fix w{k} all wall/gran model {m} primitive type 3 {g}" for k, (m, g) in
            enumerate(zip(models_by_wall, geoms))]


def many_body_cases(inputs: pathlib.Path) -> dict[str, str]:
    decks = {}
    rng = np.random.default_rng(20261213)
    lo, hi = (-0.02, -0.02, 0.0), (0.02, 0.02, 0.04)
    box = (-0.02, 0.02, -0.02, 0.02, 0.0, 0.04)

    # A: 3 types, hertz + history + sjkr2 + epsd2, six walls with different models
    d = inputs / "many_hertz_sjkr2_epsd2"
    d.mkdir(parents=True, exist_ok=True)
    write_data(d / "data.many_hertz_sjkr2_epsd2", rng, 300, 3, box, lo, hi, (0.004, 0.005, 0.003),
               (2500.0, 2000.0, 3000.0), 0.3)
    rolling3 = [
        "fix m5 all property/global cohesionEnergyDensity peratomtypepair 3 20000.0 15000.0 10000.0 15000.0 "
        "10000.0 5000.0 10000.0 5000.0 0.0",
        "fix m6 all property/global coefficientRollingFriction peratomtypepair 3 0.05 0.04 0.03 0.04 0.03 0.02 "
        "0.03 0.02 0.01",
        "fix m7 all property/global coefficientRollingViscousDamping peratomtypepair 3 0.3 0.2 0.1 0.2 0.1 0.1 "
        "0.1 0.1 0.1",
    ]
    decks["many_hertz_sjkr2_epsd2"] = many_body_deck(
        "many_hertz_sjkr2_epsd2", "300 spheres, 3 types, hertz + history + sjkr2 + epsd2, six walls "
        "(hertz/epsd2, hertz, hertz/no_history, hertz/cdt, hertz/sjkr2, hertz), gravity, sorts and rebuilds",
        "data.many_hertz_sjkr2_epsd2", 3, "f f f", three_type_mats(rolling3),
        "pair_style gran model hertz tangential history cohesion sjkr2 rolling_friction epsd2",
        box_walls(["hertz tangential history rolling_friction epsd2", "hertz tangential history",
                   "hertz tangential no_history", "hertz tangential history rolling_friction cdt",
                   "hertz tangential history cohesion sjkr2", "hertz tangential history"], lo, hi),
        "5e-06", 5000, 500)

    # B: 2 types + wall type 3, hooke/stiffness + absolute damping + cdt
    d = inputs / "many_hooke_stiff_cdt"
    d.mkdir(parents=True, exist_ok=True)
    write_data(d / "data.many_hooke_stiff_cdt", rng, 400, 3, box, lo, hi, (0.004, 0.0035), (2500.0, 2600.0),
               0.4)
    stiff3 = [
        "fix m1 all property/global kn peratomtypepair 3 20000.0 25000.0 30000.0 25000.0 30000.0 35000.0 "
        "30000.0 35000.0 40000.0",
        "fix m2 all property/global kt peratomtypepair 3 10000.0 12000.0 15000.0 12000.0 15000.0 17000.0 "
        "15000.0 17000.0 20000.0",
        "fix m3 all property/global gamman_abs peratomtypepair 3 0.3 0.25 0.2 0.25 0.2 0.2 0.2 0.2 0.2",
        "fix m4 all property/global gammat_abs peratomtypepair 3 0.15 0.1 0.1 0.1 0.1 0.1 0.1 0.1 0.05",
        "fix m5 all property/global coefficientFriction peratomtypepair 3 0.5 0.4 0.3 0.4 0.3 0.35 0.3 0.35 0.2",
        "fix m6 all property/global coefficientRollingFriction peratomtypepair 3 0.05 0.04 0.03 0.04 0.03 0.02 "
        "0.03 0.02 0.01",
    ]
    stiff_model = "hooke/stiffness tangential history rolling_friction cdt"
    decks["many_hooke_stiff_cdt"] = many_body_deck(
        "many_hooke_stiff_cdt", "400 spheres, 2 types, hooke/stiffness + absolute_damping + history + cdt, "
        "six walls of wall type 3, gravity",
        "data.many_hooke_stiff_cdt", 3, "f f f", stiff3,
        f"pair_style gran model {stiff_model} absolute_damping on",
        [w + " absolute_damping on" for w in box_walls([stiff_model] * 6, lo, hi)], "5e-06", 5000, 500)

    # C: periodic in x and y
    d = inputs / "many_periodic"
    d.mkdir(parents=True, exist_ok=True)
    write_data(d / "data.many_periodic", rng, 300, 3, box, (-0.02, -0.02, 0.0), (0.02, 0.02, 0.04),
               (0.004, 0.005), (2500.0, 2000.0), 0.3)
    per_mats = three_type_mats([
        "fix m5 all property/global cohesionEnergyDensity peratomtypepair 3 20000.0 15000.0 10000.0 15000.0 "
        "10000.0 5000.0 10000.0 5000.0 0.0",
        "fix m6 all property/global coefficientRollingFriction peratomtypepair 3 0.05 0.04 0.03 0.04 0.03 0.02 "
        "0.03 0.02 0.01",
    ])
    decks["many_periodic"] = many_body_deck(
        "many_periodic", "300 spheres, boundary p p f (ghost pairs from both sides), hertz + history + sjkr + "
        "cdt, two zplane walls, gravity",
        "data.many_periodic", 3, "p p f", per_mats,
        "pair_style gran model hertz tangential history cohesion sjkr rolling_friction cdt",
        ["fix w0 all wall/gran model hertz tangential history primitive type 3 zplane 0.0",
         "fix w1 all wall/gran model hertz tangential history primitive type 3 zplane 0.04"],
        "5e-06", 5000, 500)

    # D: cylinder wall, open bottom: atoms fall out of the box and are lost
    d = inputs / "many_cylinder_lost"
    d.mkdir(parents=True, exist_ok=True)
    write_data(d / "data.many_cylinder_lost", rng, 200, 3, (-0.02, 0.02, -0.02, 0.02, -0.01, 0.04),
               (-0.011, -0.011, 0.0), (0.011, 0.011, 0.04), (0.004, 0.003), (2500.0, 2000.0), 0.2, vz=-1.5)
    decks["many_cylinder_lost"] = many_body_deck(
        "many_cylinder_lost", "200 spheres inside a zcylinder wall with an open bottom: atoms leave the box "
        "and are deleted (lost ignore), hooke + history + epsd",
        "data.many_cylinder_lost", 3, "f f f", three_type_mats([
            "fix m5 all property/global characteristicVelocity scalar 1.0",
            "fix m6 all property/global coefficientRollingFriction peratomtypepair 3 0.05 0.04 0.03 0.04 0.03 "
            "0.02 0.03 0.02 0.01",
            "fix m7 all property/global coefficientRollingViscousDamping peratomtypepair 3 0.3 0.2 0.1 0.2 0.1 "
            "0.1 0.1 0.1 0.1"]),
        "pair_style gran model hooke tangential history rolling_friction epsd",
        ["fix w0 all wall/gran model hooke tangential history rolling_friction epsd primitive type 3 "
         "zcylinder 0.018 0.0 0.0"],
        "5e-06", 5000, 250)
    # E: many options at once (limitForce, tangential_reduce, torsionTorque, epsd3), mixed wall models
    d = inputs / "many_mixed_options"
    d.mkdir(parents=True, exist_ok=True)
    write_data(d / "data.many_mixed_options", rng, 150, 3, (-0.015, 0.015, -0.015, 0.015, 0.0, 0.04),
               (-0.015, -0.015, 0.0), (0.015, 0.015, 0.04), (0.004, 0.005, 0.003), (2500.0, 2000.0, 3000.0), 0.4)
    mixed_mats = three_type_mats([
        "fix m5 all property/global cohesionEnergyDensity peratomtypepair 3 20000.0 15000.0 10000.0 15000.0 "
        "10000.0 5000.0 10000.0 5000.0 0.0",
        "fix m6 all property/global coefficientRollingFriction peratomtypepair 3 0.05 0.04 0.03 0.04 0.03 0.02 "
        "0.03 0.02 0.01",
        "fix m7 all property/global coefficientRollingViscousDamping peratomtypepair 3 0.3 0.2 0.1 0.2 0.1 0.1 "
        "0.1 0.1 0.1",
        "fix m8 all property/global rollingStiffness scalar 3.0",
        "fix m9 all property/global characteristicVelocity scalar 1.0",
    ])
    lo3, hi3 = (-0.015, -0.015, 0.0), (0.015, 0.015, 0.04)
    decks["many_mixed_options"] = many_body_deck(
        "many_mixed_options", "150 spheres, 3 types, hertz + history + sjkr + epsd3 with limitForce, "
        "tangential_reduce and torsionTorque on; walls hooke, hertz/epsd3, hertz no_history, hooke/cdt, "
        "hertz/sjkr2 floor, hertz lid",
        "data.many_mixed_options", 3, "f f f", mixed_mats,
        "pair_style gran model hertz tangential history cohesion sjkr rolling_friction epsd3 "
        "limitForce on tangential_reduce on torsionTorque on",
        box_walls(["hooke tangential history", "hertz tangential history rolling_friction epsd3",
                   "hertz tangential no_history", "hooke tangential history rolling_friction cdt",
                   "hertz tangential history cohesion sjkr2", "hertz tangential history"], lo3, hi3),
        "5e-06", 5000, 500)
    return decks


def demo_deck(inputs: pathlib.Path) -> str:
    rng = np.random.default_rng(7)
    d = inputs / "demo"
    d.mkdir(parents=True, exist_ok=True)
    write_data(d / "data.settle", rng, 250, 1, (-0.02, 0.02, -0.02, 0.02, 0.0, 0.08),
               (-0.02, -0.02, 0.01), (0.02, 0.02, 0.08), (0.004,), (2500.0,), 0.05)
    return """# case: demo
# exercises: README demo: 250 spheres settling in a closed box (hertz + history, five walls, gravity)
# tolerance: 1e-12
#
# Run it with the real program:   liggghts -in in.settle
# or with pyliggghts:             pyliggghts in.settle

atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si

read_data data.settle

neighbor 0.001 bin
neigh_modify delay 0 every 1 check yes

# one material for spheres and walls
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5

pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-05

fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran model hertz tangential history primitive type 1 zplane 0.0
fix xlo all wall/gran model hertz tangential history primitive type 1 xplane -0.02
fix xhi all wall/gran model hertz tangential history primitive type 1 xplane 0.02
fix ylo all wall/gran model hertz tangential history primitive type 1 yplane -0.02
fix yhi all wall/gran model hertz tangential history primitive type 1 yplane 0.02
fix integr all nve/sphere

thermo 1000
thermo_style custom step atoms ke
thermo_modify lost ignore norm no
dump d all custom 4000 dump.settle """ + COLUMNS + f"""
dump_modify d sort id format "{LINE_FORMAT}"

run 20000
"""


# ---------------------------------------------------------------------------------------------
# tutorial-like insertion decks (Tutorials_public/cohesion and packing, shortened; text dumps)

def tutorial_cohesion_deck() -> str:
    return f"""# case: tutorial_cohesion
# exercises: the cohesion tutorial shortened to 5001 steps: boundary m m m, insert/pack in a cylinder region every 3000 steps (events at 1 and 3001), hertz + sjkr, zplane + zcylinder walls, compute erotate/sphere in thermo
# tolerance: 1e-12

atom_style		granular
atom_modify		map array
boundary		m m m
newton			off

communicate		single vel yes

units			si

region			reg block -0.05 0.05 -0.05 0.05 0. 0.15 units box
create_box		1 reg

neighbor		0.002 bin
neigh_modify	delay 0

fix 		m1 all property/global youngsModulus peratomtype 5.e6
fix 		m2 all property/global poissonsRatio peratomtype 0.45
fix 		m3 all property/global coefficientRestitution peratomtypepair 1 0.9
fix 		m4 all property/global coefficientFriction peratomtypepair 1 0.05
fix 		m5 all property/global characteristicVelocity scalar 2.
fix 		m6 all property/global cohesionEnergyDensity peratomtypepair 1 300000

pair_style gran model hertz tangential history cohesion sjkr
pair_coeff	* *

timestep	0.00001

fix			gravi all gravity 9.81 vector 0.0 0.0 -1.0

fix zwalls1 all wall/gran model hertz tangential history primitive type 1  zplane 0.0
fix zwalls2 all wall/gran model hertz tangential history primitive type 1  zplane 0.15
fix cylwalls all wall/gran model hertz tangential history primitive type 1  zcylinder 0.05 0. 0.

region		bc cylinder z 0.01 0.01 0.025 0.05 0.0603 units box
group		nve_group region reg

fix			pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.0015
fix			pdd1 all particledistribution/discrete 15485867 1 pts1 1.0

fix		ins nve_group insert/pack seed 32452843 distributiontemplate pdd1 &
			maxattempt 100 insert_every 3000 overlapcheck yes all_in yes vel constant 0.0 0.0 -0.2 &
			region bc particles_in_region 250 ntry_mc 10000

fix		integr nve_group nve/sphere

compute			rke all erotate/sphere
thermo_style	custom step atoms ke c_rke vol
thermo			1000
thermo_modify	lost ignore norm no

run			1
dump		d all custom 500 dump.tutorial_cohesion {COLUMNS}
dump_modify	d sort id format "{LINE_FORMAT}"

run			5000
"""


def tutorial_packing_deck() -> str:
    return f"""# case: tutorial_packing
# exercises: the packing tutorial shortened (grow 2000 steps, relax 1000): m m m, insert/pack volumefraction_region with 2 templates, variables with ${{}} and %.15g rounding, fix adapt diameter growth, six plane walls
# tolerance: 1e-12

atom_style	granular
atom_modify	map array
boundary	m m m
newton		off
communicate	single vel yes
units		si

region		reg block -0.05 0.05 -0.05 0.05 0. 0.15 units box
create_box	1 reg

neighbor	0.002 bin
neigh_modify	delay 0

fix 		m1 all property/global youngsModulus peratomtype 5.e6
fix 		m2 all property/global poissonsRatio peratomtype 0.45
fix 		m3 all property/global coefficientRestitution peratomtypepair 1 0.3
fix 		m4 all property/global coefficientFriction peratomtypepair 1 0.5

pair_style gran model hertz tangential history
pair_coeff	* *

timestep	0.00001

fix xwalls1 all wall/gran model hertz tangential history primitive type 1 xplane -0.05
fix xwalls2 all wall/gran model hertz tangential history primitive type 1 xplane +0.05
fix ywalls1 all wall/gran model hertz tangential history primitive type 1 yplane -0.05
fix ywalls2 all wall/gran model hertz tangential history primitive type 1 yplane +0.05
fix zwalls1 all wall/gran model hertz tangential history primitive type 1 zplane  0.00
fix zwalls2 all wall/gran model hertz tangential history primitive type 1 zplane  0.15

fix		pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.005
fix		pts2 all particletemplate/sphere 15485867 atom_type 1 density constant 2500 radius constant 0.008
fix		pdd1 all particledistribution/discrete 32452843 2 pts1 0.3 pts2 0.7

variable	alphastart equal 0.25
variable	alphatarget equal 0.67
variable	growts equal 2000
variable	growevery equal 40
variable	relaxts equal 1000

group		nve_group region reg

fix		ins nve_group insert/pack seed 32452867 distributiontemplate pdd1 &
			maxattempt 200 insert_every once overlapcheck yes all_in yes vel constant 0. 0. 0. &
			region reg volumefraction_region ${{alphastart}}

fix		integr nve_group nve/sphere

compute		1 all erotate/sphere
thermo_style	custom step atoms ke c_1 vol
thermo		1000
thermo_modify	lost ignore norm no

run		1
dump		d all custom 250 dump.tutorial_packing {COLUMNS}
dump_modify	d sort id format "{LINE_FORMAT}"
unfix		ins

variable	Rgrowrate equal (${{alphatarget}}/${{alphastart}})^(${{growevery}}/(3.*${{growts}}))
print		"The radius grow rate is ${{Rgrowrate}}"

compute 	rad all property/atom radius
variable	dgrown atom ${{Rgrowrate}}*2.*c_rad
fix		grow all adapt ${{growevery}} atom diameter v_dgrown

run		${{growts}}

unfix	grow
run		${{relaxts}}
"""


def tutorial_hysteresis_deck() -> str:
    return f"""# case: tutorial_hysteresis
# exercises: the hysteresis tutorial shortened to 16000 steps (run 1, run 10000, unfix, run 16000 upto): model hooke/hysteresis with tangential history between the particles (loading, plastic unloading and adhesion as they pile up), hooke walls, insert/pack every 3000 steps, m m m
# tolerance: 1e-12

atom_style		granular
atom_modify		map array
boundary		m m m
newton			off

communicate		single vel yes

units			si

region			reg block -0.05 0.05 -0.05 0.05 0. 0.15 units box
create_box		1 reg

neighbor		0.002 bin
neigh_modify	delay 0

fix 		m1 all property/global youngsModulus peratomtype 5.e6
fix 		m2 all property/global poissonsRatio peratomtype 0.45
fix 		m3 all property/global coefficientRestitution peratomtypepair 1 0.9
fix 		m4 all property/global coefficientFriction peratomtypepair 1 0.05
fix 		m5 all property/global characteristicVelocity scalar 2.
fix     m6 all property/global coefficientMaxElasticStiffness peratomtypepair 1 2.
fix     m7 all property/global coefficientAdhesionStiffness peratomtypepair 1 0.2
fix     m8 all property/global coefficientPlasticityDepth peratomtypepair 1 0.05

pair_style gran model hooke/hysteresis tangential history
pair_coeff	* *

timestep	0.00001

fix			gravi all gravity 9.81 vector 0.0 0.0 -1.0

fix zwalls1 all wall/gran model hooke tangential history primitive type 1  zplane 0.0
fix zwalls2 all wall/gran model hooke tangential history primitive type 1  zplane 0.15
fix cylwalls all wall/gran model hooke tangential history primitive type 1  zcylinder 0.05 0. 0.

region		bc cylinder z 0.01 0.01 0.025 0.05 0.0603 units box
group		nve_group region reg

fix			pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.0015
fix			pdd1 all particledistribution/discrete 15485867 1 pts1 1.0

fix		ins nve_group insert/pack seed 32452843 distributiontemplate pdd1 &
			maxattempt 100 insert_every 3000 overlapcheck yes all_in yes vel constant 0.0 0.0 -0.2 &
			region bc particles_in_region 250 ntry_mc 10000

fix		integr nve_group nve/sphere

compute			rke all erotate/sphere
thermo_style	custom step atoms ke c_rke vol
thermo			1000
thermo_modify	lost ignore norm no

run			1
dump		d all custom 2000 dump.tutorial_hysteresis {COLUMNS}
dump_modify	d sort id format "{LINE_FORMAT}"

run			10000
unfix		ins

run			16000 upto
"""


# ---- fix insert/stream ------------------------------------------------------------------------

# a tilted square of two triangles (normal up, right-handed; the velocities point down)
STREAM_FACE_STL = """solid tilted_square
facet normal 0 0 1
  outer loop
    vertex -0.2 -0.2 0.28
    vertex 0.2 -0.2 0.32
    vertex 0.2 0.2 0.32
  endloop
endfacet
facet normal 0 0 1
  outer loop
    vertex -0.2 -0.2 0.28
    vertex 0.2 0.2 0.32
    vertex -0.2 0.2 0.28
  endloop
endfacet
endsolid tilted_square
"""

STREAM_COMMON = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si

region reg block -0.5 0.5 -0.5 0.5 0 0.5 units box
create_box 1 reg
neighbor 0.004 bin
neigh_modify delay 0

fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.9
fix m4 all property/global coefficientFriction peratomtypepair 1 0.05

pair_style gran model hertz tangential history
pair_coeff * *
timestep 0.00002

fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran model hertz tangential history primitive type 1 zplane 0.0

fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.01
fix pts2 all particletemplate/sphere 15485867 atom_type 1 density constant 2500 radius constant 0.015
fix pdd1 all particledistribution/discrete 32452843 2 pts1 0.4 pts2 0.6

fix face all mesh/surface file face.stl type 1
"""


def insert_stream_cases() -> dict[str, str]:
    """The insert/stream decks (each folder also gets face.stl)."""
    return {
        "insert_stream": """# case: insert_stream
# exercises: fix insert/stream from a tilted 2-triangle face (normal flipped to the velocity), insert_every instead of extrude_length, overlapcheck no, two templates, particlerate 260 (10 or 11 per event), nparticles 45 (last event capped, then none), release by formula then fall onto a primitive floor (overlaps at release throw 3 atoms out of the box: lost ignore), 4 runs
# tolerance: 1e-12

""" + STREAM_COMMON + """fix ins all insert/stream seed 32452867 distributiontemplate pdd1 nparticles 45 &
    vel constant 0.3 0.1 -1.5 particlerate 260 insert_every 2000 overlapcheck no insertion_face face

fix integr all nve/sphere

compute rke all erotate/sphere
thermo_style custom step atoms ke c_rke
thermo 500
thermo_modify lost ignore norm no
dump d all custom 500 dump.insert_stream id type mass radius x y z vx vy vz fx fy fz omegax omegay omegaz
dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"

run 1
run 3999
run 4000
run 4000
""",
        "insert_stream_all_in": """# case: insert_stream_all_in
# exercises: fix insert/stream on a mesh/surface/planar face with all_in yes (face points redrawn near the active edges), overlapcheck yes, insert_every with a shorter duration, nparticles INF with massrate, maxattempt 20, 3 runs
# tolerance: 1e-12

""" + STREAM_COMMON.replace("fix face all mesh/surface file", "fix face all mesh/surface/planar file") + """fix ins all insert/stream seed 32452867 distributiontemplate pdd1 nparticles INF massrate 4 &
    vel constant 0.3 0.1 -1.5 insert_every 1500 maxattempt 20 all_in yes &
    overlapcheck yes insertion_face face duration 1200

fix integr all nve/sphere

compute rke all erotate/sphere
thermo_style custom step atoms ke c_rke
thermo 500
thermo_modify lost ignore norm no
dump d all custom 500 dump.insert_stream_all_in id type mass radius x y z vx vy vz fx fy fz omegax omegay omegaz
dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"

run 1
run 2999
run 3000
""",
        "insert_stream_reset_timestep": """# case: insert_stream_reset_timestep
# exercises: fix insert/stream with extrude_length, overlapcheck yes (partners: earlier streams near the face), vel uniform (release velocities drawn after the positions), mass/massrate, start, parallel yes, verbose no, and reset_timestep forwards and backwards while particles are still carried (release data restarts from the current positions, schedule shifts)
# tolerance: 1e-12

""" + STREAM_COMMON + """fix ins all insert/stream seed 32452867 distributiontemplate pdd1 mass 1.0 &
    vel uniform 0.3 0.1 -1.5 0.05 0.05 0.1 massrate 6 start 101 verbose no &
    overlapcheck yes insertion_face face extrude_length 0.06 parallel yes

fix integr all nve/sphere

compute rke all erotate/sphere
thermo_style custom step atoms ke c_rke
thermo 500
thermo_modify lost ignore norm no
dump d all custom 250 dump.insert_stream_reset_timestep id type mass radius x y z vx vy vz fx fy fz omegax omegay omegaz
dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"

run 2500
reset_timestep 5000
run 3000
reset_timestep 4000
run 4000
""",
    }


def mesh_tet_region_deck() -> str:
    """Reads data/cylinder.vtk (the mesh_tet tutorial's mesh) and data/cube.vtk (a unit cube as six
    tetrahedra, a quad and a triangle), committed beside the deck."""
    return f"""# case: mesh_tet_region
# exercises: region mesh/tet (scale, move, rotate; side in and out) filled by create_atoms on a lattice, group and set by tet region; the atoms then fall onto a wall
# tolerance: 1e-12

atom_style	granular
atom_modify	map array
boundary	f f f
newton		off
communicate	single vel yes
units		si

region		reg block -1 1 -1 1 -0.6 1.1 units box
create_box	2 reg
neighbor	0.004 bin
neigh_modify	delay 0

fix 		m1 all property/global youngsModulus peratomtype 5.e6 5.e6
fix 		m2 all property/global poissonsRatio peratomtype 0.45 0.45
fix 		m3 all property/global coefficientRestitution peratomtypepair 2 0.9 0.9 0.9 0.9
fix 		m4 all property/global coefficientFriction peratomtypepair 2 0.05 0.05 0.05 0.05
pair_style	gran model hertz tangential history
pair_coeff	* *
timestep	0.00001
fix		gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix		floor all wall/gran model hertz tangential history primitive type 1 zplane -0.512

region		cyl mesh/tet file data/cylinder.vtk scale 0.8 move 0.05 -0.02 0.1 rotate 10. -20. 35. units box
region		cube mesh/tet file data/cube.vtk scale 0.3 move -2.5 -0.5 -1.8 rotate 0. 0. 30. side in units box
region		outside mesh/tet file data/cube.vtk scale 1.2 move -0.5 -0.5 -0.5 rotate 0 0 0 side out units box
lattice		sc 0.1 origin 0.3 0.1 0.6
create_atoms	1 region cyl
lattice		sc 0.05
create_atoms	2 region cube
group		incube region cube
group		notin region outside
set		group all density 2500 diameter 0.1002
set		group incube diameter 0.02
fix		integr all nve/sphere

compute		1 all erotate/sphere
thermo_style	custom step atoms ke c_1 vol
thermo		500
thermo_modify	lost ignore norm no
dump		dmp all custom 1500 dump.mesh_tet_region {COLUMNS}
dump_modify	dmp sort id format "{LINE_FORMAT}"
run		3000
"""


def temp_ave_time_deck() -> str:
    return f"""# case: temp_ave_time
# exercises: compute temp (dynamic, extra, group), the default thermo_temp with compute_modify dynamic yes, fix ave/time (one, running with off, window with start, vector mode, f_ID inputs, overwrite, an extensive c_ke under norm yes) in thermo and variables; atoms lost near step 1250
# tolerance: 1e-12
units si
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
region box block -1 1 -1 1 -1 1 units box
create_box 1 box
neighbor 0.05 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.9
fix m4 all property/global coefficientFriction peratomtypepair 1 0.05
pair_style gran model hertz tangential history
pair_coeff * *
timestep 0.0001
lattice sc 0.2
region inner block -0.55 0.55 -0.55 0.55 -0.55 0.55 units box
create_atoms 1 region inner
set group all density 1000 diameter 0.01
region fastreg block 0 1 -1 1 -1 1 units box
group fast region fastreg
velocity all ramp vx -6 6 x -0.5 0.5
velocity all ramp vz -2 4 y -0.5 0.5 sum yes
velocity fast set NULL 1.5 NULL sum yes
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix integr all nve/sphere
compute t all temp
compute td all temp
compute_modify td dynamic yes extra 0
compute tg fast temp
compute_modify tg extra 1
compute_modify thermo_temp dynamic yes
variable T equal c_t
compute k all ke
compute r all reduce sum vx vy vz
fix a1 all ave/time 100 5 1000 c_t c_t[1] c_k v_T file ave1.txt
fix a2 all ave/time 50 2 200 c_td c_tg ave running off 2 file ave2.txt
fix a3 all ave/time 100 1 100 c_t ave window 3 file ave3.txt start 500
fix a4 all ave/time 100 2 500 c_t c_td mode vector file ave4.txt ave window 2
fix a5 all ave/time 1000 1 1000 f_a1[2] f_a3 file ave5.txt title1 "# my title"
fix a6 all ave/time 200 3 1000 c_r mode vector file ave6.txt ave running overwrite
fix a7 all ave/time 200 1 200 c_k
variable Tg equal c_tg*2
thermo_style custom step atoms ke c_t f_a2[1] f_a2[2] f_a3 f_a7 c_k
thermo 200
thermo_modify lost ignore norm yes
dump d all custom 500 dump.temp_ave_time {COLUMNS}
dump_modify d sort id format "{LINE_FORMAT}"
run 1000
thermo_modify norm no format float %20.15g
run 1000
variable x1 equal f_a1[1]
variable x4 equal f_a5[2]
variable x6 equal f_a6[3]
print "after ${{T}} ${{Tg}} ${{x1}} ${{x4}} ${{x6}}"
"""


def sweep_heap_deck() -> str:
    """The angle-of-repose example of docs/sweep.md (`pyliggghts sweep` varies mu, mur and the run lengths)."""
    return f"""# case: sweep_heap
# exercises: a column of spheres collapses onto a rough floor when its gate is removed (y periodic, atoms lost past x = 0.1); hertz + history + epsd2 rolling friction on spheres and walls; insert/pack; group by region after a run; count() and formulas; the heap's angle printed for pyliggghts sweep (docs/sweep.md)
# tolerance: 1e-12

# swept by the calibration: sliding and rolling friction; the run lengths are short by default
variable mu index 0.5
variable mur index 0.1
variable settle index 2000
variable flow index 2000

atom_style granular
atom_modify map array
boundary f p f
newton off
communicate single vel yes
units si

region reg block 0 0.1 0 0.012 0 0.08 units box
create_box 1 reg
neighbor 0.001 bin
neigh_modify delay 0

fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.3
fix m4 all property/global coefficientFriction peratomtypepair 1 ${{mu}}
fix m5 all property/global coefficientRollingFriction peratomtypepair 1 ${{mur}}

pair_style gran model hertz tangential history rolling_friction epsd2
pair_coeff * *
timestep 1e-05

fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran model hertz tangential history rolling_friction epsd2 primitive type 1 zplane 0.0
fix back all wall/gran model hertz tangential history rolling_friction epsd2 primitive type 1 xplane 0.0
fix gate all wall/gran model hertz tangential history rolling_friction epsd2 primitive type 1 xplane 0.02

region column block 0 0.02 0 0.012 0 0.08 units box
fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.0015
fix pdd1 all particledistribution/discrete 15485867 1 pts1 1.0
fix ins all insert/pack seed 32452843 distributiontemplate pdd1 maxattempt 200 insert_every once &
    overlapcheck yes all_in yes vel constant 0.0 0.0 0.0 region column particles_in_region 400

fix integr all nve/sphere
thermo_style custom step atoms ke
thermo 1000
thermo_modify lost ignore norm no

run ${{settle}}
unfix gate
dump d all custom 1000 dump.sweep_heap {COLUMNS}
dump_modify d sort id format "{LINE_FORMAT}"
run ${{flow}}

# the heap's slope: the bed height in four 10 mm bands from the number of spheres in each
# (packing fraction 0.6 assumed), a least-squares line through the four heights
variable vsphere equal 4.0/3.0*PI*0.0015*0.0015*0.0015
region b1 block 0.005 0.015 INF INF INF INF units box
region b2 block 0.015 0.025 INF INF INF INF units box
region b3 block 0.025 0.035 INF INF INF INF units box
region b4 block 0.035 0.045 INF INF INF INF units box
group b1 region b1
group b2 region b2
group b3 region b3
group b4 region b4
variable h1 equal count(b1)*v_vsphere/(0.01*0.012*0.6)
variable h2 equal count(b2)*v_vsphere/(0.01*0.012*0.6)
variable h3 equal count(b3)*v_vsphere/(0.01*0.012*0.6)
variable h4 equal count(b4)*v_vsphere/(0.01*0.012*0.6)
variable slope equal (-1.5*v_h1-0.5*v_h2+0.5*v_h3+1.5*v_h4)/0.05
variable angle equal atan(-v_slope)*180/PI
print "h1 = ${{h1}} h2 = ${{h2}} h3 = ${{h3}} h4 = ${{h4}}"
print "angle = ${{angle}}"
"""


def fidelity_cases() -> dict[str, str]:
    """Insertion fixes after their totals, reset_timestep of an insertion schedule, a spinning
    drum (a cylinder sheared across its axis) and a zero neighbour skin."""
    return {
        "insert_rate_exhausted": """# case: insert_rate_exhausted
# exercises: two fix insert/rate/region that run out of particles (nparticles 40 at 20 per event every 400 steps; mass 0.02 from start 1201 every 300 steps, last event capped) and a fix insert/pack insert_every once; after a total is reached no event forces a neighbour rebuild (Neighbor list builds as 3.8), 3 runs
# tolerance: 1e-12

atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si

region reg block -0.05 0.05 -0.05 0.05 0 0.15 units box
create_box 1 reg
neighbor 0.002 bin
neigh_modify delay 0

fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.3
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5

pair_style gran model hertz tangential history
pair_coeff * *
timestep 0.00001

fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran model hertz tangential history primitive type 1 zplane 0.0

fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.004
fix pdd1 all particledistribution/discrete 32452843 1 pts1 1.0

region top block -0.04 0.04 -0.04 0.04 0.10 0.14 units box
region mid block -0.04 0.04 -0.04 0.04 0.05 0.09 units box
region low block -0.04 0.04 -0.04 0.04 0.01 0.04 units box
fix insA all insert/rate/region seed 49979687 distributiontemplate pdd1 nparticles 40 particlerate 5000 insert_every 400 overlapcheck yes vel constant 0.0 0.0 -0.5 region top ntry_mc 4000
fix insB all insert/rate/region seed 67867967 distributiontemplate pdd1 mass 0.02 particlerate 2500 insert_every 300 start 1201 overlapcheck yes vel constant 0.0 0.0 0.0 region mid ntry_mc 4000
fix insC all insert/pack seed 86028121 distributiontemplate pdd1 insert_every once overlapcheck yes particles_in_region 5 region low ntry_mc 4000

fix integr all nve/sphere

thermo_style custom step atoms ke
thermo 200
thermo_modify lost ignore norm no
dump d all custom 400 dump.insert_rate_exhausted id type mass radius x y z vx vy vz fx fy fz omegax omegay omegaz
dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"

run 1
run 1999
run 1600
""",
        "insert_rate_reset_timestep": """# case: insert_rate_reset_timestep
# exercises: fix insert/rate/region (3 templates, all_in) with reset_timestep between two runs: the event schedule moves with the step (events at 1, 101, then 1051, 1151, ... until 70), 2000 steps
# tolerance: 1e-12

atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.05 0.05 -0.05 0.05 0. 0.1 units box
create_box 3 reg
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6 5.e6 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45 0.45 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 3 0.3 0.3 0.3 0.3 0.3 0.3 0.3 0.3 0.3
fix m4 all property/global coefficientFriction peratomtypepair 3 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 0.00001
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix zwall all wall/gran model hertz tangential history primitive type 1 zplane 0.0
fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.004
fix pts2 all particletemplate/sphere 15485867 atom_type 2 density constant 2600 radius constant 0.006
fix pts3 all particletemplate/sphere 32452843 atom_type 3 density constant 2700 radius constant 0.005
fix pdd1 all particledistribution/discrete 67867967 3 pts1 0.2 pts2 0.5 pts3 0.3
region ins block -0.03 0.03 -0.03 0.03 0.06 0.09 units box
fix ins all insert/rate/region seed 49979687 distributiontemplate pdd1 nparticles 70 particlerate 12345 insert_every 100 overlapcheck yes all_in yes vel constant 0.0 0.0 -1.0 region ins ntry_mc 4000
fix integr all nve/sphere

thermo_style custom step atoms ke
thermo 100
thermo_modify norm no
dump d all custom 100 dump.insert_rate_reset_timestep id type radius mass x y z vx vy vz
dump_modify d format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g" sort id
run 150
reset_timestep 1000

run 1850
""",
        "wall_drum_spin": """# case: wall_drum_spin
# exercises: a spinning drum: primitive ycylinder wall (inside) with shear x 0.314 across its axis (3.8 moves the mantle with spin x offset from the axis, its offsets laid out in 3.8's slot order), yplane end walls, 40 particles from insert/pack under gravity, 2 runs
# tolerance: 1e-12

atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si

region reg block -0.06 0.06 0 0.04 -0.06 0.06 units box
create_box 1 reg
neighbor 0.002 bin
neigh_modify delay 0

fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5

pair_style gran model hertz tangential history
pair_coeff * *
timestep 0.00001

fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix drum all wall/gran model hertz tangential history primitive type 1 ycylinder 0.05 0.0 0.0 shear x 0.314
fix end0 all wall/gran model hertz tangential history primitive type 1 yplane 0.0
fix end1 all wall/gran model hertz tangential history primitive type 1 yplane 0.04

fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.004
fix pdd1 all particledistribution/discrete 32452843 1 pts1 1.0
region fill block -0.025 0.025 0.005 0.035 -0.045 -0.01 units box
fix ins all insert/pack seed 49979687 distributiontemplate pdd1 insert_every once overlapcheck yes particles_in_region 40 region fill ntry_mc 4000

fix integr all nve/sphere

thermo_style custom step atoms ke
thermo 250
thermo_modify norm no
dump d all custom 500 dump.wall_drum_spin id type mass radius x y z vx vy vz fx fy fz omegax omegay omegaz
dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"

run 1
run 5999
""",
        "neighbor_zero_skin": """# case: neighbor_zero_skin
# exercises: neighbor 0 bin (skin 0): a rebuild at every step an atom moved, every one counted dangerous, 3 spheres on a zplane wall, hertz + history
# tolerance: 1e-12

atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si

region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 2 reg
neighbor 0 bin
neigh_modify delay 0 every 1 check yes

fix m1 all property/global youngsModulus peratomtype 5.e6 1.e7
fix m2 all property/global poissonsRatio peratomtype 0.45 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.7 0.7 0.9
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.3 0.3 0.4
fix m10 all property/global coefficientRollingFriction peratomtypepair 2 0.05 0.04 0.04 0.03
fix m11 all property/global coefficientRollingViscousDamping peratomtypepair 2 0.3 0.2 0.2 0.1
fix m12 all property/global rollingStiffness scalar 3.0

pair_style gran model hertz tangential history
pair_coeff * *
timestep 2e-06

create_atoms 1 single 0 0 0.00499 units box
create_atoms 2 single 0.002694 0.000898 0.01352 units box
create_atoms 1 single 0.0095 0.001 0.00449 units box
set atom 1 diameter 0.01 density 2500 vx 0 vy 0 vz 0 omegax 0 omegay 10 omegaz 0
set atom 2 diameter 0.008 density 2000 vx 0.05 vy 0 vz -0.01 omegax 0 omegay 0 omegaz 0
set atom 3 diameter 0.009 density 2500 vx -0.05 vy 0 vz 0 omegax 0 omegay -5 omegaz 0

fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix wall0 all wall/gran model hertz tangential history primitive type 2 zplane 0.0
fix integr all nve/sphere

thermo 200
thermo_style custom step atoms ke
dump d all custom 100 dump.neighbor_zero_skin id x y z vx vy vz fx fy fz
dump_modify d sort id format "%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"
thermo_modify lost ignore norm no

run 2000
""",
    }


def main(argv=None) -> None:
    import argparse
    ap = argparse.ArgumentParser(description="write the regression decks")
    ap.add_argument("--out", type=pathlib.Path, default=INPUTS, help="folder to write (default inputs/)")
    inputs = ap.parse_args(argv).out
    small = two_body_cases() + wall_cases() + cylinder_cases() + history_and_run_cases()
    by_name = {d.name: d for d in small}
    assert len(by_name) == len(small), "duplicate case name"
    decks = {d.name: d.text() for d in small + legacy_cases(by_name)}
    decks.update(many_body_cases(inputs))
    decks["tutorial_cohesion"] = tutorial_cohesion_deck()
    decks["tutorial_packing"] = tutorial_packing_deck()
    decks["tutorial_hysteresis"] = tutorial_hysteresis_deck()
    decks["mesh_tet_region"] = mesh_tet_region_deck()
    decks["temp_ave_time"] = temp_ave_time_deck()
    decks["vtk_forms"] = vtk_forms_deck()
    decks["sweep_heap"] = sweep_heap_deck()
    decks.update(fidelity_cases())
    stream = insert_stream_cases()
    decks.update(stream)
    for name, text in decks.items():
        folder = inputs / name
        folder.mkdir(parents=True, exist_ok=True)
        (folder / f"in.{name}").write_text(text)
        if name in stream:
            (folder / "face.stl").write_text(STREAM_FACE_STL)
    (inputs / "demo" / "in.settle").write_text(demo_deck(inputs))
    print(f"wrote {len(decks) + 1} decks under {inputs}")


if __name__ == "__main__":
    main()
