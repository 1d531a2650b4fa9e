"""`fix move/mesh`: a mesh moved step by step, as LIGGGHTS 3.8's mesh movers move it.

Every mover is incremental: each step it moves the *current* nodes by this step's
displacement or rotation (nothing is recomputed from the original positions) and adds its
velocity to the node velocities that the wall contact interpolates. Per step, in fix order:

    time += dt                     (the mover's own clock: from its creation, over all runs)
    first mover of the mesh        node velocities := 0
    translation styles             d = v·dt; nodes += d, centroids += d; v_node += v
    rotation styles                dφ = ω·dt about the axis through the centre; nodes rotated,
                                   centroids recomputed, normals / edge vectors / edge normals
                                   rotated by the same quaternion; v_node += (â·ω) × (node − centre)

Several movers on one mesh add up in creation order. A `rotate` or `rotate/variable` mover
carries its axis point as a reference point: when a mover moves or rotates the mesh, the
reference points of that mover and of every mover created after it on the same mesh move or
rotate with it (so a rotate defined after a linear turns about a travelling axis). `riggle` and
`vibrot` keep their origin fixed.

On neighbour-rebuild steps 3.8 recomputes edge vectors, lengths, normals, edge normals and
areas from the nodes (geometry.mesh.refresh_geometry; centroids and bounding radii are kept),
and stores the nodes; when a node has moved more than half the skin since then
(`moved_since_rebuild`, checked in pre_force of a step without a rebuild: the mesh fix's
job, walls/mesh_fixes.py), the *next* step rebuilds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from pyliggghts.engine.fix import Fix
from pyliggghts.geometry.mesh import TriMesh, outside_fixed_box
from pyliggghts.geometry.mesh_transform import rotate_about, rotate_vectors, rotation_quaternion, translate


def angular_frequency(period: float) -> float:
    return 2.0 * math.pi / period


# ---- one step of each style -----------------------------------------------------------------


@dataclass(frozen=True)
class Translation:
    """This step's displacement and the velocity it adds to every node."""

    displacement: np.ndarray
    velocity: np.ndarray


@dataclass(frozen=True)
class Rotation:
    """This step's rotation: angle dφ about `axis` (a unit vector) through `center`, and the
    angular velocity vector whose ω × (node − center) is added to the node velocities."""

    angle: float
    axis: np.ndarray
    center: np.ndarray
    omega: np.ndarray


def _vibration_rate(amplitudes, phases, omegas, t: float) -> float:
    """Σ_j −A_j ω_j sin(ω_j t + φ_j), summed in order from 0."""
    rate = 0.0
    for a, phi, w in zip(amplitudes, phases, omegas):
        rate = rate - a * w * math.sin(w * t + phi)
    return rate


@dataclass(frozen=True)
class Linear:
    """linear vx vy vz"""

    velocity: tuple[float, float, float]
    variables: ClassVar[tuple[str, ...]] = ()
    has_reference_point: ClassVar[bool] = False

    def step(self, t: float, dt: float, values, reference) -> Translation:
        v = np.array(self.velocity, dtype=np.float64)
        return Translation(v * dt, v)


@dataclass(frozen=True)
class LinearVariable:
    """linear/variable v_vx v_vy v_vz: the velocity is evaluated every step"""

    names: tuple[str, str, str]
    has_reference_point: ClassVar[bool] = False

    @property
    def variables(self) -> tuple[str, ...]:
        return self.names

    def step(self, t: float, dt: float, values, reference) -> Translation:
        v = np.array(values, dtype=np.float64)
        return Translation(v * dt, v)


@dataclass(frozen=True)
class Wiggle:
    """wiggle amplitude ax ay az period T: v = A·(ω cos ωt), moved by v·dt"""

    amplitude: tuple[float, float, float]
    omega: float
    variables: ClassVar[tuple[str, ...]] = ()
    has_reference_point: ClassVar[bool] = False

    def step(self, t: float, dt: float, values, reference) -> Translation:
        v = np.array(self.amplitude, dtype=np.float64) * (self.omega * math.cos(self.omega * t))
        return Translation(v * dt, v)


@dataclass(frozen=True)
class VibLin:
    """viblin axis ... order n amplitude ... phase ... period ...: v = â·Σ −A ω sin(ω t + φ)"""

    axis: tuple[float, float, float]  # unit
    amplitudes: tuple[float, ...]
    phases: tuple[float, ...]
    omegas: tuple[float, ...]
    variables: ClassVar[tuple[str, ...]] = ()
    has_reference_point: ClassVar[bool] = False

    def step(self, t: float, dt: float, values, reference) -> Translation:
        rate = _vibration_rate(self.amplitudes, self.phases, self.omegas, t)
        v = np.array(self.axis, dtype=np.float64) * rate
        return Translation(v * dt, v)


@dataclass(frozen=True)
class Rotate:
    """rotate origin p axis a period T: about the reference point (starts at p)"""

    origin: tuple[float, float, float]
    axis: tuple[float, float, float]  # unit
    omega: float
    variables: ClassVar[tuple[str, ...]] = ()
    has_reference_point: ClassVar[bool] = True

    def step(self, t: float, dt: float, values, reference) -> Rotation:
        axis = np.array(self.axis, dtype=np.float64)
        return Rotation(self.omega * dt, axis, reference.copy(), axis * self.omega)


@dataclass(frozen=True)
class RotateVariable:
    """rotate/variable origin p axis a omega v_w: ω evaluated every step"""

    origin: tuple[float, float, float]
    axis: tuple[float, float, float]  # unit
    name: str
    has_reference_point: ClassVar[bool] = True

    @property
    def variables(self) -> tuple[str, ...]:
        return (self.name,)

    def step(self, t: float, dt: float, values, reference) -> Rotation:
        omega = float(values[0])
        axis = np.array(self.axis, dtype=np.float64)
        return Rotation(omega * dt, axis, reference.copy(), axis * omega)


@dataclass(frozen=True)
class Riggle:
    """riggle origin p axis a period T amplitude A(degrees): dφ/dt = ω A cos(ω t), about p"""

    origin: tuple[float, float, float]
    axis: tuple[float, float, float]  # unit
    omega: float
    amplitude: float  # radians: π·A/180
    variables: ClassVar[tuple[str, ...]] = ()
    has_reference_point: ClassVar[bool] = False

    def step(self, t: float, dt: float, values, reference) -> Rotation:
        rate = self.omega * self.amplitude * math.cos(self.omega * t)
        axis = np.array(self.axis, dtype=np.float64)
        return Rotation(rate * dt, axis, np.array(self.origin, dtype=np.float64), axis * rate)


@dataclass(frozen=True)
class VibRot:
    """vibrot origin p axis a order n amplitude ... phase ... period ...: dφ/dt = Σ −A ω sin(ω t + φ)"""

    origin: tuple[float, float, float]
    axis: tuple[float, float, float]  # unit
    amplitudes: tuple[float, ...]
    phases: tuple[float, ...]
    omegas: tuple[float, ...]
    variables: ClassVar[tuple[str, ...]] = ()
    has_reference_point: ClassVar[bool] = False

    def step(self, t: float, dt: float, values, reference) -> Rotation:
        rate = _vibration_rate(self.amplitudes, self.phases, self.omegas, t)
        axis = np.array(self.axis, dtype=np.float64)
        return Rotation(rate * dt, axis, np.array(self.origin, dtype=np.float64), axis * rate)


Motion = Linear | LinearVariable | Wiggle | VibLin | Rotate | RotateVariable | Riggle | VibRot


# ---- the mover's state and the reference points -----------------------------------------------


@dataclass
class MoverState:
    """What a mover keeps from step to step and from run to run (`run.mesh_movers[fix id]`):
    its clock and its reference point (None for styles without one). `fix` is the fix object
    it belongs to: a fix defined again under the same id starts from zero, as a new 3.8 fix
    does (a restart file keeps the fix objects, so a read_restart continues the state)."""

    fix: Any
    time: float = 0.0
    reference_point: np.ndarray | None = None


def _new_state(fix: "MoveMeshFix") -> MoverState:
    ref = np.array(fix.motion.origin, dtype=np.float64) if fix.motion.has_reference_point else None
    return MoverState(fix, 0.0, ref)


def mover_state(run, fix: "MoveMeshFix") -> MoverState:
    """The state of `fix` in `run.mesh_movers`, made on first use."""
    state = run.mesh_movers.get(fix.id)
    if state is None or state.fix is not fix:
        state = _new_state(fix)
    run.mesh_movers[fix.id] = state
    return state


def shift_reference_point(state: MoverState, d: np.ndarray) -> None:
    if state.reference_point is not None:
        state.reference_point = state.reference_point + d


def turn_reference_point(state: MoverState, angle: float, axis: np.ndarray, center: np.ndarray) -> None:
    """The reference point rotated about the axis through `center` (the axis as the moving
    mover holds it, not normalised again); skipped when it lies on the centre."""
    ref = state.reference_point
    if ref is None:
        return
    rel = ref - center
    if float(rel[0] * rel[0] + rel[1] * rel[1] + rel[2] * rel[2]) > 1e-20 * float(
            ref[0] * ref[0] + ref[1] * ref[1] + ref[2] * ref[2]):
        q = rotation_quaternion(angle, axis)
        state.reference_point = rotate_vectors(rel, q) + center


def add_rotation_velocity(mesh: TriMesh, omega: np.ndarray, center: np.ndarray) -> None:
    """v_node += ω × (node − center) with the nodes after this step's rotation."""
    r = mesh.nodes - center
    v = mesh.node_velocity
    v[..., 0] += omega[1] * r[..., 2] - omega[2] * r[..., 1]
    v[..., 1] += omega[2] * r[..., 0] - omega[0] * r[..., 2]
    v[..., 2] += omega[0] * r[..., 1] - omega[1] * r[..., 0]


def apply_motion(mesh: TriMesh, motion, followers: list[MoverState]) -> None:
    """One mover's step on the mesh; `followers` are the states of this mover and of the
    movers created after it on the same mesh, whose reference points go along."""
    if isinstance(motion, Translation):
        translate(mesh, motion.displacement)
        for state in followers:
            shift_reference_point(state, motion.displacement)
        mesh.node_velocity += motion.velocity
        return
    rotate_about(mesh, motion.angle, motion.axis, motion.center)
    for state in followers:
        turn_reference_point(state, motion.angle, motion.axis, motion.center)
    add_rotation_velocity(mesh, motion.omega, motion.center)


def movers_of_mesh(fixes, mesh_id: str) -> list["MoveMeshFix"]:
    """The move/mesh fixes acting on `mesh_id`, in creation (deck) order."""
    return [f for f in fixes if isinstance(f, MoveMeshFix) and f.mesh_id == mesh_id]


def mesh_is_moving(fixes, mesh_id: str) -> bool:
    """True while a move/mesh acts on the mesh: its neighbour skin is the full skin, its
    geometry is refreshed on rebuilds and its node drift can force a rebuild."""
    return bool(movers_of_mesh(fixes, mesh_id))


def moved_since_rebuild(mesh: TriMesh, stored_nodes: np.ndarray, skin: float) -> bool:
    """True when some node is more than skin/2 away from where it was at the last rebuild
    (|Δ|² > 0.25·skin·skin); 3.8 then forces a rebuild on the next step."""
    d = mesh.nodes - stored_nodes
    dist_sq = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] + d[..., 2] * d[..., 2]
    return bool(np.any(dist_sq > 0.25 * skin * skin))


LEFT_DOMAIN = ("Mesh (id {}): Mesh elements have been lost / left the domain. Please use 'boundary m m m' "
               "or scale/translate/rotate the mesh or change its dynamics")


def left_the_box(mesh: TriMesh, domain) -> bool:
    """True when a centroid is outside the box across a fixed boundary (geometry/mesh.py)."""
    return bool(outside_fixed_box(mesh, domain).any())


@dataclass(frozen=True)
class MoveMeshFix(Fix):
    """`fix ID group move/mesh mesh MESHID style args`: moves `system.meshes[mesh_id]` in
    initial_integrate. `first`: it was the first mover of the mesh when created (3.8 fixes
    this at creation): it zeroes the node velocities at each step before adding its own.
    `variables` evaluates equal-style variables for the */variable styles (`value(name) -> float`,
    `require(name, message)`); it is not part of the fix's identity."""

    id: str
    group: str
    mesh_id: str
    motion: Motion
    first: bool = True
    moves_mesh: ClassVar[bool] = True  # the mesh fix refreshes a moved mesh at rebuilds
    variables: Any = field(default=None, compare=False, repr=False)

    def _values(self) -> list[float]:
        return [self.variables.value(name) for name in self.motion.variables]

    def setup(self, system, run) -> None:
        mover_state(run, self)
        if isinstance(self.motion, LinearVariable):
            for k, name in enumerate(self.motion.names):
                self.variables.require(name, f"Variable name {k + 1} for fix move/mesh linear/variable does not exist")
            self._values()
        elif isinstance(self.motion, RotateVariable):
            self.variables.require(self.motion.name, "Variable name 1 for fix move/mesh rotate dynamic does not exist")
        # the node velocities stay as the last step left them: 3.8 zeroes them in the setup of
        # the first mover, after the setup forces (which see the old velocities)
        mesh = system.meshes[self.mesh_id]
        mesh.moving = mesh.has_velocity = True

    def initial_integrate(self, system, run) -> None:
        mesh = system.meshes[self.mesh_id]
        state = mover_state(run, self)
        dt = system.dt
        state.time += dt
        if self.first:
            mesh.node_velocity[...] = 0.0
        values = self._values() if self.motion.variables else ()
        motion = self.motion.step(state.time, dt, values, state.reference_point)
        apply_motion(mesh, motion, [mover_state(run, f) for f in self.followers(system.fixes)])

    def followers(self, fixes) -> list["MoveMeshFix"]:
        """This mover and the movers created after it on the same mesh (their reference
        points follow this mover's motion)."""
        movers = movers_of_mesh(fixes, self.mesh_id)
        mine = next((k for k, f in enumerate(movers) if f is self), None)
        return [self] if mine is None else movers[mine:]


# the styles, by their 3.8 names
MOTION_STYLES: dict[str, type] = {
    "linear": Linear, "linear/variable": LinearVariable, "wiggle": Wiggle, "viblin": VibLin,
    "rotate": Rotate, "rotate/variable": RotateVariable, "riggle": Riggle, "vibrot": VibRot,
}
