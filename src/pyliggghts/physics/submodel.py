"""What a contact sub-model declares: the one contract between a physics module and the rest.

A sub-model (`model hertz`, `tangential history`, `cohesion sjkr`, `rolling_friction epsd`, ...)
is one module under `pyliggghts.physics.models` that defines `MODEL = SubModel(...)`. Everything
else is derived from these declarations: the vocabulary and `required_properties`
(config/registry.py), the validation of `pair_style gran` / `fix wall/gran` and `fix
property/global` (config/validate.py), the kernel plan (engine/plan.py) and the generated kernel
selector (engine/kernels.py).

The contact step a sub-model contributes is built by `SubModel.step(options, wall)`: a Python
function with the option flags and the pair/wall choice bound as constants (so numba prunes the
branches of options that are off), which the kernel compiles into its per-contact code. Its
signature is fixed per family (see `STEP_SIGNATURES`); the pure laws it calls are @njit functions
of the same module, each with its equation in its docstring.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

FAMILIES = ("surface", "normal", "cohesion", "tangential", "rolling")

# The per-contact step of each family: arguments → results (ξ: the sub-model's own history
# columns as a tuple, read before and written after the contact; p: the type pair's coefficients).
STEP_SIGNATURES = {
    "normal": "(p, r_eff, m_eff, overlap, v_n, history, update_history) -> (F_n, k_n, k_t, γ_n, γ_t, history)",
    "cohesion": "(p, f_n, r, radius_i, radius_j) -> (F_coh, F_n seen by friction)",
    # a liquid-bridge cohesion model (bridge=True) has two steps instead (physics/liquid_bridge.py)
    "cohesion bridge, touching": ("(p, f_n, r, radius_i, radius_j, normal, v_n, vtr, c_i, c_j, w_i, w_j, history) "
                                  "-> (F, T_i, T_j, F_n seen by friction, history, w_i, w_j)"),
    "cohesion bridge, close": ("(p, d, r², radius_i, radius_j, v_rel, omega_i, omega_j, w_i, w_j, history, dt) "
                               "-> (has force, F, T_i, T_j, history, liquid flux_i, liquid flux_j, w_i, w_j)"),
    "tangential": "(p, normal, vtr, k_t, gamma_t, f_n, history, dt, update_history) -> (F_t, history)",
    "rolling": ("(p, normal, omega_rel, k_n, k_t, f_n, overlap, r_eff, radius_i, mass_i, radius_j, mass_j, "
                "history, dt, update_history) -> (T_rolling, history)"),
}


@dataclass(frozen=True)
class Property:
    """A `fix property/global NAME STYLE values` material property.

    `shape` is the style LIGGGHTS requires ("scalar" | "peratomtype" | "peratomtypepair");
    `field` the physics name inside `MaterialTable`; `check(value, units, soft, hard)` returns
    LIGGGHTS 3.8's message for a value out of range, or None.
    """

    name: str
    field: str
    shape: str
    unit: str
    example: float  # a plausible value, used in "add this line" suggestions
    check: Callable[..., str | None] | None = None

    @property
    def style(self) -> str:
        return self.shape

    def problem(self, value: float, units: str, soft: bool = False, hard: bool = False) -> str | None:
        return self.check(value, units, soft, hard) if self.check else None


@dataclass(frozen=True)
class Requirement:
    """A property a sub-model needs, named in "as requested by <caller>" (default: the model's
    own caller); `only_if` / `unless` name a ContactSpec option field it depends on."""

    property: Property
    caller: str = ""
    only_if: str = ""
    unless: str = ""

    def applies(self, options: dict[str, bool]) -> bool:
        if self.only_if and not options.get(self.only_if, False):
            return False
        return not (self.unless and options.get(self.unless, False))


@dataclass(frozen=True)
class Coefficient:
    """A per-type-pair table (or a scalar) the kernel reads for every contact, by name.

    `gather(materials, options)` builds it from the MaterialTable (float64[n, n], or a float
    for `scalar`); sub-models that do not declare it get zeros (or 0.0).
    """

    name: str
    gather: Callable[..., object]
    scalar: bool = False


@dataclass(frozen=True)
class History:
    """Per-contact history columns of a sub-model. `flips` is True for a vector that changes sign
    when the pair is seen from the other atom (the shear displacement), False for a symmetric
    value (the maximum overlap): LIGGGHTS's "newton flag" of the history value."""

    name: str
    size: int
    flips: bool = True


@dataclass(frozen=True, eq=False)  # compared (and hashed) by identity: one object per module
class SubModel:
    """One selectable sub-model of a family.

    family / keyword: the selector and its value in `pair_style gran` (`model hooke/hysteresis`);
    ident: the sub-model's number within its family, part of the compiled kernels' identity
    (never reuse one); caller: what LIGGGHTS prints in "as requested by <caller>"; options: the
    on/off keyword names (ContactSpec fields) it accepts; requirements: its material properties
    in LIGGGHTS's check order; coefficients: the type-pair tables its step reads; history: its
    per-contact columns; widens_cutoff: True if it acts beyond touching, then
    contact_distance(materials, options) is the factor on R_i + R_j the neighbour list must reach
    (LIGGGHTS's contact distance factor); bridge: a liquid-bridge cohesion model, whose
    make_step returns (touching step, close step) and whose steps read the per-atom
    surfaceLiquidContent and add to liquidFlux;
    whitelist: (normal models) LIGGGHTS 3.8's compiled combinations, {tangential: "cohesion/rolling
    ..."}, the others print a warning; make_step(options, wall): the per-contact step.
    """

    family: str
    keyword: str
    ident: int
    caller: str
    options: tuple[str, ...] = ()
    requirements: tuple[Requirement, ...] = ()
    coefficients: tuple[Coefficient, ...] = ()
    history: tuple[History, ...] = ()
    widens_cutoff: bool = False
    contact_distance: Callable[..., float] | None = None
    bridge: bool = False
    whitelist: dict[str, str] = field(default_factory=dict)
    make_step: Callable[[dict[str, bool], bool], Callable] | None = None

    @property
    def name(self) -> str:
        return self.keyword

    @property
    def history_size(self) -> int:
        return sum(h.size for h in self.history)

    @property
    def is_off(self) -> bool:
        """True for a family's "nothing" entry (tangential off, surface default): no step."""
        return self.make_step is None

    def step(self, options: dict[str, bool], wall: bool) -> Callable:
        if self.make_step is None:
            raise TypeError(f"{self.family} {self.keyword} has no contact step")
        return self.make_step({k: bool(options.get(k, False)) for k in self.options}, bool(wall))


def absent(family: str, keyword: str = "off") -> SubModel:
    """The "no sub-model" entry of a family (ident 0): contributes nothing, needs nothing."""
    return SubModel(family, keyword, 0, f"{family}_model {keyword}")
