"""The dry run of one deck: each line through the interpreter (dry-run mode), every problem kept.

A line that fails leaves the state as the handler left it and the walk goes on with the next
line, so independent problems are all reported; a line whose text needs a value known only
while running (variables.UNKNOWN) is not checked. On top of the run's own errors and
warnings, --check adds advice the run does not print: a property name that looks misspelt,
`units` never set while the materials look SI, a formula naming a LAMMPS-only thermo keyword.
"""

from __future__ import annotations

import io
import math
import os
import re
from dataclasses import dataclass, field

import numpy as np

from pyliggghts.advisor import advise_system
from pyliggghts.config.registry import PROPERTIES, describe_contact
from pyliggghts.deck.commands import Command
from pyliggghts.deck.errors import DeckError, Diagnostic, SourceSpan, suggest
from pyliggghts.deck.parser import parse_line, substitute
from pyliggghts.engine.fixes import WallGranFix
from pyliggghts.walls.mesh_fixes import MeshWallFix
from pyliggghts.interp.handlers import HANDLERS
from pyliggghts.interp.interpreter import Interpreter
from pyliggghts.interp.state import QuitDeck
from pyliggghts.variables import UnknownValue
from pyliggghts.interp.vocabulary import LIGGGHTS_COMMANDS

# a failed command whose absence makes a later command fail for the same reason
_CASCADES = {"pair_coeff command before pair_style is defined": "pair_style",
             "Cannot create atoms with undefined lattice (add a lattice command)": "lattice"}
# a model pyliggghts lacks (atom style, 2d): what follows is written for it, so only what is not
# supported either is reported after it
_WHOLE_DECK = ("atom_style", "dimension")
_BEFORE_BOX = "command before simulation box is defined"
_DEFINES_ID = frozenset("fix compute region dump group".split())
_MAKES_BOX = frozenset("create_box read_data read_restart".split())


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


class _Walk:
    def __init__(self, report: CheckReport, sim: Interpreter):
        self.report, self.sim = report, sim
        self.seen: set[tuple] = set()
        self.failed: set[str] = set()  # command names that failed (and what a misspelt one meant)
        self.failed_ids: set[str] = set()  # IDs a failed fix/compute/region/dump line would have defined
        self.advice = None  # (Advice, its (radius, density, type) rows) at the last run with sizes

    def add(self, diagnostic: Diagnostic) -> None:
        span = diagnostic.span
        key = (span.file, span.line, span.column, diagnostic.message) if span else (None, diagnostic.message)
        if diagnostic.message.endswith(_BEFORE_BOX):
            key = diagnostic.message  # once per command: the cause is the same
        if key not in self.seen:
            self.seen.add(key)
            self.report.diagnostics.append(diagnostic)

    def failure(self, name: str, line, exc: DeckError) -> None:
        for d in exc.diagnostics:
            if _CASCADES.get(d.message) in self.failed or any(f"'{i}'" in d.message for i in self.failed_ids):
                continue  # the consequence of an error already reported
            if self.failed.intersection(_WHOLE_DECK) and not d.message.startswith("not supported yet"):
                continue
            if d.message.endswith(_BEFORE_BOX) and self.failed.intersection(_MAKES_BOX):
                continue  # the box command failed
            self.add(d)
        self.failed.add(name)
        words = line.text.split()
        if name in _DEFINES_ID and len(words) > 1:
            self.failed_ids.add(words[1])
        if name not in HANDLERS:
            self.failed.add(suggest(name, LIGGGHTS_COMMANDS | set(HANDLERS)) or name)

    def walk(self) -> None:
        sim = self.sim
        while sim.frames:
            frame = sim.frames[-1]
            if frame.pc >= len(frame.lines):
                sim.frames.pop()
                continue
            line = frame.lines[frame.pc]
            frame.pc += 1
            name = line.text.split()[0] if line.text.split() else ""
            sim.current_span = line.span
            try:
                substituted = substitute(line, sim.lookup)
                if substituted.text.strip():  # as the interpreter's execute_line
                    cmd = parse_line(substituted)
                    sim.execute(cmd)
                    self.after(cmd)
            except QuitDeck:
                return
            except UnknownValue:
                pass  # the line needs a value known only while running
            except DeckError as exc:
                self.failure(name, line, exc)
            finally:
                for warning in sim.dry.warnings:
                    self.add(warning)
                sim.dry.warnings.clear()
                if name == "run":
                    self.units_look_si()

    # ---- advice the run does not print ----------------------------------------------------
    def after(self, cmd: Command) -> None:
        if cmd.name == "fix" and len(cmd.args) > 3 and cmd.args[2].text == "property/global":
            prop = cmd.args[3]
            close = None if prop.text in PROPERTIES else suggest(prop.text, PROPERTIES, cutoff=0.8)
            if close:
                self.add(Diagnostic(prop.span, f"property '{prop.text}' is not used by any contact model — did "
                                               f"you mean '{close}'?", "warning"))
        elif cmd.name == "variable" and len(cmd.args) > 2 and cmd.args[1].text in ("equal", "atom"):
            for diagnostic in lammps_thermo_in_formula(cmd.args[0].text, cmd.args[2:]):
                self.add(diagnostic)
        elif cmd.name == "run":
            # a dry run inserts nothing: after `unfix ins` a run has no sizes left; keep the last that had
            found = _advice_with_sizes(self.sim.system)
            if found is not None and (found[0].rayleigh_time is not None or self.advice is None):
                self.advice = found

    def units_look_si(self) -> None:
        sim = self.sim
        youngs = sim.properties.get("youngsModulus")
        if sim.units_span is not None or youngs is None or sim.system.units != "lj":
            return
        values = []
        for word in youngs.args[5:]:
            try:
                values.append(float(word.text))
            except ValueError:
                pass
        if any(v >= 1e4 for v in values):
            self.add(Diagnostic(youngs.span, "units were never set (so they are lj) but youngsModulus looks like "
                                             "SI: did you forget 'units si'?", "warning"))

    # ---- summary of a clean deck --------------------------------------------------------------
    def summarise(self) -> list[str]:
        s = self.sim.system
        n_types = s.n_types if s.domain is not None else "?"
        lines = [f"units {s.units}, {n_types} atom type(s), {self.sim.dry.runs} run command(s) checked"]
        if s.pair is not None and self.sim.pair_command is not None:
            lines += describe_contact(s.pair, f"pair_style {self.sim.pair_command.args[0].text}: ")
        for f in s.fixes:
            if isinstance(f, WallGranFix):
                where = " ".join(f"{g:g}" if isinstance(g, float) else str(g) for g in f.geometry)
                lines += describe_contact(f.contact, f"fix {f.id} wall/gran ({where}, wall type {f.wall_type + 1}): ")
            elif isinstance(f, MeshWallFix):
                where = ", ".join(f"mesh {m}: {s.meshes[m].n} triangles" for m in f.meshes if m in s.meshes)
                lines += describe_contact(f.contact, f"fix {f.id} wall/gran ({where}): ")
        if s.materials is not None:
            lines.append(f"material table ({s.materials.n_types} type(s)):")
            deck_names = {p.field: p.name for p in PROPERTIES.values()}
            for name, array in s.materials.values.items():
                lines.append(f"  {deck_names.get(name, name):34s} {_show(array)}")
        if self.advice is not None:
            lines.extend(_advice_lines(*self.advice))
        return lines


def _advice_with_sizes(system):
    """advisor.advise_system and the (radius, density, type) rows it chose from, in its order:
    the particles, then the smallest sphere of each insertion template."""
    try:
        advice = advise_system(system)
    except (ValueError, TypeError, AttributeError, IndexError, FloatingPointError):
        return None
    st = system.state
    rows = list(zip(st.radius[: st.n].tolist(), st.density[: st.n].tolist(), (st.type[: st.n] + 1).tolist()))
    for fix in system.fixes:
        for t in getattr(getattr(fix, "distribution", None), "templates", ()):
            try:
                rows.append((float(t.radius.min_value), float(t.density.min_value), int(t.atom_type)))
            except (AttributeError, TypeError, ValueError):
                continue
    return advice, rows


def _advice_lines(advice, rows) -> list[str]:
    lines = []
    u = advice.unit
    if advice.hertz_time is not None:
        line = (f"Hertz time {advice.hertz_time:.4g}{u} at impact speed {advice.impact_speed:.3g} "
                f"(dt = {100.0 * advice.hertz_fraction:.3g} %)")
        if advice.skin_ratio is not None and math.isfinite(advice.skin_ratio):
            line += f"; half skin / distance moved between rebuild checks = {advice.skin_ratio:.3g}"
        lines.append(line)
    if advice.rayleigh_time is not None and advice.rayleigh_atom is not None and advice.rayleigh_atom < len(rows):
        r, rho, t = rows[advice.rayleigh_atom]
        lines.append(f"time step {advice.dt:g}{u} = {100.0 * advice.rayleigh_fraction:.3g} % of the Rayleigh time "
                     f"{advice.rayleigh_time:.4g}{u} of the smallest particle (r = {r:g}, density {rho:g}, type {t})")
    return lines


def _show(array: np.ndarray) -> str:
    """A material array on one line: '0.5', '5e+06 1e+07' or '0.5 0.7 / 0.7 0.9' (rows)."""
    if array.ndim == 0:
        return f"{float(array):g}"
    if array.ndim == 1:
        return " ".join(f"{v:g}" for v in array)
    return " / ".join(" ".join(f"{v:g}" for v in row) for row in array)


# LAMMPS thermo keywords LIGGGHTS 3.8 dropped: a formula naming one stops the run where it is
# evaluated ("Invalid thermo keyword in variable formula" [obs]); a warning, it may never be
_LAMMPS_ONLY_THERMO = frozenset("""
temp press pe etotal enthalpy evdwl ecoul epair ebond eangle edihed eimp emol elong etail
pxx pyy pzz pxy pxz pyz ecouple econserve
""".split())
_NAME = re.compile(r"[A-Za-z_]\w*|[()]")
_MATH = frozenset("sqrt exp ln log abs sin cos tan asin acos atan atan2 ceil floor round ramp stagger logfreq "
                  "stride".split())


def lammps_thermo_in_formula(name: str, words) -> list[Diagnostic]:
    found = []
    for word in words:
        opened: list[bool] = []  # per open paren: True when a group/compute function opened it
        pending = False
        for m in _NAME.finditer(word.text):
            token = m.group(0)
            if token == "(":
                opened.append(pending)
                pending = False
                continue
            if token == ")":
                if opened:
                    opened.pop()
                continue
            if word.text[m.end():].lstrip().startswith("("):
                pending = token not in _MATH
                continue
            if token in _LAMMPS_ONLY_THERMO and not any(opened):
                span = word.span
                if span is not None and "\n" not in word.text:  # point at the name itself
                    column = span.column + int(word.quoted) + m.start()
                    span = SourceSpan(span.file, span.line, column, span.line, column + len(token), span.text)
                found.append(Diagnostic(span, f"variable '{name}' uses '{token}', which LIGGGHTS 3.8 does not "
                                              "have: evaluating it stops with 'Invalid thermo keyword in variable "
                                              "formula'", "warning",
                                        "LIGGGHTS 3.8 has no temperature, pressure or potential-energy keywords; "
                                        "ke is the kinetic energy"))
    return found


def analyse(path, variables=None, text: str | None = None, cwd: str | None = None) -> CheckReport:
    """The full report for one deck: every diagnostic, and a summary when it is clean.
    Relative file names resolve against `cwd` (default: the current folder), as in a run."""
    path = os.fspath(path)
    report = CheckReport(path)
    sim = Interpreter(variables=variables, log_file=None, screen=io.StringIO(), echo="none", cwd=cwd, dry_run=True)
    walk = _Walk(report, sim)
    try:
        sim.push_file(path if os.path.isabs(path) or cwd is None or text is not None else os.path.join(cwd, path), text)
    except DeckError as exc:
        for d in exc.diagnostics:
            walk.add(d)
        return report
    except OSError as exc:
        walk.add(Diagnostic(None, f"cannot read '{path}': {exc.strerror}"))
        return report
    walk.walk()
    report.runs = sim.dry.runs
    if report.ok:
        report.summary = walk.summarise()
    return report


def check(path, variables=None) -> list[Diagnostic]:
    """What `--check` prints: every problem of the deck (empty for a valid deck)."""
    return analyse(path, variables).diagnostics
