"""The generated kernel selector: an undeclared model code is refused when the kernel compiles."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from pyliggghts.config.contact import ContactSpec, option_keywords
from pyliggghts.engine import kernels
from pyliggghts.engine.plan import ID_BITS, encode

from .common import materials


def two_touching_spheres(kernel):
    f = np.zeros((2, 3))
    tq = np.zeros((2, 3))
    kernel.compute(np.array([[0.0, 0.0, 0.0], [0.0019, 0.0, 0.0]]), np.zeros((2, 3)), np.zeros((2, 3)),
                   np.array([1e-3, 1e-3]), np.array([1e-5, 1e-5]), np.zeros(2, np.int32), np.zeros(2, np.uint8), 2,
                   np.array([0, 1, 1]), np.array([1]), np.zeros((1, kernel.history_size)), np.zeros(1, np.uint8),
                   1e-6, True, f, tq)
    return f


def test_unknown_normal_model_code_is_a_typing_error_not_another_model():
    kernel = kernels.PairKernel(ContactSpec("hertz"), materials())
    assert two_touching_spheres(kernel)[0, 0] < 0.0  # the declared code compiles and repels
    unknown = encode(ContactSpec("hooke")) | (62 << (3 * ID_BITS + len(option_keywords())))
    kernel._literals = (unknown,)
    kernel._entries = {}
    with pytest.raises(numba.errors.TypingError, match="unknown contact model code .*no normal sub-model has the id 62"):
        two_touching_spheres(kernel)


def test_unknown_rolling_model_code_in_a_wall_kernel_is_a_typing_error():
    kernel = kernels.WallKernel(ContactSpec("hertz"), materials(), ("zplane", 0.0), 0)
    kernel._literals = (encode(ContactSpec("hertz")) | (17 << len(option_keywords())), kernel.geometry_kind)
    with pytest.raises(numba.errors.TypingError, match="no rolling sub-model has the id 17"):
        kernel.compute(np.array([[0.0, 0.0, 0.0009]]), np.zeros((1, 3)), np.zeros((1, 3)), np.array([1e-3]),
                       np.array([1e-5]), np.zeros(1, np.int32), np.ones(1, np.uint8), 1, np.zeros((1, 0)), 1e-6, True,
                       np.zeros((1, 3)), np.zeros((1, 3)))
