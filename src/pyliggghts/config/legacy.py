"""Older granular syntaxes → the same ContactSpec the LIGGGHTS 3.x syntax gives.

Two forms are translated:

1. LIGGGHTS 2.x styles `gran/hooke`, `gran/hooke/history`, `gran/hertz/history`,
   `gran/hooke/history/stiffness`, `gran/hertz/history/stiffness` (and 2.3's
   `gran/hooke/stiffness`), with the keywords `rolling_friction cdt|epsd|epsd2|off`,
   `cohesion sjkr|sjkr2|off`, `tangential_damping on|off`, `viscous stokes|off`,
   `absolute_damping on|off`; the walls `wall/gran/<same suffix>`.
2. The LAMMPS / LIGGGHTS-1.x positional form `gran/hooke/history Kn Kt gamma_n gamma_t xmu
   dampflag`: its numbers are stiffness-model coefficients, so it maps onto
   `hooke/stiffness` / `hertz/stiffness` with the implied kn, kt, gamman, gammat and
   coefficientFriction for every type pair (Kt NULL = 2/7 Kn and gamma_t NULL = gamma_n/2,
   as in LAMMPS; dampflag 0 = tangential_damping off).

The translation keeps the 3.8 contact laws. Where 2.x computed differently (history reset
on separation, cohesion inside the friction limit, the Stokes number of `viscous`),
results follow 3.8, not 2.x. LAMMPS's sliding branch also damps differently from
LIGGGHTS's history model, so a positional deck reproduces LIGGGHTS 3.8 semantics.
"""

from __future__ import annotations

import re
from typing import Sequence

from pyliggghts.config.contact import ContactSpec
from pyliggghts.config.parsing import parse_float, spec_from_choices
from pyliggghts.config.registry import KEYWORD_BY_FIELD
from pyliggghts.deck.commands import Word
from pyliggghts.deck.errors import DeckError, SourceSpan, did_you_mean

# 2.x style suffix → (normal model, tangential model) in 3.x names
LEGACY_MODELS: dict[str, tuple[str, str]] = {
    "hooke": ("hooke", "no_history"),
    "hooke/history": ("hooke", "history"),
    "hertz/history": ("hertz", "history"),
    "hooke/stiffness": ("hooke/stiffness", "no_history"),
    "hooke/history/stiffness": ("hooke/stiffness", "history"),
    "hertz/history/stiffness": ("hertz/stiffness", "history"),
}
LEGACY_PAIR_STYLES = tuple("gran/" + suffix for suffix in LEGACY_MODELS)
LEGACY_WALL_STYLES = tuple("wall/gran/" + suffix for suffix in LEGACY_MODELS)

# 2.x keyword → (3.x family or ContactSpec field, {2.x value: 3.x value})
LEGACY_KEYWORDS: dict[str, tuple[str, dict[str, object]]] = {
    "rolling_friction": ("rolling", {"cdt": "cdt", "epsd": "epsd", "epsd2": "epsd2", "off": "off"}),
    "cohesion": ("cohesion", {"sjkr": "sjkr", "sjkr2": "sjkr2", "off": "off"}),
    "tangential_damping": ("tangential_damping", {"on": True, "off": False}),
    "viscous": ("viscous", {"stokes": True, "off": False}),
    "absolute_damping": ("absolute_damping", {"on": True, "off": False}),
}
# the normal models of the 2.x styles that accept each 2.x option keyword (as 3.x declares it)
LEGACY_OPTION_MODELS = {
    field: tuple(m for m in KEYWORD_BY_FIELD[field].accepted_by if m in {n for n, _ in LEGACY_MODELS.values()})
    for field in ("tangential_damping", "viscous", "absolute_damping")
}

_POSITIONAL = re.compile(r"([+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|NULL)\Z")


def looks_positional(word: Word) -> bool:
    """True if the word after a 2.x style name is a number or NULL (the LAMMPS form)."""
    return bool(_POSITIONAL.match(word.text)) or word.text[:1].isdigit()


def _suffix(style: Word, wall: bool) -> str:
    return style.text[len("wall/gran/"):] if wall else style.text[len("gran/"):]


def legacy_choices(style: Word, problems, wall: bool = False) -> tuple[dict[str, str], int]:
    """The {family: sub-model} a 2.x style name stands for (and 0: nothing consumed yet)."""
    suffix = _suffix(style, wall)
    if suffix not in LEGACY_MODELS:
        styles = LEGACY_WALL_STYLES if wall else LEGACY_PAIR_STYLES
        problems.error(style.span, f"unknown style '{style.text}'{did_you_mean(style.text, styles)}")
        return {}, 0
    normal, tangential = LEGACY_MODELS[suffix]
    return {"normal": normal, "tangential": tangential}, 0


def apply_legacy_keyword(words: Sequence[Word], k: int, chosen: dict[str, str], options: dict[str, bool],
                         problems, given: set[str]) -> int:
    """Read the 2.x keyword at words[k] into `chosen` / `options`; returns the next index.
    `given` collects the keywords seen so far on the line (to report repeats)."""
    word = words[k]
    target, values = LEGACY_KEYWORDS[word.text]
    if k + 1 >= len(words):
        problems.error(word.span, f"'{word.text}' needs a value ({'|'.join(values)})")
        return k + 1
    value = words[k + 1]
    if value.text not in values:
        hint = None
        if word.text == "rolling_friction" and value.text == "epsd3":
            hint = "epsd3 exists only in the 3.x syntax: pair_style gran model ... rolling_friction epsd3"
        elif word.text == "viscous" and value.text == "on":
            hint = "the 2.x styles write 'viscous stokes'"
        problems.error(value.span, f"while parsing '{word.text}' argument: expected "
                                   f"{' or '.join(values)}, got '{value.text}'"
                                   f"{did_you_mean(value.text, values)}", hint)
        return k + 2
    mapped = values[value.text]
    if word.text in given:
        problems.error(word.span, f"'{word.text}' is given twice")
        return k + 2
    given.add(word.text)
    if target in ("rolling", "cohesion"):
        chosen[target] = mapped  # type: ignore[assignment]
    else:
        normal = chosen.get("normal")
        accepted = LEGACY_OPTION_MODELS[target]
        if normal is not None and normal not in accepted and mapped:
            problems.error(word.span, f"'{word.text} {value.text}' needs model {' or '.join(accepted)} in "
                                      f"LIGGGHTS 3.8 (this style is model {normal})")
        elif normal in accepted:
            options[target] = bool(mapped)
    return k + 2


def finish_legacy(style: Word, chosen: dict[str, str], options: dict[str, bool], problems) -> None:
    """`rolling_friction off` / `cohesion off` mean the family is absent."""
    for family in ("rolling", "cohesion"):
        if chosen.get(family) == "off":
            del chosen[family]


def legacy_spec(style: Word, words: Sequence[Word], problems) -> ContactSpec | None:
    """`pair_style gran/<2.x style> [keyword value ...]` → ContactSpec (keywords in any order)."""
    chosen, _ = legacy_choices(style, problems)
    options: dict[str, bool] = {}
    given: set[str] = set()
    k = 0
    while k < len(words):
        word = words[k]
        if word.text in LEGACY_KEYWORDS:
            k = apply_legacy_keyword(words, k, chosen, options, problems, given)
            continue
        hint = None
        if word.text in ("model", "tangential", "surface"):
            hint = f"'{style.text}' already names its model; the 3.x syntax is 'pair_style gran model ...'"
        problems.error(word.span, f"unknown keyword '{word.text}' for pair_style {style.text}"
                                  f"{did_you_mean(word.text, LEGACY_KEYWORDS)}", hint)
        k += 2 if k + 1 < len(words) and words[k + 1].text not in LEGACY_KEYWORDS else 1
    finish_legacy(style, chosen, options, problems)
    spec = spec_from_choices(chosen) if chosen else None
    return spec.with_options(**options) if spec else None


# ---------------------------------------------------------------------------------------
# LAMMPS positional form
# ---------------------------------------------------------------------------------------

POSITIONAL_MODELS = {
    "gran/hooke": ("hooke/stiffness", "no_history"),
    "gran/hooke/history": ("hooke/stiffness", "history"),
    "gran/hertz/history": ("hertz/stiffness", "history"),
}
POSITIONAL_NAMES = ("Kn", "Kt", "gamma_n", "gamma_t", "xmu", "dampflag")


def positional_pair(style: Word, words: Sequence[Word], problems,
                    end: SourceSpan | None = None) -> tuple[ContactSpec | None, dict[str, float]]:
    """`pair_style gran/hooke/history Kn Kt gamma_n gamma_t xmu dampflag` → (spec, implied
    per-type-pair values of kn, kt, gamman, gammat, coefficientFriction)."""
    if style.text not in POSITIONAL_MODELS:
        problems.error(style.span, f"'{style.text}' has no LAMMPS positional form; only "
                                   f"{', '.join(POSITIONAL_MODELS)} take 'Kn Kt gamma_n gamma_t xmu dampflag'")
        return None, {}
    if len(words) != 6:
        span = words[6].span if len(words) > 6 else end
        problems.error(span, f"pair_style {style.text} with numbers needs exactly 6 of them "
                             f"(Kn Kt gamma_n gamma_t xmu dampflag), got {len(words)}")
        return None, {}
    values: dict[str, float | None] = {}
    for word, name in zip(words, POSITIONAL_NAMES):
        if word.text == "NULL":
            if name not in ("Kt", "gamma_t"):
                problems.error(word.span, f"{name} cannot be NULL (only Kt and gamma_t can)")
            values[name] = None
            continue
        try:
            values[name] = parse_float(word, name)
        except DeckError as exc:
            problems.extend(exc)
    if problems:
        return None, {}
    kn, gamman, xmu, dampflag = values["Kn"], values["gamma_n"], values["xmu"], values["dampflag"]
    kt = values["Kt"] if values["Kt"] is not None else kn * 2.0 / 7.0
    gammat = values["gamma_t"] if values["gamma_t"] is not None else 0.5 * gamman
    for name, value, word in (("Kn", kn, words[0]), ("Kt", kt, words[1]), ("gamma_n", gamman, words[2]),
                              ("gamma_t", gammat, words[3])):
        if value < 0:
            problems.error(word.span, f"{name} must be >= 0, got {word.text}")
    if not 0 <= xmu <= 10000:
        problems.error(words[4].span, f"xmu must be between 0 and 10000, got {words[4].text}")
    if dampflag not in (0.0, 1.0):
        problems.error(words[5].span, f"dampflag must be 0 or 1, got {words[5].text}")
    if problems:
        return None, {}
    normal, tangential = POSITIONAL_MODELS[style.text]
    spec = spec_from_choices({"normal": normal, "tangential": tangential})
    spec = spec.with_options(tangential_damping=dampflag == 1.0)
    implied = {"kn": kn, "kt": kt, "gamman": gamman, "gammat": gammat, "coefficientFriction": xmu}
    return spec, implied
