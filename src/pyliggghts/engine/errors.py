"""The error a run stops with; numba-free, so the interpreter can name it without the engine."""

from __future__ import annotations


class RunError(Exception):
    """A run stopped by a blow-up (NaN, overlap beyond a radius, a jump of more than half the
    skin) or lost atoms under `thermo_modify lost error`. `atom_ids` are deck tags."""

    def __init__(self, step: int, message: str, atom_ids=()):
        self.step = int(step)
        self.message = message
        self.atom_ids = tuple(int(a) for a in atom_ids)
        ids = f" (atoms {', '.join(map(str, self.atom_ids))})" if self.atom_ids else ""
        super().__init__(f"step {self.step}: {message}{ids}")
