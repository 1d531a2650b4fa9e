"""`pyliggghts --check`: read a deck statically and report every problem before anything runs.

The walk follows the deck line by line like the interpreter would (following `include`,
but not `jump`/`if`), substituting the variables whose value is known without running
(index, string, getenv, and equal-style formulas of constants, plus `-var` values). It tracks
units, the create_box type count, fix property/global definitions, pair_style/pair_coeff,
wall fixes, communicate/newton, and at each `run` validates everything the run would need.
Nothing is compiled and nothing is run.

The command vocabulary (what LIGGGHTS 3.8 has, what pyliggghts supports) is the table below;
the interpreter uses `command_problem` for the same answers.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from pyliggghts.config import validate
from pyliggghts.config.contact import ContactSpec, TangentialModel
from pyliggghts.config.legacy import LEGACY_WALL_STYLES
from pyliggghts.config.materials import MaterialTable
from pyliggghts.config.registry import PROPERTIES
from pyliggghts.deck.commands import Command, Word
from pyliggghts.deck.errors import DeckError, Diagnostic, SourceSpan, did_you_mean, suggest
from pyliggghts.deck.parser import parse_line, substitute
from pyliggghts.deck.source import LogicalLine, read_deck

# ---------------------------------------------------------------------------------------
# vocabulary: LIGGGHTS 3.8 (liggghts -h, input.cpp commands, manual) vs pyliggghts
# ---------------------------------------------------------------------------------------

SUPPORTED_COMMANDS = frozenset("""
units atom_style atom_modify boundary newton communicate dimension region create_box lattice
create_atoms read_data write_data set group velocity timestep neighbor neigh_modify fix compute
thermo thermo_style thermo_modify dump dump_modify undump unfix uncompute run variable next jump
label if print include log echo clear shell quit soft_particles hard_particles write_restart
read_restart pair_style pair_coeff processors
""".split())

LIGGGHTS_COMMANDS = SUPPORTED_COMMANDS | frozenset("""
angle_coeff angle_style bond_coeff bond_style bond_write box change_box compute_modify
delete_atoms delete_bonds dielectric dihedral_coeff dihedral_style displace_atoms fix_modify
improper_coeff improper_style info kspace_modify kspace_style mass min_modify min_style minimize
package pair_modify pair_write partition read_dump replicate reset_timestep restart rotate
run_style run_time special_bonds suffix write_dump orient origin neigh_settings thermo_log
""".split())

SUPPORTED_STYLES: dict[str, frozenset[str]] = {
    "fix": frozenset("""nve/sphere gravity freeze viscous wall/gran wall/reflect property/global
        particletemplate/sphere particledistribution/discrete insert/pack insert/rate/region adapt
        check/timestep/gran""".split()) | frozenset(LEGACY_WALL_STYLES),
    "compute": frozenset("erotate/sphere ke property/atom reduce".split()),
    "dump": frozenset("custom custom/vtk".split()),
}

LIGGGHTS_STYLES: dict[str, frozenset[str]] = {
    "fix": SUPPORTED_STYLES["fix"] | frozenset("""
        addforce ave/atom ave/correlate ave/euler ave/euler/stress ave/histo ave/spatial ave/time
        aveforce box/relax buoyancy couple/cfd couple/cfd/convection couple/cfd/radiation
        couple/cfd/convectiveImpl couple/cfd/speciesConvection couple/cfd/force
        couple/cfd/dragforce couple/cfd/force/implicit check/timestep/sph contacthistory
        contacthistory/mesh contactproperty/atom contactproperty/atom/wall continuum/weighted
        deform deform/check diam/max drag dt/reset efield enforce2d external fiber/spring/simple
        heat/gran/conduction heat/gran insert/stream couple/lb/onetoone lineforce massflow/mesh
        massflow/mesh/sieve mesh/surface mesh/surface/planar momentum move move/mesh
        move/mesh/gran move/mesh/file multicontact/halfspace multisphere multisphere/nointegration
        concave multisphere/break neighlist/mesh nve nve/asphere nve/asphere/noforce nve/limit
        nve/line nve/noforce nve/sph nve/sph/stationary particledistribution/discrete/numberbased
        particledistribution/discrete/massbased planeforce print property/atom
        property/atom/timetracer property/atom/regiontracer/time property/atom/tracer
        property/atom/tracer/stream custom_property/global property/atomtype property/atomtypepair
        region/variable rigid transportequation/scalar setforce sph/density/continuity
        sph/density/corr sph/density/summation sph/pressure spring spring/rg spring/self
        store/force store/state particletemplate/multiplespheres particletemplate/multisphere
        particletemplate/superquadric wall/region wall/region/sph wall/sph pour
        mesh/surface/stress mesh/surface/stress/servo
        """.split()),
    "compute": SUPPORTED_STYLES["compute"] | frozenset("""
        atom/molecule bond/local centro/atom cluster/atom cna/atom com com/molecule contact/atom
        contact/atom/gran coord/atom displace/atom erotate erotate/asphere erotate/multisphere
        erotate/sphere/atom erotate/superquadric group/group gyration gyration/molecule
        inertia/molecule ke/atom ke/multisphere msd msd/molecule nparticles/tracer/region
        pair/gran/local wall/gran/local pe pe/atom pressure property/local property/molecule rdf
        reduce/sph reduce/region rigid multisphere multisphere/single slice stress/atom temp
        voronoi/atom""".split()),
    "dump": SUPPORTED_STYLES["dump"] | frozenset("""atom atom/vtk custom/vtm decomposition/vtk
        euler/vtk image local local/gran/vtk mesh/stl stl mesh/vtk mesh/gran/VTK mesh/vtm movie
        xyz""".split()),
}
REGION_STYLES = frozenset("block cone cylinder intersect mesh/tet plane prism sphere union wedge".split())
UNITS = ("lj", "real", "metal", "si", "cgs", "electron", "micro", "nano")
GRANULAR_UNITS = ("si", "cgs", "lj")
DEFAULT_SKIN = {"lj": 0.3, "si": 0.001, "cgs": 0.1}  # neighbor's default skin per units
DEFAULT_DT = {"lj": 0.005, "real": 1.0, "metal": 0.001, "si": 1e-8, "cgs": 1e-8, "electron": 0.001,
              "micro": 2.0, "nano": 0.00045}


def command_problem(cmd: Command) -> Diagnostic | None:
    """'unknown command ...' / 'not supported yet: ...' for a command, or None if supported."""
    name = cmd.name
    if name not in LIGGGHTS_COMMANDS:
        return Diagnostic(cmd.span, f"unknown command '{name}'{did_you_mean(name, sorted(LIGGGHTS_COMMANDS))}")
    if name not in SUPPORTED_COMMANDS:
        return validate.not_supported(cmd.span, name)
    position = {"fix": 2, "compute": 2, "dump": 2}.get(name)
    if position is None:
        return None
    if len(cmd.args) <= position:
        span = cmd.args[-1].span if cmd.args else cmd.span
        return Diagnostic(span, f"{name} needs an ID, a group and a style")
    style = cmd.args[position]
    if style.text in SUPPORTED_STYLES[name]:
        return None
    if style.text in LIGGGHTS_STYLES[name]:
        return validate.not_supported(style.span, f"{name} {style.text}")
    if "$" in style.text:
        return None
    return Diagnostic(style.span, f"unknown {name} style '{style.text}'"
                                  f"{did_you_mean(style.text, sorted(LIGGGHTS_STYLES[name]))}")


# ---------------------------------------------------------------------------------------
# static variables
# ---------------------------------------------------------------------------------------


class Dynamic(Exception):
    """A value that is only known while running (atom data, thermo output, ...)."""


_TOKEN = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)|(v_\w+|[A-Za-z_]\w*(?:\[\d+\])?)"
                    r"|(\*\*|&&|\|\||==|!=|<=|>=|[-+*/^()<>!,%]))")
_FUNCTIONS = {
    "sqrt": math.sqrt, "exp": math.exp, "ln": math.log, "log": math.log10, "abs": abs,
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin, "acos": math.acos,
    "atan": math.atan, "ceil": math.ceil, "floor": math.floor, "round": round,
}


class ConstantFormula:
    """Evaluates an equal-style formula made only of numbers, PI, other known equal/index
    variables and math functions; anything else (c_, f_, thermo keywords) → Dynamic."""

    def __init__(self, text: str, variable: Callable[[str], str]):
        self.tokens = []
        pos = 0
        text = text.strip()
        while pos < len(text):
            m = _TOKEN.match(text, pos)
            if not m or m.end() == pos:
                raise ValueError(f"cannot read {text[pos:pos + 10]!r} in formula")
            self.tokens.append(m.group(1) or m.group(2) or m.group(3))
            pos = m.end()
        self.k = 0
        self.variable = variable

    def value(self) -> float:
        result = self._or()
        if self.k != len(self.tokens):
            raise ValueError("unexpected text in formula")
        return result

    def _peek(self):
        return self.tokens[self.k] if self.k < len(self.tokens) else None

    def _take(self):
        self.k += 1
        return self.tokens[self.k - 1]

    def _binary(self, ops, nxt):
        left = nxt()
        while self._peek() in ops:
            op = self._take()
            right = nxt()
            left = ops[op](left, right)
        return left

    def _or(self):
        return self._binary({"||": lambda a, b: float(bool(a) or bool(b))}, self._and)

    def _and(self):
        return self._binary({"&&": lambda a, b: float(bool(a) and bool(b))}, self._eq)

    def _eq(self):
        return self._binary({"==": lambda a, b: float(a == b), "!=": lambda a, b: float(a != b)}, self._cmp)

    def _cmp(self):
        return self._binary({"<": lambda a, b: float(a < b), "<=": lambda a, b: float(a <= b),
                             ">": lambda a, b: float(a > b), ">=": lambda a, b: float(a >= b)}, self._add)

    def _add(self):
        return self._binary({"+": lambda a, b: a + b, "-": lambda a, b: a - b}, self._mul)

    def _mul(self):
        return self._binary({"*": lambda a, b: a * b, "/": lambda a, b: a / b,
                             "%": lambda a, b: math.fmod(a, b)}, self._pow)

    def _pow(self):
        return self._binary({"^": lambda a, b: math.pow(a, b)}, self._unary)

    def _unary(self):
        if self._peek() == "-":
            self._take()
            return -self._unary()
        if self._peek() == "!":
            self._take()
            return float(not self._unary())
        return self._atom()

    def _atom(self):
        token = self._take() if self._peek() is not None else None
        if token is None:
            raise ValueError("formula ends too early")
        if token == "(":
            inner = self._or()
            if self._take() != ")":
                raise ValueError("missing ')'")
            return inner
        if token[0].isdigit() or token[0] == ".":
            return float(token)
        if token == "PI":
            return math.pi
        if token in _FUNCTIONS and self._peek() == "(":
            self._take()
            args = [self._or()]
            while self._peek() == ",":
                self._take()
                args.append(self._or())
            self._take()
            return float(_FUNCTIONS[token](*args))
        if token.startswith("v_"):
            try:
                return float(self.variable(token[2:]))
            except KeyError:
                raise Dynamic(token) from None  # defined in a way the static walk cannot follow
        raise Dynamic(token)


def format_equal(value: float) -> str:
    """An equal-style value as LIGGGHTS substitutes it (%.15g)."""
    return "%.15g" % value


# ---------------------------------------------------------------------------------------
# the static walk
# ---------------------------------------------------------------------------------------


@dataclass
class Template:
    radius: float
    density: float | None
    atom_type: int | None  # 1-based as written


@dataclass
class CheckReport:
    """What `--check` found: diagnostics (all of them) and, for a clean deck, a summary."""

    path: str
    diagnostics: list[Diagnostic] = field(default_factory=list)
    runs: int = 0
    summary: list[str] = field(default_factory=list)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == "error"]

    @property
    def ok(self) -> bool:
        return not self.errors


@dataclass
class _Variable:
    style: str
    value: str | None  # text for index/string, formula for equal; None = only known at run time


class Checker:
    """Walks one deck (and its includes) statically."""

    def __init__(self, path: str, variables: dict[str, list[str]] | None = None):
        self.report = CheckReport(path)
        self.seen: set[tuple] = set()
        self.cli_variables = {k: (v if isinstance(v, list) else [v]) for k, v in (variables or {}).items()}
        self.variables: dict[str, _Variable] = {k: _Variable("index", v[0] if v else "")
                                                for k, v in self.cli_variables.items()}
        self.include_depth = 0
        self.before_box: set[str] = set()
        self.misspelt: set[str] = set()  # commands the user probably meant (no cascades)
        self.reset()

    def reset(self) -> None:
        """`clear`: back to the defaults of a fresh LIGGGHTS (variables survive)."""
        self.units = "lj"
        self.units_span: SourceSpan | None = None
        self.dimension = 3
        self.n_types: int | None = None
        self.box = False
        self.properties: dict[str, Command] = {}
        self.pair: Command | None = None
        self.pair_spec: ContactSpec | None = None
        self.pair_implied: dict[str, float] = {}
        self.pair_coeff_pairs: set[tuple[int, int]] = set()  # 1-based (i <= j) pairs covered
        self.walls: dict[str, tuple[Command, object | None]] = {}
        self.fixes: dict[str, str] = {}
        self.computes: set[str] = set()
        self.comm_vel = False
        self.newton_pair = True
        self.soft = self.hard = False
        self.dt: float | None = None
        self.neigh_delay, self.neigh_every = 10, 1  # LIGGGHTS defaults
        self.skin: float | None = None  # `neighbor SKIN bin`; None = the units' default
        self.max_speed: float | None = None  # largest |v| given by `set ... vx vy vz`
        self.single_types: list[int | None] = []  # atom type of each `create_atoms T single`, by id
        self.gravity: tuple[float, list[float]] | None = None  # fix gravity magnitude, direction
        self.block_extents: dict[str, tuple[float, float, float]] = {}  # block regions (lattice units ignored)
        self.box_extent: tuple[float, float, float] | None = None
        self.neigh_span: SourceSpan | None = None
        self.templates: dict[str, Template] = {}
        self.sizes: list[Template] = []
        self.table: MaterialTable | None = None

    # ---- diagnostics ------------------------------------------------------------------
    def add(self, diagnostic: Diagnostic) -> None:
        span = diagnostic.span
        key = (span.file, span.line, span.column, diagnostic.message) if span else (None, diagnostic.message)
        if key not in self.seen:
            self.seen.add(key)
            self.report.diagnostics.append(diagnostic)

    def error(self, span, message, hint=None) -> None:
        self.add(Diagnostic(span, message, "error", hint))

    def absorb(self, exc: DeckError) -> None:
        for d in exc.diagnostics:
            self.add(d)

    # ---- variables --------------------------------------------------------------------
    def lookup(self, name: str) -> str:
        if name.startswith("$("):
            try:
                return "%.20g" % ConstantFormula(name[2:-1], self.lookup).value()
            except (ValueError, ZeroDivisionError, OverflowError, TypeError, IndexError):
                raise Dynamic(name) from None
        var = self.variables.get(name)
        if var is None:
            raise KeyError(name)
        if var.value is None:
            raise Dynamic(name)
        if var.style == "equal":
            try:
                return format_equal(ConstantFormula(var.value, self.lookup).value())
            except (ValueError, ZeroDivisionError, OverflowError, TypeError, IndexError):
                raise Dynamic(name) from None
        return var.value

    def define_variable(self, cmd: Command) -> None:
        if len(cmd.args) < 2:
            self.error(cmd.span, "variable needs a name and a style")
            return
        name, style = cmd.args[0].text, cmd.args[1].text
        rest = [w.text for w in cmd.args[2:]]
        if name in self.cli_variables:
            if style not in ("index", "delete"):
                self.error(cmd.args[1].span, f"Cannot redefine variable as a different style: '{name}' "
                                             f"is set with -var (index style) on the command line")
            return
        if style == "delete":
            self.variables.pop(name, None)
        elif style in ("index", "world", "universe", "uloop"):
            if name not in self.variables:
                self.variables[name] = _Variable("index", rest[0] if rest else "")
        elif style == "loop":
            if name not in self.variables:
                first = rest[0] if len(rest) >= 2 and rest[0].isdigit() and rest[1].isdigit() else "1"
                self.variables[name] = _Variable("index", first)
        elif style == "string":
            self.variables[name] = _Variable("string", " ".join(rest))
        elif style == "equal":
            self.variables[name] = _Variable("equal", " ".join(rest))
        elif style == "getenv":
            self.variables[name] = _Variable("string", os.environ.get(rest[0], "") if rest else "")
        elif style in ("file", "atomfile", "atom", "python", "format"):
            self.variables[name] = _Variable(style, None)
        else:
            styles = ("delete", "index", "loop", "world", "universe", "uloop", "string", "getenv", "file",
                      "atomfile", "equal", "atom")
            self.error(cmd.args[1].span, f"unknown variable style '{style}'{did_you_mean(style, styles)}")
        if style in ("equal", "atom"):
            self._lammps_thermo_in_formula(name, cmd.args[2:])

    def _lammps_thermo_in_formula(self, name: str, words) -> None:
        """A formula naming temp, pe, press, ... stops the run where it is evaluated ("Invalid
        thermo keyword in variable formula" [obs]); only a warning here, it may never be."""
        for word in words:
            depth_args = []  # per open paren: True when a group/compute function opened it (IDs inside)
            pending = False
            for m in _TOKEN.finditer(word.text):
                token, op = m.group(2), m.group(3)
                if op == "(":
                    depth_args.append(pending)
                pending = False
                if op == ")" and depth_args:
                    depth_args.pop()
                if token is None:
                    continue
                if word.text[m.end():].lstrip().startswith("("):
                    pending = token not in _FUNCTIONS
                    continue
                if token in _LAMMPS_ONLY_THERMO and not any(depth_args):
                    span = word.span
                    if span is not None and "\n" not in word.text:  # point at the name itself
                        column = span.column + int(word.quoted) + m.start(2)
                        span = SourceSpan(span.file, span.line, column, span.line, column + len(token), span.text)
                    self.add(Diagnostic(span, f"variable '{name}' uses '{token}', which LIGGGHTS 3.8 does not "
                                                   "have: evaluating it stops with 'Invalid thermo keyword in "
                                                   "variable formula'", "warning",
                                        "LIGGGHTS 3.8 has no temperature, pressure or potential-energy keywords; "
                                        "ke is the kinetic energy"))

    # ---- walking ----------------------------------------------------------------------
    def walk_file(self, path: str, text: str | None = None) -> None:
        try:
            lines = read_deck(path, text)
        except DeckError as exc:
            self.absorb(exc)
            return
        for line in lines:
            try:
                line = substitute(line, self.lookup)
            except Dynamic:
                # its value only exists while running; a box made this way still exists
                if line.text.split()[0] in ("create_box", "read_data", "read_restart"):
                    self.box, self.n_types = True, None
                continue
            except DeckError as exc:
                self.absorb(exc)
                continue
            try:
                cmd = parse_line(line)
            except DeckError as exc:
                self.absorb(exc)
                continue
            if cmd.name == "quit":
                return
            try:
                self.command(cmd)
            except DeckError as exc:
                self.absorb(exc)

    def command(self, cmd: Command) -> None:
        problem = command_problem(cmd)
        if problem is not None:
            self.add(problem)
            if cmd.name not in LIGGGHTS_COMMANDS:
                self.misspelt.add(suggest(cmd.name, LIGGGHTS_COMMANDS) or cmd.name)
            if cmd.name == "fix" and len(cmd.args) >= 1:
                self.fixes[cmd.args[0].text] = "?"
            if cmd.name == "compute" and len(cmd.args) >= 1:
                self.computes.add(cmd.args[0].text)  # it exists, even if unsupported
            return
        if not self.box and cmd.name in NEED_BOX:
            if cmd.name not in self.before_box:  # once per command name: the cause is the same
                self.before_box.add(cmd.name)
                self.error(cmd.span, f"{cmd.name.capitalize()} command before simulation box is defined",
                           "define the box first with create_box, read_data or read_restart")
            return
        handler = HANDLERS.get(cmd.name)
        if handler is not None:
            handler(self, cmd)

    # ---- the run-time requirements ----------------------------------------------------
    def validate_run(self, cmd: Command) -> None:
        self.report.runs += 1
        if cmd.args:
            try:
                validate.parse_int(cmd.args[0], "the number of steps")
            except DeckError as exc:
                self.absorb(exc)
        if not self.box:
            self.error(cmd.span, "Run command before simulation box is defined",
                       "define the box first with create_box, read_data or read_restart")
            return
        if self.pair is None:
            return
        if self.pair_spec is None:
            return  # the pair_style line already has its error
        if self.units not in GRANULAR_UNITS:
            self.error(self.units_span or self.pair.span,
                       f"granular pair styles need units si, cgs or lj, not '{self.units}'")
        missing = [(i, j) for i in range(1, (self.n_types or 0) + 1) for j in range(i, (self.n_types or 0) + 1)
                   if (i, j) not in self.pair_coeff_pairs]
        if missing and not self.pair_coeff_pairs:
            self.error(cmd.span, "All pair coeffs are not set: add 'pair_coeff * *' after pair_style",
                       "granular styles take their coefficients from fix property/global; pair_coeff * * is still required")
        elif missing:
            shown = ", ".join(f"{i}-{j}" for i, j in missing[:6]) + (", ..." if len(missing) > 6 else "")
            self.error(cmd.span, f"All pair coeffs are not set: no pair_coeff for types {shown}",
                       "granular styles normally use 'pair_coeff * *'")
        if not self.comm_vel:
            self.error(cmd.span, "Pair granular requires ghost atoms store velocity: add "
                                 "'communicate single vel yes'")
        if self.newton_pair and self.pair_spec.tangential == TangentialModel.HISTORY:
            self.error(cmd.span, "Pair granular with shear history requires newton pair off: add 'newton off'")
        youngs = self.properties.get("youngsModulus")
        if self.units_span is None and youngs is not None and self.units == "lj":
            values = [w.text for w in youngs.args[5:]]
            if any(validate._FLOAT.match(v) and float(v) >= 1e4 for v in values):
                self.add(Diagnostic(youngs.span, "units were never set (so they are lj) but youngsModulus "
                                                 "looks like SI: did you forget 'units si'?", "warning"))
        if self.neigh_delay != 0:
            self.add(Diagnostic(self.neigh_span or cmd.span, "It is heavily recommended to use "
                                "'neigh_modify delay 0' with granular pair styles", "warning"))
        if self.n_types is None:
            return
        specs = [self.pair_spec]
        origins = [self.pair.span]
        for wall_cmd, wall in self.walls.values():
            if wall is not None:
                specs.append(wall.contact)
                origins.append(wall_cmd.span)
        try:
            self.table = validate.material_table(self.properties, specs, self.n_types, self.units,
                                                 self.soft, self.hard, origins=origins,
                                                 implied=self.pair_implied)
        except DeckError as exc:
            self.table = None
            self.absorb(exc)
            return
        found = self.advice()
        if found is not None:  # dt above 20 % of the Rayleigh time, Hertz time, skin: warnings at `run`
            for message in found[0].warnings():
                self.add(Diagnostic(cmd.span, message, "warning"))

    # ---- summary ----------------------------------------------------------------------
    def summarise(self) -> list[str]:
        lines = [f"units {self.units}, {self.n_types if self.n_types is not None else '?'} atom type(s), "
                 f"{self.report.runs} run command(s) checked"]
        if self.pair_spec is not None:
            style = self.pair.args[0].text if self.pair and self.pair.args else "?"
            lines.append(f"pair_style {style}: {self.pair_spec.describe()}")
        for wall_id, (_, wall) in self.walls.items():
            if wall is not None:
                where = " ".join(f"{g:g}" if isinstance(g, float) else str(g) for g in wall.geometry)
                lines.append(f"fix {wall_id} wall/gran ({where}, wall type {wall.wall_type + 1}): "
                             f"{wall.contact.describe()}")
        if self.table is not None:
            lines.append(f"material table ({self.table.n_types} type(s)):")
            deck_names = {p.field: p.name for p in PROPERTIES.values()}
            for name, array in self.table.values.items():
                lines.append(f"  {deck_names.get(name, name):34s} {_show(array)}")
        found = self.advice()
        if found is not None and found[0].hertz_time is not None:
            a = found[0]
            line = (f"Hertz time {a.hertz_time:.4g}{a.unit} at impact speed {a.impact_speed:.3g} "
                    f"(dt = {100.0 * a.hertz_fraction:.3g} %)")
            if a.skin_ratio is not None:
                line += f"; half skin / distance moved between rebuild checks = {a.skin_ratio:.3g}"
            lines.append(line)
        rayleigh = self.rayleigh()
        if rayleigh:
            lines.append(rayleigh)
        return lines

    def advice(self):
        """advisor.Advice for the sizes, templates and speeds known so far (None if no table)."""
        from pyliggghts.advisor import advise

        table = self.table
        sizes = list(self.sizes) + list(self.templates.values())
        if table is None or not sizes:
            return None
        sizes = [s for s in sizes if s.density is not None and s.radius > 0]
        if not sizes:
            return None
        dt = self.dt if self.dt is not None else DEFAULT_DT.get(self.units, 0.005)
        skin = self.skin if self.skin is not None else DEFAULT_SKIN.get(self.units)
        speed = [self.max_speed] if self.max_speed is not None else None
        gravity = height = 0.0
        if self.gravity is not None and self.box_extent is not None:
            d = np.asarray(self.gravity[1], dtype=float)
            gravity = self.gravity[0]
            height = float(abs(np.asarray(self.box_extent) @ (d / np.sqrt(d @ d))))
        known = speed is not None or gravity * height > 0
        return advise(dt, [s.radius for s in sizes], [s.density for s in sizes],
                      [(s.atom_type or 1) - 1 for s in sizes], table.get("youngs_modulus"),
                      table.get("poisson_ratio"), speed=speed, gravity=gravity, drop_height=height,
                      skin=skin if known else None, every=self.neigh_every, delay=self.neigh_delay,
                      units=self.units), sizes

    def rayleigh(self) -> str | None:
        """dt as a fraction of the Rayleigh time of the smallest particle (when known)."""
        found = self.advice()
        if found is None:
            return None
        advice, sizes = found
        if advice.rayleigh_time is None:
            return None
        smallest = sizes[advice.rayleigh_atom]
        t, t_r, dt = (smallest.atom_type or 1) - 1, advice.rayleigh_time, advice.dt
        unit = advice.unit
        return (f"time step {dt:g}{unit} = {100.0 * dt / t_r:.3g} % of the Rayleigh time {t_r:.4g}{unit} of the "
                f"smallest particle (r = {smallest.radius:g}, density {smallest.density:g}, type {t + 1})")


def _show(array: np.ndarray) -> str:
    """A material array on one line: '0.5', '5e+06 1e+07' or '0.5 0.7 / 0.7 0.9' (rows)."""
    if array.ndim == 0:
        return f"{float(array):g}"
    if array.ndim == 1:
        return " ".join(f"{v:g}" for v in array)
    return " / ".join(" ".join(f"{v:g}" for v in row) for row in array)


# ---------------------------------------------------------------------------------------
# command handlers (one small function per command name)
# ---------------------------------------------------------------------------------------


def _first(cmd: Command, what: str) -> Word:
    if not cmd.args:
        raise DeckError.at(cmd.span, f"{cmd.name} needs {what}")
    return cmd.args[0]


def _units(ch: Checker, cmd: Command) -> None:
    word = _first(cmd, "a unit style")
    if word.text not in UNITS:
        ch.error(word.span, f"unknown units '{word.text}'{did_you_mean(word.text, UNITS)}",
                 f"choices: {', '.join(UNITS)}")
        return
    ch.units, ch.units_span = word.text, word.span


def _dimension(ch: Checker, cmd: Command) -> None:
    word = _first(cmd, "2 or 3")
    if word.text not in ("2", "3"):
        ch.error(word.span, f"dimension must be 2 or 3, got '{word.text}'")
        return
    ch.dimension = int(word.text)


def _create_box(ch: Checker, cmd: Command) -> None:
    if ch.box:
        raise DeckError.at(cmd.span, "Cannot create_box after simulation box is defined")
    if len(cmd.args) < 2:
        raise DeckError.at(cmd.span, "create_box needs the number of atom types and a region")
    n = validate.parse_int(cmd.args[0], "the number of atom types")
    if n < 1:
        raise DeckError.at(cmd.args[0].span, f"create_box needs at least 1 atom type, got {n}")
    ch.n_types, ch.box = n, True
    ch.box_extent = ch.block_extents.get(cmd.args[1].text)


def _read_data(ch: Checker, cmd: Command) -> None:
    ch.box = True
    word = _first(cmd, "a file name")
    for candidate in (Path(word.text), Path(cmd.span.file).parent / word.text):
        if candidate.is_file():
            try:
                head = candidate.read_text(errors="replace").splitlines()[:40]
            except OSError:
                return
            for text in head:
                m = re.match(r"\s*(\d+)\s+atom\s+types", text)
                if m:
                    ch.n_types = int(m.group(1))
            return


def _read_restart(ch: Checker, cmd: Command) -> None:
    ch.box = True  # the type count lives in the binary file; type checks are skipped


def _newton(ch: Checker, cmd: Command) -> None:
    word = _first(cmd, "on or off")
    if word.text not in ("on", "off"):
        raise DeckError.at(word.span, f"newton takes on or off, got '{word.text}'")
    ch.newton_pair = word.text == "on"
    if len(cmd.args) > 1:
        if cmd.args[1].text not in ("on", "off"):
            raise DeckError.at(cmd.args[1].span, f"newton takes on or off, got '{cmd.args[1].text}'")


def _communicate(ch: Checker, cmd: Command) -> None:
    texts = cmd.arg_texts()
    if texts and texts[0] not in ("single", "multi"):
        raise DeckError.at(cmd.args[0].span, f"communicate style must be single or multi, got '{texts[0]}'")
    for k, text in enumerate(texts):
        if text == "vel":
            if k + 1 >= len(texts) or texts[k + 1] not in ("yes", "no"):
                span = cmd.args[k + 1].span if k + 1 < len(texts) else cmd.args[k].span
                raise DeckError.at(span, "'vel' takes yes or no")
            ch.comm_vel = texts[k + 1] == "yes"


def _pair_style(ch: Checker, cmd: Command) -> None:
    ch.pair, ch.pair_spec, ch.pair_implied = cmd, None, {}
    ch.pair_coeff_pairs = set()  # a new pair style needs its coefficients again
    warnings: list[Diagnostic] = []
    ch.pair_spec = validate.contact_from_pair_style(cmd, dimension=ch.dimension, warnings=warnings)
    for warning in warnings:
        ch.add(warning)
    ch.pair_implied = validate.positional_properties(cmd)


def _type_range(word: Word, n_types: int | None) -> range:
    """The 1-based types a pair_coeff index stands for: '*', 'n', 'n*', '*n', 'm*n'."""
    top = n_types if n_types is not None else 10 ** 6
    m = re.fullmatch(r"(\d*)\*(\d*)", word.text)
    if m:
        lo = int(m.group(1)) if m.group(1) else 1
        hi = int(m.group(2)) if m.group(2) else top
    else:
        lo = hi = validate.parse_int(word, "an atom type in pair_coeff")
    if n_types is not None and not (1 <= lo <= hi <= n_types):
        raise DeckError.at(word.span, f"pair_coeff atom type {word.text} is outside 1..{n_types}"
                           if not m else f"pair_coeff type range {word.text} is outside 1..{n_types}")
    return range(lo, hi + 1)


def _pair_coeff(ch: Checker, cmd: Command) -> None:
    if ch.pair is None:
        if "pair_style" in ch.misspelt:
            return  # the misspelt pair_style line has its own error
        raise DeckError.at(cmd.span, "pair_coeff before pair_style", "define pair_style first")
    if len(cmd.args) < 2:
        raise DeckError.at(cmd.span, "pair_coeff needs two atom types (granular styles: pair_coeff * *)")
    rows, columns = (_type_range(word, ch.n_types) for word in cmd.args[:2])
    if len(cmd.args) > 2 and ch.pair_spec is not None:
        raise DeckError.at(cmd.args[2].span, "granular pair styles take no pair_coeff coefficients: "
                                             "write 'pair_coeff * *'")
    if ch.n_types is not None:
        ch.pair_coeff_pairs.update((min(i, j), max(i, j)) for i in rows for j in columns)


def _check_type(ch: Checker, word: Word, what: str) -> int | None:
    t = validate.parse_int(word, what)
    if ch.n_types is not None and not 1 <= t <= ch.n_types:
        ch.error(word.span, f"{what} {t} is outside 1..{ch.n_types} (create_box defines {ch.n_types})")
        return None
    return t


def _fix(ch: Checker, cmd: Command) -> None:
    fix_id, style = cmd.args[0].text, cmd.args[2].text
    ch.fixes[fix_id] = style
    _FIX_HANDLERS.get(style, lambda ch, cmd: None)(ch, cmd)
    if style.startswith("wall/gran"):
        _fix_wall_gran(ch, cmd)


def _fix_property_global(ch: Checker, cmd: Command) -> None:
    if len(cmd.args) < 4:
        raise DeckError.at(cmd.args[2].span, "property/global needs a property name, a style and values")
    name = cmd.args[3]
    if name.text not in PROPERTIES:
        # other property/global fixes (for user formulas) are legal; note likely typos only
        close = suggest(name.text, PROPERTIES, cutoff=0.8)
        if close:
            best = f" — did you mean '{close}'?"
            ch.add(Diagnostic(name.span, f"property '{name.text}' is not used by any contact model{best}",
                              "warning"))
        return
    ch.properties[name.text] = cmd


def _fix_wall_gran(ch: Checker, cmd: Command) -> None:
    fix_id = cmd.args[0].text
    ch.walls[fix_id] = (cmd, None)
    warnings: list[Diagnostic] = []
    wall = validate.wall_from_fix(cmd, ch.n_types if ch.n_types is not None else 10 ** 9, warnings=warnings)
    for warning in warnings:
        ch.add(warning)
    ch.walls[fix_id] = (cmd, wall)


def _keyword_values(words, names):
    """{keyword: index} of the first occurrence of each keyword in `names`."""
    found = {}
    for k, w in enumerate(words):
        if w.text in names and w.text not in found:
            found[w.text] = k
    return found


GRAVITY_STYLES = {"vector": 3, "chute": 1, "spherical": 2, "gradient": 4}


def _fix_gravity(ch: Checker, cmd: Command) -> None:
    """fix ID group gravity MAGNITUDE vector X Y Z (the other 3.8 styles are not supported yet)."""
    words = cmd.args[3:]
    if not words:
        raise DeckError.at(cmd.args[2].span, "Illegal fix gravity command: needs a magnitude and a style",
                           "e.g. fix g all gravity 9.81 vector 0.0 0.0 -1.0")
    validate.parse_float(words[0], "the gravity magnitude")
    if len(words) < 2 or words[1].text not in GRAVITY_STYLES:
        span = words[1].span if len(words) > 1 else words[0].span
        got = f" '{words[1].text}'" if len(words) > 1 else ""
        raise DeckError.at(span, f"Illegal fix gravity command: unknown style{got}"
                                 f"{did_you_mean(words[1].text, GRAVITY_STYLES) if len(words) > 1 else ''}",
                           "e.g. fix g all gravity 9.81 vector 0.0 0.0 -1.0")
    style = words[1].text
    if style != "vector":
        raise DeckError.at(words[1].span, f"not supported yet: fix gravity {style}")
    if len(words) != 5:
        raise DeckError.at(words[1].span, f"Illegal fix gravity command: 'vector' needs 3 numbers, got {len(words) - 2}")
    direction = [validate.parse_float(w, "a gravity direction component") for w in words[2:]]
    if not any(direction):
        raise DeckError.at(words[1].span, "Illegal fix gravity command: the direction vector is zero")
    magnitude = validate.parse_float(words[0], "the gravity magnitude")
    if all(math.isfinite(v) for v in (magnitude, *direction)):
        ch.gravity = (abs(magnitude), direction)  # for the advisor's free-fall impact speed


def _fix_particletemplate(ch: Checker, cmd: Command) -> None:
    words = cmd.args[3:]
    at = _keyword_values(words, ("atom_type", "radius", "density"))
    atom_type = None
    if "atom_type" in at and at["atom_type"] + 1 < len(words):
        atom_type = _check_type(ch, words[at["atom_type"] + 1], "atom_type")
    radius = density = None
    for key in ("radius", "density"):
        if key in at and at[key] + 2 < len(words):
            kind = words[at[key] + 1].text
            k = at[key] + 2
            if kind in ("gaussian", "lognormal", "uniform") and words[k].text in ("number", "mass"):
                k += 1  # 'radius gaussian number mu sigma'
            if kind in ("constant", "gaussian", "lognormal", "uniform") and k < len(words):
                value = validate.parse_float(words[k], f"the template {key}")
                if value <= 0:
                    ch.error(words[k].span, f"template {key} must be > 0, got {words[k].text}")
                if key == "radius":
                    radius = value
                else:
                    density = value
    if radius is not None:
        ch.templates[cmd.args[0].text] = Template(radius, density, atom_type)


def _unfix(ch: Checker, cmd: Command) -> None:
    word = _first(cmd, "a fix ID")
    if word.text not in ch.fixes:
        raise DeckError.at(word.span, f"Could not find fix ID to delete ('{word.text}')"
                                      f"{did_you_mean(word.text, ch.fixes)}")
    del ch.fixes[word.text]
    ch.walls.pop(word.text, None)
    ch.templates.pop(word.text, None)
    for name, prop in list(ch.properties.items()):
        if prop.args and prop.args[0].text == word.text:
            del ch.properties[name]


def _yes_no(attr: str):
    def handler(ch: Checker, cmd: Command) -> None:
        word = _first(cmd, "yes or no")
        if word.text not in ("yes", "no"):
            raise DeckError.at(word.span, f"{cmd.name} takes yes or no, got '{word.text}'")
        setattr(ch, attr, word.text == "yes")
    return handler


def _timestep(ch: Checker, cmd: Command) -> None:
    dt = validate.parse_float(_first(cmd, "a time step"), "the time step")
    if dt <= 0:
        raise DeckError.at(cmd.args[0].span, f"the time step must be > 0, got {cmd.args[0].text}")
    ch.dt = dt


def _create_atoms(ch: Checker, cmd: Command) -> None:
    atom_type = _check_type(ch, _first(cmd, "an atom type"), "create_atoms atom type")
    if len(cmd.args) > 1 and cmd.args[1].text == "single":  # ids 1, 2, ... in creation order
        ch.single_types.append(atom_type)


def _set(ch: Checker, cmd: Command) -> None:
    words = cmd.args
    if len(words) < 2:
        raise DeckError.at(cmd.span, "set needs a style (atom, type, group, region) and an ID")
    atom_type = None
    if words[0].text == "type" and words[1].text.isdigit():
        atom_type = int(words[1].text)
    elif words[0].text == "atom" and words[1].text.isdigit() and 0 < int(words[1].text) <= len(ch.single_types):
        atom_type = ch.single_types[int(words[1].text) - 1]
    at = _keyword_values(words[2:], ("diameter", "density", "type", "vx", "vy", "vz"))
    values = {}
    for key, k in at.items():
        if 2 + k + 1 >= len(words):
            raise DeckError.at(words[2 + k].span, f"'{key}' needs a value")
        word = words[2 + k + 1]
        if key == "type":
            if _check_type(ch, word, "set atom type") is not None:
                atom_type = int(word.text)
        else:
            values[key] = validate.parse_float(word, f"the {key}")
    speed = math.sqrt(sum(values.get(k, 0.0) ** 2 for k in ("vx", "vy", "vz")))
    if any(k in values for k in ("vx", "vy", "vz")) and math.isfinite(speed):
        ch.max_speed = max(ch.max_speed or 0.0, speed)
    if "diameter" in values:
        ch.sizes.append(Template(0.5 * values["diameter"], values.get("density"), atom_type))


def _include(ch: Checker, cmd: Command) -> None:
    word = _first(cmd, "a file name")
    candidates = [Path(word.text), Path(cmd.span.file).parent / word.text]
    for candidate in candidates:
        if candidate.is_file():
            if ch.include_depth > 20:
                raise DeckError.at(word.span, "include nesting deeper than 20 files")
            ch.include_depth += 1
            try:
                ch.walk_file(str(candidate))
            finally:
                ch.include_depth -= 1
            return
    raise DeckError.at(word.span, f"include file '{word.text}' not found")


def _region(ch: Checker, cmd: Command) -> None:
    if len(cmd.args) < 2:
        raise DeckError.at(cmd.span, "region needs an ID and a style")
    style = cmd.args[1]
    if style.text not in REGION_STYLES:
        raise DeckError.at(style.span, f"unknown region style '{style.text}'"
                                       f"{did_you_mean(style.text, REGION_STYLES)}")
    if style.text == "block" and len(cmd.args) >= 8 and all(validate._FLOAT.match(w.text) for w in cmd.args[2:8]):
        b = [float(w.text) for w in cmd.args[2:8]]
        ch.block_extents[cmd.args[0].text] = (b[1] - b[0], b[3] - b[2], b[5] - b[4])


def _neighbor(ch: Checker, cmd: Command) -> None:
    skin = validate.parse_float(_first(cmd, "a skin distance and a style"), "the neighbor skin")
    if skin < 0:
        raise DeckError.at(cmd.args[0].span, f"the neighbor skin must be >= 0, got {cmd.args[0].text}")
    ch.skin = skin


def _neigh_modify(ch: Checker, cmd: Command) -> None:
    words = cmd.args
    for k, word in enumerate(words):
        if word.text in ("delay", "every") and k + 1 < len(words):
            value = validate.parse_int(words[k + 1], f"neigh_modify {word.text}")
            if value < (0 if word.text == "delay" else 1):
                raise DeckError.at(words[k + 1].span, f"neigh_modify {word.text} must be "
                                                      f"{'>= 0' if word.text == 'delay' else '>= 1'}")
            setattr(ch, "neigh_" + word.text, value)
            ch.neigh_span = cmd.span
    if ch.neigh_delay % ch.neigh_every:
        raise DeckError.at(cmd.span, "Neighbor delay must be 0 or multiple of every setting")


# dump custom / custom/vtk columns of LIGGGHTS 3.8 (deck_conventions §2.4; superquadric
# fields for that atom style; density/p/rho for custom/vtk)
DUMP_COLUMNS = frozenset("""
id mol id_multisphere type element mass x y z xs ys zs xu yu zu xsu ysu zsu ix iy iz vx vy vz fx fy fz
q mux muy muz mu radius diameter omegax omegay omegaz angmomx angmomy angmomz tqx tqy tqz density p rho
shapex shapey shapez quat1 quat2 quat3 quat4 blockiness1 blockiness2 inertiax inertiay inertiaz
""".split())
_DUMP_REFERENCE = re.compile(r"[cfv]_[A-Za-z0-9_]+(\[\d+\])?\Z")


def _dump(ch: Checker, cmd: Command) -> None:
    if len(cmd.args) < 5:
        raise DeckError.at(cmd.span, "dump needs an ID, a group, a style, N and a file name")
    validate.parse_int(cmd.args[3], "the dump interval N")
    if cmd.args[2].text not in ("custom", "custom/vtk"):
        return
    if len(cmd.args) == 5:
        raise DeckError.at(cmd.args[4].span, f"dump {cmd.args[2].text} needs at least one column")
    for word in cmd.args[5:]:
        if word.text not in DUMP_COLUMNS and not _DUMP_REFERENCE.match(word.text):
            ch.error(word.span, f"Invalid attribute '{word.text}' in dump {cmd.args[2].text} command"
                                f"{did_you_mean(word.text, sorted(DUMP_COLUMNS))}")


# LAMMPS keywords LIGGGHTS 3.8 dropped (no temperature, pressure or potential-energy tally) [obs]
_LAMMPS_ONLY_THERMO = frozenset("""
temp press pe etotal enthalpy evdwl ecoul epair ebond eangle edihed eimp emol elong etail
pxx pyy pzz pxy pxz pyz ecouple econserve
""".split())


def thermo_keyword_problem(text: str) -> tuple[str, str | None] | None:
    """(message, hint) for a `thermo_style custom` keyword the run would refuse, else None.

    3.8 accepts output.thermo.LIGGGHTS_KEYWORDS; pyliggghts computes the ones in its HEADERS
    (the run and --check share this verdict).
    """
    from pyliggghts.output import thermo

    if text in thermo.HEADERS:
        return None
    if text in thermo.LIGGGHTS_KEYWORDS:
        return (f"thermo keyword '{text}' is valid in LIGGGHTS 3.8 but pyliggghts does not compute it",
                "pyliggghts computes: " + " ".join(thermo.HEADERS))
    message = f"Invalid keyword '{text}' in thermo_style custom command"
    if text in _LAMMPS_ONLY_THERMO:  # a near name ('temp' ~ 'step') would mislead here
        return message, "LIGGGHTS 3.8 has no temperature, pressure or potential-energy keywords; ke is the kinetic energy"
    return message + did_you_mean(text, thermo.HEADERS), None


def _thermo_style(ch: Checker, cmd: Command) -> None:
    """thermo_style custom: LIGGGHTS resolves keywords, c_ and f_ references at this line."""
    if not cmd.args or cmd.args[0].text != "custom":
        return
    for word in cmd.args[1:]:
        text = word.text
        m = re.fullmatch(r"([cfv])_([A-Za-z0-9_]+)(\[\d+\])?", text)
        if m is None:
            problem = thermo_keyword_problem(text)
            if problem is not None:
                ch.error(word.span, *problem)
        elif m.group(1) == "c" and m.group(2) not in ch.computes:
            ch.error(word.span, f"Could not find thermo custom compute ID '{m.group(2)}'"
                                f"{did_you_mean(m.group(2), ch.computes)}",
                     "define the compute before thermo_style")
        elif m.group(1) == "f" and m.group(2) not in ch.fixes:
            ch.error(word.span, f"Could not find thermo custom fix ID '{m.group(2)}'"
                                f"{did_you_mean(m.group(2), ch.fixes)}",
                     "define the fix before thermo_style")


def _compute(ch: Checker, cmd: Command) -> None:
    ch.computes.add(cmd.args[0].text)


def _uncompute(ch: Checker, cmd: Command) -> None:
    word = _first(cmd, "a compute ID")
    if word.text not in ch.computes:
        raise DeckError.at(word.span, f"Could not find compute ID to delete ('{word.text}')"
                                      f"{did_you_mean(word.text, ch.computes)}")
    ch.computes.discard(word.text)


def _print(ch: Checker, cmd: Command) -> None:
    """print substitutes its quoted text again when it runs (deck_conventions §2.2): an
    undefined variable there makes LIGGGHTS 3.8 abort without a message, so report it now."""
    for word in cmd.args:
        if not word.quoted or "$" not in word.text:
            continue
        start = SourceSpan(word.span.file, word.span.line, word.span.column + 1, text=word.span.text)
        try:
            substitute(LogicalLine(word.text, start), ch.lookup)
        except Dynamic:
            pass


def _if(ch: Checker, cmd: Command) -> None:
    """Variables defined inside if/then/else commands may exist afterwards: mark them as
    known only at run time, so later references are not called undefined."""
    for word in cmd.args[1:]:
        if not word.quoted:
            continue
        for piece in re.split(r";|\n", word.text):
            parts = piece.split()
            if len(parts) >= 2 and parts[0] == "variable" and parts[1] not in ch.variables:
                ch.variables[parts[1]] = _Variable("dynamic", None)


def _clear(ch: Checker, cmd: Command) -> None:
    ch.reset()


# commands LIGGGHTS refuses before create_box / read_data / read_restart ("X command before
# simulation box is defined"; checked with the 3.8 binary for fix, pair_coeff, create_atoms, set)
NEED_BOX = frozenset("fix compute dump pair_coeff create_atoms set group velocity displace_atoms "
                     "delete_atoms write_data write_restart".split())

HANDLERS: dict[str, Callable[[Checker, Command], None]] = {
    "units": _units,
    "dimension": _dimension,
    "create_box": _create_box,
    "read_data": _read_data,
    "read_restart": _read_restart,
    "newton": _newton,
    "communicate": _communicate,
    "pair_style": _pair_style,
    "pair_coeff": _pair_coeff,
    "fix": _fix,
    "unfix": _unfix,
    "soft_particles": _yes_no("soft"),
    "hard_particles": _yes_no("hard"),
    "timestep": _timestep,
    "create_atoms": _create_atoms,
    "set": _set,
    "include": _include,
    "region": _region,
    "variable": lambda ch, cmd: ch.define_variable(cmd),
    "run": lambda ch, cmd: ch.validate_run(cmd),
    "clear": _clear,
    "print": _print,
    "thermo_style": _thermo_style,
    "compute": _compute,
    "uncompute": _uncompute,
    "dump": _dump,
    "if": _if,
    "neigh_modify": _neigh_modify,
    "neighbor": _neighbor,
}

_FIX_HANDLERS: dict[str, Callable[[Checker, Command], None]] = {
    "property/global": _fix_property_global,
    "particletemplate/sphere": _fix_particletemplate,
    "gravity": _fix_gravity,
}


# ---------------------------------------------------------------------------------------
# entry points
# ---------------------------------------------------------------------------------------


def analyse(path, variables=None, text: str | None = None) -> CheckReport:
    """The full report for one deck: every diagnostic, and a summary when it is clean."""
    checker = Checker(os.fspath(path), variables)
    checker.walk_file(os.fspath(path), text)
    if checker.report.ok:
        checker.report.summary = checker.summarise()
    return checker.report


def check(path, variables=None) -> list[Diagnostic]:
    """What `--check` prints: every problem of the deck (empty for a valid deck)."""
    return analyse(path, variables).diagnostics
