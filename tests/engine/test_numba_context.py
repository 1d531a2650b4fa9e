"""numba's tables are loaded without scipy.linalg and cffi, and BLAS code still compiles afterwards."""

from __future__ import annotations

import subprocess
import sys

SCRIPT = """
import sys
from pyliggghts.engine.numba_context import load_numba_context
load_numba_context()
print('scipy.linalg' in sys.modules, 'cffi' in sys.modules)
import numpy as np
from numba import njit
dot = njit(lambda a, b: np.dot(a, b))
print(dot(np.arange(3.0), np.arange(3.0)), 'scipy.linalg' in sys.modules)
"""


def test_the_context_loads_without_scipy_linalg_and_dot_still_compiles():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "False", "5.0", "True"]
