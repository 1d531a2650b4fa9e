"""`-mode fast`: fastmath twins of the contact kernels, never the default, kept apart from the
exact ones (engine/kernels.fast_kernels, physics/jit.fast_twin).

- the twins are separate dispatchers with fastmath on and their own cache names, and every
  exact dispatcher they are made from sets fastmath=False explicitly (so it cannot inherit a
  fast caller's flag);
- on a dense lattice of touching spheres (hertz + tangential history) the fast pair kernel's
  forces and torques agree with the exact kernel's to 1e-12 relative, and compiling and running
  it leaves the exact kernel's results unchanged bit for bit;
- a deck run with PYLIGGGHTS_MODE=fast says so in its log and moves the particles by no more
  than 1e-12 of a diameter over 300 steps; the CLI's -mode sets the variable and refuses
  other values.
"""

from __future__ import annotations

import io

import numpy as np
import pytest

from pyliggghts.config.contact import ContactSpec, NormalModel, TangentialModel
from pyliggghts.engine import kernels
from pyliggghts.engine.system import MODE_VARIABLE, fast_mode
from pyliggghts.interp.interpreter import run_text
from pyliggghts.physics import geometry
from pyliggghts.physics.jit import FAST_SUFFIX
from pyliggghts.tools.cli import UsageError, parse_args

from engine_helpers import materials

SPEC = ContactSpec(NormalModel.HERTZ, TangentialModel.HISTORY)


def _lattice(n: int = 5, diameter: float = 0.002):
    """n³ spheres at 0.99 diameter spacing (each overlaps its lattice neighbours), random
    velocities and spins; the half list of lattice neighbours."""
    rng = np.random.default_rng(3)
    idx = np.arange(n)
    grid = np.stack(np.meshgrid(idx, idx, idx, indexing="ij"), -1).reshape(-1, 3)
    count = len(grid)
    first = np.zeros(count + 1, np.int64)
    neighbors = []
    for i, g in enumerate(grid):
        for axis in range(3):
            if g[axis] + 1 < n:
                h = g.copy()
                h[axis] += 1
                neighbors.append((h[0] * n + h[1]) * n + h[2])
        first[i + 1] = len(neighbors)
    return dict(x=grid * (0.99 * diameter), v=rng.normal(0.0, 0.1, (count, 3)),
                omega=rng.normal(0.0, 10.0, (count, 3)), radius=np.full(count, 0.5 * diameter),
                rmass=np.full(count, 2500.0 * np.pi / 6 * diameter**3), type_=np.zeros(count, np.int32),
                frozen=np.zeros(count, np.uint8), nlocal=count, first=first,
                neighbors=np.array(neighbors, np.int64))


def _forces(kernel, scene, steps: int = 3):
    m = len(scene["neighbors"])
    history = np.zeros((m, kernel.history_size))
    touch = np.zeros(m, np.uint8)
    f = np.zeros_like(scene["x"])
    torque = np.zeros_like(scene["x"])
    args = [scene[k] for k in ("x", "v", "omega", "radius", "rmass", "type_", "frozen", "nlocal", "first",
                               "neighbors")]
    for _ in range(steps):  # later calls use the shear history of earlier ones
        f[:] = 0.0
        torque[:] = 0.0
        kernel.compute(*args, history, touch, 1e-6, True, f, torque)
    return f, torque, history


def test_fast_kernels_are_fastmath_twins_with_their_own_cache_names():
    fast = kernels.fast_kernels()
    assert set(fast) == {"compute_pair_forces", "compute_pair_forces_threaded", "compute_wall_forces",
                         "compute_wall_forces_threaded"}
    for name, twin in fast.items():
        exact = getattr(kernels, name)
        assert twin is not exact
        assert twin.py_func.__qualname__ == name + FAST_SUFFIX
        assert twin.targetoptions["fastmath"] is True and exact.targetoptions["fastmath"] is False
        assert type(twin._cache).__name__ == "FunctionCache"  # cached on disk, under its own name
    assert geometry.pair_effective_mass.targetoptions["fastmath"] is False
    assert kernels.PairKernel(SPEC, materials()).fast is False  # never the default


def test_fast_pair_forces_agree_with_exact_and_leave_exact_untouched():
    scene = _lattice()
    exact = kernels.PairKernel(SPEC, materials())
    f0, t0, h0 = _forces(exact, scene)
    f1, t1, h1 = _forces(kernels.PairKernel(SPEC, materials(), fast=True), scene)
    scale_f, scale_t = np.abs(f0).max(), np.abs(t0).max()
    assert scale_f > 1e-3 and scale_t > 1e-8  # the lattice really is in contact, and spinning
    assert np.abs(f1 - f0).max() <= 1e-12 * scale_f
    assert np.abs(t1 - t0).max() <= 1e-12 * scale_t
    assert np.abs(h1 - h0).max() <= 1e-12 * np.abs(h0).max()
    f2, t2, h2 = _forces(kernels.PairKernel(SPEC, materials()), scene)
    assert np.array_equal(f2, f0) and np.array_equal(t2, t0) and np.array_equal(h2, h0)


TWO_SPHERES = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_box 1 box
create_atoms 1 single -0.0011 0.0 0.0 units box
create_atoms 1 single 0.0011 0.0001 0.0 units box
set group all density 2500 diameter 0.002
velocity all set 0.0 0.0 0.0 units box
set atom 1 vx 0.3 vy 0.05
set atom 2 vx -0.3
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-6
fix integr all nve/sphere
run 300
"""


def _final_positions(monkeypatch, mode: str):
    monkeypatch.setenv(MODE_VARIABLE, mode)
    screen = io.StringIO()
    sim = run_text(TWO_SPHERES, log_file=None, screen=screen)
    state = sim.system.state
    return state.x[np.argsort(state.tag)].copy(), screen.getvalue()


def test_fast_mode_run_is_announced_and_close_to_exact(monkeypatch):
    x_exact, text_exact = _final_positions(monkeypatch, "exact")
    x_fast, text_fast = _final_positions(monkeypatch, "fast")
    assert fast_mode()
    assert "-mode fast" in text_fast and "-mode fast" not in text_exact
    assert np.abs(x_exact[1, 0] - x_exact[0, 0]) < 0.0022  # they did collide and rebound
    assert np.abs(x_fast - x_exact).max() <= 1e-12 * 0.002


def test_cli_mode_option():
    assert parse_args(["-mode", "fast", "in.deck"]).mode == "fast"
    assert parse_args(["in.deck"]).mode is None
    with pytest.raises(UsageError, match="-mode takes exact or fast"):
        parse_args(["-mode", "fastest", "in.deck"])
