"""The command and style names of LIGGGHTS 3.8 (`liggghts -h`, input.cpp, the manual), and the
one verdict on a name the interpreter has no handler for: "unknown command" (3.8 has no such
command either) or "not supported yet" (3.8 has it, pyliggghts does not). The supported names
are the interpreter's own tables (HANDLERS, FIX_STYLES, ...); this module only knows 3.8's.
"""

from __future__ import annotations

from pyliggghts.config.legacy import LEGACY_WALL_STYLES
from pyliggghts.config.validate import not_supported
from pyliggghts.deck.errors import DeckError, SourceSpan, did_you_mean
from pyliggghts.output import thermo

LIGGGHTS_COMMANDS = frozenset("""
angle_coeff angle_style atom_modify atom_style bond_coeff bond_style bond_write boundary box
change_box clear communicate compute compute_modify create_atoms create_box delete_atoms
delete_bonds dielectric dihedral_coeff dihedral_style dimension displace_atoms dump dump_modify
echo fix fix_modify group hard_particles if improper_coeff improper_style include info jump
kspace_modify kspace_style label lattice log mass min_modify min_style minimize neigh_modify
neigh_settings neighbor newton next orient origin package pair_coeff pair_modify pair_style
pair_write partition print processors quit read_data read_dump read_restart region replicate
reset_timestep restart rotate run run_style run_time set shell soft_particles special_bonds
suffix thermo thermo_log thermo_modify thermo_style timestep uncompute undump unfix units
variable velocity write_data write_dump write_restart
""".split())

LIGGGHTS_STYLES: dict[str, frozenset[str]] = {
    "fix": frozenset("""
    adapt addforce ave/atom ave/correlate ave/euler ave/euler/stress ave/histo ave/spatial ave/time
    aveforce box/relax buoyancy check/timestep/gran check/timestep/sph concave contacthistory
    contacthistory/mesh contactproperty/atom contactproperty/atom/wall continuum/weighted couple/cfd
    couple/cfd/convection couple/cfd/convectiveImpl couple/cfd/dragforce couple/cfd/force
    couple/cfd/force/implicit couple/cfd/radiation couple/cfd/speciesConvection couple/lb/onetoone
    custom_property/global deform deform/check diam/max drag dt/reset efield enforce2d external
    fiber/spring/simple freeze gravity heat/gran heat/gran/conduction insert/pack insert/rate/region
    insert/stream lineforce massflow/mesh massflow/mesh/sieve mesh/surface mesh/surface/planar
    mesh/surface/stress mesh/surface/stress/servo momentum move move/mesh move/mesh/file
    move/mesh/gran multicontact/halfspace multisphere multisphere/break multisphere/nointegration
    neighlist/mesh nve nve/asphere nve/asphere/noforce nve/limit nve/line nve/noforce nve/sph
    nve/sph/stationary nve/sphere particledistribution/discrete
    particledistribution/discrete/massbased particledistribution/discrete/numberbased
    particletemplate/multiplespheres particletemplate/multisphere particletemplate/sphere
    particletemplate/superquadric planeforce pour print property/atom
    property/atom/regiontracer/time property/atom/timetracer property/atom/tracer
    property/atom/tracer/stream property/atomtype property/atomtypepair property/global
    region/variable rigid setforce sph/density/continuity sph/density/corr sph/density/summation
    sph/pressure spring spring/rg spring/self store/force store/state transportequation/scalar
    viscous wall/gran wall/reflect wall/region wall/region/sph wall/sph
    """.split()) | frozenset(LEGACY_WALL_STYLES),
    "compute": frozenset("""
    atom/molecule bond/local centro/atom cluster/atom cna/atom com com/molecule contact/atom
    contact/atom/gran coord/atom displace/atom erotate erotate/asphere erotate/multisphere
    erotate/sphere erotate/sphere/atom erotate/superquadric group/group gyration gyration/molecule
    inertia/molecule ke ke/atom ke/multisphere msd msd/molecule multisphere multisphere/single
    nparticles/tracer/region pair/gran/local pe pe/atom pressure property/atom property/local
    property/molecule rdf reduce reduce/region reduce/sph rigid slice stress/atom temp voronoi/atom
    wall/gran/local
    """.split()),
    "dump": frozenset("""
    atom/vtk custom custom/vtk custom/vtm decomposition/vtk euler/vtk image local
    local/gran/vtk mesh/gran/VTK mesh/stl mesh/vtk mesh/vtm movie stl xyz
    """.split()),
    "region": frozenset("block cone cylinder intersect mesh/tet plane prism sphere union wedge".split()),
}


# LIGGGHTS 3.8 names besides commands and styles: atom styles, lattices, `set` keywords and
# dump custom columns (superquadric, SPH and multisphere ones included)
LIGGGHTS_NAMES: dict[str, frozenset[str]] = {
    "units style": frozenset("lj real metal si cgs electron micro nano".split()),
    "atom style": frozenset("""angle atomic body bond charge dipole electron ellipsoid full granular granular/disc
        hybrid line meso molecular peri sph sphere superquadric template tri wavepacket""".split()),
    "lattice style": frozenset("none sc bcc fcc hcp diamond sq sq2 hex custom".split()),
    "set keyword": frozenset("""type type/fraction mol x y z charge mass shape length tri theta angmom omega diameter
        density volume image bond angle dihedral improper meso_e meso_cv meso_rho meso_p sphkernel property/atom
        property/atom/all quat quat/random dipole dipole/random spin spin/random vx vy vz omegax omegay omegaz
        blockiness inertia""".split()),
    "dump column": frozenset("""id mol id_multisphere type element mass x y z xs ys zs xu yu zu xsu ysu zsu ix iy iz
        vx vy vz fx fy fz q mux muy muz mu radius diameter omegax omegay omegaz angmomx angmomy angmomz tqx tqy
        tqz density p rho shapex shapey shapez quat1 quat2 quat3 quat4 blockiness1 blockiness2 inertiax inertiay
        inertiaz""".split()),
}


# Names LIGGGHTS 3.8's manual lists that Debian's 3.8.0 program lacks as well ("Unknown command",
# "Invalid ... style" [obs]): refused as not supported yet, saying the real program has none either
MANUAL_ONLY: dict[str, frozenset[str]] = {
    "command": frozenset({"neighbor_skin"}),
    "compute": frozenset({"coord/gran", "msd/nongauss"}),
    "fix": frozenset("bond/break bond/create nve/superquadric poems rigid/nph rigid/npt rigid/nve rigid/nvt "
                     "rigid/small".split()),
    "dump": frozenset({"atom"}),
    "atom style": frozenset({"bond/gran", "convexhull"}),
}


def _manual_only(span, kind: str, name: str) -> DeckError:
    what = name if kind == "command" else f"{kind} {name}"
    alternative = ALTERNATIVES.get(what)
    return DeckError([not_supported(span, f"{what}: the LIGGGHTS 3.8 manual lists it, but the 3.8.0 program has "
                                          f"none either" + (f" (use {alternative})" if alternative else ""))])


# What pyliggghts has instead of a LIGGGHTS 3.8 name it lacks ("not supported yet: X; use Y")
ALTERNATIVES: dict[str, str] = {
    "fix nve": "fix nve/sphere",
    "fix nve/limit": "fix nve/sphere with a smaller time step",
    "fix pour": "fix insert/pack, insert/rate/region or insert/stream",
    "fix move/mesh/gran": "fix move/mesh",
    "fix wall/region": "fix wall/gran with a primitive (plane, cylinder) or a mesh wall",
    "fix setforce": "fix freeze (zero force and torque)",
    "fix aveforce": "fix freeze (zero force and torque)",
    "fix ave/euler": "fix ave/spatial x lower D y lower D z lower D density/mass vx vy vz (cell averages in a file)",
    "compute erotate": "compute erotate/sphere",
    "compute gyration": "the variable function gyration(group)",
    "compute reduce/region": "compute reduce on a group made from the region (group ID region REG)",
    "compute pe": "compute ke and erotate/sphere (granular contacts store no potential energy)",
    "dump atom": "dump custom with id type xs ys zs, the columns of LAMMPS's dump atom",
    "dump image": "dump custom/vtk and a viewer such as ParaView or OVITO",
    "dump movie": "dump custom/vtk and a viewer such as ParaView or OVITO",
    "dump atom/vtk": "dump custom/vtk",
    "dump custom/vtm": "dump custom/vtk",
    "dump mesh/vtm": "dump mesh/vtk",
    "dump local/gran/vtk": "the Python API's sim.contacts()",
    "region cone": "region cylinder or a mesh/tet region",
    "region wedge": "a mesh/tet region",
    "region prism": "region block or a mesh/tet region",
    "region intersect": "a mesh/tet region",
    "region union": "a mesh/tet region",
    "region plane": "region block with INF bounds",
    "run_style": "no run_style line: pyliggghts always integrates as run_style verlet",
    "write_dump": "a dump and run 0",
    "displace_atoms": "set atom ID x X y Y z Z",
    "delete_atoms": "a smaller region in create_atoms or an insertion fix",
}


def _not_supported(span, what: str) -> DeckError:
    alternative = ALTERNATIVES.get(what)
    return DeckError([not_supported(span, what + (f" (use {alternative})" if alternative else ""))])


def name_problem(kind: str, word, supported) -> DeckError:
    """The error for a `kind` name (see LIGGGHTS_NAMES) that is not among `supported`."""
    if word.text in LIGGGHTS_NAMES[kind]:
        return _not_supported(word.span, f"{kind} {word.text}")
    if word.text in MANUAL_ONLY.get(kind, ()):
        return _manual_only(word.span, kind, word.text)
    return DeckError.at(word.span, f"unknown {kind} '{word.text}'{did_you_mean(word.text, supported)} "
                                   f"(choices: {', '.join(supported)})")


def command_problem(name: str, span: SourceSpan | None, supported) -> DeckError:
    """The error for command `name`, which has no handler among `supported`."""
    if len(name) > 80:  # garbage (a 10 MB line): no fuzzy match, no 10 MB message
        return DeckError.at(span, f"unknown command '{name[:40]}...' ({len(name)} characters)")
    if name in LIGGGHTS_COMMANDS:
        return _not_supported(span, name)
    if name in MANUAL_ONLY["command"]:
        return _manual_only(span, "command", name)
    # suggestions only among names that would run
    return DeckError.at(span, f"unknown command '{name}'{did_you_mean(name, sorted(supported))}")


def style_problem(kind: str, style: str, span: SourceSpan | None, supported) -> DeckError:
    """The error for a `kind` (fix, compute, dump, region) style that is not among `supported`."""
    if style in LIGGGHTS_STYLES[kind]:
        return _not_supported(span, f"{kind} {style}")
    if style in MANUAL_ONLY.get(kind, ()):
        return _manual_only(span, kind, style)
    return DeckError.at(span, f"unknown {kind} style '{style}'{did_you_mean(style, sorted(supported))}")


# LAMMPS keywords LIGGGHTS 3.8 dropped (no temperature, pressure or potential-energy tally) [obs]
_LAMMPS_ONLY_THERMO = frozenset("""
temp press pe etotal enthalpy evdwl ecoul epair ebond eangle edihed eimp emol elong etail
pxx pyy pzz pxy pxz pyz ecouple econserve
""".split())


def thermo_keyword_problem(text: str) -> tuple[str, str | None] | None:
    """(message, hint) for a `thermo_style custom` keyword the run would refuse, else None.

    3.8 accepts output.thermo.LIGGGHTS_KEYWORDS; pyliggghts computes the ones in its HEADERS.
    """
    if text in thermo.HEADERS:
        return None
    if text in thermo.LIGGGHTS_KEYWORDS:
        return (f"thermo keyword '{text}' is valid in LIGGGHTS 3.8 but pyliggghts does not compute it",
                "pyliggghts computes: " + " ".join(thermo.HEADERS))
    message = f"Invalid keyword '{text}' in thermo_style custom command"
    if text in _LAMMPS_ONLY_THERMO:  # a near name ('temp' ~ 'step') would mislead here
        return message, ("LIGGGHTS 3.8 has no temperature, pressure or potential-energy keywords; ke is the "
                         "kinetic energy")
    return message + did_you_mean(text, thermo.HEADERS), None
