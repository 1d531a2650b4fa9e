"""`fix ID group insert/rate/region seed S distributiontemplate D nparticles N|mass M
particlerate R|massrate MR insert_every IE [general keywords] region REG [ntry_mc n]`

Inserts at a rate rather than to a target: each event (every IE steps from the step after
the definition) wants n = trunc(R·IE·dt + u) particles (u from the insert generator),
capped by what is left of the total N. Everything else (MC volume and its redo, split,
candidates, overlap test, ids) is the insert/pack event core (pack.py).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from pyliggghts.deck.commands import Command
from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.insert.distribution import Distribution
from pyliggghts.insert.keywords import ArgReader
from pyliggghts.insert.pack import (
    GENERAL_KEYWORDS, InsertFixBase, InsertOptions, InsertReport, lookup_distribution,
    lookup_region, read_general_keywords,
)

RATE_KEYWORDS = ("nparticles", "mass", "particlerate", "massrate")
RATE_REGION_KEYWORDS = ("region", "check_dist_from_subdomain_border", "ntry_mc")


@dataclass(frozen=True)
class RateTarget:
    """total: particles (nparticles) or mass (mass), math.inf for INF; rate per time unit
    in particles (particlerate) or mass (massrate)."""

    region: str
    total: float
    total_is_mass: bool
    rate: float
    rate_is_mass: bool
    ntry_mc: int = 100000
    check_dist_from_subdomain_border: bool = True


class InsertRateRegion(InsertFixBase):
    """`fix insert/rate/region`: a fixed number of particles per event into `region`."""

    style = "insert/rate/region"

    def __init__(self, id, group, options: InsertOptions, target: RateTarget,
                 distribution: Distribution, region, step_defined: int = 0,
                 group_bits: Mapping[str, int] | None = None, dt: float = 1.0) -> None:
        super().__init__(id, group, options, distribution, region, step_defined, group_bits)
        self.target = target
        self.dt = dt

    @classmethod
    def from_command(cls, command: Command, fixes: Mapping[str, object],
                     regions: Mapping[str, object], step: int = 0,
                     groups: Mapping[str, int] | None = None, dt: float = 1.0) -> "InsertRateRegion":
        """Like InsertPack.from_command; `dt` is the timestep (the rate is per time unit)."""
        words = command.args
        reader = ArgReader(command, 3, f"fix {words[0].text if words else '?'} insert/rate/region")
        rate_words: dict = {}
        options = read_general_keywords(reader, RATE_REGION_KEYWORDS, _rate_keyword_readers(rate_words))
        if "insert_every" not in command.arg_texts():
            raise reader.error("missing required keyword 'insert_every'", reader.command.args[2])
        if options.insert_every == 0:
            raise reader.error("'insert_every' must be a number of steps for insert/rate/region "
                               "('once' is for insert/pack)", reader.command.args[2])
        target = _read_region_keywords(reader, rate_words)
        distribution = lookup_distribution(reader, fixes, options.distribution, clumps_ok=True)
        region = lookup_region(reader, regions, target.region)
        fix = cls(words[0].text, words[1].text, options, target, distribution, region, step,
                  groups, dt)
        fix.span = words[0].span
        return fix

    # ---- counts ------------------------------------------------------------------------
    @property
    def total_particles(self) -> float:
        """N, or M / expected particle mass; inf for INF."""
        t = self.target
        return t.total / self.distribution.mass_expect if t.total_is_mass else t.total

    @property
    def particles_per_event(self) -> float:
        """rate·insert_every·dt, the rate in particles (massrate / expected mass)."""
        t = self.target
        rate = t.rate / self.distribution.mass_expect if t.rate_is_mass else t.rate
        return rate * self.options.insert_every * self.dt

    def prepare(self, domain: Domain, step: int) -> list:
        """Run setup (insert/pack's), with 3.8's rate lines the first time: the first as a
        (screen, log file) pair (the log has a comma before "(mass rate"), then, for a finite
        total, the particles, their mass and the steps the insertion takes."""
        first = not self._is_setup
        lines = super().prepare(domain, step)
        if not first:
            return lines
        per, every = self.particles_per_event, self.options.insert_every
        rate = per / (every * self.dt)
        screen = (f"INFO: Particle insertion {self.id}: {per:f} particles every {every} steps - particle rate "
                  f"{rate:f}  (mass rate {rate * self.distribution.mass_expect:e})")
        lines[1:] = [(screen, screen.replace("  (mass rate", ", (mass rate"))]
        total = self.total_particles
        if not math.isinf(total):
            ninsert = int(total)
            final = (self.first_step if ninsert <= per
                     else int(self.first_step + int(float(ninsert) / per) * float(every)))
            lines.append(f"      {ninsert} particles (mass {ninsert * self.distribution.mass_expect:e}) "
                         f"within {final - self.first_step} steps")
        return lines

    def forces_reneighbor(self, step: int) -> bool:
        # once the total is inserted, 3.8 schedules no further event (next_reneighbor = 0)
        return self.is_event(step) and self.n_inserted < self.total_particles

    def maybe_insert(self, step: int, state: ParticleState, domain: Domain) -> InsertReport | None:
        """Called in pre_exchange of every rebuild step; inserts on event steps. The event
        that reaches the total ends the schedule (no later event, no forced rebuild); one
        that inserts nothing keeps it going unless the total is already reached."""
        if not self.is_event(step):
            return None
        total = self.total_particles
        bounded = not math.isinf(total)
        ninsert = int(total) if bounded else 0
        n = int(self.particles_per_event + self.rng.uniform())
        if bounded and self.n_inserted + n >= ninsert:
            n = max(ninsert - self.n_inserted, 0)
            self.exact_number = True
        report = self.insert(step, state, domain, n, n * self.options.maxattempt,
                             f"region {self.target.region} too full for the overlap check")
        if bounded and self.n_inserted >= ninsert:
            self.finished = True
        if report is None:
            return InsertReport(step, 0, 0, 0.0, self.n_inserted, self.mass_inserted, [
                "WARNING: Particle insertion: Inserting no particle - check particle insertion "
                "settings (./src/fix_insert.cpp:703)"])
        return report


def _rate_keyword_readers(rate_words: dict) -> dict:
    """Readers for nparticles/mass/particlerate/massrate, which sit among the general keywords."""

    def read(reader: ArgReader, word) -> None:
        if word.text in rate_words:
            raise reader.error(f"'{word.text}' given twice", word)
        if word.text in ("nparticles", "mass") and reader.peek() == "INF":
            reader.next(word.text)
            rate_words[word.text] = (math.inf, word)
        else:
            rate_words[word.text] = (reader.positive(word.text), word)

    return {k: read for k in RATE_KEYWORDS}


def _read_region_keywords(reader: ArgReader, rate_words: dict) -> RateTarget:
    opts: dict = {}
    while reader.more():
        word = reader.next("keyword")
        key = word.text
        if key == "region":
            opts["region"] = reader.next(key).text
        elif key == "ntry_mc":
            opts["ntry_mc"] = reader.int_(key, minimum=1000)
        elif key == "check_dist_from_subdomain_border":
            opts[key] = reader.yes_no(key)
        elif key in GENERAL_KEYWORDS or key in RATE_KEYWORDS:
            raise reader.error(
                f"unknown keyword '{key}' here: general insert keywords must come before the "
                "insert/rate/region keywords (region, ntry_mc, check_dist_from_subdomain_border)",
                word)
        else:
            raise reader.unknown(word, RATE_REGION_KEYWORDS)
    if "region" not in opts:
        raise reader.error("missing required keyword 'region'", reader.command.args[2])
    where = reader.command.args[2]
    if ("nparticles" in rate_words) == ("mass" in rate_words):
        raise reader.error("exactly one of 'nparticles' or 'mass' must be given", where)
    if ("particlerate" in rate_words) == ("massrate" in rate_words):
        raise reader.error("exactly one of 'particlerate' or 'massrate' must be given", where)
    total_is_mass = "mass" in rate_words
    rate_is_mass = "massrate" in rate_words
    total = rate_words["mass" if total_is_mass else "nparticles"][0]
    rate = rate_words["massrate" if rate_is_mass else "particlerate"][0]
    return RateTarget(total=total, total_is_mass=total_is_mass, rate=rate,
                      rate_is_mass=rate_is_mass, **opts)
