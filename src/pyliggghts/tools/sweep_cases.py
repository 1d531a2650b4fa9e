"""The cases of a sweep: `--var` specifications, their combinations and each case's key.

A `--var` word is `NAME=SPEC`:
- `lo:hi:n` — n values from lo to hi, both included (`e=0.3:0.9:7` → 0.3, 0.4, ..., 0.9);
  for `--lhs` it is the interval [lo, hi] (n is then optional and ignored);
- `a,b,c` — the listed values, passed to the deck verbatim (`model=hertz,hooke` works too);
- `a` — one value, the same in every case.

Combinations: `grid` (every combination, the first variable slowest), `zipped` (the k-th
value of each variable; equal lengths), `latin_hypercube` (n cases, each variable's range cut
into n strata and each stratum used once, seeded).

A case's key is the SHA-256 of the deck text, the text of every file the deck reads (any word
of the deck or of its includes that names an existing file in the deck's folder, after the
case's variables are substituted, except the files of output commands: dump, log, write_*,
restart, print/fix ave/* ... file) and the variables: the same key means the same run, so a
result stored under it can be reused.
"""

from __future__ import annotations

import hashlib
import itertools
import os
import re
import shlex
from dataclasses import dataclass

import numpy as np

from pyliggghts.deck.source import read_deck

NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*$")
KEY_VERSION = b"pyliggghts-sweep-1\n"


class SweepSpecError(ValueError):
    """A `--var` word or a case list that cannot be used (the message says why)."""


@dataclass(frozen=True)
class VarSpec:
    """One `--var`: explicit `values`, or the interval `lo`..`hi` (`count` values on a grid)."""

    name: str
    values: tuple[str, ...] = ()
    lo: float | None = None
    hi: float | None = None
    count: int | None = None

    def grid_values(self) -> tuple[str, ...]:
        if self.values:
            return self.values
        if self.count is None:
            raise SweepSpecError(f"--var {self.name}={format_number(self.lo)}:{format_number(self.hi)} "
                                 f"needs a count for --grid/--zip (lo:hi:n)")
        return tuple(format_number(v) for v in np.linspace(self.lo, self.hi, self.count))


def format_number(value: float) -> str:
    """A number as the deck gets it: 10 significant digits, no float noise (0.3, not 0.30000000000000004)."""
    return f"{float(value):.10g}"


def format_value(value) -> str:
    """A case value (from Python) as `-var` text: floats shortest round-trip, the rest str()."""
    if isinstance(value, (bool, np.bool_)):
        raise SweepSpecError(f"a variable value cannot be a boolean ({value!r})")
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return str(value)


def parse_var(word: str) -> VarSpec:
    """`NAME=lo:hi[:n]`, `NAME=a,b,c` or `NAME=a` → VarSpec (SweepSpecError if malformed)."""
    name, eq, spec = word.partition("=")
    name = name.strip()
    if not eq or not spec.strip():
        raise SweepSpecError(f"--var '{word}': expected NAME=lo:hi:n, NAME=a,b,c or NAME=value")
    if not NAME.match(name):
        raise SweepSpecError(f"--var '{word}': '{name}' is not a variable name")
    spec = spec.strip()
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) not in (2, 3):
            raise SweepSpecError(f"--var '{word}': a range is lo:hi:n (or lo:hi for --lhs)")
        try:
            lo, hi = float(parts[0]), float(parts[1])
        except ValueError:
            raise SweepSpecError(f"--var '{word}': range ends must be numbers") from None
        count = None
        if len(parts) == 3:
            try:
                count = int(parts[2])
            except ValueError:
                count = 0
            if count < 1:
                raise SweepSpecError(f"--var '{word}': the count n of lo:hi:n must be a positive integer")
        return VarSpec(name, lo=lo, hi=hi, count=count)
    values = tuple(v.strip() for v in spec.split(","))
    if any(not v for v in values):
        raise SweepSpecError(f"--var '{word}': empty value in the list")
    return VarSpec(name, values=values)


def _unique(specs: list[VarSpec]) -> None:
    names = [s.name for s in specs]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise SweepSpecError(f"variable {', '.join(twice)} given more than once")


def grid(specs: list[VarSpec]) -> list[dict[str, str]]:
    """Every combination; the first variable varies slowest."""
    _unique(specs)
    names = [s.name for s in specs]
    return [dict(zip(names, combo)) for combo in itertools.product(*(s.grid_values() for s in specs))]


def zipped(specs: list[VarSpec]) -> list[dict[str, str]]:
    """Case k takes the k-th value of every variable (single values repeat)."""
    _unique(specs)
    columns = [s.grid_values() for s in specs]
    lengths = {len(c) for c in columns if len(c) > 1}
    if len(lengths) > 1:
        shown = ", ".join(f"{s.name}: {len(c)}" for s, c in zip(specs, columns))
        raise SweepSpecError(f"--zip needs equally many values per variable ({shown})")
    n = lengths.pop() if lengths else 1
    return [{s.name: (c[k] if len(c) > 1 else c[0]) for s, c in zip(specs, columns)} for k in range(n)]


def latin_hypercube(specs: list[VarSpec], n: int, seed: int = 0) -> list[dict[str, str]]:
    """n cases: each variable's range cut into n equal strata, one point drawn uniformly in each,
    the strata shuffled independently per variable (numpy PCG64 seeded with `seed`). A listed
    variable takes item floor(u·len) of its list; a single value stays fixed."""
    _unique(specs)
    if n < 1:
        raise SweepSpecError("--lhs needs a positive number of cases")
    rng = np.random.Generator(np.random.PCG64(seed))
    columns = {}
    for spec in specs:
        u = (rng.permutation(n) + rng.random(n)) / n
        if spec.values:
            columns[spec.name] = [spec.values[min(int(x * len(spec.values)), len(spec.values) - 1)] for x in u]
        else:
            columns[spec.name] = [format_number(spec.lo + x * (spec.hi - spec.lo)) for x in u]
    return [{name: col[k] for name, col in columns.items()} for k in range(n)]


def normalise_cases(cases) -> list[dict[str, str]]:
    """Python case dicts → {name: value text}, names checked."""
    out = []
    for k, case in enumerate(cases):
        if not isinstance(case, dict):
            raise SweepSpecError(f"case {k} is {type(case).__name__}, not a dict of variable values")
        row = {}
        for name, value in case.items():
            if not isinstance(name, str) or not NAME.match(name):
                raise SweepSpecError(f"case {k}: {name!r} is not a variable name")
            row[name] = format_value(value)
        out.append(row)
    return out


# ---- what a deck reads, and the key ---------------------------------------------------------

@dataclass(frozen=True)
class DeckInputs:
    """What a case's run folder needs so that the deck's relative names work there: `files`
    (read by the deck; relative to the deck's folder, linked into the run folder) and
    `folders` (named as the folder of an output, e.g. `post` of `post/dump*.liggghts`)."""

    files: tuple[str, ...]
    folders: tuple[str, ...]


_REFERENCE = re.compile(r"\$\{([A-Za-z0-9_]+)\}|\$([A-Za-z0-9_])")


def _words(text: str) -> list[str]:
    try:
        return shlex.split(text, comments=False, posix=True)
    except ValueError:  # an unbalanced quote: the plain words still name files
        return text.split()


def _substitute(word: str, variables: dict[str, str]) -> str:
    return _REFERENCE.sub(lambda m: variables.get(m.group(1) or m.group(2), m.group(0)), word)


def _inside(rel: str) -> bool:
    return not os.path.isabs(rel) and not rel.startswith("..")


# commands whose file names are written, never read
OUTPUT_COMMANDS = frozenset({"dump", "dump_modify", "log", "write_data", "write_restart", "write_dump", "restart"})
# fix styles whose `file` / `append` keyword names an output
OUTPUT_FIX_PREFIXES = ("ave/", "print", "massflow/", "check/")


def output_words(words: list[str]) -> set[int]:
    """Indices of the words of one command that name files it writes."""
    if not words:
        return set()
    if words[0] in OUTPUT_COMMANDS:
        return set(range(1, len(words)))
    writes = words[0] == "print" or (words[0] == "fix" and len(words) > 3
                                      and words[3].startswith(OUTPUT_FIX_PREFIXES))
    if not writes:
        return set()
    return {k + 1 for k, w in enumerate(words[:-1]) if w in ("file", "append", "screen")}


def deck_inputs(deck: str, variables: dict[str, str]) -> DeckInputs:
    """The files and output folders named by the deck and its includes (recursively)."""
    base = os.path.dirname(os.path.abspath(deck))
    files: list[str] = []
    folders: list[str] = []
    todo = [os.path.abspath(deck)]
    seen = set()
    while todo:
        path = todo.pop(0)
        if path in seen:
            continue
        seen.add(path)
        for line in read_deck(path):
            words = [_substitute(w, variables) for w in _words(line.text)]
            outputs = output_words(words)
            for k, word in enumerate(words):
                if not word or "$" in word or "\n" in word:
                    continue
                rel = os.path.normpath(word)
                full = os.path.join(base, rel)
                if os.path.isfile(full) and k not in outputs:
                    if _inside(rel) and rel not in files and full != os.path.abspath(deck):
                        files.append(rel)
                    if k == 1 and words[0] == "include":
                        todo.append(os.path.abspath(full))
                else:
                    parent = os.path.dirname(rel)
                    if parent and _inside(parent) and os.path.isdir(os.path.join(base, parent)) \
                            and parent not in folders:
                        folders.append(parent)
    return DeckInputs(tuple(files), tuple(folders))


def _digest_file(path: str, cache: dict) -> str:
    st = os.stat(path)
    stamp = (path, st.st_mtime_ns, st.st_size)
    if stamp not in cache:
        h = hashlib.sha256()
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
        cache[stamp] = h.hexdigest()
    return cache[stamp]


def case_key(deck: str, inputs: DeckInputs, variables: dict[str, str], cache: dict | None = None) -> str:
    """SHA-256 (hex) of the deck's text, the files it reads (by relative name) and the variables."""
    cache = {} if cache is None else cache
    base = os.path.dirname(os.path.abspath(deck))
    h = hashlib.sha256(KEY_VERSION)
    h.update(b"deck\0" + _digest_file(os.path.abspath(deck), cache).encode() + b"\n")
    for rel in sorted(inputs.files):
        h.update(b"file\0" + rel.encode() + b"\0" + _digest_file(os.path.join(base, rel), cache).encode() + b"\n")
    for name in sorted(variables):
        h.update(b"var\0" + name.encode() + b"\0" + variables[name].encode() + b"\n")
    return h.hexdigest()
