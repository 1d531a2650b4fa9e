"""Input-script variables (LIGGGHTS 3.8 `variable` command) and the LAMMPS expression evaluator.

Styles: index, loop, string, getenv, equal, atom, delete (manual: variable.html).
`-var name v1 v2 ...` on the command line defines an index variable that a later
`variable name index ...` line does not replace.

Text substitution (`${name}`, `$x`) prints an equal-style value with %.15g;
an immediate `$(expr)` prints with %.20g. The evaluator follows LAMMPS's precedence
table: unary > ^ > * / % > + - > comparisons > == != > && > ||, all left-associative,
so `-2^2` is 4 and `2^3^2` is 64. Values are floats, or float64 arrays for atom style;
every operation is one IEEE double operation in the written order.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np


class VariableError(Exception):
    """A problem in a variable definition or formula (the interpreter adds file:line)."""


class UnknownValue(Exception):
    """A value only known while running was needed as a number or as text (a dry run only)."""


class _Unknown:
    """A value only known while running (a dry run's thermo keywords, computes, atoms after a
    run): every operation on it gives UNKNOWN; turning it into a number raises UnknownValue."""

    _instance = None

    def __new__(cls):
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __float__(self):
        raise UnknownValue("a value known only while running")

    def __repr__(self) -> str:
        return "UNKNOWN"


UNKNOWN = _Unknown()


class Environment(Protocol):
    """What formulas can read from the running simulation."""

    def thermo_keyword(self, name: str) -> float | None: ...
    def compute_value(self, cid: str, index: int | None, per_atom: bool): ...
    def atom_value(self, name: str) -> np.ndarray | None: ...
    def atom_value_by_id(self, name: str, atom_id: int) -> float: ...
    def group_function(self, name: str, args: list[str]) -> float: ...


def _c_format(fmt: str, value) -> str:
    """printf of a double: glibc writes a nan with its sign bit set as '-nan'."""
    value = float(value)
    if math.isnan(value):
        return "-nan" if math.copysign(1.0, value) < 0.0 else "nan"
    return fmt % value


def format_equal(value) -> str:
    """Text of an equal-style value in `${name}` substitution (%.15g)."""
    return _c_format("%.15g", value)


def format_immediate(value) -> str:
    """Text of an immediate `$(expr)` value (%.20g, as 3.8 prints it)."""
    return _c_format("%.20g", value)


# ---- tokens ---------------------------------------------------------------------------

_NUMBER = re.compile(r"(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_OPERATORS = ("&&", "||", "==", "!=", "<=", ">=", "<", ">", "+", "-", "*", "/", "%", "^", "!")

# binary operator → precedence (higher binds tighter); LAMMPS variable.cpp order
_BINARY = {"||": 1, "&&": 2, "==": 3, "!=": 3, "<": 4, "<=": 4, ">": 4, ">=": 4,
           "+": 5, "-": 5, "*": 6, "/": 6, "%": 6, "^": 7}


def _tokenize(text: str) -> list[tuple[str, str]]:
    tokens = []
    i = 0
    while i < len(text):
        c = text[i]
        if c.isspace():
            i += 1
            continue
        m = _NUMBER.match(text, i)
        if m:
            tokens.append(("num", m.group(0)))
            i = m.end()
            continue
        m = _NAME.match(text, i)
        if m:
            tokens.append(("name", m.group(0)))
            i = m.end()
            continue
        if c in "()[],":
            tokens.append((c, c))
            i += 1
            continue
        for op in _OPERATORS:
            if text.startswith(op, i):
                tokens.append(("op", op))
                i += len(op)
                break
        else:
            raise VariableError(f"Invalid syntax in variable formula '{text}' at '{text[i:]}'")
    return tokens


# ---- math functions -------------------------------------------------------------------


def _c_result(fn_array, *args) -> float:
    """What C's libm gives where Python's math raises (overflow: ±inf, outside the
    domain: nan), taken from numpy's version of the function."""
    with np.errstate(all="ignore"):
        return float(fn_array(*(np.float64(a) for a in args)))


def _per(fn_scalar, fn_array):
    """fn_scalar (libm, as 3.8 computes) on floats, fn_array on arrays; C's inf/nan where
    Python would raise."""
    def f(a):
        if isinstance(a, np.ndarray):
            with np.errstate(all="ignore"):
                return fn_array(a)
        try:
            return fn_scalar(a)
        except (OverflowError, ValueError):
            return _c_result(fn_array, a)
    return f


def _checked_sqrt(a):
    if np.any(np.asarray(a) < 0.0):
        raise VariableError("Sqrt of negative value in variable formula")
    return np.sqrt(a) if isinstance(a, np.ndarray) else math.sqrt(a)


def _checked_log(fn_scalar, fn_array, what):
    def f(a):
        if np.any(np.asarray(a) <= 0.0):
            raise VariableError(f"{what} of zero/negative value in variable formula")
        return fn_array(a) if isinstance(a, np.ndarray) else fn_scalar(a)
    return f


def _checked_unit(fn_scalar, fn_array, what):
    def f(a):
        if np.any(np.abs(np.asarray(a)) > 1.0):
            raise VariableError(f"{what} of invalid value in variable formula")
        return fn_array(a) if isinstance(a, np.ndarray) else fn_scalar(a)
    return f


def _round(a):
    # C's MYROUND: floor(a + 0.5)
    if isinstance(a, np.ndarray):
        return np.floor(a + 0.5)
    return a + 0.5 if math.isinf(a) or math.isnan(a) else float(math.floor(a + 0.5))


_UNARY_FUNCTIONS: dict[str, Callable] = {
    "sqrt": _checked_sqrt,
    "exp": _per(math.exp, np.exp),
    "ln": _checked_log(math.log, np.log, "Log"),
    "log": _checked_log(math.log10, np.log10, "Log"),
    "abs": _per(math.fabs, np.abs),
    "sin": _per(math.sin, np.sin),
    "cos": _per(math.cos, np.cos),
    "tan": _per(math.tan, np.tan),
    "asin": _checked_unit(math.asin, np.arcsin, "Arcsin"),
    "acos": _checked_unit(math.acos, np.arccos, "Arccos"),
    "atan": _per(math.atan, np.arctan),
    "ceil": _per(lambda a: float(math.ceil(a)), np.ceil),
    "floor": _per(lambda a: float(math.floor(a)), np.floor),
    "round": _round,
}

# functions taking formulas as arguments, and how many
_CALLS = {**{name: 1 for name in _UNARY_FUNCTIONS}, "atan2": 2, "ramp": 2, "stagger": 2,
          "logfreq": 3, "stride": 3}

_CONSTANTS = {"PI": math.pi}

# thermo keywords a formula may name directly (others fall through to the environment)
_GROUP_FUNCTIONS = {"count", "mass", "charge", "xcm", "vcm", "fcm", "bound", "gyration", "ke",
                    "angmom", "torque", "inertia", "omega"}

# per-atom vectors an atom-style formula may name
ATOM_KEYWORDS = ("id", "mass", "type", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "radius")

# `name[ID]`: one atom's value in any formula; LIGGGHTS 3.8 names the radius `r` there [obs]
ATOM_VALUES_BY_ID = frozenset("id mass type x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz r".split())


def _truth(v):
    return np.where(v, 1.0, 0.0) if isinstance(v, np.ndarray) else (1.0 if v else 0.0)


def _binary(op: str, a, b):
    if a is UNKNOWN or b is UNKNOWN:
        return UNKNOWN
    arrays = isinstance(a, np.ndarray) or isinstance(b, np.ndarray)
    if op == "+":
        return a + b
    if op == "-":
        return a - b
    if op == "*":
        return a * b
    if op == "/":
        if np.any(np.asarray(b) == 0.0):
            raise VariableError("Divide by 0 in variable formula")
        return a / b
    if op == "%":
        if np.any(np.asarray(b) == 0.0):
            raise VariableError("Modulo 0 in variable formula")
        if arrays:
            with np.errstate(all="ignore"):
                return np.fmod(a, b)
        try:
            return math.fmod(a, b)
        except ValueError:  # fmod(inf, b): C gives nan
            return _c_result(np.fmod, a, b)
    if op == "^":
        if np.any(np.asarray(b) == 0.0):
            raise VariableError("Power by 0 in variable formula")
        if arrays:
            with np.errstate(all="ignore"):
                return np.power(a, b)
        try:
            return math.pow(a, b)
        except (OverflowError, ValueError):  # C: ±inf beyond the range, nan off the domain
            return _c_result(np.power, a, b)
    if op == "<":
        return _truth(a < b)
    if op == "<=":
        return _truth(a <= b)
    if op == ">":
        return _truth(a > b)
    if op == ">=":
        return _truth(a >= b)
    if op == "==":
        return _truth(a == b)
    if op == "!=":
        return _truth(a != b)
    if op == "&&":
        return _truth((np.asarray(a) != 0.0) & (np.asarray(b) != 0.0)) if arrays else _truth(a != 0.0 and b != 0.0)
    if op == "||":
        return _truth((np.asarray(a) != 0.0) | (np.asarray(b) != 0.0)) if arrays else _truth(a != 0.0 or b != 0.0)
    raise VariableError(f"unknown operator '{op}'")


class _Parser:
    """Operator-precedence evaluation over the token list with explicit stacks (no recursion
    per nesting level: thousands of parentheses or unary signs cost no Python frames).
    Unary '-' and '!' bind tighter than every binary operator; binary operators are
    left-associative, `_BINARY` gives their precedence."""

    def __init__(self, text: str, store: "VariableStore", env: Environment | None, per_atom: bool):
        self.text = text
        self.tokens = _tokenize(text)
        self.pos = 0
        self.store = store
        self.env = env
        self.per_atom = per_atom

    def error(self, what: str = "") -> VariableError:
        return VariableError(f"Invalid syntax in variable formula '{self.text}'" + (f": {what}" if what else ""))

    def peek(self):
        return self.tokens[self.pos] if self.pos < len(self.tokens) else (None, None)

    def take(self, kind: str | None = None, value: str | None = None):
        tok = self.peek()
        if tok[0] is None or (kind and tok[0] != kind) or (value and tok[1] != value):
            raise self.error(f"expected {value or kind}")
        self.pos += 1
        return tok

    def parse(self):
        if not self.tokens:
            raise self.error("empty formula")
        values: list = []
        # entries: ("unary", op) | ("binary", op) | ("(",) | ("call", name, n_args)
        ops: list[tuple] = []
        want_operand = True
        while self.pos < len(self.tokens):
            kind, val = self.peek()
            if want_operand:
                if kind == "op" and val in ("-", "!"):
                    self.pos += 1
                    ops.append(("unary", val))
                elif kind == "(":
                    self.pos += 1
                    ops.append(("(",))
                elif kind == "name" and val in _CALLS and self._next_is("("):
                    self.pos += 2
                    ops.append(("call", val, 1))
                else:
                    values.append(self.operand())
                    self._apply_unary(values, ops)
                    want_operand = False
                continue
            self.pos += 1
            if kind == "op" and val in _BINARY:
                self._reduce(values, ops, _BINARY[val])
                ops.append(("binary", val))
                want_operand = True
            elif kind == ",":
                self._reduce(values, ops, 0)
                if not ops or ops[-1][0] != "call":
                    raise self.error("unexpected ','")
                _, name, n = ops.pop()
                ops.append(("call", name, n + 1))
                want_operand = True
            elif kind == ")":
                self._reduce(values, ops, 0)
                if not ops or ops[-1][0] not in ("(", "call"):
                    raise self.error("unexpected ')'")
                top = ops.pop()
                if top[0] == "call":
                    n = top[2]
                    args = values[len(values) - n:]
                    del values[len(values) - n:]
                    values.append(self.call(top[1], args))
                self._apply_unary(values, ops)
            else:
                raise self.error(f"unexpected '{val}'")
        if want_operand:
            raise self.error("expected a value")
        self._reduce(values, ops, 0)
        if ops:
            raise self.error("expected )")
        return values[0]

    def _next_is(self, kind: str) -> bool:
        return self.pos + 1 < len(self.tokens) and self.tokens[self.pos + 1][0] == kind

    @staticmethod
    def _apply_unary(values: list, ops: list) -> None:
        """The unary signs written before the operand just completed, innermost first."""
        while ops and ops[-1][0] == "unary":
            op = ops.pop()[1]
            value = values[-1]
            if value is UNKNOWN:
                continue
            if op == "-":
                values[-1] = -value
            else:
                values[-1] = (_truth(np.asarray(value) == 0.0) if isinstance(value, np.ndarray)
                              else _truth(value == 0.0))

    @staticmethod
    def _reduce(values: list, ops: list, min_prec: int) -> None:
        """Apply the pending binary operators of precedence >= min_prec (left-associative)."""
        while ops and ops[-1][0] == "binary" and _BINARY[ops[-1][1]] >= min_prec:
            op = ops.pop()[1]
            right = values.pop()
            values[-1] = _binary(op, values[-1], right)

    def operand(self):
        """A number, variable, compute/fix value, constant, keyword, `name[ID]` or a group
        function (whose arguments are names, not formulas)."""
        kind, val = self.take()
        if kind == "num":
            return float(val)
        if kind != "name":
            raise self.error(f"unexpected '{val}'")
        nxt = self.peek()[0]
        if val.startswith("v_"):
            return self.store.reference(val[2:], self.env, per_atom=self.per_atom)
        if val.startswith(("c_", "f_")):
            index = None
            if nxt == "[":
                self.take("[")
                index = int(self.take("num")[1])
                self.take("]")
                if self.peek()[0] == "[":  # c_ID[i][j] / f_ID[i][j]: a global array's element
                    self.take("[")
                    index = (index, int(self.take("num")[1]))
                    self.take("]")
            if self.env is None:
                raise VariableError(f"'{val}' needs a running simulation")
            return self.env.compute_value(val, index, self.per_atom)
        if nxt == "(":
            if val in _GROUP_FUNCTIONS:
                args = self.arguments()
                if self.env is None:
                    raise VariableError(f"group function '{val}()' needs a running simulation")
                return self.env.group_function(val, args)
            raise VariableError(f"Invalid math/group function '{val}()' in variable formula")
        if nxt == "[":
            return self.atom_by_id(val)
        if val in _CONSTANTS:
            return _CONSTANTS[val]
        if self.per_atom and val in ATOM_KEYWORDS and self.env is not None:
            return self.env.atom_value(val)
        if self.env is not None:
            value = self.env.thermo_keyword(val)
            if value is not None:
                return value
        raise VariableError(f"Invalid thermo keyword '{val}' in variable formula")

    def call(self, name: str, args: list):
        """A math or time function applied to its evaluated arguments."""
        if len(args) != _CALLS[name]:
            raise VariableError(f"Invalid math function syntax in variable formula: {name}() takes "
                                f"{_CALLS[name]} argument{'s' if _CALLS[name] > 1 else ''}, got {len(args)}")
        if name in _UNARY_FUNCTIONS:
            value = args[0]
            return UNKNOWN if value is UNKNOWN else _UNARY_FUNCTIONS[name](value)
        if name == "atan2":
            y, x = args
            if x is UNKNOWN or y is UNKNOWN:
                return UNKNOWN
            return np.arctan2(y, x) if isinstance(y, np.ndarray) or isinstance(x, np.ndarray) else math.atan2(y, x)
        return self.time_function(name, args)

    def arguments(self) -> list[str]:
        """Raw text of comma-separated arguments up to the matching ')'."""
        self.take("(")
        args, depth, current = [], 0, []
        while True:
            kind, val = self.take()
            if kind == "(":
                depth += 1
            elif kind == ")":
                if depth == 0:
                    args.append(" ".join(current))
                    return [a for a in args if a != ""] if args != [""] else []
                depth -= 1
            elif kind == "," and depth == 0:
                args.append(" ".join(current))
                current = []
                continue
            current.append(val)

    def atom_by_id(self, name: str):
        """`x[ID]`: the value of the atom with tag ID (0 when no atom has it, as 3.8 gives)."""
        self.take("[")
        kind, text = self.take()
        if kind != "num" or not text.isdigit() or self.peek()[0] != "]":
            raise VariableError("Non digit character between brackets in variable")
        self.take("]")
        atom_id = int(text)
        if atom_id <= 0:
            raise VariableError("Index between variable brackets must be positive")
        if name not in ATOM_VALUES_BY_ID:
            raise VariableError(f"Invalid atom vector in variable formula ('{name}[{text}]')")
        if self.env is None:
            raise VariableError(f"'{name}[{text}]' needs a running simulation")
        return self.env.atom_value_by_id(name, atom_id)

    def time_function(self, name: str, args: list):
        env = self.env
        step = env.thermo_keyword("step") if env else 0.0
        if step is UNKNOWN or any(a is UNKNOWN for a in args):
            return UNKNOWN
        if name == "ramp":
            begin, end = env.run_bounds() if env and hasattr(env, "run_bounds") else (0, 0)
            delta = 0.0 if end == begin else (step - begin) / (end - begin)
            return args[0] + delta * (args[1] - args[0])
        if name == "stagger":
            x, y = args
            last = math.floor(step / x) * x
            nxt = last + y
            return nxt if nxt > step else last + x
        if name == "logfreq":
            return _logfreq(step, *args)
        if name == "stride":
            x, y, z = args
            if step < x:
                return x
            if step < y:
                offset = step - x
                return x + (math.floor(offset / z) + 1) * z if x + (math.floor(offset / z) + 1) * z <= y else 1e300
            return 1e300
        raise self.error(name)


def _logfreq(step, x, y, z):
    """Next step in the sequence x, 2x, ..., yx, z·x, 2z·x, ... (LAMMPS logfreq)."""
    if step < x:
        return x
    lower = x
    while step >= z * lower:
        lower *= z
    multiple = math.floor(step / lower)
    if multiple < y:
        return (multiple + 1) * lower
    return z * lower


# ---- the store ------------------------------------------------------------------------


@dataclass(frozen=True)
class LoopValues:
    """The values lo..hi of a loop variable as text (zero-padded to `width`), made when read:
    `variable i loop 10000000000000` costs nothing until it is used."""

    lo: int
    hi: int
    width: int = 0

    def __len__(self) -> int:
        return self.hi - self.lo + 1

    def __getitem__(self, k: int) -> str:
        if not 0 <= k < len(self):
            raise IndexError(k)
        return str(self.lo + k).zfill(self.width)


@dataclass
class Variable:
    name: str
    style: str  # index | loop | string | getenv | equal | atom
    values: list[str] | LoopValues
    which: int = 0
    pad: int = 0  # loop pad width (0 = none)

    def text(self) -> str:
        return self.values[self.which]


@dataclass
class VariableStore:
    """All variables of one interpreter. Command-line `-var` values are index variables."""

    variables: dict[str, Variable] = field(default_factory=dict)
    # during one evaluation: the values of the equal/atom variables it depends on
    _known: dict | None = field(default=None, repr=False, compare=False)

    @classmethod
    def from_command_line(cls, pairs: dict[str, object] | None) -> "VariableStore":
        store = cls()
        for name, value in (pairs or {}).items():
            values = [str(v) for v in value] if isinstance(value, (list, tuple)) else [str(value)]
            store.variables[name] = Variable(name, "index", values)
        return store

    def __contains__(self, name: str) -> bool:
        return name in self.variables

    def define(self, name: str, style: str, args: list[str]) -> None:
        """`variable name style args...` with LAMMPS's redefinition rules."""
        if not re.fullmatch(r"[A-Za-z0-9_]+", name):
            raise VariableError(f"Variable name '{name}' must have only alphanumeric characters or underscores")
        old = self.variables.get(name)
        if style == "delete":
            self.variables.pop(name, None)
            return
        if old is not None and old.style != style:
            raise VariableError(f"Cannot redefine variable '{name}' as a different style "
                                f"(it is '{old.style}', this line says '{style}')")
        if style in ("index", "loop") and old is not None:
            return  # first definition (or -var) wins
        if style == "index":
            if not args:
                raise VariableError("Illegal variable command: index needs at least one value")
            self.variables[name] = Variable(name, style, list(args))
        elif style == "loop":
            self.variables[name] = self._loop(name, args)
        elif style in ("string", "equal", "atom", "getenv"):
            if len(args) != 1:
                raise VariableError(f"Illegal variable command: {style} takes one argument (quote a formula with spaces)")
            self.variables[name] = Variable(name, style, [args[0]])
        elif style in ("world", "universe", "uloop"):
            # one world only: these behave like the first value of an index variable
            if not args:
                raise VariableError(f"Illegal variable command: {style} needs a value")
            self.variables[name] = (Variable(name, "index", list(args)) if style != "uloop"
                                    else self._loop(name, args[:1]))
        else:
            raise VariableError(f"Unknown variable style '{style}' (choices: index, loop, string, getenv, equal, atom, delete)")

    @staticmethod
    def _loop(name: str, args: list[str]) -> Variable:
        pad = 0
        if args and args[-1] == "pad":
            args = args[:-1]
            pad = 1
        try:
            numbers = [int(a) for a in args]
        except ValueError:
            raise VariableError("Illegal variable loop command: bounds must be integers") from None
        if len(numbers) == 1:
            lo, hi = 1, numbers[0]
        elif len(numbers) == 2:
            lo, hi = numbers
        else:
            raise VariableError("Illegal variable loop command: use 'loop N' or 'loop N1 N2'")
        if hi < lo or hi < 1:
            raise VariableError("Invalid variable loop bounds")
        width = len(str(hi)) if pad else 0
        return Variable(name, "loop", LoopValues(lo, hi, width), pad=width)

    def next(self, names: list[str]) -> bool:
        """`next a b ...`: advance; True when a list ran out (the variables are deleted)."""
        exhausted = False
        for name in names:
            var = self.variables.get(name)
            if var is None:
                raise VariableError(f"Invalid variable '{name}' in next command")
            if var.style not in ("index", "loop"):
                raise VariableError(f"Invalid variable style '{var.style}' with next command")
        for name in names:
            var = self.variables[name]
            var.which += 1
            if var.which >= len(var.values):
                exhausted = True
                del self.variables[name]
        return exhausted

    def text(self, name: str, env: Environment | None) -> str | None:
        """What `${name}` becomes, or None if there is no such variable."""
        var = self.variables.get(name)
        if var is None:
            return None
        if var.style in ("index", "loop", "string"):
            return var.text()
        if var.style == "getenv":
            return os.environ.get(var.values[0], "")
        if var.style == "equal":
            return format_equal(self.evaluate(name, env))  # UnknownValue for UNKNOWN
        raise VariableError(f"Variable '{name}' is atom-style: it cannot be substituted as text")

    def evaluate(self, name: str, env: Environment | None, per_atom: bool = False):
        """Numeric value of variable `name` (a float, or an array for atom style)."""
        var = self.variables.get(name)
        if var is None:
            raise VariableError(f"Invalid variable name 'v_{name}' in variable formula")
        if var.style == "atom":
            if not per_atom:
                raise VariableError(f"Atom-style variable '{name}' used in an equal-style formula")
            return evaluate_formula(var.values[0], self, env, per_atom=True, name=name)
        if var.style == "equal":
            return evaluate_formula(var.values[0], self, env, per_atom=per_atom, name=name)
        text = var.text() if var.style != "getenv" else os.environ.get(var.values[0], "")
        try:
            return float(text)
        except ValueError:
            return evaluate_formula(text, self, env, per_atom=per_atom)

    def reference(self, name: str, env: Environment | None, per_atom: bool = False):
        """`v_name` inside a formula. As in LIGGGHTS 3.8, every style but atom goes through its
        text: an equal-style value is printed with %.15g and read back with atof [obs], so
        `v_m` in a formula can differ from the value `m` itself in the last digits."""
        var = self.variables.get(name)
        if var is None:
            raise VariableError(f"Invalid variable name 'v_{name}' in variable formula")
        if var.style == "atom":
            if not per_atom:
                raise VariableError(f"Atom-style variable '{name}' used in an equal-style formula")
            if self._known is not None and name in self._known:
                return self._known[name]
            return evaluate_formula(var.values[0], self, env, per_atom=True)
        if var.style == "equal" and self._known is not None and name in self._known:
            value = self._known[name]
            return UNKNOWN if value is UNKNOWN else c_atof(format_equal(value))
        try:
            return c_atof(self.text(name, env))
        except UnknownValue:
            return UNKNOWN

    def is_equal_style(self, name: str) -> bool:
        var = self.variables.get(name)
        return var is not None and var.style == "equal"


_ATOF = re.compile(r"\s*[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|\s*[+-]?(inf|nan)", re.I)


def c_atof(text: str) -> float:
    """C atof: the longest numeric prefix, 0.0 when there is none."""
    m = _ATOF.match(text)
    return float(m.group(0)) if m else 0.0


def _referenced(text: str) -> list[str]:
    """Names of the variables a formula reads (v_name), in order; none if it does not parse."""
    try:
        return [val[2:] for kind, val in _tokenize(text) if kind == "name" and val.startswith("v_")]
    except VariableError:
        return []


def _evaluate_dependencies(text: str, store: VariableStore, env: Environment | None,
                           per_atom: bool, root: str | None) -> dict:
    """Values of the equal- and atom-style variables a formula reads, directly or through
    others, each evaluated once after the ones it reads (a depth-first walk with its own
    stack: a chain of thousands of variables needs no recursion). A variable that reads
    itself, directly or around a loop, is an error."""
    known: dict = {}
    store._known = known
    path = [root] if root else []
    stack = [(None, iter(_referenced(text)), per_atom)]  # (variable, names left, per-atom?)
    while stack:
        _, names, context = stack[-1]
        for name in names:
            var = store.variables.get(name)
            if var is None or name in known or var.style not in ("equal", "atom"):
                continue
            if var.style == "atom" and not context:
                continue  # reference() says why an atom value cannot be read here
            if name in path:
                loop = path[path.index(name):] + [name]
                raise VariableError("Variable has circular dependency: "
                                    + " -> ".join(f"v_{n}" for n in loop))
            path.append(name)
            stack.append((name, iter(_referenced(var.values[0])), var.style == "atom"))
            break
        else:
            name = stack.pop()[0]
            if name is not None:
                path.pop()
                var = store.variables[name]
                known[name] = _evaluate_text(var.values[0], store, env, var.style == "atom")
    return known


def _evaluate_text(text: str, store: VariableStore, env: Environment | None, per_atom: bool):
    value = _Parser(text, store, env, per_atom).parse()
    if value is UNKNOWN:
        return UNKNOWN
    if not per_atom and isinstance(value, np.ndarray):
        if value.ndim == 0:
            return float(value)
        raise VariableError(f"Per-atom value in equal-style variable formula '{text}' "
                            "(use an atom-style variable, or compute reduce)")
    return value


def evaluate_formula(text: str, store: VariableStore, env: Environment | None, per_atom: bool = False,
                     name: str | None = None):
    """Value of a LAMMPS formula (float; float64[n] if per_atom and it reads atom data);
    `name`: the variable whose formula it is (to report a loop back to it)."""
    if store._known is not None:
        return _evaluate_text(text, store, env, per_atom)
    try:
        _evaluate_dependencies(text, store, env, per_atom, name)
        return _evaluate_text(text, store, env, per_atom)
    finally:
        store._known = None

