"""`fix ID group particledistribution/discrete[/massbased|/numberbased] SEED N t1 w1 t2 w2 ...`

A discrete mixture of particle templates. The weights are mass fractions (default and
`/massbased`) or number fractions (`/numberbased`); internally only number fractions are
used. The distribution's own generator splits an event's particle count between the
templates.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from pyliggghts.deck.commands import Command
from pyliggghts.insert.keywords import ArgReader
from pyliggghts.insert.random import ParkMiller
from pyliggghts.insert.multisphere_template import MultisphereTemplate
from pyliggghts.insert.templates import ParticleTemplate

DISTRIBUTION_STYLES = (
    "particledistribution/discrete",
    "particledistribution/discrete/massbased",
    "particledistribution/discrete/numberbased",
)


def number_fractions(weights, masses, mass_based: bool) -> np.ndarray:
    """Number fraction of each template.

    w_i ← w_i / Σw (plain left-to-right sum); mass-based: w_i ← w_i/m_i, then w_i ← w_i / Σw again.
    """
    w = [float(x) for x in weights]
    total = 0.0
    for x in w:
        total += x
    w = [x / total for x in w]
    if mass_based:
        w = [x / m for x, m in zip(w, masses)]
        total = 0.0
        for x in w:
            total += x
        w = [x / total for x in w]
    return np.array(w)


def exact_split(n: int, fractions: np.ndarray, rng: ParkMiller) -> np.ndarray:
    """`random_distribute exact`: counts summing to exactly n.

    n_i = trunc(n·w_i), e_i = n·w_i − n_i, gap = n − Σn_i; gap times: r = u·gap and the first
    j whose running remainder sum e_0 + … + e_j ≥ r (else the last) gets one more.
    """
    products = [n * float(w) for w in fractions]
    counts = [int(p) for p in products]
    remainders = [p - c for p, c in zip(products, counts)]
    gap = n - sum(counts)
    for _ in range(gap):
        r = rng.uniform() * gap
        running = 0.0
        chosen = len(counts) - 1
        for j, e in enumerate(remainders):
            running += e
            if running >= r:
                chosen = j
                break
        counts[chosen] += 1
    return np.array(counts, dtype=np.int64)


def uncorrelated_split(n: int, fractions: np.ndarray, rng: ParkMiller) -> np.ndarray:
    """`random_distribute uncorrelated`: n_i = trunc(n·w_i + u), one draw per template."""
    return np.array([int(n * float(w) + rng.uniform()) for w in fractions], dtype=np.int64)


class Distribution:
    """Templates with number fractions; `insertion_order` is decreasing expected volume."""

    def __init__(self, id: str, group: str, seed: int, templates: list[ParticleTemplate],
                 weights: list[float], mass_based: bool = True) -> None:
        self.id = id
        self.group = group
        self.seed = seed
        self.templates = list(templates)
        self.weights = list(weights)
        self.mass_based = mass_based
        self.rng = ParkMiller(seed)
        volumes = [t.expected_volume() for t in templates]
        masses = [t.expected_mass() for t in templates]
        self.fractions = number_fractions(weights, masses, mass_based)
        self.volume_expect = 0.0
        self.mass_expect = 0.0
        for v, m, w in zip(volumes, masses, self.fractions):
            self.volume_expect += v * w
            self.mass_expect += m * w
        # stable sort = bubble sort swapping only strictly smaller volumes
        self.insertion_order = sorted(range(len(templates)), key=lambda i: -volumes[i])

    @classmethod
    def from_command(cls, command: Command, fixes: Mapping[str, object]) -> "Distribution":
        """`fixes`: the fixes defined so far, by id (the templates must be among them)."""
        words = command.args
        style = words[2].text if len(words) > 2 else "particledistribution/discrete"
        what = f"fix {words[0].text if words else '?'} {style}"
        reader = ArgReader(command, 3, what)
        if style not in DISTRIBUTION_STYLES:
            raise reader.error(f"unknown style '{style}'")
        if not reader.more():
            raise reader.error("expected a random seed")
        seed = reader.seed(style)
        count_word = reader.args[reader.pos] if reader.more() else None
        ntemplates = reader.int_("number of templates", minimum=1)
        templates, weights = [], []
        for k in range(ntemplates):
            if not reader.more():
                raise reader.error(
                    f"{ntemplates} templates announced but only {k} template/weight pairs given",
                    count_word,
                )
            word = reader.next("template id")
            template = fixes.get(word.text)
            if not isinstance(template, (ParticleTemplate, MultisphereTemplate)):
                kind = "is not a particle template" if template is not None else "does not exist"
                raise reader.error(f"particle template fix '{word.text}' {kind}", word)
            if template in templates:
                raise reader.error(f"template '{word.text}' is used twice", word)
            wword = reader.args[reader.pos] if reader.more() else None
            weight = reader.float_(f"weight of {word.text}")
            if not weight > 0.0:
                raise reader.error(f"weight of '{word.text}' must be > 0, got {weight:g}", wword)
            templates.append(template)
            weights.append(weight)
        if reader.more():
            raise reader.error(
                f"unexpected word '{reader.peek()}' after {ntemplates} template/weight pairs",
                reader.args[reader.pos],
            )
        return cls(words[0].text, words[1].text, seed, templates, weights,
                   mass_based=not style.endswith("numberbased"))

    def get_state(self):
        """The generator state (for restart files)."""
        return self.rng.get_state()

    def set_state(self, saved) -> None:
        self.rng.set_state(saved)

    @property
    def max_radius(self) -> float:
        return max(t.max_radius for t in self.templates)

    @property
    def min_radius(self) -> float:
        return min(t.min_radius for t in self.templates)

    @property
    def has_clumps(self) -> bool:
        return any(isinstance(t, MultisphereTemplate) for t in self.templates)

    def split(self, n: int, exact: bool = True) -> np.ndarray:
        """Particles per template (template index order) for an event of n particles."""
        if exact:
            return exact_split(n, self.fractions, self.rng)
        return uncorrelated_split(n, self.fractions, self.rng)

    def generate(self, n: int, exact: bool = True):
        """Split n, draw each template's radii/densities (index order), return the particle
        list in insertion order: (template index int64[k], radius[k], density[k])."""
        counts = self.split(n, exact)
        drawn = [t.generate(int(c)) for t, c in zip(self.templates, counts)]
        index = [np.full(int(counts[i]), i, dtype=np.int64) for i in self.insertion_order]
        radius = [drawn[i][0] for i in self.insertion_order]
        density = [drawn[i][1] for i in self.insertion_order]
        if not index:
            return np.zeros(0, np.int64), np.zeros(0), np.zeros(0)
        return np.concatenate(index), np.concatenate(radius), np.concatenate(density)

    def info_lines(self) -> list[str]:
        """The summaries LIGGGHTS prints when the fix is defined (mass% only if mass-based)."""
        masses = [t.expected_mass() for t in self.templates]
        mass_share = [w * m for w, m in zip(self.fractions, masses)]
        total = sum(mass_share)
        out = []
        if self.mass_based:
            out.append(f"Fix {self.id_style} (id {self.id}): distribution based on mass%:")
            out += [f"    {t.id}: d={2.0 * t.max_radius:e} (max. bounding sphere) mass%={100.0 * s / total:f}%"
                    for t, s in zip(self.templates, mass_share)]
        out.append(f"Fix {self.id_style} (id {self.id}): distribution based on number%:")
        out += [f"    {t.id}: d={2.0 * t.max_radius:e} (max. bounding sphere) number%={100.0 * w:f}%"
                for t, w in zip(self.templates, self.fractions)]
        return out

    id_style = "particledistribution/discrete"
