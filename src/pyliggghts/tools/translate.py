"""`pyliggghts translate`: rewrite a deck's 2.x / LAMMPS-positional granular lines in the
LIGGGHTS 3.8 syntax that Debian's `liggghts` accepts, keeping everything else byte for byte.

Data flow:  deck text ──deck/source.read_deck──▶ logical lines with character positions
            ──_words──▶ words with offsets ──_rewrite_pair / _rewrite_wall──▶ (replacement, notes)
            ──_splice──▶ new text (only the rewritten ranges change).

What is rewritten:
- `pair_style gran/<2.x style> [keyword value ...]` →
  `pair_style gran model M tangential T [cohesion C] [rolling_friction R] [on/off keywords]`
  (selectors in the fixed 3.8 order, `viscous stokes` → `viscous on`);
- `fix ID G wall/gran/<2.x style> ...` → `fix ID G wall/gran model ... primitive ... [shear ...]
  [store_force ...] [on/off keywords]` (the 3.8 order for walls);
- `pair_style gran/hooke[/history] | gran/hertz/history Kn Kt gamma_n gamma_t xmu dampflag`
  (LAMMPS positional form) → `pair_style gran model hooke/stiffness|hertz/stiffness ...` plus
  `fix property/global` lines for the coefficients it implies, inserted just before it
  (Kt NULL = 2/7 Kn and gamma_t NULL = gamma_n/2, written with repr() so they round-trip);
- LAMMPS `fix ID G wall/gran Kn Kt gamma_n gamma_t xmu dampflag zplane lo hi | zcylinder R` with
  the same six numbers as that pair_style → `wall/gran model ... primitive type 1 zplane lo`
  (+ a second fix for hi) / `zcylinder R 0 0`: type 1's table entries hold those numbers.

Every rewrite is checked: the new words must give the same ContactSpec (and, for walls, the
same geometry, wall type and shear) as pyliggghts's reading of the old ones. Where 2.x (or
LAMMPS) physics differs from 3.8, a warning cites the line, so the user knows that a
comparison with the real program is a comparison with 3.8 physics. Input that cannot be
translated exactly raises DeckError with file:line and the reason.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from dataclasses import dataclass

from pyliggghts.config import legacy
from pyliggghts.config.contact import CohesionModel, NormalModel, RollingModel, TangentialModel
from pyliggghts.config.registry import KEYWORDS, required_properties
from pyliggghts.deck.commands import Command, Word
from pyliggghts.deck.errors import DeckError, Diagnostic, SourceSpan
from pyliggghts.deck.source import LogicalLine, read_deck, read_text

# fix IDs of the inserted property lines (a suffix is added if the deck already uses one)
PROPERTY_FIX_PREFIX = "pyl_"
NOTE_TAG = "# pyliggghts translate:"


@dataclass(frozen=True)
class _Tok:
    """One word of a logical line: unquoted text, raw text as written, offsets in line.text."""

    text: str
    raw: str
    start: int
    end: int


def _words(line: LogicalLine) -> list[_Tok]:
    """Whitespace-separated words of a logical line ("..." and '...' group, quotes dropped)."""
    out, k, s = [], 0, line.text
    while k < len(s):
        if s[k].isspace():
            k += 1
            continue
        start, buf, quote = k, [], None
        while k < len(s) and (quote or not s[k].isspace()):
            ch = s[k]
            if quote:
                if ch == quote:
                    quote = None
                else:
                    buf.append(ch)
            elif ch in "\"'":
                quote = ch
            else:
                buf.append(ch)
            k += 1
        out.append(_Tok("".join(buf), s[start:k], start, k))
    return out


def _word(line: LogicalLine, tok: _Tok) -> Word:
    return Word(tok.text, line.span_at(tok.start, tok.end), tok.raw[:1] in "\"'")


def _command(line: LogicalLine, toks: list[_Tok], texts: list[str] | None = None) -> Command:
    """A Command for the validators; `texts` replaces the words' texts (same spans)."""
    words = [_word(line, t) for t in toks]
    if texts is not None:
        words = [Word(x, w.span, w.quoted) for x, w in zip(texts, words)]
    return Command(words[0].text, tuple(words[1:]), words[0].span)


def _diag(line: LogicalLine, tok: _Tok | None, message: str, severity: str = "warning",
          hint: str | None = None) -> Diagnostic:
    span = line.span_at(tok.start, tok.end) if tok is not None else line.span
    return Diagnostic(span, message, severity, hint)


# ---------------------------------------------------------------------------------------------
# where the 2.x formulas differ from 3.8

def physics_warnings(line: LogicalLine, tok: _Tok, spec, *, wall: bool, positional: bool) -> list[Diagnostic]:
    """The 2.x → 3.8 (or LAMMPS → 3.8) physics differences that apply to one translated line."""
    out = []
    if positional:
        out.append(_diag(line, tok, "LAMMPS positional coefficients are mapped onto the 3.8 "
                                    f"{'hertz' if spec.normal == NormalModel.HERTZ_STIFFNESS else 'hooke'}/stiffness "
                                    "model: kn, kt, gamma_n, gamma_t and xmu act as in LAMMPS, but the "
                                    "Coulomb sliding branch follows 3.8 (LAMMPS rescales the shear history "
                                    "and counts damping in the limit); results are 3.8 physics"))
    who = "LAMMPS" if positional else "2.x"
    if spec.tangential == TangentialModel.HISTORY and not wall:
        out.append(_diag(line, tok, f"{who} zeroes a pair's shear history as soon as the spheres separate; 3.8 "
                                    "keeps it until the next neighbour-list rebuild, so a pair "
                                    "that touches again within one list lifetime continues with its old shear"))
    if spec.cohesion != CohesionModel.OFF:
        out.append(_diag(line, tok, "2.x always counts the cohesion force in the Coulomb friction limit (and "
                                    "in the epsd/epsd2 rolling limit) as |F_n + F_coh|; 3.8 does so only "
                                    "with 'tangential_reduce on' (differences of order 1 in sliding contacts)"))
    if spec.viscous:
        out.append(_diag(line, tok, "2.x's 'viscous stokes' builds the Stokes number from v_r·d (r times "
                                    "larger than 3.8's, which uses the normal velocity v_n) and uses "
                                    "pi = 3.1416; 3.8's 'viscous on' gives a different restitution"))
    if wall and spec.rolling == RollingModel.CDT:
        out.append(_diag(line, tok, "2.x uses the contact radius R - delta/2 as the lever arm of the wall "
                                    "cdt rolling torque; 3.8 uses the sphere radius R"))
    if spec.normal == NormalModel.HOOKE and not positional:
        out.append(_diag(line, tok, "hooke gamma_n is computed as sqrt(4 m kn / (1 + (pi/L)^2)) in 2.x and "
                                    "sqrt(4 m kn L^2 / (L^2 + pi^2)) in 3.8: equal in exact arithmetic, "
                                    "different in the last bits", "note"))
    return out


# ---------------------------------------------------------------------------------------------
# pair_style

def _check_same(old, new, line: LogicalLine, what: str) -> None:
    if old != new:  # a translator bug, not a user error: say so loudly, with the line
        raise DeckError.at(line.span, f"internal error: the translated {what} reads as {new}, the original "
                                      f"as {old}; please report this deck")


def _selectors(chosen: dict[str, str], explicit_off: list[str]) -> list[str]:
    """3.8 model/value pairs in the fixed order; explicit `off` values the user wrote are kept."""
    out = ["model", chosen["normal"], "tangential", chosen["tangential"]]
    for family, selector in (("cohesion", "cohesion"), ("rolling", "rolling_friction")):
        if family in chosen:
            out += [selector, chosen[family]]
        elif family in explicit_off:
            out += [selector, "off"]
    return out


def _legacy_keywords(toks: list[_Tok], normal: str, line: LogicalLine, diags: list) -> tuple[dict, list, list]:
    """2.x keyword words → ({family: sub-model}, [explicit 'off' families], [3.8 on/off words])."""
    chosen: dict[str, str] = {}
    explicit_off: list[str] = []
    onoff: list[str] = []
    k = 0
    while k + 1 < len(toks):
        key, value = toks[k].text, toks[k + 1].text
        target, values = legacy.LEGACY_KEYWORDS[key]
        mapped = values[value]
        if target in ("rolling", "cohesion"):
            if mapped == "off":
                chosen.pop(target, None)
                explicit_off.append(target)
            else:
                chosen[target] = mapped
        else:
            accepted = legacy.LEGACY_OPTION_MODELS[target]
            name = KEYWORDS[key].name if key in KEYWORDS else key
            if normal in accepted:
                onoff += [name, "on" if mapped else "off"]
            else:  # an 'off' 3.8 would reject for this model: a no-op, dropped
                diags.append(_diag(line, toks[k], f"'{key} {value}' dropped: LIGGGHTS 3.8 accepts '{key}' only "
                                                  f"with model {' or '.join(accepted)}, and 'off' is the default",
                                   "note"))
        k += 2
    return chosen, explicit_off, onoff


def _rewrite_pair(line: LogicalLine, toks: list[_Tok], diags: list, ctx: "_Context"):
    """(start offset, end offset, new text, inserted lines) for a 2.x or positional pair_style."""
    from pyliggghts.config.validate import contact_from_pair_style

    style = toks[1]
    words = toks[2:]
    _no_variables(line, toks[1:])
    old_cmd = _command(line, toks)
    old_spec = contact_from_pair_style(old_cmd)  # DeckError for bad 2.x input, with spans
    inserted: list[str] = []
    if words and legacy.looks_positional(_word(line, words[0])):
        new_words = _positional_pair(line, toks, old_spec, diags, ctx, inserted)
    else:
        normal, tangential = legacy.LEGACY_MODELS[style.text[len("gran/"):]]
        chosen, explicit_off, onoff = _legacy_keywords(words, normal, line, diags)
        chosen.update(normal=normal, tangential=tangential)
        new_words = ["gran", *_selectors(chosen, explicit_off), *onoff]
    new_cmd = Command("pair_style", tuple(Word(w, line.span) for w in new_words), line.span)
    _check_same(old_spec, contact_from_pair_style(new_cmd), line, "pair_style")
    diags.extend(physics_warnings(line, style, old_spec, wall=False, positional=bool(inserted)))
    return style.start, toks[-1].end, " ".join(new_words), inserted


def _positional_pair(line, toks, spec, diags, ctx: "_Context", inserted: list[str]) -> list[str]:
    """3.8 words for a LAMMPS positional pair_style, and the property lines it needs."""
    from pyliggghts.config.validate import positional_properties

    implied = positional_properties(_command(line, toks))
    if ctx.n_types is None:
        raise DeckError.at(line.span_at(toks[1].start, toks[1].end),
                           "cannot translate the LAMMPS positional form: the number of atom types is not "
                           f"known here ({ctx.n_types_reason}), and the kn/kt/gamman/gammat tables need it",
                           "write the create_box type count as a number, or translate by hand")
    clash = [name for name in implied if name in ctx.properties]
    if clash:
        where = ctx.properties[clash[0]]
        raise DeckError.at(line.span_at(toks[1].start, toks[1].end),
                           f"cannot translate the LAMMPS positional form exactly: the deck also defines "
                           f"{', '.join(clash)} with fix property/global (line {where}); 3.8 would use that "
                           f"table instead of these coefficients",
                           "remove one of the two definitions")
    if ctx.positional_done:
        raise DeckError.at(line.span_at(toks[1].start, toks[1].end),
                           "cannot translate a second LAMMPS positional pair_style: fix property/global "
                           "tables are global, so two coefficient sets cannot both be inserted")
    ctx.positional_done = True
    ctx.positional_pair = (toks[1].text, implied, spec)
    n = ctx.n_types
    names = [name for name, _ in required_properties(spec) if name in implied]
    inserted.append(f"{NOTE_TAG} LAMMPS 'pair_style {' '.join(t.raw for t in toks[1:])}' = these "
                    f"per-type-pair tables (Kt NULL = 2/7 Kn, gamma_t NULL = gamma_n/2, "
                    f"xmu = coefficientFriction)")
    for name in names:
        fix_id = ctx.fresh_id(PROPERTY_FIX_PREFIX + name)
        values = " ".join([repr(float(implied[name]))] * (n * n))
        inserted.append(f"fix {fix_id} all property/global {name} peratomtypepair {n} {values}")
    normal, tangential = legacy.POSITIONAL_MODELS[toks[1].text]
    words = ["gran", "model", normal, "tangential", tangential]
    if not spec.tangential_damping:
        words += ["tangential_damping", "off"]
    diags.append(_diag(line, toks[1], f"inserted {len(names)} fix property/global lines ({', '.join(names)}) "
                                      f"for {n} atom types before this line", "note"))
    return words


# ---------------------------------------------------------------------------------------------
# fix wall/gran/<style>

_PRIMITIVE_ARGS = {"xplane": 1, "yplane": 1, "zplane": 1, "xcylinder": 3, "ycylinder": 3, "zcylinder": 3}


def _wall_groups(line: LogicalLine, toks: list[_Tok]):
    """Split the words after a 2.x wall style into (primitive words, general words, 2.x keyword words)."""
    primitive, general, keywords = [], [], []
    k = 0
    while k < len(toks):
        t = toks[k].text
        if t == "primitive":
            n = 4 + _PRIMITIVE_ARGS.get(toks[k + 3].text if k + 3 < len(toks) else "", 1)
            primitive += toks[k:k + n]   # primitive type T <geometry> <numbers>
            k += n
        elif t == "mesh":                 # mesh n_meshes N meshes id1 ... idN
            count = toks[k + 2].text if k + 2 < len(toks) else ""
            if (k + 3 >= len(toks) or toks[k + 1].text != "n_meshes" or not count.isdigit()
                    or toks[k + 3].text != "meshes" or k + 4 + int(count) > len(toks)):
                raise DeckError.at(line.span_at(toks[k].start, toks[k].end),
                                   "a mesh wall is written 'mesh n_meshes N meshes ID1 ... IDN'")
            n = 4 + int(count)
            primitive += toks[k:k + n]
            k += n
        elif t == "shear":
            general += toks[k:k + 3]
            k += 3
        elif t == "store_force":
            general += toks[k:k + 2]
            k += 2
        elif t in legacy.LEGACY_KEYWORDS:
            keywords += toks[k:k + 2]
            k += 2
        else:  # the validator has accepted the line, so this cannot happen; refuse rather than guess
            raise DeckError.at(line.span_at(toks[k].start, toks[k].end), f"cannot translate '{t}' here")
    return primitive, general, keywords


def _rewrite_wall(line: LogicalLine, toks: list[_Tok], diags: list, ctx: "_Context"):
    from pyliggghts.config.validate import wall_from_fix

    style = toks[3]
    if style.text == "wall/gran":
        return _positional_wall(line, toks, diags, ctx)
    # numbers given as variables are kept as written; the validator sees a placeholder
    texts = [("1" if "$" in t.text and k > 4 else t.text) for k, t in enumerate(toks)]
    _no_variables(line, [t for k, t in enumerate(toks) if texts[k] == t.text])
    n_types = ctx.n_types or 10 ** 6
    primitive, general, keywords = _wall_groups(line, toks[4:])
    mesh = bool(primitive) and primitive[0].text == "mesh"
    if mesh:  # the contact law is compared on a stand-in plane (the meshes need not exist here)
        stand_in = {t: w for t, w in zip(primitive, ["primitive", "type", "1", "zplane"] + ["0"] * len(primitive))}
        texts = [stand_in.get(t, texts[k]) for k, t in enumerate(toks)]
        keep = [k for k, t in enumerate(toks) if t not in primitive or primitive.index(t) < 5]
        old = wall_from_fix(_command(line, [toks[k] for k in keep], [texts[k] for k in keep]), n_types)
    else:
        old = wall_from_fix(_command(line, toks, texts), n_types)
    normal, tangential = legacy.LEGACY_MODELS[style.text[len("wall/gran/"):]]
    chosen, explicit_off, onoff = _legacy_keywords(keywords, normal, line, diags)
    chosen.update(normal=normal, tangential=tangential)
    new_words = ["wall/gran", *_selectors(chosen, explicit_off), *[t.raw for t in primitive + general], *onoff]
    check_words = ["wall/gran", *_selectors(chosen, explicit_off),
                   *[texts[toks.index(t)] for t in (primitive[:5] if mesh else primitive) + general], *onoff]
    head = [_word(line, t) for t in toks[:3]]
    new_cmd = Command("fix", tuple(head[1:] + [Word(w, line.span) for w in check_words]), head[0].span)
    new = wall_from_fix(new_cmd, n_types)
    _check_same(old, new, line, "fix wall/gran")
    diags.extend(physics_warnings(line, style, old.contact, wall=True, positional=False))
    return style.start, toks[-1].end, " ".join(new_words), []


_LAMMPS_WALLS = {"xplane": 2, "yplane": 2, "zplane": 2, "xcylinder": 1, "ycylinder": 1, "zcylinder": 1}


def _positional_wall(line: LogicalLine, toks: list[_Tok], diags: list, ctx: "_Context"):
    """LAMMPS `fix ID G wall/gran Kn Kt gamma_n gamma_t xmu dampflag wallstyle args [shear dim v]`.

    3.8 walls take their coefficients from the type-pair tables, so the mapping is exact only
    when a positional pair_style above inserted uniform tables with the same six numbers: the
    wall then becomes `primitive type 1` (every type pair holds the same values). `zplane lo hi`
    becomes one fix per non-NULL plane, `zcylinder R` a cylinder on the axis (`R 0 0`)."""
    from pyliggghts.config.validate import Problems, wall_from_fix

    fix_id = toks[1]
    words = toks[4:]
    where = line.span_at(words[0].start, words[0].end)
    _no_variables(line, toks)
    if ctx.positional_pair is None:
        raise DeckError.at(where, "cannot translate LAMMPS positional fix wall/gran coefficients exactly: in 3.8 "
                                  "a wall takes kn/kt/gamma from the type-pair tables of its 'primitive type', and "
                                  "no LAMMPS positional pair_style above defines those tables",
                           "write it in 3.8 form, e.g. fix w all wall/gran model hooke/stiffness tangential "
                           "history primitive type 1 zplane 0.0")
    pair_style, pair_values, pair_spec = ctx.positional_pair
    if len(words) < 8:
        raise DeckError.at(where, "LAMMPS fix wall/gran needs Kn Kt gamma_n gamma_t xmu dampflag, then a wall "
                                  "style (xplane/yplane/zplane lo hi, or x/y/zcylinder radius)")
    problems = Problems()
    head = [_word(line, t) for t in words[:6]]
    spec, values = legacy.positional_pair(Word(pair_style, where), head, problems)
    problems.raise_if_any()
    if values != pair_values or spec != pair_spec:
        raise DeckError.at(where, "cannot translate LAMMPS positional fix wall/gran coefficients exactly: they "
                                  f"differ from the pair_style's ({', '.join(f'{k} {v:g}' for k, v in values.items())}"
                                  f" vs {', '.join(f'{k} {v:g}' for k, v in pair_values.items())}), but 3.8 walls "
                                  "share the type-pair tables", "give the wall the pair_style's numbers, or write "
                                  "3.8 syntax with a wall type of its own")
    kind = words[6]
    if kind.text not in _LAMMPS_WALLS:
        raise DeckError.at(line.span_at(kind.start, kind.end),
                           f"cannot translate LAMMPS wall style '{kind.text}'",
                           "choices: xplane/yplane/zplane lo hi, xcylinder/ycylinder/zcylinder radius")
    nargs = _LAMMPS_WALLS[kind.text]
    args = words[7:7 + nargs]
    rest = words[7 + nargs:]
    if len(args) < nargs:
        raise DeckError.at(line.span_at(kind.start, kind.end), f"'{kind.text}' needs {nargs} values")
    extra: list[str] = []
    k = 0
    while k < len(rest):
        if rest[k].text == "shear" and k + 2 < len(rest):
            extra += [t.raw for t in rest[k:k + 3]]
            k += 3
        else:
            raise DeckError.at(line.span_at(rest[k].start, rest[k].end),
                               f"cannot translate LAMMPS fix wall/gran keyword '{rest[k].text}' "
                               f"(only 'shear dim v' has a 3.8 equivalent)")
    normal, tangential = legacy.POSITIONAL_MODELS[pair_style]
    models = ["wall/gran", "model", normal, "tangential", tangential]
    if not spec.tangential_damping:
        extra += ["tangential_damping", "off"]
    if nargs == 1:
        geometries = [[kind.text, args[0].raw, "0", "0"]]
    else:
        geometries = [[kind.text, a.raw] for a in args if a.text != "NULL"]
        if not geometries:
            raise DeckError.at(line.span_at(args[0].start, args[-1].end), "both walls are NULL")
    commands = []
    for n, geometry in enumerate(geometries):
        ident = fix_id.raw if n == 0 else ctx.fresh_id(fix_id.text + "_hi")
        words38 = models + ["primitive", "type", "1", *geometry, *extra]
        cmd = Command("fix", tuple(Word(w, line.span) for w in [ident, toks[2].text, *words38]), line.span)
        wall = wall_from_fix(cmd, ctx.n_types or 10 ** 6)   # must parse, with the pair's contact law
        _check_same(pair_spec, wall.contact, line, "fix wall/gran")
        commands.append((ident, " ".join(words38)))
    if len(commands) > 1:
        diags.append(_diag(line, kind, f"LAMMPS '{kind.text} lo hi' became two fixes, {commands[0][0]} and "
                                       f"{commands[1][0]}; an 'unfix {fix_id.text}' removes only the first, and "
                                       "LAMMPS applied only the nearer of the two planes to each particle"))
    diags.append(_diag(line, fix_id, "the LAMMPS wall uses the pair_style's coefficients: it became "
                                     "'primitive type 1', whose type-pair table entries hold them", "note"))
    diags.extend(physics_warnings(line, toks[3], pair_spec, wall=True, positional=True))
    indent = re.match(r"[ \t]*", line.span.text).group(0)
    new = commands[0][1] + "".join(f"{ctx.ending}{indent}fix {ident} {toks[2].raw} {text}"
                                   for ident, text in commands[1:])
    return toks[3].start, toks[-1].end, new, []


def _no_variables(line: LogicalLine, toks: list[_Tok]) -> None:
    for t in toks:
        if "$" in t.text:
            raise DeckError.at(line.span_at(t.start, t.end),
                               f"cannot translate a 2.x granular line whose model words use a variable "
                               f"('{t.text}'): the 3.8 keyword order depends on its value",
                               "substitute the value by hand, or run the deck with pyliggghts, which reads 2.x")


# ---------------------------------------------------------------------------------------------
# whole deck

class _Context:
    """What a positional translation needs to know about the rest of the deck."""

    def __init__(self, lines: list[LogicalLine], base_dir: str | None):
        self.n_types: int | None = None
        self.n_types_reason = "no create_box or read_data before the pair_style"
        self.properties: dict[str, int] = {}   # property/global name -> line
        self.fix_ids: set[str] = set()
        self.positional_done = False
        self.positional_pair = None   # (style, implied values, ContactSpec) once one is translated
        self.ending = "\n"             # line ending for lines the translation adds
        self._lines = lines
        self._base = base_dir
        for line in lines:
            toks = _words(line)
            if len(toks) >= 2 and toks[0].text == "fix":
                self.fix_ids.add(toks[1].text)
                if len(toks) >= 5 and toks[3].text == "property/global":
                    self.properties.setdefault(toks[4].text, line.span.line)

    def types_before(self, line_no: int) -> None:
        """n_types from the last create_box/read_data above line `line_no`."""
        self.n_types, self.n_types_reason = None, "no create_box or read_data before the pair_style"
        for line in self._lines:
            if line.span.line >= line_no:
                break
            toks = _words(line)
            if not toks:
                continue
            if toks[0].text == "create_box" and len(toks) > 1:
                if re.fullmatch(r"\d+", toks[1].text):
                    self.n_types = int(toks[1].text)
                else:
                    self.n_types, self.n_types_reason = None, f"create_box {toks[1].text}"
            elif toks[0].text == "read_data" and len(toks) > 1:
                self.n_types, self.n_types_reason = _data_types(toks[1].text, self._base)

    def fresh_id(self, base: str) -> str:
        name, k = base, 1
        while name in self.fix_ids:
            k += 1
            name = f"{base}{k}"
        self.fix_ids.add(name)
        return name


def _data_types(name: str, base: str | None) -> tuple[int | None, str]:
    if "$" in name:
        return None, f"read_data {name}"
    path = name if os.path.isabs(name) or base is None else os.path.join(base, name)
    try:
        head = read_text(path).splitlines()[:40]
    except DeckError:
        return None, f"read_data {name}: file not found"
    for text in head:
        m = re.match(r"\s*(\d+)\s+atom\s+types\b", text)
        if m:
            return int(m.group(1)), ""
    return None, f"read_data {name}: no 'atom types' line"


def _is_legacy_pair(toks: list[_Tok]) -> bool:
    return len(toks) >= 2 and toks[0].text == "pair_style" and toks[1].text in legacy.LEGACY_PAIR_STYLES


def _is_legacy_wall(toks: list[_Tok]) -> bool:
    if len(toks) < 4 or toks[0].text != "fix":
        return False
    if toks[3].text in legacy.LEGACY_WALL_STYLES:
        return True
    return toks[3].text == "wall/gran" and len(toks) > 4 and legacy.looks_positional(
        Word(toks[4].text, SourceSpan("", 1)))


def translate_deck(text: str, file: str = "<deck>", *, base_dir: str | None = None
                   ) -> tuple[str, list[Diagnostic]]:
    """Deck text → (3.8-syntax text, diagnostics). See the module docstring.

    Only the granular style lines change (and property lines are inserted for a LAMMPS
    positional pair_style); every other byte is kept. `base_dir` (default: the folder of
    `file`) is where a `read_data` file is looked up for its type count. DeckError (all
    problems, with spans) for input that is wrong or cannot be translated exactly.
    """
    if base_dir is None and os.path.exists(file):
        base_dir = os.path.dirname(os.path.abspath(file))
    lines = read_deck(file, text=text)
    ctx = _Context(lines, base_dir)
    ctx.ending = "\r\n" if "\r\n" in text else "\n"
    diags: list[Diagnostic] = []
    errors: list[Diagnostic] = []
    edits = []   # (start (line, col), end (line, col), new text, inserted lines)
    for line in lines:
        toks = _words(line)
        try:
            if _is_legacy_pair(toks):
                ctx.types_before(line.span.line)
                start, end, new, inserted = _rewrite_pair(line, toks, diags, ctx)
            elif _is_legacy_wall(toks):
                ctx.types_before(line.span.line)
                start, end, new, inserted = _rewrite_wall(line, toks, diags, ctx)
            else:
                if toks and toks[0].text == "include":
                    diags.append(_diag(line, toks[0], "included files are not translated; run "
                                                      "'pyliggghts translate' on them too", "note"))
                continue
        except DeckError as exc:
            errors.extend(exc.diagnostics)
            continue
        first, last = line.position(start), line.position(end - 1)
        if first[0] != last[0]:
            diags.append(_diag(line, None, "the '&'-continued command was joined onto one line", "note"))
        edits.append((first, (last[0], last[1] + 1), new, inserted))
        head = " ".join(t.raw for t in toks if t.end <= start)
        diags.append(Diagnostic(line.span_at(start, end), f"rewritten to 3.8 syntax: {head} {new}", "note"))
    if errors:
        raise DeckError([d for d in errors if d.severity == "error"] or errors)
    if edits:
        for line in lines:
            toks = _words(line)
            if len(toks) >= 2 and toks[0].text == "units" and toks[1].text == "cgs":
                diags.append(_diag(line, toks[1], "2.x checked youngsModulus >= 5e5 in CGS units; 3.8 requires "
                                                  ">= 5e7 (or 'soft_particles yes')"))
        first_line = edits[0][0][0]
        diags.append(Diagnostic(SourceSpan(file, first_line), "2.x (like LAMMPS) assembles the normal force as "
                                "(kn delta/r - gamma_n v.d/r^2) d, 3.8 as F_n n: the same formula with different "
                                "rounding, so a 2.x run and a 3.8 run differ in the last bits", "note"))
    diags.sort(key=lambda d: (d.line or 0, d.column or 0))
    return _splice(text, edits), diags


def _splice(text: str, edits) -> str:
    """Apply the edits (1-based (line, column) ranges, end exclusive) to the physical text."""
    physical = text.splitlines(keepends=True)
    offsets, pos = [], 0
    for p in physical:
        offsets.append(pos)
        pos += len(p)

    def at(line, column):
        return offsets[line - 1] + column - 1

    out, cursor = [], 0
    for (l0, c0), (l1, c1), new, inserted in edits:
        if inserted:
            start_of_line = offsets[l0 - 1]
            indent = re.match(r"[ \t]*", physical[l0 - 1]).group(0)
            ending = physical[l0 - 1][len(physical[l0 - 1].rstrip("\r\n")):] or "\n"
            out.append(text[cursor:start_of_line])
            out.append("".join(indent + s + ending for s in inserted))
            cursor = start_of_line
        out.append(text[cursor:at(l0, c0)])
        out.append(new)
        cursor = at(l1, c1)
    out.append(text[cursor:])
    return "".join(out)


def needs_translation(text: str, file: str = "<deck>") -> bool:
    """True if the deck has a 2.x or LAMMPS-positional granular line."""
    try:
        lines = read_deck(file, text=text)
    except DeckError:
        return False
    return any(_is_legacy_pair(t) or _is_legacy_wall(t) for t in (_words(line) for line in lines))


# ---------------------------------------------------------------------------------------------
# command line

def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="pyliggghts translate",
        description="Rewrite a deck's LIGGGHTS 2.x granular lines (pair_style gran/hertz/history ..., "
                    "fix ... wall/gran/<style> ...) and the LAMMPS positional form (pair_style "
                    "gran/hooke/history Kn Kt gamma_n gamma_t xmu dampflag) in the LIGGGHTS 3.8 syntax; "
                    "every other line, comment and blank is kept as it is. Warnings name the lines where "
                    "2.x physics differs from 3.8, whose physics the translated deck then has.",
        epilog="exit status: 0 translated (or nothing to translate), 2 bad or untranslatable input")
    ap.add_argument("deck", help="the input deck (2.x or 3.x syntax)")
    ap.add_argument("-o", "--output", metavar="OUT",
                    help="write the translated deck here (default: standard output); '-' = standard output")
    ap.add_argument("-q", "--quiet", action="store_true", help="print only warnings, not the notes")
    return ap


def translate_main(argv=None) -> int:
    """`pyliggghts translate in.deck [-o out]`: the exit status (0 ok, 2 bad input)."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2, message already printed)
        return int(exc.code or 0)
    try:
        text = read_text(args.deck)
        new, diags = translate_deck(text, args.deck)
    except DeckError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    for d in diags:
        if d.severity != "note" or not args.quiet:
            print(d.render(), file=sys.stderr)
    if args.output and args.output != "-":
        try:
            with open(args.output, "w", encoding="utf-8", newline="") as fh:
                fh.write(new)
        except OSError as exc:
            print(f"pyliggghts translate: cannot write {args.output}: {exc.strerror or exc}", file=sys.stderr)
            return 2
    else:
        sys.stdout.write(new)
    n = sum(1 for d in diags if d.message.startswith("rewritten to 3.8"))
    print(f"{args.deck}: {n} line{'s' if n != 1 else ''} rewritten"
          + (f" -> {args.output}" if args.output and args.output != "-" else ""), file=sys.stderr)
    return 0
