"""`fix ID group particletemplate/sphere SEED atom_type T density STYLE ... radius STYLE ...`

A template says what one inserted sphere is: its atom type, radius and density. Each
template owns a Park–Miller generator (its SEED); `constant` values draw nothing,
so decks with constant templates never touch it.

LIGGGHTS 3.8 accepts only `constant` values: any other style is "invalid radius random style"
(resp. density) [obs], and so it is here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pyliggghts.deck.commands import Command
from pyliggghts.deck.errors import DeckError
from pyliggghts.insert.keywords import ArgReader
from pyliggghts.insert.random import ParkMiller

TEMPLATE_KEYWORDS = ("atom_type", "density", "radius", "volume_limit", "relative")


def sphere_volume(radius):
    """V = (((r·r)·r)·4)·π/3, in this operation order (scalar or float64[n])."""
    return radius * radius * radius * 4.0 * math.pi / 3.0


def sphere_mass(radius, density):
    """m = ρ·((((r·r)·r)·4)·π/3), the mass LIGGGHTS gives an inserted sphere."""
    return density * sphere_volume(radius)


@dataclass(frozen=True)
class Pdf:
    """A template property. LIGGGHTS 3.8 has only `constant` values (any other "random style"
    is refused), so a draw is the value itself and takes nothing from the generator."""

    style: str
    a: float  # the value

    @property
    def is_constant(self) -> bool:
        return True

    @property
    def max_value(self) -> float:
        return self.a

    @property
    def min_value(self) -> float:
        return self.a

    def mean(self) -> float:
        return self.a

    def draw(self, rng: ParkMiller) -> float:
        return self.a


def _read_pdf(reader: ArgReader, keyword: str, template_id: str) -> Pdf:
    word = reader.next(keyword)
    if word.text != "constant":
        raise DeckError.at(word.span, f"Fix particletemplate/sphere (id {template_id}): invalid {keyword} "
                                      "random style", "LIGGGHTS 3.8 accepts only 'constant'")
    return Pdf("constant", reader.positive(keyword))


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
                opts[key] = _read_pdf(reader, key, words[0].text)
            elif key == "volume_limit":
                opts[key] = reader.positive(key)
            elif key == "relative":
                opts[key] = reader.yes_no(key)
            else:
                raise reader.unknown(word, TEMPLATE_KEYWORDS)
        template = cls(words[0].text, words[1].text, seed, **opts)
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
        """V = (((r·r)·r)·4)·π/3."""
        return sphere_volume(self.radius.a)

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
