"""`fix ID group property/atom NAME scalar|vector restart commGhost commRev values...`: one
named per-atom property (a float per atom, or a row of floats), kept in the particle arrays.

The values live in `ParticleState.arrays[array_name(NAME)]`, so they follow the atoms through
every sort, deletion, insertion (a new atom gets the default values) and restart like the
built-in arrays do. As in LIGGGHTS 3.8, the first run setup after the fix was defined sets the
group's atoms to the defaults once (`just_created`); `set ... property/atom NAME v...` changes
them afterwards, and is refused before that first setup.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pyliggghts.engine.fix import Fix


def array_name(name: str) -> str:
    """The key of property NAME in ParticleState.arrays (apart from the built-in names)."""
    return f"property/atom:{name}"


@dataclass(eq=False)
class PropertyAtomFix(Fix):
    """Per-atom property `name`: `defaults` one value (scalar) or several (vector)."""

    id: str
    group: str
    name: str
    vector: bool
    defaults: tuple[float, ...]
    restart: bool = True
    comm_ghost: bool = True
    comm_reverse: bool = False
    just_created: bool = True

    @property
    def key(self) -> str:
        return array_name(self.name)

    def default_row(self) -> np.ndarray:
        return np.array(self.defaults, dtype=np.float64) if self.vector else np.float64(self.defaults[0])

    def attach(self, state) -> None:
        """Create the array: every atom there now takes the defaults (as 3.8's constructor)."""
        state.add_property(self.key, self.default_row())

    def detach(self, state) -> None:
        state.drop_property(self.key)

    def values(self, state) -> np.ndarray:
        """float64[n] (scalar) or float64[n, k] (vector): the owned atoms' values (a view)."""
        return state.arrays[self.key][: state.n]

    def setup(self, system, run) -> None:
        if self.just_created:
            self.just_created = False
            in_group = system.group_mask(self.group)
            self.values(system.state)[in_group] = self.default_row()

    def per_atom(self, state, index: int | None) -> np.ndarray:
        """What `f_ID` (scalar; `f_ID[0]` too) or `f_ID[i]` (column i of a vector) reads."""
        values = self.values(state)
        if not self.vector:
            if index not in (None, 0):
                raise ValueError(f"fix {self.id} is a per-atom scalar: use f_{self.id} (no index)")
            return values
        if index is None or not 1 <= index <= values.shape[1]:
            raise ValueError(f"fix {self.id} is a per-atom vector of {values.shape[1]}: "
                             f"use f_{self.id}[1..{values.shape[1]}]")
        return values[:, index - 1]
