"""The fix protocol: what every `fix` is to the run loop.

A fix is one class deriving from `Fix` that overrides the hooks it acts in; the loop calls
each hook for every fix that overrides it, in deck order (the order of `System.fixes`), at
these points of LIGGGHTS 3.8's Verlet step (engine/loop.py has the whole order):

    setup            every run setup (not for a continued `run N pre no`), before the first
                     neighbour build: per-run data, INFO lines (insert/pack's region volume)
    initial_integrate   first half-kick and drift (nve/sphere)
    post_integrate   right after: position corrections (wall/reflect)
    pre_exchange     on neighbour-rebuild steps only, after the pair histories are saved and
                     before atoms are wrapped, sorted and listed: adding atoms (insertion)
    post_neighbor    after every neighbour build, the setup's included, and when a `pre no` run
                     continues the previous list: per-atom data that follows the list
    pre_force        every step and the setup, before the forces; the ghosts take the changes
                     (fix adapt's radii)
    post_force       after the pair forces, the setup's included (gravity, walls, freeze,
                     viscous): summation order = deck order, as in LIGGGHTS
    final_integrate  second half-kick (nve/sphere)
    end_of_step      after final_integrate, before the step's dumps and thermo
                     (check/timestep/gran)

Every hook is `hook(self, system, run)`: `system` is the engine.system.System being advanced
(`system.step` is the current step), `run` the engine.runstate.RunState of this run (its
`ops` are the per-atom loops, serial or threaded; `in_setup` is True while the setup runs;
`emit(lines)` prints a message). Hooks act on whole groups with array kernels, never a Python
call per atom.

Besides hooks a fix may declare (class attributes / methods with defaults here):
    varies_radius   its pre_force changes radii: the radius-aware rebuild trigger is used
    freezes         its group's atoms are frozen bodies for the pair kernel (fix freeze)
    carries_state   it owns per-atom run state (wall histories): `run N pre no` continues
                    the previous run only while these fixes are unchanged
    forces_reneighbor(step)   True on steps that need a neighbour rebuild (insertion events)
    next_reneighbor_step(step)  the first step >= `step` at which forces_reneighbor may be True
                              (None: never); the default, `step`, means "any step": the compiled
                              step driver then leaves every step to the Python loop
    particle_templates()      (type, largest radius) of particles it will create, so the
                              neighbour cutoff covers them from the setup on
    global_vector()           the values `f_ID[i]` reads (None: the fix computes none)
    prescribed_atoms(system)  bool[n] of the owned atoms whose motion this step it sets whatever
                              their forces (insert/stream's atoms before release), or None: a deep
                              overlap with such an atom is the prescription's, not a blow-up, so
                              it does not stop the run
    exclude_pairs(system, run, first, neighbors, n)   the half list without the pairs it
                              excludes (fix multisphere: pairs inside one body), right after
                              each build and before the histories are restored
    global_freq     steps between two evaluations of that vector (0: every step)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

# in the order the loop reaches them within a step
HOOKS = ("setup", "initial_integrate", "post_integrate", "pre_exchange", "post_neighbor", "pre_force",
         "post_force", "final_integrate", "end_of_step")


class Fix:
    """Base of every fix: `id` and `group` (the group name; `System.group_bit(group)` gives its
    mask bit), the hooks (no-ops here) and the declarations of the module docstring."""

    id: str
    group: str

    varies_radius: ClassVar[bool] = False
    freezes: ClassVar[bool] = False
    carries_state: ClassVar[bool] = False
    global_freq: ClassVar[int] = 0

    def setup(self, system, run) -> None:
        pass

    def initial_integrate(self, system, run) -> None:
        pass

    def post_integrate(self, system, run) -> None:
        pass

    def pre_exchange(self, system, run) -> None:
        pass

    def post_neighbor(self, system, run) -> None:
        pass

    def pre_force(self, system, run) -> None:
        pass

    def post_force(self, system, run) -> None:
        pass

    def final_integrate(self, system, run) -> None:
        pass

    def end_of_step(self, system, run) -> None:
        pass

    def forces_reneighbor(self, step: int) -> bool:
        return False

    def next_reneighbor_step(self, step: int) -> int | None:
        return step

    def particle_templates(self) -> list[tuple[int, float]]:
        return []

    def global_vector(self):
        return None

    def prescribed_atoms(self, system):
        return None

    def exclude_pairs(self, system, run, first, neighbors, n):
        return first, neighbors


def overrides(fix: Fix, name: str) -> bool:
    """True when `fix`'s class defines hook or query `name` itself (not the base's default)."""
    return getattr(type(fix), name) is not getattr(Fix, name)


@dataclass
class FixHooks:
    """For one run: the fixes that act in each hook, in deck order (`for_fixes` sorts them)."""

    setup: list[Fix] = field(default_factory=list)
    initial_integrate: list[Fix] = field(default_factory=list)
    post_integrate: list[Fix] = field(default_factory=list)
    pre_exchange: list[Fix] = field(default_factory=list)
    post_neighbor: list[Fix] = field(default_factory=list)
    pre_force: list[Fix] = field(default_factory=list)
    post_force: list[Fix] = field(default_factory=list)
    final_integrate: list[Fix] = field(default_factory=list)
    end_of_step: list[Fix] = field(default_factory=list)
    reneighbor: list[Fix] = field(default_factory=list)  # fixes with forces_reneighbor
    exclusions: list[Fix] = field(default_factory=list)  # fixes with exclude_pairs
    templates: list[tuple[int, float]] = field(default_factory=list)
    frozen_groups: list[str] = field(default_factory=list)
    stateful: list[Fix] = field(default_factory=list)
    varies_radius: bool = False

    @classmethod
    def for_fixes(cls, fixes) -> FixHooks:
        hooks = cls()
        for fix in fixes:
            for name in HOOKS:
                if overrides(fix, name):
                    getattr(hooks, name).append(fix)
            if overrides(fix, "forces_reneighbor"):
                hooks.reneighbor.append(fix)
            if overrides(fix, "exclude_pairs"):
                hooks.exclusions.append(fix)
            hooks.templates += fix.particle_templates()
            if fix.freezes:
                hooks.frozen_groups.append(fix.group)
            if fix.carries_state:
                hooks.stateful.append(fix)
            hooks.varies_radius |= fix.varies_radius
        return hooks
