"""The surface liquid of the liquid-bridge cohesion models: the transport equation LIGGGHTS 3.8
creates for them (`fix liquidtransfer all transportequation/scalar`) and its per-atom properties.

At the first run setup of a deck whose pair style uses easo/ or washino/capillary/viscous, 3.8
adds the fix `liquidtransfer` at the end of the fix list, and right after it three
property/atom fixes: `surfaceLiquidContent` (default: surfaceLiquidContentInitial as printed
with %e), `liquidFlux` and `liquidSource` (0). Per step:

    initial_integrate   liquidFlux = 0
    pair forces         a breaking bridge adds to both atoms' liquidFlux (engine/bridge_kernels.py)
    final_integrate     w += (liquidFlux + liquidSource)·dt for every atom

`f_liquidtransfer` is Σ w over the atoms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pyliggghts.engine.fix import Fix
from pyliggghts.engine.property_atom import PropertyAtomFix, array_name

TRANSPORT_ID = "liquidtransfer"
LIQUID_CONTENT = array_name("surfaceLiquidContent")
LIQUID_FLUX = array_name("liquidFlux")
LIQUID_SOURCE = array_name("liquidSource")


def liquid_properties(initial_content: float) -> list[PropertyAtomFix]:
    """The property/atom fixes of the transport equation, in 3.8's order."""
    return [PropertyAtomFix("surfaceLiquidContent", "all", "surfaceLiquidContent", False, (float(initial_content),),
                            restart=True, comm_ghost=True, comm_reverse=False),
            PropertyAtomFix("liquidFlux", "all", "liquidFlux", False, (0.0,), restart=True, comm_ghost=False,
                            comm_reverse=True),
            PropertyAtomFix("liquidSource", "all", "liquidSource", False, (0.0,), restart=True, comm_ghost=True,
                            comm_reverse=False)]


def advance_liquid(content: np.ndarray, flux: np.ndarray, source: np.ndarray, dt: float) -> None:
    """w ← w + (Q̇ + Q̇_source·1)·dt, in place (one double operation chain per atom, as 3.8)."""
    content += (flux + source * 1.0) * dt


@dataclass(eq=False)
class LiquidTransportFix(Fix):
    """`liquidtransfer`: zeroes liquidFlux at the start of a step, integrates the content at its end."""

    id: str = TRANSPORT_ID
    group: str = "all"

    def initial_integrate(self, system, run) -> None:
        system.state.arrays[LIQUID_FLUX][: system.state.n] = 0.0

    def final_integrate(self, system, run) -> None:
        st = system.state
        a = st.arrays
        n = st.n
        in_group = system.group_mask(self.group)[:n]
        content = a[LIQUID_CONTENT][:n]
        new = content.copy()
        advance_liquid(new, a[LIQUID_FLUX][:n], a[LIQUID_SOURCE][:n], system.dt)
        content[in_group] = new[in_group]

    def state_scalar(self, system) -> float:
        """Σ w over the atoms, in storage order."""
        total = 0.0
        for w in system.state.arrays[LIQUID_CONTENT][: system.state.n]:
            total += float(w)
        return total
