"""Heat conduction in granular matter: `fix heat/gran[/conduction]` and the transport equation
it drives, in LIGGGHTS 3.8's step order.

A heat/gran fix owns four per-atom properties (engine/property_atom.py), made as 3.8 makes them
right after the fix: `directionalHeatFlux` (vector of 3), then, through the transport equation
`ste_heattransfer`, `Temp` (initial_temperature), `heatFlux` and `heatSource` (0). Per step:

    initial_integrate   the heat fix zeroes directionalHeatFlux, the transport equation heatFlux
    post_force          (deck order) each primitive wall with a temperature adds its heat; the
                        heat fix adds the conduction of every touching pair (not in the setup:
                        3.8's fix has no setup step, so the setup's dump shows the last flux)
    final_integrate     T += (Q̇ + Q̇_source)·dt/(m·c) for the group's atoms

`f_ID` of the heat fix (and of ste_heattransfer) is Σ c·m·T, the thermal energy. The compiled
loops are engine/heat_kernels.py, imported only when a run has a heat fix.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pyliggghts.config.heat import HeatTables
from pyliggghts.engine.fix import Fix
from pyliggghts.engine.property_atom import PropertyAtomFix, array_name

AREA_MODES = {"overlap": 0, "constant": 1, "projection": 2}
TEMPERATURE = array_name("Temp")
HEAT_FLUX = array_name("heatFlux")
HEAT_SOURCE = array_name("heatSource")
DIRECTIONAL_FLUX = array_name("directionalHeatFlux")


def _kernels():
    from pyliggghts.engine import heat_kernels  # numba: only decks with heat transfer

    return heat_kernels


def heat_properties(group: str, initial_temperature: float) -> list[PropertyAtomFix]:
    """The property/atom fixes 3.8's heat/gran creates, in its order: directionalHeatFlux
    (right after the heat fix), then those of the transport equation (after ste_heattransfer)."""
    return [PropertyAtomFix("directionalHeatFlux", "all", "directionalHeatFlux", True, (0.0, 0.0, 0.0),
                            restart=False, comm_ghost=True, comm_reverse=False),
            PropertyAtomFix("Temp", "all", "Temp", False, (float(initial_temperature),), restart=True,
                            comm_ghost=True, comm_reverse=False),
            PropertyAtomFix("heatFlux", "all", "heatFlux", False, (0.0,), restart=True, comm_ghost=False,
                            comm_reverse=True),
            PropertyAtomFix("heatSource", "all", "heatSource", False, (0.0,), restart=True, comm_ghost=True,
                            comm_reverse=False)]


@dataclass(eq=False)
class TransportEquationFix(Fix):
    """`ste_heattransfer` (3.8's transportequation/scalar): zeroes the flux at the start of a
    step and integrates the temperature at its end."""

    id: str
    group: str
    tables: HeatTables | None = None

    def initial_integrate(self, system, run) -> None:
        system.state.arrays[HEAT_FLUX][: system.state.n] = 0.0

    def final_integrate(self, system, run) -> None:
        st = system.state
        a = st.arrays
        _kernels().advance_temperature(a[TEMPERATURE], a[HEAT_FLUX], a[HEAT_SOURCE], a["rmass"], a["type"],
                                       a["mask"], run.group_bits[self.group], st.n, system.dt,
                                       self.tables.capacity)

    def state_scalar(self, system) -> float:
        """Σ c·m·T over all atoms, in storage order."""
        st = system.state
        if self.tables is None:
            raise ValueError(f"fix {self.id}: the thermal energy needs a run first (thermalCapacity is read "
                             "at the run's setup)")
        return float(_kernels().thermal_energy(st.arrays[TEMPERATURE], st.arrays["rmass"], st.arrays["type"],
                                               st.n, self.tables.capacity))

    def is_extensive(self, index) -> bool:
        return True


@dataclass(eq=False)
class HeatGranFix(Fix):
    """fix heat/gran[/conduction]: conduction through the contacts of the pair list.

    area_mode: AREA_MODES value; fixed_area: `contact_area constant A`; area_correction: the
    overlap scaled back to the original Young's moduli (youngsModulusOriginal)."""

    id: str
    group: str
    initial_temperature: float
    style: str = "heat/gran"
    area_mode: int = 0
    fixed_area: float = 0.0
    area_correction: bool = False
    transport: TransportEquationFix = field(default=None)  # the transport equation it drives
    # walls whose heat exchange 3.8 has switched on: at a wall's first run setup its force
    # comes before its heat initialisation, so that setup adds no wall heat
    heated_walls: set = field(default_factory=set)
    # (step, float64[nghost]): the ghosts' temperatures this step's conduction used (3.8's ghosts
    # keep them until the next communication; compute pair/gran/local's heatFlux reads them)
    ghost_temperature: tuple | None = field(default=None, repr=False)

    def companions(self) -> list[Fix]:
        """The fixes 3.8 creates with this one, in its fix order after it."""
        props = heat_properties(self.group, self.initial_temperature)
        return [props[0], self.transport, *props[1:]]

    @property
    def tables(self) -> HeatTables | None:
        return self.transport.tables

    def initial_integrate(self, system, run) -> None:
        system.state.arrays[DIRECTIONAL_FLUX][: system.state.n] = 0.0

    def post_force(self, system, run) -> None:
        if run.in_setup or run.first is None:
            return
        st = system.state
        a = st.arrays
        n = st.n
        nghost = run.nghost
        temperature, mask = a[TEMPERATURE], a["mask"]
        if nghost:  # ghosts carry their owner's temperature and groups
            owner = run.ghost_owner
            temperature = np.concatenate([temperature[:n], temperature[owner]])
            mask = np.concatenate([mask[:n], mask[owner]])
            self.ghost_temperature = (system.step, temperature[n:])
        t = self.tables
        _kernels().conduct_pairs(a["x"], a["radius"], a["type"], mask, run.group_bits[self.group], n, run.first,
                                 run.neighbors, temperature, t.conductivity, t.overlap_ratio, self.area_mode,
                                 self.fixed_area, self.area_correction, a[HEAT_FLUX], a[DIRECTIONAL_FLUX])

    def state_scalar(self, system) -> float:
        return self.transport.state_scalar(system)

    def is_extensive(self, index) -> bool:
        return True


def add_wall_heat(wall_fix, system, run, wall) -> None:
    """A primitive wall's heat (wall_fix.temperature set) into heatFlux, after its force."""
    heat = next((f for f in system.fixes if isinstance(f, HeatGranFix)), None)
    if heat is None:
        return
    if run.in_setup and wall_fix.id not in heat.heated_walls:
        heat.heated_walls.add(wall_fix.id)
        return
    kernel = wall.kernel
    a = system.state.arrays
    t = heat.tables
    _kernels().wall_heat(a["x"], a[TEMPERATURE], a[HEAT_FLUX], a["radius"], a["type"], wall.in_group, wall.atoms,
                         kernel.geometry_kind, kernel.axis, kernel.position, kernel.cylinder_radius,
                         kernel.center_b, kernel.center_c, float(wall_fix.temperature), wall_fix.wall_type,
                         t.conductivity, t.overlap_ratio,
                         heat.area_correction and heat.style == "heat/gran/conduction")
