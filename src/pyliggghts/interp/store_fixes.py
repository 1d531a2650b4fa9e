"""`fix print` (a text substituted and printed every N steps), `fix store/force` (each atom's
force at its place in the post_force order, a per-atom vector f_ID[1..3]) and `fix store/state`
(per-atom attributes and c_/f_/v_ values stored once or every N steps).

fix print: `fix ID group print N "text" [file F | append F] [screen yes|no] [title T]`. The
text is substituted again at each end of step that is a multiple of N (never at a run's setup)
and written to screen, log and the file. The file starts with "# Fix print output for fix ID"
or the title (title `none`: no first line).

fix store/force: at every post_force (the setup's included) in deck order, so it holds the
forces added by the pair and the fixes before it; atoms outside the group hold 0.
"""

from __future__ import annotations

import os

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.fix import Fix
from pyliggghts.interp.atom_values import check_reference, is_reference, need_words, parse_reference, per_atom_value
from pyliggghts.interp.fixes import FIX_STYLES
from pyliggghts.interp.flow import _resubstitute
from pyliggghts.interp.words import _int
from pyliggghts.output import displacement
from pyliggghts.output.dump import atom_column
from pyliggghts.variables import VariableError

PRINT_ILLEGAL = "Illegal fix print command"


class FixPrint(Fix):
    def __init__(self, sim, fid: str, group: str, every: int, text, path: str | None, screen: bool):
        self.sim, self.id, self.group, self.style = sim, fid, group, "print"
        self.every, self.text, self.path, self.screen = every, text, path, screen

    def end_of_step(self, system, run) -> None:
        if system.step % self.every:
            return
        try:
            line = _resubstitute(self.sim, self.text) + "\n"
        except VariableError as exc:
            raise DeckError.at(self.sim.current_span, f"fix {self.id} print: {exc}") from None
        if self.screen:
            self.sim.out.both(line)
        if self.path is not None:
            with open(self.path, "a") as fh:
                fh.write(line)

    def global_vector(self):
        return None


def make_print(sim, cmd, fid: str, group: str) -> FixPrint:
    need_words(cmd, 5, "print", 'fix ID group print N "text" [file F | append F] [screen yes|no] [title T]')
    a = cmd.args
    every = _int(a[3], "fix print N")
    if every <= 0:
        raise DeckError.at(a[3].span, f"{PRINT_ILLEGAL}: N must be > 0")
    path_word, mode, screen, title = None, "w", True, None
    k = 5
    while k < len(a):
        key = a[k].text
        if key not in ("file", "append", "screen", "title"):
            raise DeckError.at(a[k].span, f"{PRINT_ILLEGAL}: unknown keyword '{key}' (file, append, screen, title)")
        if k + 1 >= len(a):
            raise DeckError.at(a[k].span, f"{PRINT_ILLEGAL}: '{key}' needs a value")
        value = a[k + 1]
        if key in ("file", "append"):
            path_word, mode = value, "w" if key == "file" else "a"
        elif key == "screen":
            if value.text not in ("yes", "no"):
                raise DeckError.at(value.span, f"{PRINT_ILLEGAL}: screen must be yes or no")
            screen = value.text == "yes"
        else:
            title = value.text
        k += 2
    path = sim._path(path_word.text) if path_word is not None else None
    if path is not None:
        _open_output(sim, path, mode, path_word, "" if title == "none" else
                     (title if title is not None else f"# Fix print output for fix {fid}") + "\n")
    return FixPrint(sim, fid, group, every, a[4], path, screen)


def _open_output(sim, path: str, mode: str, word, header: str) -> None:
    """Create (or, mode "a", extend) a fix's output file with its header; a dry run only checks
    the file could be written."""
    problem = f"Cannot open fix print file {word.text}"
    if sim.dry is not None:
        folder = os.path.dirname(os.path.abspath(path))
        if not (os.path.isdir(folder) and os.access(folder, os.W_OK)) or os.path.isdir(path):
            raise DeckError.at(word.span, problem)
        return
    try:
        with open(path, mode) as fh:
            fh.write(header)
    except OSError:
        raise DeckError.at(word.span, problem) from None


class FixStoreForce(Fix):
    """f_ID[1..3]: the force of each group atom at this fix's post_force, 0 for the others;
    kept per atom (state.arrays) so that sorting keeps it with its atom."""

    def __init__(self, fid: str, group: str):
        self.id, self.group, self.style = fid, group, "store/force"
        self.key = f"fix_store_force_{fid}"

    def attach(self, state) -> None:
        state.add_property(self.key, np.zeros(3))

    def detach(self, state) -> None:
        state.drop_property(self.key)

    def post_force(self, system, run) -> None:
        state = system.state
        n = state.n
        chosen = system.group_mask(self.group)[:n]
        store = state.arrays[self.key]
        store[:n] = np.where(chosen[:, None], state.arrays["f"][:n], 0.0)

    def per_atom(self, state, index: int | None) -> np.ndarray:
        if index is None or not 1 <= index <= 3:
            raise ValueError(f"fix {self.id} is a per-atom vector of 3: use f_{self.id}[1..3]")
        return state.arrays[self.key][: state.n, index - 1]

    per_atom_columns = 3

    def global_vector(self):
        return None


def make_store_force(sim, cmd, fid: str, group: str) -> FixStoreForce:
    fix = FixStoreForce(fid, group)
    fix.attach(sim.system.state)
    return fix


# the attributes a granular atom has (3.8: mol, q, mu*, angmom* are not allocated)
STATE_KEYWORDS = ("id", "type", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu", "ix", "iy", "iz",
                  "vx", "vy", "vz", "fx", "fy", "fz", "radius", "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz")
UNALLOCATED = ("mol", "q", "mux", "muy", "muz", "angmomx", "angmomy", "angmomz")
STATE_ILLEGAL = "Illegal fix store/state command"


class FixStoreState(Fix):
    """`fix ID group store/state N input ... [com yes|no]`. The attributes are stored when the
    fix is defined, the c_/f_/v_ inputs at the first run's setup; with N > 0 all of them again
    at the end of every step that is a multiple of N. Attributes read 0 outside the group; a
    compute or fix input leaves the other atoms' numbers as they were (a variable zeroes
    them). `com yes` takes the group's centre of mass from xu, yu, zu. (3.8 itself often crashes
when one with N > 0 and c_/f_/v_ inputs is defined before the first run: it asks a compute list
that does not exist yet; pyliggghts runs such a deck.)"""

    def __init__(self, sim, fid: str, group: str, every: int, values: list, com: bool):
        self.sim, self.id, self.group, self.style = sim, fid, group, "store/state"
        self.every, self.values, self.com = every, values, com
        self.key = f"fix_store_state_{fid}"
        self.first = True

    @property
    def per_atom_columns(self) -> int:
        return 0 if len(self.values) == 1 else len(self.values)

    def attach(self, state) -> None:
        state.add_property(self.key, np.zeros(len(self.values)))

    def detach(self, state) -> None:
        state.drop_property(self.key)

    def sample_at_setup(self, system) -> None:
        if self.first:
            self.store(system, attributes=False, references=True)
            self.first = False

    def end_of_step(self, system, run) -> None:
        if self.every and system.step % self.every == 0:
            self.store(system, attributes=True, references=True)

    def store(self, system, *, attributes: bool, references: bool) -> None:
        state = system.state
        n = state.n
        chosen = system.group_mask(self.group)[:n]
        stored = state.arrays[self.key]
        d = system.domain
        cm = None
        if self.com:
            prd = d.hi - d.lo
            cm = displacement.centre_of_mass(state.x, state.image, prd, state.rmass, chosen,
                                             displacement.group_mass(state.rmass, chosen))
        for m, value in enumerate(self.values):
            kind, name, _ = value
            if kind == "a" and attributes:
                column = np.asarray(atom_column(state, d, name), dtype=np.float64)[:n]
                if cm is not None and name in ("xu", "yu", "zu"):
                    column = column - cm["xyz".index(name[0])]
                stored[:n, m] = np.where(chosen, column, 0.0)
            elif kind != "a" and references:
                sample = np.asarray(per_atom_value(self.sim, value, self.group), dtype=np.float64)
                if kind == "v":
                    stored[:n, m] = np.where(chosen, sample, 0.0)
                else:
                    stored[:n, m] = np.where(chosen, sample, stored[:n, m])

    def per_atom(self, state, index: int | None) -> np.ndarray:
        stored = state.arrays[self.key][: state.n]
        if len(self.values) == 1:
            if index not in (None, 0):
                raise ValueError(f"fix {self.id} stores one value per atom: use f_{self.id} (no index)")
            return stored[:, 0]
        if index is None or not 1 <= index <= len(self.values):
            raise ValueError(f"fix {self.id} stores {len(self.values)} values per atom: "
                             f"use f_{self.id}[1..{len(self.values)}]")
        return stored[:, index - 1]

    def global_vector(self):
        return None


def make_store_state(sim, cmd, fid: str, group: str) -> FixStoreState:
    need_words(cmd, 5, "store/state", "fix ID group store/state N input1 [input2 ...] [com yes|no]")
    a = cmd.args
    every = _int(a[3], "store/state N")
    if every < 0:
        raise DeckError.at(a[3].span, f"{STATE_ILLEGAL}: N must be >= 0")
    values, words = [], []
    k = 4
    while k < len(a):
        w = a[k]
        if w.text in STATE_KEYWORDS:
            values.append(("a", w.text, 0))
        elif w.text in UNALLOCATED:
            raise DeckError.at(w.span, f"Fix store/state for atom property that isn't allocated ('{w.text}': "
                                       "granular atoms have none)")
        elif is_reference(w.text):
            values.append(parse_reference(w, STATE_ILLEGAL))
        else:
            break
        words.append(w)
        k += 1
    com = False
    while k < len(a):
        if a[k].text != "com":
            raise DeckError.at(a[k].span, f"{STATE_ILLEGAL}: unknown input or keyword '{a[k].text}' (inputs: "
                                          f"{' '.join(STATE_KEYWORDS)} c_ID f_ID v_name; keyword: com)")
        if k + 1 >= len(a) or a[k + 1].text not in ("yes", "no"):
            raise DeckError.at(a[k].span, f"{STATE_ILLEGAL}: com must be yes or no")
        com = a[k + 1].text == "yes"
        k += 2
    for w, value in zip(words, values):
        if value[0] != "a":
            check_reference(sim, w, value, "store/state", every)
    fix = FixStoreState(sim, fid, group, every, values, com)
    fix.attach(sim.system.state)
    if sim.system.domain is not None:
        fix.store(sim.system, attributes=True, references=False)
    return fix


FIX_STYLES["print"] = make_print
FIX_STYLES["store/force"] = make_store_force
FIX_STYLES["store/state"] = make_store_state
