"""The storing and printing fixes under the engine's fix protocol: `fix print`, `fix
store/force` and `fix store/state`; their deck words are interp/store_fixes.py, which gives
print its `substitute(text)` and store/state its `read(value)` (a c_/f_/v_ input now).

fix print: the text is substituted again at each end of step that is a multiple of N (never at
a run's setup) and written to screen, log and the file.
fix store/force: at every post_force (the setup's included) in deck order, so it holds the
forces added by the pair and the fixes before it; atoms outside the group hold 0.
"""

from __future__ import annotations

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.fix import Fix
from pyliggghts.output import displacement
from pyliggghts.output.dump import atom_column
from pyliggghts.variables import VariableError


class FixPrint(Fix):
    """Every `every` steps: substitute(text) to screen and log (unless screen no) and the file."""

    def __init__(self, sim, fid: str, group: str, every: int, text, path: str | None, screen: bool, substitute):
        self.sim, self.id, self.group, self.style = sim, fid, group, "print"
        self.substitute = substitute
        self.every, self.text, self.path, self.screen = every, text, path, screen

    def end_of_step(self, system, run) -> None:
        if system.step % self.every:
            return
        try:
            line = self.substitute(self.text) + "\n"
        except VariableError as exc:
            raise DeckError.at(self.sim.current_span, f"fix {self.id} print: {exc}") from None
        if self.screen:
            self.sim.out.both(line)
        if self.path is not None:
            with open(self.path, "a") as fh:
                fh.write(line)

    def global_vector(self):
        return None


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


class FixStoreState(Fix):
    """`fix ID group store/state N input ... [com yes|no]`. The attributes are stored when the
    fix is defined, the c_/f_/v_ inputs at the first run's setup; with N > 0 all of them again
    at the end of every step that is a multiple of N. Attributes read 0 outside the group; a
    compute or fix input leaves the other atoms' numbers as they were (a variable zeroes
    them). `com yes` takes the group's centre of mass from xu, yu, zu. (3.8 itself often crashes
    when one with N > 0 and c_/f_/v_ inputs is defined before the first run: it asks a compute list
    that does not exist yet; pyliggghts runs such a deck.)"""

    def __init__(self, sim, fid: str, group: str, every: int, values: list, com: bool, read):
        self.sim, self.id, self.group, self.style = sim, fid, group, "store/state"
        self.read = read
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
                sample = np.asarray(self.read(value), dtype=np.float64)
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
