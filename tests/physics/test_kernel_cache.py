"""Compile-only-what-a-scene-needs and the on-disk cache, checked in fresh processes.

Each subprocess uses its own NUMBA_CACHE_DIR (a temporary directory), so the first one
compiles cold and the second must load both kernels from that cache without compiling.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

SRC = os.path.join(os.path.dirname(__file__), "..", "..", "src")

PROBE = r"""
import json, time
t0 = time.perf_counter()
import numpy as np
from pyliggghts.config.contact import *
from pyliggghts.config.materials import MaterialTable
from pyliggghts.engine import kernels
from pyliggghts.physics import rolling
from pyliggghts.physics.models import cdt, hooke, hooke_hysteresis, sjkr, sjkr2, tangential_history, tangential_no_history

mat = MaterialTable.from_properties(1, {
    "youngsModulus": np.array([5e6]), "poissonsRatio": np.array([0.45]),
    "coefficientRestitution": np.array([[0.5]]), "coefficientFriction": np.array([[0.5]]),
    "coefficientRollingFriction": np.array([[0.05]]), "coefficientRollingViscousDamping": np.array([[0.3]]),
    "cohesionEnergyDensity": np.array([[3e5]]), "characteristicVelocity": np.array(1.0),
    "FluidViscosity": np.array([[1e-3]]), "CriticalStokes": np.array([[10.0]]),
    "MaximumRestitution": np.array([[0.9]])})
SPECS = {
    "hertz_only": ContactSpec(NormalModel.HERTZ),
    "all_options": ContactSpec(NormalModel.HOOKE, TangentialModel.HISTORY, CohesionModel.SJKR,
                               RollingModel.EPSD, viscous=True, limit_force=True, kt_to_kn_user=True,
                               tangential_reduce=True),
}
# laws that belong to sub-models or options the hertz-only scene does not have
OPTIONAL = {"cdt_pair_torque": cdt.cdt_pair_torque, "epsd_spring_torque": rolling.epsd_spring_torque,
            "sjkr_pair_area": sjkr.sjkr_pair_area, "sjkr2_pair_area": sjkr2.sjkr2_pair_area,
            "viscous_log_restitution": hooke.viscous_log_restitution, "hooke_damping": hooke.hooke_damping,
            "history_tangential_force": tangential_history.history_tangential_force,
            "no_history_tangential_force": tangential_no_history.no_history_tangential_force,
            "hysteresis_force": hooke_hysteresis.hysteresis_force}
which = __import__("sys").argv[1:]
out = {"import_s": time.perf_counter() - t0}
x = np.array([[0.0, 0.0, 0.0], [0.0019, 0.0001, 0.0]])
for name in which:
    if name.startswith("wall"):
        continue
    k = kernels.PairKernel(SPECS[name], mat)
    f = np.zeros((2, 3)); tq = np.zeros((2, 3))
    t = time.perf_counter()
    k.compute(x, np.array([[0.1, 0, 0], [0, 0, 0]]), np.zeros((2, 3)), np.array([1e-3, 1e-3]),
              np.array([1e-5, 1e-5]), np.zeros(2, np.int32), np.zeros(2, np.uint8), 2, np.array([0, 1, 1]),
              np.array([1]), np.zeros((1, k.history_size)), np.zeros(1, np.uint8), 1e-6, True, f, tq)
    stats = kernels.compute_pair_forces.stats
    out[name] = {"first_call_s": time.perf_counter() - t, "history_size": k.history_size,
                 "fx": float(f[0, 0]),
                 "compiled_laws": sorted(n for n, d in OPTIONAL.items() if d.signatures)}
if "wall_hertz_only" in which:
    w = kernels.WallKernel(SPECS["hertz_only"], mat, ("zplane", 0.0), 0)
    f = np.zeros((1, 3))
    w.compute(np.array([[0.0, 0.0, 0.0009]]), np.zeros((1, 3)), np.zeros((1, 3)), np.array([1e-3]),
              np.array([1e-5]), np.zeros(1, np.int32), np.ones(1, np.uint8), 1, np.zeros((1, w.history_size)),
              1e-6, True, f, np.zeros((1, 3)))
    out["wall_hertz_only"] = {"fz": float(f[0, 2]), "history_size": w.history_size,
                              "compiled_laws": sorted(n for n, d in OPTIONAL.items() if d.signatures)}
out["cache_hits"] = sum(kernels.compute_pair_forces.stats.cache_hits.values())
out["cache_misses"] = sum(kernels.compute_pair_forces.stats.cache_misses.values())
print(json.dumps(out))
"""


def run_probe(cache_dir, *kernels_to_build):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), PYTHONPATH=os.path.abspath(SRC))
    done = subprocess.run([sys.executable, "-c", PROBE, *kernels_to_build], env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("numba_cache")


def test_hertz_only_kernel_compiles_no_optional_laws(cache_dir):
    cold = run_probe(cache_dir, "hertz_only", "wall_hertz_only")
    assert cold["hertz_only"]["compiled_laws"] == []
    assert cold["hertz_only"]["history_size"] == 0
    assert cold["wall_hertz_only"]["compiled_laws"] == [] and cold["wall_hertz_only"]["history_size"] == 0
    assert cold["wall_hertz_only"]["fz"] > 0.0
    assert cold["cache_misses"] >= 1 and cold["cache_hits"] == 0
    # the same probe does see the optional laws when the scene asks for them
    cold_all = run_probe(cache_dir, "all_options")
    assert set(cold_all["all_options"]["compiled_laws"]) == {
        "epsd_spring_torque", "sjkr_pair_area", "viscous_log_restitution", "hooke_damping",
        "history_tangential_force"}
    assert cold_all["all_options"]["history_size"] == 6


def test_second_process_loads_kernels_from_disk_cache(cache_dir):
    warm = run_probe(cache_dir, "hertz_only", "all_options")
    assert warm["cache_hits"] == 2 and warm["cache_misses"] == 0
    # nothing was compiled: loading skips typing, so no law got a signature in this process
    assert warm["hertz_only"]["compiled_laws"] == [] and warm["all_options"]["compiled_laws"] == []
    assert warm["hertz_only"]["fx"] < 0.0  # and the loaded kernel computes the repulsion
