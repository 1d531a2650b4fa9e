"""`fix mesh/surface/stress/servo`: a mesh wall driven by a controller so that the force (or
torque) the particles exert on it reaches a set point, as LIGGGHTS 3.8's servo module does.

The controlled value is the stress module's total force (`ctrlPV force`, the mesh translates
along `axis`) or total torque about `com` (`ctrlPV torque`, the mesh turns about `axis`
through `com`). Per step, in 3.8's order:

    initial_integrate   force:  xcm += dt·vcm; nodes := nodes₀ + (xcm − xcm₀), centroids
                                recomputed; the stress reference point follows xcm
                        torque: φ += dt·(ω·â); nodes := nodes₀ rotated by φ about com,
                                centroids recomputed, edge/normal vectors turned by dφ
    post_force          the wall contacts add up the total force / torque (MeshLoads)
    final_integrate     after the stress totals: the controller output, limited to the
                        largest velocity, becomes vcm (or ω) and the node velocities

nodes₀, xcm₀ and φ = 0 are taken at every run's setup. The set point is stored negated
(the particles push against the wall). PID: e = sp − pv, Σe += e·dt, dpv/dt from the last
step's pv; u = −u_max·(kp·e + ki·Σe − kd·dpv/dt)/|sp| along â. `mode auto`: a proportional
controller whose gain depends on the relative error and on whether the mesh touches any
particle (v_min = ratio·r_min/dt). Saturation rescales u to the limit; with ki > 0 the
integral is reset to the value that gives the limit (anti-windup).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pyliggghts.geometry.mesh import TriMesh, triangle_centers
from pyliggghts.geometry.mesh_transform import rotate_vectors, rotation_quaternion

# the controlled process value
FORCE, TORQUE = "force", "torque"
# the radius 3.8 starts its smallest-radius search from (no atoms: this value)
BIG = 1000000.0
# auto mode: below this relative error the gain is a tenth of v_min, above ERR_HIGH all of it
ERR_LOW, ERR_HIGH, AUTO_SCALE = 0.9, 1.0, 0.1


def dot3(a, b) -> float:
    return float(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


def unit3(v) -> np.ndarray:
    """v/|v| as 3.8 normalises in place (a zero vector stays zero)."""
    v = np.array(v, dtype=np.float64)
    norm = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return v * (0.0 if norm == 0.0 else 1.0 / norm)


def sign(x: float) -> int:
    return (0.0 < x) - (x < 0.0)


@dataclass
class ServoControl:
    """The servo's settings and its state kept from step to step and from run to run.
    `set_point` is −target_val (None: a variable `target_name` gives it each step)."""

    ctrl: str | None = None
    axis: np.ndarray = field(default_factory=lambda: np.zeros(3))
    xcm: np.ndarray | None = None
    set_point: float = 0.0
    target_name: str | None = None
    vel_max: float = 0.0
    kp: float = 0.01
    ki: float = 0.0
    kd: float = 0.0
    auto: bool = False
    ratio: float = 0.0
    integrate: bool = True
    # state
    vcm: np.ndarray = field(default_factory=lambda: np.zeros(3))
    omega: np.ndarray = field(default_factory=lambda: np.zeros(3))
    xcm_orig: np.ndarray = field(default_factory=lambda: np.zeros(3))
    total_phi: float = 0.0
    sum_err: float = 0.0
    old_pv: float = 0.0
    err: float = 0.0
    nodes_orig: np.ndarray | None = None
    # from the run's init
    op_max: float = 0.0
    op_min: float = 0.0

    @property
    def output(self) -> np.ndarray:
        """The controller output: the velocity (force) or angular velocity (torque)."""
        return self.vcm if self.ctrl == FORCE else self.omega

    def start_run(self, mesh: TriMesh, radii: np.ndarray, dt: float) -> None:
        """3.8's init and setup_pre_force: the limits, the original nodes and position."""
        r_min = BIG
        for r in radii.tolist():
            r_min = min(r_min, r)
        vel_min = self.ratio * r_min / dt
        if self.ctrl == FORCE:
            self.op_max, self.op_min = self.vel_max, vel_min
        else:
            r_far = largest_axis_distance(mesh, self.axis, self.xcm)
            self.op_max, self.op_min = self.vel_max / r_far, vel_min / r_far
        self.nodes_orig = mesh.nodes.copy()
        self.xcm_orig = self.xcm.copy()
        self.total_phi = 0.0

    def move(self, mesh: TriMesh, dt: float) -> None:
        """initial_integrate: the mesh one step on with the output of the last step."""
        if not self.integrate:
            return
        if self.ctrl == FORCE:
            v = self.vcm
            self.xcm = self.xcm + np.array([dt * v[0], dt * v[1], dt * v[2]])
            shift = self.xcm - self.xcm_orig
            mesh.nodes[...] = self.nodes_orig + shift
            mesh.center[...] = triangle_centers(mesh.nodes)
        else:
            d_phi = dt * dot3(self.omega, self.axis)
            self.total_phi += d_phi
            turn_from_orig(mesh, self.nodes_orig, self.total_phi, d_phi, self.axis, self.xcm)

    def control(self, measured: np.ndarray, n_contacts: int, dt: float, set_point: float | None = None) -> None:
        """final_integrate: the new output from this step's measured force / torque."""
        if not self.integrate:
            return
        if set_point is not None:
            self.set_point = set_point
        sp = self.set_point
        sp_inv = 1.0 / abs(sp)
        pv = dot3(measured, self.axis)
        if self.auto:
            self.err = (sp - pv) * sp_inv
            e = abs(self.err)
            if n_contacts == 0:
                gain = self.op_max
            elif e <= ERR_LOW:
                gain = AUTO_SCALE * self.op_min
            elif e >= ERR_HIGH:
                gain = self.op_min
            else:
                gain = AUTO_SCALE * self.op_min + ((1 - AUTO_SCALE) * self.op_min) * (e - ERR_LOW) / (ERR_HIGH - ERR_LOW)
            out = self.axis * (-gain * self.err)
        else:
            self.err = sp - pv
            self.sum_err += self.err * dt
            dfdt = -(pv - self.old_pv) / dt
            mag = -self.op_max * (self.err * self.kp + self.sum_err * self.ki + dfdt * self.kd) * sp_inv
            out = self.axis * mag
            self.old_pv = pv
        out = self._limit(out, n_contacts)
        if self.ctrl == FORCE:
            self.vcm = out
        else:
            self.omega = out

    def _limit(self, out: np.ndarray, n_contacts: int) -> np.ndarray:
        vmag = math.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2])
        limit = self.op_min if self.auto and n_contacts > 0 else self.op_max
        if vmag > limit and vmag != 0:
            out = (limit / vmag) * out
            if self.ki > 0:
                along = dot3(out, self.axis)
                self.sum_err = (-sign(along) * self.set_point - self.err * self.kp) / self.ki
        return out

    def node_velocity(self, mesh: TriMesh) -> np.ndarray:
        """vcm at every node (force), ω × (node − com) (torque)."""
        if self.ctrl == FORCE:
            return np.broadcast_to(self.vcm, mesh.nodes.shape).copy()
        r = mesh.nodes - self.xcm
        w = self.omega
        v = np.empty_like(r)
        v[..., 0] = w[1] * r[..., 2] - w[2] * r[..., 1]
        v[..., 1] = w[2] * r[..., 0] - w[0] * r[..., 2]
        v[..., 2] = w[0] * r[..., 1] - w[1] * r[..., 0]
        return v


def largest_axis_distance(mesh: TriMesh, axis: np.ndarray, point: np.ndarray) -> float:
    """The largest |â × (node − point)| over the nodes."""
    r = mesh.nodes - point
    c0 = axis[1] * r[..., 2] - axis[2] * r[..., 1]
    c1 = axis[2] * r[..., 0] - axis[0] * r[..., 2]
    c2 = axis[0] * r[..., 1] - axis[1] * r[..., 0]
    dist = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
    return max(0.0, float(dist.max())) if dist.size else 0.0


def turn_from_orig(mesh: TriMesh, nodes_orig: np.ndarray, total: float, step: float, axis, origin) -> None:
    """3.8's total rotation: the original nodes turned by the total angle about the axis
    through `origin` (the unit axis used as given), centroids recomputed, the edge and normal
    vectors turned by this step's angle."""
    q_total = rotation_quaternion(total, axis)
    q_step = rotation_quaternion(step, axis)
    origin = np.asarray(origin, dtype=np.float64)
    shifted = float(origin[0] * origin[0] + origin[1] * origin[1] + origin[2] * origin[2]) > 0.0
    nodes = rotate_vectors(nodes_orig - origin if shifted else nodes_orig, q_total)
    mesh.nodes[...] = nodes + origin if shifted else nodes
    mesh.center[...] = triangle_centers(mesh.nodes)
    mesh.edge_vec[...] = rotate_vectors(mesh.edge_vec, q_step)
    mesh.edge_norm[...] = rotate_vectors(mesh.edge_norm, q_step)
    mesh.surface_norm[...] = rotate_vectors(mesh.surface_norm, q_step)


# ---- the fix ----------------------------------------------------------------------------------

from pyliggghts.engine.errors import RunError  # noqa: E402
from pyliggghts.walls.mesh_fixes import MeshSurfaceFix  # noqa: E402

STYLE = "mesh/surface/stress/servo"


@dataclass(frozen=True)
class MeshServoFix(MeshSurfaceFix):
    """A mesh/surface/stress whose mesh the servo moves (`servo`: settings and state)."""

    servo: ServoControl = field(default=None, compare=False)
    variables: Any = field(default=None, compare=False, repr=False)  # value(name), require(name, message)
    moves_mesh = True

    @property
    def mesh_id(self) -> str:
        return self.id

    def _fail(self, system, message: str):
        raise RunError(system.step, f"Fix {STYLE} (id {self.id}): {message}")

    def setup(self, system, run) -> None:
        s = self.servo
        mesh = system.meshes[self.id]
        others = [f for f in system.fixes if getattr(f, "moves_mesh", False) and f is not self
                  and getattr(f, "mesh_id", None) == self.id]
        if others:
            self._fail(system, "this fix does not allow superposition with moving mesh fixes")
        if not any(self.id in getattr(f, "meshes", ()) for f in system.fixes):
            self._fail(system, "The servo-wall requires a contact model. Therefore, it has to be used for a "
                               "fix wall/gran too.")
        super().setup(system, run)
        self.loads.reference_point = tuple(s.xcm.tolist())
        if s.target_name is not None:
            self.variables.require(s.target_name, "Variable name does not exist")
        st = system.state
        if s.ctrl == TORQUE and largest_axis_distance(mesh, s.axis, s.xcm) == 0.0:
            self._fail(system, "All mesh nodes are located at the rotation axis.")
        s.start_run(mesh, st.arrays["radius"][:st.n], system.dt)
        skin = system.neighbor.skin
        if s.vel_max >= skin / (2.0 * system.dt):
            self._fail(system, "vel_max < skin/(2.*dt) required")
        mesh.has_velocity = True

    def initial_integrate(self, system, run) -> None:
        s = self.servo
        s.move(system.meshes[self.id], system.dt)
        if s.integrate and s.ctrl == FORCE:
            self.loads.reference_point = tuple(s.xcm.tolist())

    def final_integrate(self, system, run) -> None:
        super().final_integrate(system, run)
        s = self.servo
        if not s.integrate:
            return
        set_point = None
        if s.target_name is not None:
            set_point = -self.variables.value(s.target_name)
            if set_point == 0.0:
                self._fail(system, "Set point (desired force/torque/shear) has to be != 0.0")
        measured = self.loads.total_force if s.ctrl == FORCE else self.loads.total_torque
        contacts = run.mesh_contacts.get(self.id)
        n_contacts = len(contacts.tri_index) if contacts is not None else 0
        s.control(measured, n_contacts, system.dt, set_point)
        mesh = system.meshes[self.id]
        mesh.node_velocity[...] = s.node_velocity(mesh)

    def global_vector(self):
        return [*self.loads.vector(), *self.servo.xcm.tolist()]
