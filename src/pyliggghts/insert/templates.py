"""`fix ID group particletemplate/sphere SEED atom_type T density STYLE ... radius STYLE ...`

A template says what one inserted sphere is: its atom type, radius and density. Each
template owns a Park–Miller generator (its SEED); `constant` values draw nothing,
so decks with constant templates never touch it.

LIGGGHTS 3.8 itself accepts only `constant` ("invalid radius random style" otherwise). The
styles `uniform MIN MAX`, `gaussian MU SIGMA` and `lognormal MU SIGMA` (MU, SIGMA of ln r) are
a pyliggghts extension, drawn from the template's generator; nothing real to compare with.
Gaussian and lognormal draws are redrawn outside MU ± 3·SIGMA (of r, resp. ln r), which keeps
the bounding radius finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pyliggghts.deck.commands import Command
from pyliggghts.insert.keywords import ArgReader
from pyliggghts.insert.random import ParkMiller

PDF_STYLES = ("constant", "uniform", "gaussian", "lognormal")
TEMPLATE_KEYWORDS = ("atom_type", "density", "radius", "volume_limit", "relative")


def sphere_volume(radius):
    """V = (((r·r)·r)·4)·π/3, in this operation order (scalar or float64[n])."""
    return radius * radius * radius * 4.0 * math.pi / 3.0


def sphere_mass(radius, density):
    """m = ρ·((((r·r)·r)·4)·π/3), the mass LIGGGHTS gives an inserted sphere."""
    return density * sphere_volume(radius)


@dataclass(frozen=True)
class Pdf:
    """A one-dimensional distribution of a template property."""

    style: str
    a: float  # constant value | uniform min | mu
    b: float = 0.0  # uniform max | sigma

    @property
    def is_constant(self) -> bool:
        return self.style == "constant"

    @property
    def max_value(self) -> float:
        if self.style == "constant":
            return self.a
        if self.style == "uniform":
            return self.b
        if self.style == "gaussian":
            return self.a + 3.0 * self.b
        return math.exp(self.a + 3.0 * self.b)

    @property
    def min_value(self) -> float:
        if self.style in ("constant", "uniform"):
            return self.a
        if self.style == "gaussian":
            return self.a - 3.0 * self.b
        return math.exp(self.a - 3.0 * self.b)

    def mean(self) -> float:
        if self.style == "constant":
            return self.a
        if self.style == "uniform":
            return 0.5 * (self.a + self.b)
        if self.style == "gaussian":
            return self.a
        return math.exp(self.a + 0.5 * self.b * self.b)

    def mean_cube(self) -> float:
        """E[x³] (untruncated closed forms for gaussian and lognormal)."""
        if self.style == "constant":
            return self.a * self.a * self.a
        if self.style == "uniform":
            lo, hi = self.a, self.b
            return (hi**4 - lo**4) / (4.0 * (hi - lo)) if hi > lo else lo**3
        if self.style == "gaussian":
            return self.a**3 + 3.0 * self.a * self.b * self.b
        return math.exp(3.0 * self.a + 4.5 * self.b * self.b)

    def draw(self, rng: ParkMiller) -> float:
        if self.style == "constant":
            return self.a
        if self.style == "uniform":
            return self.a + rng.uniform() * (self.b - self.a)
        lo, hi = self.a - 3.0 * self.b, self.a + 3.0 * self.b
        while True:
            g = self.a + self.b * rng.gaussian()
            if lo <= g <= hi:
                return g if self.style == "gaussian" else math.exp(g)


def _read_pdf(reader: ArgReader, keyword: str) -> Pdf:
    style = reader.choice(keyword, PDF_STYLES)
    if style == "constant":
        return Pdf(style, reader.positive(keyword))
    word = reader.args[reader.pos] if reader.more() else None
    if style == "lognormal":
        a = reader.float_(keyword)
    else:
        a = reader.positive(keyword)
    b = reader.float_(keyword) if style != "uniform" else reader.positive(keyword)
    if style == "uniform" and b < a:
        raise reader.error(f"'{keyword} uniform' needs MIN <= MAX, got {a:g} > {b:g}", word)
    if style in ("gaussian", "lognormal") and b < 0.0:
        raise reader.error(f"'{keyword} {style}' needs SIGMA >= 0, got {b:g}", word)
    if style == "gaussian" and a - 3.0 * b <= 0.0:
        raise reader.error(f"'{keyword} gaussian' MU − 3·SIGMA must be > 0 (got {a - 3.0 * b:g})", word)
    return Pdf(style, a, b)


class ParticleTemplate:
    """One sphere species. `atom_type` is 1-based as in the deck; `type` is 0-based."""

    def __init__(self, id: str, group: str, seed: int, atom_type: int = 1,
                 radius: Pdf = Pdf("constant", 1.0), density: Pdf = Pdf("constant", 1.0),
                 volume_limit: float = 1e-12, relative: bool = False) -> None:
        self.id = id
        self.group = group
        self.seed = seed
        self.atom_type = atom_type
        self.radius = radius
        self.density = density
        self.volume_limit = volume_limit
        self.relative = relative
        self.rng = ParkMiller(seed)
        self.warnings: list[str] = []  # for the interpreter to print (non-LIGGGHTS styles)

    @classmethod
    def from_command(cls, command: Command) -> "ParticleTemplate":
        """From `fix ID group particletemplate/sphere SEED keyword values ...`."""
        words = command.args
        what = f"fix {words[0].text if words else '?'} particletemplate/sphere"
        reader = ArgReader(command, 3, what)
        if len(words) < 4:
            raise reader.error("expected a random seed after 'particletemplate/sphere'")
        seed = reader.seed("particletemplate/sphere")
        opts: dict = {}
        while reader.more():
            word = reader.next("particletemplate/sphere")
            key = word.text
            if key == "atom_type":
                opts["atom_type"] = reader.int_(key, minimum=1)
            elif key in ("density", "radius"):
                opts[key] = _read_pdf(reader, key)
            elif key == "volume_limit":
                opts[key] = reader.positive(key)
            elif key == "relative":
                opts[key] = reader.yes_no(key)
            else:
                raise reader.unknown(word, TEMPLATE_KEYWORDS)
        template = cls(words[0].text, words[1].text, seed, **opts)
        for name in ("radius", "density"):
            pdf = getattr(template, name)
            if not pdf.is_constant:
                template.warnings.append(
                    f"{command.args[0].span}: warning: fix {template.id}: '{name} {pdf.style}' is a "
                    "pyliggghts extension; LIGGGHTS 3.8 accepts only 'constant'")
        if sphere_volume(template.radius.min_value) < template.volume_limit:
            raise reader.error(
                f"particle volume {sphere_volume(template.radius.min_value):g} is below "
                f"volume_limit {template.volume_limit:g} (too small for machine precision); "
                "lower volume_limit if this is intended",
                command.args[0],
            )
        return template

    def get_state(self):
        """The generator state (for restart files)."""
        return self.rng.get_state()

    def set_state(self, saved) -> None:
        self.rng.set_state(saved)

    # ---- what the distribution needs --------------------------------------------------
    @property
    def type(self) -> int:
        return self.atom_type - 1

    @property
    def max_radius(self) -> float:
        """Bounding radius of the largest sphere this template can produce."""
        return self.radius.max_value

    @property
    def min_radius(self) -> float:
        return self.radius.min_value

    def expected_volume(self) -> float:
        """V = (((r·r)·r)·4)·π/3 for a constant radius; E[r³]·4·π/3 otherwise."""
        if self.radius.is_constant:
            return sphere_volume(self.radius.a)
        return self.radius.mean_cube() * 4.0 * math.pi / 3.0

    def expected_mass(self) -> float:
        return self.density.mean() * self.expected_volume()

    def generate(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Radius and density of n particles: per particle the radius, then the density."""
        radius = np.empty(n)
        density = np.empty(n)
        for k in range(n):
            radius[k] = self.radius.draw(self.rng)
            density[k] = self.density.draw(self.rng)
        return radius, density
