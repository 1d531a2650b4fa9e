"""`fix ID group move/mesh mesh MESHID style args` and the `unfix` rules of moving meshes.

The words are checked in LIGGGHTS 3.8's order with its messages (fix_move_mesh.cpp and the
mesh movers): numbers are read as 3.8 reads them (only digits, signs, '.', 'e', 'E', then
atof), extra words give 3.8's WARNING and are ignored, a `*/variable` style names its
variables as v_name (3.8 just drops the first two characters).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine import mesh_motion as mm
from pyliggghts.geometry.mesh_transform import unit_axis
from pyliggghts.output import log as logout
from pyliggghts.variables import VariableError, c_atof

_FLOAT_CHARS = re.compile(r"[0-9+\-.eE]*\r?\Z")
_INT_CHARS = re.compile(r"[0-9+\-]*\r?\Z")
_ATOI = re.compile(r"\s*[+-]?\d+")


def _numeric(word) -> float:
    """force->numeric: digits, signs, '.', 'e' and 'E' only, then C atof."""
    if not _FLOAT_CHARS.match(word.text):
        raise DeckError.at(word.span, "Expected floating point parameter in input script or data file")
    return c_atof(word.text.rstrip("\r"))


def _inumeric(word) -> int:
    """force->inumeric: digits and signs only, then C atoi."""
    if not _INT_CHARS.match(word.text):
        raise DeckError.at(word.span, "Expected integer parameter in input script or data file")
    m = _ATOI.match(word.text)
    return int(m.group(0)) if m else 0


@dataclass
class DeckVariables:
    """The interpreter's variables as a mover evaluates them during a run."""

    sim: Any
    fix_id: str

    def value(self, name: str) -> float:
        try:
            return float(self.sim.variables.evaluate(name, self.sim))
        except VariableError as exc:  # reported at the run line that evaluated it
            raise DeckError.at(self.sim.current_span, f"fix {self.fix_id} move/mesh: {exc}") from None

    def require(self, name: str, message: str) -> None:
        if name not in self.sim.variables:
            raise DeckError.at(self.sim.current_span, message)


class _Words:
    """The mover's words (words[0] is the style) with 3.8's checks."""

    def __init__(self, sim, cmd, words):
        self.sim, self.cmd, self.w = sim, cmd, words

    def __len__(self) -> int:
        return len(self.w)

    def need(self, count: int, style: str) -> None:
        if len(self.w) < count:
            raise DeckError.at(self.w[-1].span, f"Not enough arguments for movement type {style}")

    def excess(self, count: int, message: str, where: str) -> None:
        if len(self.w) > count:
            self.sim.out.both(logout.warning_line(message, where))

    def keyword(self, k: int, name: str) -> None:
        if self.w[k].text != name:
            raise DeckError.at(self.w[k].span, f"Expected keyword '{name}'")

    def number(self, k: int) -> float:
        return _numeric(self.w[k])

    def vector(self, k: int) -> tuple[float, float, float]:
        return (self.number(k), self.number(k + 1), self.number(k + 2))

    def variable(self, k: int) -> str:
        return self.w[k].text[2:]


def _only(words: _Words, style: str, count: int, where: str) -> None:
    words.need(count, style)
    words.excess(count, f"Movement type {style} requires only {count} arguments, excess arguments will be ignored",
                 where)


def _linear(sim, words: _Words):
    _only(words, "linear", 4, "./src/mesh_mover_linear.cpp:73")
    return mm.Linear(words.vector(1))


def _linear_variable(sim, words: _Words):
    _only(words, "linear/variable", 4, "./src/mesh_mover_linear.cpp:125")
    names = tuple(words.variable(k) for k in (1, 2, 3))
    for k, name in enumerate(names):
        if name not in sim.variables:
            raise DeckError.at(words.w[k + 1].span,
                               f"Variable name {k + 1} for fix move/mesh linear/variable does not exist")
    return mm.LinearVariable(names)


def _wiggle(sim, words: _Words):
    _only(words, "wiggle", 7, "./src/mesh_mover_linear.cpp:236")
    words.keyword(1, "amplitude")
    amplitude = words.vector(2)
    words.keyword(5, "period")
    return mm.Wiggle(amplitude, mm.angular_frequency(words.number(6)))


def _harmonics(words: _Words, style: str, first: int, order: int):
    """(amplitudes, phases, omegas) after 'amplitude' at `first`; 3.8 reads 3·order numbers
    but checks for 2·order only (and warns for the third set), so the third is checked here."""
    words.keyword(first, "amplitude")
    words.keyword(first + 1 + order, "phase")
    words.keyword(first + 2 + 2 * order, "period")
    words.need(first + 3 + 3 * order, style)
    amplitudes = tuple(words.number(first + 1 + j) for j in range(order))
    phases = tuple(words.number(first + 2 + order + j) for j in range(order))
    omegas = tuple(mm.angular_frequency(words.number(first + 3 + 2 * order + j)) for j in range(order))
    return amplitudes, phases, omegas


def _order_range(words: _Words, k: int, order: int) -> None:
    if order > 30 or order < 1:
        raise DeckError.at(words.w[k].span, "order can be at most 30 and must be greater 0")


def _viblin(sim, words: _Words):
    words.need(7, "viblin")
    words.keyword(5, "order")
    order = _inumeric(words.w[6])
    words.need(10 + 2 * order, "viblin")
    words.excess(10 + 2 * order, "Movement type wiggle requires only (10 + 2*$order) arguments, excess arguments "
                                 "will be ignored", "./src/mesh_mover_linear.cpp:303")
    _order_range(words, 6, order)
    words.keyword(1, "axis")
    axis = tuple(float(c) for c in unit_axis(words.vector(2)))
    return mm.VibLin(axis, *_harmonics(words, "viblin", 7, order))


def _rotation_head(words: _Words):
    words.keyword(1, "origin")
    origin = words.vector(2)
    words.keyword(5, "axis")
    axis = tuple(float(c) for c in unit_axis(words.vector(6)))
    return origin, axis


def _rotate(sim, words: _Words):
    _only(words, "rotate", 11, "./src/mesh_mover_rotation.cpp:73")
    origin, axis = _rotation_head(words)
    words.keyword(9, "period")
    return mm.Rotate(origin, axis, mm.angular_frequency(words.number(10)))


def _rotate_variable(sim, words: _Words):
    _only(words, "rotate/variable", 11, "./src/mesh_mover_rotation.cpp:151")
    origin, axis = _rotation_head(words)
    words.keyword(9, "omega")
    name = words.variable(10)
    if name not in sim.variables:
        raise DeckError.at(words.w[10].span, "Variable name 1 for fix move/mesh rotate/variable does not exist")
    try:  # 3.8 evaluates it once here
        float(sim.variables.evaluate(name, sim))
    except VariableError as exc:
        raise DeckError.at(words.w[10].span, str(exc)) from None
    return mm.RotateVariable(origin, axis, name)


def _riggle(sim, words: _Words):
    _only(words, "riggle", 13, "./src/mesh_mover_rotation.cpp:259")
    origin, axis = _rotation_head(words)
    words.keyword(9, "period")
    omega = mm.angular_frequency(words.number(10))
    words.keyword(11, "amplitude")
    return mm.Riggle(origin, axis, omega, math.pi * words.number(12) / 180.0)


def _vibrot(sim, words: _Words):
    words.need(11, "vibrot")
    words.keyword(9, "order")
    order = _inumeric(words.w[10])
    _order_range(words, 10, order)
    words.need(14 + 2 * order, "vibrot")
    words.excess(14 + 2 * order, "Movement type vibrot requires only (14 + 2*$order) arguments, excess arguments "
                                 "will be ignored", "./src/mesh_mover_rotation.cpp:347")
    origin, axis = _rotation_head(words)
    return mm.VibRot(origin, axis, *_harmonics(words, "vibrot", 11, order))


_PARSERS = {"linear": _linear, "linear/variable": _linear_variable, "wiggle": _wiggle, "viblin": _viblin,
            "rotate": _rotate, "rotate/variable": _rotate_variable, "riggle": _riggle, "vibrot": _vibrot}


def fix_move_mesh(sim, cmd, fid: str, group: str) -> mm.MoveMeshFix:
    """`fix ID group move/mesh mesh MESHID style args` → an engine MoveMeshFix."""
    args = cmd.args
    if len(args) < 6:
        raise DeckError.at(args[-1].span, "Illegal fix move/mesh command, you need to specify a mesh")
    if args[3].text != "mesh":
        raise DeckError.at(args[3].span, "Illegal fix move/mesh command, expecting keyword 'mesh'")
    mesh_id = args[4].text
    if mesh_id not in sim.system.meshes:
        raise DeckError.at(args[4].span, "Illegal fix move/mesh command, illegal mesh ID provided")
    parse = _PARSERS.get(args[5].text)
    if parse is None:
        raise DeckError.at(args[5].span, "Mesh movement type not available",
                           f"one of: {', '.join(_PARSERS)}")
    motion = parse(sim, _Words(sim, cmd, args[5:]))
    mesh_fix = next((f for f in sim.system.fixes if f.id == mesh_id), None)
    if getattr(mesh_fix, "surface_velocity", None) is not None or getattr(mesh_fix, "surface_rotation", None):
        raise DeckError.at(cmd.span, "Illegal fix move/mesh command, cannot apply move to a mesh using keywords "
                                     "'velocity' or 'angular_velocity'")
    first = not any(f.id != fid for f in mm.movers_of_mesh(sim.system.fixes, mesh_id))
    sim.system.meshes[mesh_id].moving = True
    return mm.MoveMeshFix(fid, group, mesh_id, motion, first, DeckVariables(sim, fid))


def unfix_checks(sim, fid: str, span) -> None:
    """What 3.8 does at `unfix ID` for moving meshes, before the fix is removed: a mesh may not
    be unfixed while a mover acts on it; the first mover of a mesh may not be unfixed before
    the later ones; an unfixed mover leaves the mesh where it is with zero node velocities."""
    fixes = sim.system.fixes
    if fid in sim.system.meshes:
        movers = mm.movers_of_mesh(fixes, fid)
        if movers:
            style = next((getattr(f, "style", None) for f in fixes if f.id == fid), None) or "mesh/surface"
            raise DeckError.at(span, f"Fix {style} (id {fid}): illegal unfix command, may not unfix a moving mesh "
                                     f"while a fix move is applied to it. Unfix the fix move/mesh first "
                                     f"(id: {movers[0].id})")
    mover = next((f for f in fixes if f.id == fid and isinstance(f, mm.MoveMeshFix)), None)
    if mover is None:
        return
    if mover.first and len(mm.movers_of_mesh(fixes, mover.mesh_id)) > 1:
        raise DeckError.at(span, "Illegal deletion of a fix move/mesh. There is another fix move/mesh command "
                                 "active on the same mesh. Superposed fix move/mesh commands must be unfixed in "
                                 "reverse order of creation")
    mesh = sim.system.meshes.get(mover.mesh_id)
    if mesh is not None:
        mesh.node_velocity[...] = 0.0
        mesh.moving = len(mm.movers_of_mesh(fixes, mover.mesh_id)) > 1
