"""Value-by-value comparison with Debian's liggghts 3.8 (bit-identical is the target).

Each case (tests/physics/liggghts_cases.py) runs the real program on a generated deck
and our kernels through the test driver; every dumped x, v, f, ω, τ must agree to
1e-12 normalised difference (in practice they are equal). A default subset keeps the
suite fast; PYLIGGGHTS_ALL_CASES=1 runs every case.
"""

from __future__ import annotations

import os
import shutil

import pytest

from .liggghts_cases import CASES, normalised_difference

DEFAULT = ["hertz_history", "hooke_viscous", "hertz_sjkr_treduce", "hertz_epsd", "wall_hertz", "wall_hooke_cdt",
           "wall_sjkr2", "cylinder_inside", "cylinder_outside_y", "wall_shear", "wall_initial_overlap_epsd",
           "cylinder_spin_x", "cylinder_spin_z"]
SELECTED = list(CASES) if os.environ.get("PYLIGGGHTS_ALL_CASES") else DEFAULT


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs Debian's liggghts binary")
@pytest.mark.parametrize("name", SELECTED)
def test_dumps_match_liggghts(name, tmp_path):
    case = CASES[name]
    reference = case.reference(str(tmp_path))
    ours = case.simulate()
    assert case.contact_frames > 10  # the scenario really exercises the contact law
    assert normalised_difference(ours, reference) <= 1e-12, f"{name}: differs from liggghts"


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs Debian's liggghts binary")
def test_comparison_detects_a_wrong_option(tmp_path):
    """Negative control: our run with `tangential_damping off` against LIGGGHTS's run with
    it on must differ, so a zero difference above really means agreement."""
    reference = CASES["hertz_history"].reference(str(tmp_path))
    wrong = CASES["hertz_tdamp_off"].simulate()
    assert normalised_difference(wrong, reference) > 1e-6
