"""bench/sweep_restitution.py: a restitution sweep from Python compiles kernels once."""

import importlib.util
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def load_sweep():
    spec = importlib.util.spec_from_file_location("sweep_restitution", ROOT / "bench" / "sweep_restitution.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_sweep_reuses_the_compiled_kernels():
    sweep = load_sweep()
    rows = sweep.sweep([0.3, 0.6, 0.9], steps=400)
    assert [r["e"] for r in rows] == [0.3, 0.6, 0.9]
    assert [r["compiled"] for r in rows[1:]] == [0, 0]
    assert sweep.compiled_specialisations() > 0  # the counter sees the engine's dispatchers
    heights = np.array([r["height"] for r in rows])
    assert ((heights > 0.003) & (heights < 0.08)).all()
    assert len({r["ke"] for r in rows}) == 3  # the restitution changes the result (bottom layer bounced)
