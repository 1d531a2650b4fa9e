"""docs/supported.md, generated from the vocabulary the interpreter runs on.

    python -m pyliggghts.tools.supported > docs/supported.md      (tests check it is current)

Every LIGGGHTS 3.8 command and style name (and every name pyliggghts adds) gets one verdict:
- **matches 3.8** — accepted, and used by at least one committed reference deck whose dumps and
  thermo pyliggghts reproduces (tests/regression); the decks are named;
- **runs** — accepted, but no committed reference deck uses it yet;
- **ours** — a pyliggghts name LIGGGHTS 3.8 does not have;
- **refused: why** — LIGGGHTS 3.8 has it, pyliggghts stops with the message given.

The names come from the tables the run and `--check` share (interp.vocabulary), the contact
sub-models from their declarations (config.registry); the reference use from the decks named
by reference_outputs/*/case.json.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

from pyliggghts.config.legacy import LEGACY_PAIR_STYLES, LEGACY_WALL_STYLES
from pyliggghts.config.registry import LIGGGHTS_SUBMODELS, submodels
from pyliggghts.config.validate import UNSUPPORTED_PAIR_STYLES
from pyliggghts.deck.errors import DeckError
from pyliggghts.deck.source import read_deck
from pyliggghts.interp.vocabulary import LIGGGHTS_COMMANDS, LIGGGHTS_STYLES

ROOT = Path(__file__).resolve().parents[3]

# where the style name sits in a command's words (after the command name)
STYLE_POSITION = {"fix": 2, "compute": 2, "dump": 2, "region": 1}
CONTACT_SELECTORS = {"model": "normal", "tangential": "tangential", "cohesion": "cohesion",
                     "rolling_friction": "rolling", "surface": "surface"}


@dataclass(frozen=True)
class Entry:
    category: str     # "command", "fix", "compute", "dump", "region", "normal", "tangential", ...
    name: str
    verdict: str      # "matches 3.8" | "runs" | "ours" | "refused"
    detail: str = ""  # reference decks, or why it is refused


def reference_decks(root: Path = ROOT) -> list[Path]:
    """The decks of the committed 3.x reference cases (2.x decks map onto a 3.x case), and the
    LIGGGHTS tutorials with committed output of the real program (reference_outputs/
    tutorials_<folder or deck name>/, compared by tests/regression)."""
    decks = []
    for manifest in sorted((root / "reference_outputs").glob("*/case.json")):
        case = json.loads(manifest.read_text())
        if "reference" not in case:
            decks.append(root / case["deck"])
    for deck in sorted((root / "inputs" / "tutorials").glob("*/in.*")):
        names = (deck.parent.name, deck.name.removeprefix("in."))
        if any((root / "reference_outputs" / f"tutorials_{n}").is_dir() for n in names):
            decks.append(deck)
    return decks


def names_used(deck: Path) -> dict[str, set[str]]:
    """category → names a deck uses: commands, fix/compute/dump/region styles, contact sub-models
    (pair_style gran and wall/gran selectors), read word by word from its logical lines."""
    used: dict[str, set[str]] = defaultdict(set)
    try:
        lines = read_deck(deck)
    except DeckError:
        return used
    for line in lines:
        words = line.text.split()
        if not words:
            continue
        command, args = words[0], words[1:]
        used["command"].add(command)
        position = STYLE_POSITION.get(command)
        if position is not None and len(args) > position:
            used[command].add(args[position])
        if command == "pair_style" and args:
            used["pair_style"].add(args[0])
        if command in ("pair_style", "fix"):
            for k, word in enumerate(args[:-1]):
                family = CONTACT_SELECTORS.get(word)
                if family and not args[k + 1].startswith("$"):
                    used[family].add(args[k + 1])
    return used


def reference_use(root: Path = ROOT) -> dict[tuple[str, str], list[str]]:
    """(category, name) → the reference cases (deck folder names) that use it."""
    use: dict[tuple[str, str], list[str]] = defaultdict(list)
    for deck in reference_decks(root):
        case = deck.parent.name if deck.parent.parent.name != "tutorials" else f"tutorial {deck.parent.name}"
        for category, names in names_used(deck).items():
            for name in names:
                if case not in use[(category, name)]:
                    use[(category, name)].append(case)
    return use


def verdicts(accepted: dict[str, set[str]], liggghts: dict[str, set[str]],
             refusals: dict[tuple[str, str], str], use: dict[tuple[str, str], list[str]]) -> list[Entry]:
    """One Entry per name of each category, in category then name order."""
    out = []
    for category in accepted.keys() | liggghts.keys():
        ours, theirs = accepted.get(category, set()), liggghts.get(category, set())
        for name in sorted(ours | theirs):
            if name in ours:
                cases = sorted(use.get((category, name), ()))
                if name not in theirs:
                    out.append(Entry(category, name, "ours"))
                elif cases:
                    shown = ", ".join(cases[:4]) + (f" and {len(cases) - 4} more" if len(cases) > 4 else "")
                    out.append(Entry(category, name, "matches 3.8", shown))
                else:
                    out.append(Entry(category, name, "runs"))
            else:
                out.append(Entry(category, name, "refused", refusals.get((category, name), "not supported yet")))
    order = {c: k for k, c in enumerate(CATEGORY_TITLES)}
    return sorted(out, key=lambda e: (order.get(e.category, len(order)), e.name))


CATEGORY_TITLES = {
    "command": "Commands",
    "fix": "Fix styles",
    "compute": "Compute styles",
    "dump": "Dump styles",
    "region": "Region styles",
    "pair_style": "Pair styles",
    "normal": "Contact models: normal (`model`)",
    "tangential": "Contact models: tangential (`tangential`)",
    "cohesion": "Contact models: cohesion (`cohesion`)",
    "rolling": "Contact models: rolling friction (`rolling_friction`)",
    "surface": "Contact models: surface (`surface`)",
}


def render(entries: list[Entry], notes: dict[str, str] | None = None) -> str:
    """The Markdown page: a summary count per category, then one table per category."""
    notes = notes or {}
    by_category: dict[str, list[Entry]] = defaultdict(list)
    for e in entries:
        by_category[e.category].append(e)
    lines = ["# What pyliggghts supports",
             "",
             "Generated by `python -m pyliggghts.tools.supported` from the tables the run and",
             "`--check` share; `tests/tools/test_supported.py` fails when this page is stale.",
             "",
             "- **matches 3.8**: accepted, and used by committed reference decks whose dumps and thermo",
             "  pyliggghts reproduces number by number (`reference_outputs/`, `tests/regression`);",
             "- **runs**: accepted, no reference deck uses it yet;",
             "- **ours**: a pyliggghts addition that LIGGGHTS 3.8 does not have;",
             "- **refused**: LIGGGHTS 3.8 has it; pyliggghts stops with the reason given, at the",
             "  line, in the run and in `--check` alike.",
             "",
             "| | matches 3.8 | runs | ours | refused |",
             "|---|---|---|---|---|"]
    for category, items in by_category.items():
        count = {v: sum(e.verdict == v for e in items) for v in ("matches 3.8", "runs", "ours", "refused")}
        lines.append(f"| {CATEGORY_TITLES.get(category, category)} | " + " | ".join(str(count[v]) for v in count) + " |")
    for category, items in by_category.items():
        lines += ["", f"## {CATEGORY_TITLES.get(category, category)}", ""]
        if category in notes:
            lines += [notes[category], ""]
        lines += ["| name | verdict | reference decks / reason |", "|---|---|---|"]
        for e in items:
            detail = e.detail.replace("|", "\\|")
            lines.append(f"| `{e.name}` | {e.verdict} | {detail} |")
    return "\n".join(lines) + "\n"


# LIGGGHTS 3.8's pair styles (manual, Section_commands 4.4 and `liggghts -h`)
LIGGGHTS_PAIR_STYLES = frozenset({"gran", *UNSUPPORTED_PAIR_STYLES})

NOTES = {
    "command": "A command not listed here is refused as `unknown command` (LIGGGHTS 3.8 has no such "
               "command either), with the nearest name suggested.",
    "fix": "The `wall/gran/<model>` styles are the LIGGGHTS 2.x wall syntax: 3.8 refuses them, "
           "pyliggghts reads them onto the 3.8 physics (and `pyliggghts translate` rewrites them).",
    "pair_style": "The `gran/<model>` styles are the LIGGGHTS 2.x pair syntax (see the fix styles' note).",
    "dump": "`custom/vtk` writes every form 3.8 picks by the file suffix (legacy `.vtk`, `.vtp`, `.vtu`, "
            "`.pvtp`, `.pvtu`), `mesh/vtk` `.vtk`, `.vtp` and `.pvtp`, `custom/vtm` its `.vtm` "
            "(`particle_properties` only); ASCII, `dump_modify binary yes` and "
            "`compressor zlib` byte-identical to 3.8 (reference deck vtk_forms; docs/viewers.md says which "
            "viewer opens which).",
}


def _requirements(model) -> str:
    """The material properties a sub-model needs; those that depend on an option grouped
    after it ("with viscous: ...", "without tangential_damping: ...")."""
    groups: dict[str, list[str]] = {}
    for r in model.requirements:
        key = f"with {r.only_if}" if r.only_if else f"without {r.unless}" if r.unless else ""
        names = groups.setdefault(key, [])
        if r.property.name not in names:
            names.append(r.property.name)
    parts = [", ".join(groups.pop(""))] if "" in groups else []
    parts += [f"{key}: {', '.join(names)}" for key, names in groups.items()]
    return "; ".join(parts)


def contact_models() -> dict[str, dict[str, str]]:
    """family → {keyword: the material properties it needs} for the declared sub-models (and the
    names LIGGGHTS 3.8 has that no module declares, with an empty entry)."""
    out = {}
    for family, theirs in LIGGGHTS_SUBMODELS.items():
        ours = {k: m for k, m in submodels(family).items() if k != "off"}
        out[family] = {k: _requirements(m) for k, m in ours.items()}
        out[family].update({k: "" for k in theirs if k not in ours})
    return out


def vocabulary() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(pyliggghts's accepted names, LIGGGHTS 3.8's names) per category, from the interpreter's
    tables and interp.vocabulary."""
    from pyliggghts.interp.atoms import REGION_STYLES
    from pyliggghts.interp.fixes import COMPUTE_STYLES, FIX_STYLES
    from pyliggghts.interp.handlers import HANDLERS
    from pyliggghts.interp.outputs import DUMP_STYLES

    legacy_walls = set(LEGACY_WALL_STYLES)
    accepted = {"command": set(HANDLERS), "fix": set(FIX_STYLES), "compute": set(COMPUTE_STYLES),
                "dump": set(DUMP_STYLES), "region": set(REGION_STYLES),
                "pair_style": {"gran", *LEGACY_PAIR_STYLES}}
    theirs = {"command": set(LIGGGHTS_COMMANDS), "fix": set(LIGGGHTS_STYLES["fix"]) - legacy_walls,
              "compute": set(LIGGGHTS_STYLES["compute"]), "dump": set(LIGGGHTS_STYLES["dump"]),
              "region": set(LIGGGHTS_STYLES["region"]), "pair_style": set(LIGGGHTS_PAIR_STYLES)}
    for family, models in contact_models().items():
        accepted[family] = set(submodels(family)) & set(models)
        theirs[family] = set(LIGGGHTS_SUBMODELS[family])
    return accepted, theirs


def supported_page(root: Path = ROOT) -> str:
    accepted, theirs = vocabulary()
    entries = verdicts(accepted, theirs, {}, reference_use(root))
    needs = {(family, k): v for family, models in contact_models().items() for k, v in models.items() if v}
    entries = [Entry(e.category, e.name, e.verdict, "; ".join(filter(None, (
        f"needs {needs[(e.category, e.name)]}" if (e.category, e.name) in needs else "", e.detail))))
        for e in entries]
    return render(entries, NOTES)


def main(argv=None) -> int:
    sys.stdout.write(supported_page())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
