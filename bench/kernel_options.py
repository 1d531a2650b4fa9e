"""Cost of contact options: the pair kernel of a hertz-only scene against the same scene
with (nearly) every option switched on, plus cold and cached compile times.

    PYTHONPATH=src python bench/kernel_options.py [--n 20] [--repeat 7] [--fast]

Scene: an n×n×n cubic lattice of equal spheres at 0.99 diameter spacing (every particle
overlaps its 6 lattice neighbours; 3 contacts per particle in the half list), random
velocities and spins. The timed call is `PairKernel.compute` with history updates on.
Compile times are measured in fresh subprocesses with their own NUMBA_CACHE_DIR.
`--fast` adds each scene's `-mode fast` kernel (fastmath twins, PairKernel(fast=True)).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from pyliggghts.config.contact import CohesionModel, ContactSpec, NormalModel, RollingModel, TangentialModel
from pyliggghts.config.materials import MaterialTable

SCENES = {
    "hertz_only": ContactSpec(NormalModel.HERTZ),
    "hertz_history": ContactSpec(NormalModel.HERTZ, TangentialModel.HISTORY),
    # every option a single law can carry at once (viscous and ktToKnUser are hooke-only;
    # absolute_damping belongs to hooke/stiffness and cannot be combined with them)
    "all_options": ContactSpec(NormalModel.HOOKE, TangentialModel.HISTORY, CohesionModel.SJKR,
                               RollingModel.EPSD3, limit_force=True, kt_to_kn_user=True, viscous=True,
                               tangential_reduce=True, torsion_torque=True),
}


def materials() -> MaterialTable:
    one = lambda v: np.array([[v]])  # noqa: E731
    return MaterialTable.from_properties(1, {
        "youngsModulus": np.array([5e6]), "poissonsRatio": np.array([0.45]),
        "coefficientRestitution": one(0.5), "coefficientFriction": one(0.5),
        "coefficientRollingFriction": one(0.05), "coefficientRollingViscousDamping": one(0.3),
        "rollingStiffness": np.array(3.0), "cohesionEnergyDensity": one(3e5),
        "characteristicVelocity": np.array(1.0), "FluidViscosity": one(1e-3),
        "CriticalStokes": one(10.0), "MaximumRestitution": one(0.9),
    })


def lattice(n: int, diameter: float = 0.002, seed: int = 1):
    rng = np.random.default_rng(seed)
    spacing = 0.99 * diameter
    idx = np.arange(n)
    grid = np.stack(np.meshgrid(idx, idx, idx, indexing="ij"), -1).reshape(-1, 3)
    x = grid * spacing
    count = len(x)
    lin = lambda g: (g[:, 0] * n + g[:, 1]) * n + g[:, 2]  # noqa: E731
    first = np.zeros(count + 1, dtype=np.int64)
    neighbors = []
    for i, g in enumerate(grid):
        for axis in range(3):
            if g[axis] + 1 < n:
                h = g.copy()
                h[axis] += 1
                neighbors.append(lin(h[None])[0])
        first[i + 1] = len(neighbors)
    return dict(
        x=x, v=rng.normal(0.0, 0.1, (count, 3)), omega=rng.normal(0.0, 10.0, (count, 3)),
        radius=np.full(count, 0.5 * diameter), rmass=np.full(count, 2500.0 * np.pi / 6 * diameter**3),
        type_=np.zeros(count, np.int32), frozen=np.zeros(count, np.uint8), nlocal=count, first=first,
        neighbors=np.array(neighbors, dtype=np.int64),
    )


def time_scene(name: str, scene: dict, repeat: int, calls: int, fast: bool = False) -> dict:
    from pyliggghts.engine.kernels import PairKernel

    kernel = PairKernel(SCENES[name], materials(), **({"fast": True} if fast else {}))
    m = len(scene["neighbors"])
    history = np.zeros((m, kernel.history_size))
    touch = np.zeros(m, np.uint8)
    f = np.zeros_like(scene["x"])
    torque = np.zeros_like(scene["x"])
    args = [scene[k] for k in ("x", "v", "omega", "radius", "rmass", "type_", "frozen", "nlocal", "first",
                               "neighbors")]
    kernel.compute(*args, history, touch, 1e-6, True, f, torque)  # compile or load
    samples = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(calls):
            f[:] = 0.0
            torque[:] = 0.0
            kernel.compute(*args, history, touch, 1e-6, True, f, torque)
        samples.append((time.perf_counter() - t) / calls)
    return {"median_s": statistics.median(samples), "min_s": min(samples), "contacts": int(touch.sum()),
            "history_size": kernel.history_size}


COMPILE_PROBE = r"""
import json, sys, time
t = time.perf_counter()
import numpy as np
sys.path.insert(0, %(bench)r)
import kernel_options as ko
import pyliggghts.engine.kernels  # numba import and module set-up are not compile time
scene = ko.lattice(3)
t_import = time.perf_counter() - t
t = time.perf_counter()
ko.time_scene(sys.argv[1], scene, 1, 1, fast=sys.argv[2] == "fast")
print(json.dumps({"import_s": t_import, "first_call_s": time.perf_counter() - t}))
"""


def compile_times(name: str, cache_dir: str, fast: bool = False) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    code = COMPILE_PROBE % {"bench": os.path.dirname(os.path.abspath(__file__))}
    out = {}
    for label in ("cold", "cached", "cached"):
        done = subprocess.run([sys.executable, "-c", code, name, "fast" if fast else "exact"], env=env, capture_output=True, text=True,
                              check=True)
        seconds = json.loads(done.stdout.strip().splitlines()[-1])["first_call_s"]
        out[label] = min(seconds, out.get(label, seconds))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20, help="lattice edge (n³ particles)")
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--calls", type=int, default=20)
    parser.add_argument("--no-compile", action="store_true", help="skip the compile-time subprocesses")
    parser.add_argument("--fast", action="store_true", help="also the -mode fast (fastmath) kernels")
    opts = parser.parse_args()
    scene = lattice(opts.n)
    print(f"{opts.n**3} particles, {len(scene['neighbors'])} listed pairs")
    runs = [(name, False) for name in SCENES] + ([(name, True) for name in SCENES] if opts.fast else [])
    label = lambda name, fast: name + (" fast" if fast else "")  # noqa: E731
    results = {}
    for _ in range(1 if not opts.fast else 2):  # with --fast: exact and fast alternate, twice
        for name, fast in runs:
            r = time_scene(name, scene, opts.repeat, opts.calls, fast)
            old = results.get(label(name, fast))
            results[label(name, fast)] = r if old is None or r["median_s"] < old["median_s"] else old
    base = results["hertz_only"]["median_s"]
    if not opts.no_compile:
        shared_cache = tempfile.mkdtemp(prefix="numba-bench-")
        for name, fast in runs:
            # each scene in its own fresh cache: the cold time includes the physics laws
            results[label(name, fast)].update(
                compile_times(name, tempfile.mkdtemp(prefix="numba-bench-", dir=shared_cache), fast))
    for name, r in results.items():
        line = (f"{name:19s} median {r['median_s'] * 1e3:7.3f} ms/call (min {r['min_s'] * 1e3:7.3f})"
                f"  {r['median_s'] / r['contacts'] * 1e9:6.1f} ns/contact  x{r['median_s'] / base:4.2f}"
                f"  history {r['history_size']}")
        if "cold" in r:
            line += f"  compile cold {r['cold']:5.1f} s, cached {r['cached']:5.2f} s"
        print(line)


if __name__ == "__main__":
    main()
