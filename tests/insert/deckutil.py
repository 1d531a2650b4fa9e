"""Test helpers: read the insertion commands of a small reference deck into the insert API,
with protocol-conforming block/cylinder regions of our own (docs/architecture.md),
and read LIGGGHTS dumps written with %.17g."""

from __future__ import annotations

import shlex
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pyliggghts.deck.commands import Command, Word
from pyliggghts.deck.errors import SourceSpan
from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.insert import Distribution, InsertPack, InsertRateRegion, ParticleTemplate

DATA = Path(__file__).parent / "data"


@dataclass(frozen=True)
class BlockRegion:
    id: str
    lo: tuple
    hi: tuple
    volume_exact = None

    def bounding_box(self):
        return np.array(self.lo, float), np.array(self.hi, float)

    def inside(self, x):
        x = np.asarray(x, float).reshape(-1, 3)
        return np.all((x >= np.array(self.lo)) & (x <= np.array(self.hi)), axis=1)

    def near_surface(self, x, cut):
        x = np.asarray(x, float).reshape(-1, 3)
        lo, hi = np.array(self.lo), np.array(self.hi)
        near = np.zeros(len(x), bool)
        for k in range(3):
            near |= (x[:, k] - lo[k] < cut) | (hi[k] - x[:, k] < cut)
        return near & self.inside(x)


@dataclass(frozen=True)
class CylinderRegion:
    id: str
    axis: int
    c1: float
    c2: float
    radius: float
    lo: float
    hi: float
    volume_exact = None

    def _split(self, x):
        x = np.asarray(x, float).reshape(-1, 3)
        a, b = [k for k in range(3) if k != self.axis]
        d1, d2 = x[:, a] - self.c1, x[:, b] - self.c2
        return np.sqrt(d1 * d1 + d2 * d2), x[:, self.axis]

    def bounding_box(self):
        lo, hi = np.empty(3), np.empty(3)
        a, b = [k for k in range(3) if k != self.axis]
        lo[a], hi[a] = self.c1 - self.radius, self.c1 + self.radius
        lo[b], hi[b] = self.c2 - self.radius, self.c2 + self.radius
        lo[self.axis], hi[self.axis] = self.lo, self.hi
        return lo, hi

    def inside(self, x):
        rho, along = self._split(x)
        return (rho <= self.radius) & (along >= self.lo) & (along <= self.hi)

    def near_surface(self, x, cut):
        rho, along = self._split(x)
        near = ((rho > 0.0) & (self.radius - rho < cut)) | (along - self.lo < cut) | (self.hi - along < cut)
        return near & self.inside(x)


@dataclass(frozen=True)
class SphereRegion:
    id: str
    centre: tuple
    radius: float
    volume_exact = None

    def _rho(self, x):
        d = np.asarray(x, float).reshape(-1, 3) - np.array(self.centre)
        return np.sqrt((d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) + d[:, 2] * d[:, 2])

    def bounding_box(self):
        c = np.array(self.centre, float)
        return c - self.radius, c + self.radius

    def inside(self, x):
        return self._rho(x) <= self.radius

    def near_surface(self, x, cut):
        rho = self._rho(x)
        return (rho <= self.radius) & (self.radius - rho < cut)


def command_from_line(line: str, file: str = "in.test", lineno: int = 1) -> Command:
    words, col = [], 1
    for tok in shlex.split(line):
        col = line.find(tok, col - 1) + 1
        span = SourceSpan(file, lineno, col, lineno, col + len(tok), line)
        words.append(Word(tok, span))
        col += len(tok)
    return Command(words[0].text, tuple(words[1:]), words[0].span)


@dataclass
class Deck:
    fixes: dict
    regions: dict
    domain: Domain
    dt: float
    inserters: list


def load_deck(path: Path) -> Deck:
    """The commands of `path` that insertion needs (region, boundary, create_box, timestep, fix)."""
    fixes, regions, inserters = {}, {}, []
    boundary, domain, dt = ("f", "f", "f"), None, 1e-5
    text = Path(path).read_text().replace("&\n", " ")
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#")[0].strip()
        if not line:
            continue
        cmd = command_from_line(line, str(path), lineno)
        a = cmd.arg_texts()
        if cmd.name == "boundary":
            boundary = tuple(a)
        elif cmd.name == "timestep":
            dt = float(a[0])
        elif cmd.name == "region":
            if a[1] == "block":
                v = [float(t) for t in a[2:8]]
                regions[a[0]] = BlockRegion(a[0], (v[0], v[2], v[4]), (v[1], v[3], v[5]))
            elif a[1] == "sphere":
                v = [float(t) for t in a[2:6]]
                regions[a[0]] = SphereRegion(a[0], tuple(v[:3]), v[3])
            elif a[1] == "cylinder":
                regions[a[0]] = CylinderRegion(a[0], "xyz".index(a[2]), *[float(t) for t in a[3:8]])
        elif cmd.name == "create_box":
            lo, hi = regions[a[1]].bounding_box()
            bnd = tuple((s[0], s[-1]) for s in boundary)
            domain = Domain(lo.copy(), hi.copy(), bnd)
        elif cmd.name == "fix" and a[2] == "particletemplate/sphere":
            fixes[a[0]] = ParticleTemplate.from_command(cmd)
        elif cmd.name == "fix" and a[2].startswith("particledistribution/discrete"):
            fixes[a[0]] = Distribution.from_command(cmd, fixes)
        elif cmd.name == "fix" and a[2] == "insert/pack":
            fixes[a[0]] = InsertPack.from_command(cmd, fixes, regions, step=0)
            inserters.append(fixes[a[0]])
        elif cmd.name == "fix" and a[2] == "insert/rate/region":
            fixes[a[0]] = InsertRateRegion.from_command(cmd, fixes, regions, step=0, dt=dt)
            inserters.append(fixes[a[0]])
    return Deck(fixes, regions, domain, dt, inserters)


def read_dump(path: Path) -> dict[int, np.ndarray]:
    """{step: float64[n, 10]} of `id type radius mass x y z vx vy vz` rows, sorted by id."""
    frames, lines, i = {}, Path(path).read_text().splitlines(), 0
    while i < len(lines):
        assert lines[i] == "ITEM: TIMESTEP"
        step, n = int(lines[i + 1]), int(lines[i + 3])
        rows = [[float(t) for t in ln.split()] for ln in lines[i + 9: i + 9 + n]]
        data = np.array(rows).reshape(n, 10) if n else np.zeros((0, 10))
        frames[step] = data[np.argsort(data[:, 0])]
        i += 9 + n
    return frames


def state_rows(state: ParticleState) -> np.ndarray:
    """Rows like read_dump's (type 1-based), sorted by id."""
    rows = np.column_stack([state.tag, state.type + 1, state.radius, state.rmass, state.x, state.v])
    return rows[np.argsort(rows[:, 0])]


def state_from_rows(rows: np.ndarray) -> ParticleState:
    """Old atoms taken from a reference frame (for repeated events)."""
    st = ParticleState()
    n = len(rows)
    radius, mass = rows[:, 2], rows[:, 3]
    st.append(n, tag=rows[:, 0].astype(np.int64), type=rows[:, 1].astype(np.int32) - 1, mask=1,
              x=rows[:, 4:7], v=rows[:, 7:10], radius=radius, rmass=mass,
              density=mass / (radius * radius * radius * 4.0 * np.pi / 3.0))
    return st
