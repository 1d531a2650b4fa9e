"""compare_dumps / compare_logs on constructed dumps with known differences."""

from __future__ import annotations

import json
import math
import pathlib

import numpy as np
import pytest

from pyliggghts.tools.compare import compare_dumps, compare_logs, value_differences
from pyliggghts.io.dump import DumpFrame, ThermoRun, read_dump

REFS = pathlib.Path(__file__).resolve().parents[2] / "reference_outputs"
COLS = ("id", "type", "x", "vx")


def frame(step, rows):
    data = np.array(rows, dtype=np.float64).reshape(-1, len(COLS))
    return DumpFrame(step, len(data), np.zeros((3, 2)), "ff ff ff", COLS, data)


def base():
    """3 frames of 3 atoms; x ~ 1e-2, vx ~ 1."""
    return [frame(s, [(1, 1, 0.01 + s * 1e-5, 1.0), (2, 1, -0.02, -0.5), (3, 2, 0.005, 0.25 - s * 0.01)])
            for s in (0, 100, 200)]


def test_identical_inputs_are_bit_identical_and_pass():
    r = compare_dumps(base(), base())
    assert r.ok and r.max_norm() == 0.0
    assert all(c.n_identical == c.n_values == 9 for c in r.columns)
    assert [c.column for c in r.columns] == ["type", "x", "vx"]      # id is the key, not a value
    assert "bit-identical" in r.table()


def test_known_perturbation_gives_exact_abs_and_normalised_difference():
    b = base()
    d = b[1].data.copy()
    d[2, 3] += 1e-9           # atom 3, vx at step 100 (0.24 + 1e-9)
    b[1] = frame(100, d)
    r = compare_dumps(base(), b, rtol=1e-12)
    vx = next(c for c in r.columns if c.column == "vx")
    assert vx.max_abs == pytest.approx(1e-9, rel=1e-6)
    # scale = largest |vx| in that frame = 1.0, so norm = 1e-9 / 1.0
    assert vx.max_norm == pytest.approx(1e-9, rel=1e-6)
    assert (vx.worst_step, vx.worst_id) == (100, 3)
    assert vx.n_identical == 8 and vx.n_exceeded == 1
    assert r.first_exceeded == (100, ["vx"])
    assert not r.ok
    # the other columns stay bit-identical
    assert next(c for c in r.columns if c.column == "x").n_identical == 9
    # a looser tolerance accepts it
    assert compare_dumps(base(), b, rtol=1e-8).ok
    assert compare_dumps(base(), b, rtol=0.0, atol=2e-9).ok


def test_reordered_atoms_match_by_id():
    b = [frame(f.timestep, f.data[::-1]) for f in base()]
    r = compare_dumps(base(), b)
    assert r.ok and r.max_norm() == 0.0


def test_missing_atom_is_reported_with_step_and_id():
    b = base()
    b[2] = frame(200, b[2].data[[0, 2]])     # atom 2 gone at step 200
    r = compare_dumps(base(), b)
    assert not r.ok
    assert r.missing_atoms == [(200, 2, "b")]
    assert r.first_bad_frame == 200
    assert r.max_norm() == 0.0               # what is present still agrees
    assert any("1 atoms missing, first: step 200 id 2 not in B" in s for s in r.failures())


def test_missing_frame_is_reported():
    r = compare_dumps(base(), base()[:2])
    assert not r.ok
    assert r.frames_only_in_a == [200] and r.frames_only_in_b == []
    assert len(r.frames) == 2
    assert "steps only in A" in r.table()


def test_normalised_difference_uses_the_column_scale_of_the_frame():
    # a near-zero value differing by 1e-12 is judged against the frame's largest |value| (2.0)
    diff, norm, ident, denom = value_differences(np.array([1e-15, 2.0]), np.array([1e-15 + 1e-12, 2.0]), 2.0)
    assert norm[0] == pytest.approx(1e-12 / 2.0, rel=1e-3)
    assert ident.tolist() == [False, True]


def test_nan_handling_and_signed_zero():
    diff, norm, ident, _ = value_differences(np.array([np.nan, np.nan, 0.0, 1.0]),
                                             np.array([np.nan, 1.0, -0.0, 1.0]), 1.0)
    assert norm[0] == 0.0 and ident[0]
    assert math.isinf(norm[1])
    assert norm[2] == 0.0 and not ident[2]        # -0 equals 0 but is not the same bits
    assert ident[3]


def test_json_report_is_valid_and_complete():
    b = base()
    b[2] = frame(200, b[2].data[[0, 2]])
    d = b[1].data.copy()
    d[0, 2] = np.nan
    b[1] = frame(100, d)
    doc = json.loads(compare_dumps(base(), b).to_json())
    assert doc["ok"] is False
    assert doc["missing_atoms"] == [[200, 2, "b"]]
    x = next(c for c in doc["columns"] if c["column"] == "x")
    assert x["max_norm"] == "inf" and x["first_exceeded_step"] == 100
    assert doc["first_exceeded"] == [100, ["x"]]


def test_real_references_two_runs_pre_no_vs_pre_yes_differ_after_the_split():
    """The second `run` with pre yes recomputes forces from full-step velocities (spec 5.3)."""
    r = compare_dumps(REFS / "two_runs_pre_no" / "dump.two_runs_pre_no",
                      REFS / "two_runs_pre_yes" / "dump.two_runs_pre_yes")
    assert not r.ok
    assert r.first_exceeded[0] == 1400        # identical up to the split at step 1300
    assert 1e-7 < r.max_norm() < 1e-4


def test_compare_logs_thermo_tables():
    a = [ThermoRun(("Step", "Atoms", "KinEng"), np.array([[0, 2, 1.0], [1000, 2, 0.5]]))]
    b = [ThermoRun(("Step", "Atoms", "KinEng"), np.array([[0, 2, 1.0], [1000, 2, 0.5000001]]))]
    r = compare_logs(a, b, rtol=1e-8)
    assert not r.ok and r.first_exceeded == (1, ["KinEng"])
    ke = next(c for c in r.columns if c.column == "KinEng")
    assert ke.worst_id == 1000 and ke.max_norm == pytest.approx(1e-7, rel=1e-6)
    assert compare_logs(a, b, rtol=1e-6).ok
    # a missing thermo row and a missing run
    c = [ThermoRun(("Step", "Atoms", "KinEng"), np.array([[0, 2, 1.0]])), a[0]]
    r = compare_logs(a, c, rtol=1e-6)
    assert not r.ok and r.frames_only_in_b == [1]
    assert r.missing_atoms == [(1, 1000, "b")]


def test_compare_logs_of_the_real_program():
    log = REFS / "many_periodic" / "log.liggghts"
    assert compare_logs(log, log).ok


def test_compare_logs_checks_the_run_counters(tmp_path):
    """Neighbour-build counts after each run are compared exactly (a rebuild-trigger check)."""
    ref = (REFS / "two_runs_pre_no" / "log.liggghts").read_text()
    ours = tmp_path / "log.liggghts"
    ours.write_text(ref.replace("Neighbor list builds = 1", "Neighbor list builds = 3"))
    r = compare_logs(REFS / "two_runs_pre_no" / "log.liggghts", ours)
    assert r.max_norm() == 0.0 and not r.ok
    assert r.summary_mismatches == [(2, "neighbor_builds", 1, 3)]
    assert "run 2: neighbor builds 1 in A, 3 in B" in r.table()


def test_empty_frames_and_atoms_lost_in_both_inputs_compare_equal(tmp_path):
    text = ("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
            "ITEM: ATOMS id type x vx \n"
            "ITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
            "ITEM: ATOMS id type x vx \n7 1 0.5 -1.0 \n")
    (tmp_path / "a").write_text(text)
    frames = read_dump(tmp_path / "a")
    assert frames[0].natoms == 0 and frames[0].data.shape == (0, 4)
    r = compare_dumps(tmp_path / "a", tmp_path / "a")
    assert r.ok and [f.n_matched for f in r.frames] == [0, 1]
