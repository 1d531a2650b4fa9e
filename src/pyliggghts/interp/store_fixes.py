"""`fix print` (a text substituted and printed every N steps), `fix store/force` (each atom's
force at its place in the post_force order, a per-atom vector f_ID[1..3]) and `fix store/state`
(per-atom attributes and c_/f_/v_ values stored once or every N steps).

fix print: `fix ID group print N "text" [file F | append F] [screen yes|no] [title T]`. The
text is substituted again at each end of step that is a multiple of N (never at a run's setup)
and written to screen, log and the file. The file starts with "# Fix print output for fix ID"
or the title (title `none`: no first line).

fix store/force: at every post_force (the setup's included) in deck order, so it holds the
forces added by the pair and the fixes before it; atoms outside the group hold 0.

This module reads the commands and makes 3.8's checks; the fixes are sampling/store.py.
"""

from __future__ import annotations

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.atom_values import AtomReader, check_reference, is_reference, need_words, parse_reference
from pyliggghts.interp.fixes import FIX_STYLES
from pyliggghts.interp.flow import _resubstitute
from pyliggghts.interp.words import _int
from pyliggghts.sampling.options import create_fix_file
from pyliggghts.sampling.store import FixPrint, FixStoreForce, FixStoreState

PRINT_ILLEGAL = "Illegal fix print command"



class Substitution:
    """substitute(word) of fix print: the text with its variables substituted now."""

    def __init__(self, sim):
        self.sim = sim

    def __call__(self, word) -> str:
        return _resubstitute(self.sim, word)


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
        header = "" if title == "none" else (title if title is not None else f"# Fix print output for fix {fid}") + "\n"
        create_fix_file(sim.dry is not None, path, path_word, header, "print", mode)
    return FixPrint(sim, fid, group, every, a[4], path, screen, Substitution(sim))




def make_store_force(sim, cmd, fid: str, group: str) -> FixStoreForce:
    fix = FixStoreForce(fid, group)
    fix.attach(sim.system.state)
    return fix


# the attributes a granular atom has (3.8: mol, q, mu*, angmom* are not allocated)
STATE_KEYWORDS = ("id", "type", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu", "ix", "iy", "iz",
                  "vx", "vy", "vz", "fx", "fy", "fz", "radius", "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz")
UNALLOCATED = ("mol", "q", "mux", "muy", "muz", "angmomx", "angmomy", "angmomz")
STATE_ILLEGAL = "Illegal fix store/state command"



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
    fix = FixStoreState(sim, fid, group, every, values, com, AtomReader(sim, group))
    fix.attach(sim.system.state)
    if sim.system.domain is not None:
        fix.store(sim.system, attributes=True, references=False)
    return fix


FIX_STYLES["print"] = make_print
FIX_STYLES["store/force"] = make_store_force
FIX_STYLES["store/state"] = make_store_state
