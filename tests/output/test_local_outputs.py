"""compute pair/gran/local, compute stress/atom and dump local: the dumps are LIGGGHTS 3.8's own
bytes, the columns satisfy the contact geometry the binary's numbers show, and the errors
point at the word (file:line:col)."""

from __future__ import annotations

import io
import math
import pathlib
import shutil

import numpy as np
import pytest

from pyliggghts.checker import analyse
from pyliggghts.io.dump import read_dump
from pyliggghts.output.local import remap_into_box

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFS = ROOT / "reference_outputs"
BASE = (ROOT / "tests" / "check" / "data" / "base.include").read_text()


@pytest.mark.parametrize("case", ["compute_pair_gran_local", "compute_pair_gran_local_keywords",
                                  "compute_stress_atom", "compute_wall_gran_local",
                                  "compute_pair_gran_local_heat"])
def test_local_and_stress_dumps_are_liggghts_bytes(case, tmp_path):
    from pyliggghts.interp.interpreter import run_file

    shutil.copytree(ROOT / "inputs" / case, tmp_path, dirs_exist_ok=True)
    run_file(f"in.{case}", cwd=str(tmp_path), log_file=None, screen=io.StringIO())
    assert (tmp_path / f"dump.{case}").read_bytes() == (REFS / case / f"dump.{case}").read_bytes()


def _frames(case: str):
    return read_dump(REFS / case / f"dump.{case}")


def test_default_columns_hold_an_image_pair_with_its_flag_and_the_remapped_partner():
    first = _frames("compute_pair_gran_local")[0]
    assert first.natoms == 6
    # atoms 8 (y = -0.0255) and 7 (y = 0.0255) touch across periodic y: the row is 8's, the
    # image of 7 is written back inside the box, the flag says periodic
    row = first.data[0]
    assert tuple(row[12:15]) == (8.0, 7.0, 1.0)
    image = 0.0255 - 0.06  # the ghost of 7, shifted by one period
    assert tuple(row[0:6]) == (0.0, -0.0255, 0.005, 0.0, image + 0.06, 0.005)
    assert row[4] != 0.0255  # remapped by adding the period back, not copied from atom 7
    # the 0.009 distance of image pair (1, 2) across x: area −π/4·(r−2R)(r)(r)(r+2R)/r² with R = 0.005
    r, radius = 0.009, 0.005
    area = -math.pi / 4 * ((r - 2 * radius) * r * r * (r + 2 * radius)) / (r * r)
    assert first.data[1, 24] == pytest.approx(area, rel=1e-12)
    assert first.data[1, 15] == pytest.approx(6.60873, rel=1e-5)  # the repulsion along +x on atom 2


def test_normal_and_tangential_force_add_up_to_the_force_along_the_centre_line():
    # columns: vel 1-6, id 7-9, force_normal 10-12, force_tangential 13-15, torque 16-18,
    # torque_normal 19-21, torque_tangential 22-24, delta 25, contactPoint 26-28 (+ index first)
    frames = _frames("compute_pair_gran_local_keywords")
    rows = np.concatenate([f.data for f in frames if f.natoms])
    assert frames[0].columns[0] == "index" and len(rows) > 20
    fn, ft = rows[:, 10:13], rows[:, 13:16]
    tn, tt, torque = rows[:, 19:22], rows[:, 22:25], rows[:, 16:19]
    assert np.abs((tn + tt) - torque).max() <= 1e-12 * np.abs(torque).max()
    # the tangential part is perpendicular to the normal part; the overlap is positive
    dots = np.einsum("ij,ij->i", fn, ft)
    assert np.abs(dots).max() <= 1e-9 * (np.linalg.norm(fn, axis=1) * np.linalg.norm(ft, axis=1)).max()
    assert (rows[:, 25] > 0).all() and (rows[:, 25] < 0.005).all()
    assert 3.0 not in rows[:, 7:9]  # atom 3 is outside the compute's group


def test_stress_is_minus_the_kinetic_term_without_contacts():
    frames = _frames("compute_stress_atom")
    for f in frames:
        # c_sk[3] = −m·vz·vz: never positive; c_s[3] includes it
        assert (f.column("c_sk[3]") <= 0).all()
    first = frames[0]
    k = list(first.ids).index(9)  # atom 9 flies alone: its stress is its kinetic term only
    assert first.column("c_s[3]")[k] == first.column("c_sk[3]")[k] == pytest.approx(
        -(2500 * math.pi / 6 * 0.01 ** 3) * 1.0 * 1.0, rel=1e-12)


def test_wall_rows_put_the_contact_point_on_the_mesh_and_split_the_force_along_its_normal():
    # columns: pos 1-6, vel 7-12, id 13-15, force 16-18, force_normal 19-21, force_tangential 22-24,
    # torque 25-27, torque_normal 28-30, torque_tangential 31-33, history 34-36, contactArea 37, delta 38
    rows = np.concatenate([f.data for f in _frames("compute_wall_gran_local") if f.natoms])
    assert len(rows) > 20 and set(rows[:, 14]) <= {1.0, 2.0, 3.0} and set(rows[:, 12]) == {0.0}
    gap = np.linalg.norm(rows[:, 3:6] - rows[:, 0:3], axis=1)  # centre to contact point = R − δ
    assert np.allclose(gap, 0.05 - rows[:, 37], rtol=0, atol=1e-15)
    assert np.allclose(rows[:, 18:21] + rows[:, 21:24], rows[:, 15:18], rtol=0, atol=1e-12)
    # contact area (R² − r²)·π = π(2Rδ − δ²)
    delta = rows[:, 37]
    assert np.allclose(rows[:, 36], math.pi * (2 * 0.05 * delta - delta * delta), rtol=1e-9, atol=0)


def test_remap_brings_an_image_back_by_whole_periods():
    x = np.array([[0.0345, 0.0, -0.0295], [-0.03, 0.03, 0.1]])
    out = remap_into_box(x, np.array([-0.03, -0.03, 0.0]), np.array([0.03, 0.03, 0.1]), (True, True, False))
    assert out[0, 0] == 0.0345 - 0.06 and out[1, 0] == -0.03 and out[1, 1] == 0.03 - 0.06
    assert out[0, 2] == -0.0295  # not periodic: kept


def _first_error(text: str, tmp_path):
    deck = tmp_path / "in.deck"
    deck.write_text(text)
    errors = analyse(deck.name, cwd=str(tmp_path)).errors
    assert errors, "expected --check to reject the deck"
    e = errors[0]
    return f"{pathlib.Path(e.span.file).name}:{e.span.line}:{e.span.column}", e.message


@pytest.mark.parametrize("lines, where, message", [
    ("compute p all pair/gran/local pos forces\n", "in.deck:22:35",
     "Compute pair/gran/local (id p): illegal/unrecognized keyword"),
    ("compute p all pair/gran/local heatFlux\n", "in.deck:22:1",
     "Compute pair/gran/local can not calculate heat flux values since no fix heat/gran/conduction not compute them"),
    ("compute p all pair/gran/local ms_id\n", "in.deck:22:31",
     "not supported yet: compute pair/gran/local keyword 'ms_id'"),
    ("compute p all pair/gran/local contactPoint\ncompute w all wall/gran/local\n", "in.deck:23:1",
     "Compute wall/gran/local requires a fix of type wall/gran using one or more mesh walls. This fix has to come "
     "before the compute in the script"),
    ("compute p all pair/gran/local\ndump d all local 5 dump.l index c_p[26]\n", "in.deck:23:33",
     "Dump local compute vector is accessed out-of-range"),
    ("compute p all pair/gran/local\ndump d all local 5 dump.l index x\n", "in.deck:23:33",
     "Invalid attribute in dump local command"),
    ("compute p all pair/gran/local\ndump d all local 5 dump.l index\n", "in.deck:23:1",
     "Dump local attributes contain no compute or fix"),
    ("compute s all stress/atom ke wall\n", "in.deck:22:30", "Illegal compute stress/atom command"),
    ("compute q all property/local ptype1 natom2\n", "in.deck:22:37",
     "Compute property/local cannot use these inputs together"),
])
def test_check_points_at_the_bad_word(lines, where, message, tmp_path):
    assert _first_error(BASE + lines + "run 10\n", tmp_path) == (where, message)


def test_check_accepts_the_local_outputs(tmp_path):
    deck = tmp_path / "in.deck"
    deck.write_text(BASE + "compute p all pair/gran/local force_normal contactPoint verbose\n"
                           "compute s all stress/atom\n"
                           "dump d all local 5 dump.l index c_p[1] c_p[6]\ndump_modify d label CONTACTS\n"
                           "dump e all custom 5 dump.s id c_s[1]\nrun 10\n")
    assert analyse(deck.name, cwd=str(tmp_path)).ok
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.deck"]


@pytest.mark.parametrize("style", ["stress/atom", "pair/gran/local"])
def test_a_liquid_bridge_deck_refuses_the_contact_outputs_at_their_line(style, tmp_path):
    # their contact pass sees touching pairs only, while a bridge also pulls pairs apart
    for f in (ROOT / "inputs" / "wet_easo").iterdir():
        shutil.copy(f, tmp_path)
    lines = (tmp_path / "in.wet_easo").read_text().splitlines()
    at = max(k for k, line in enumerate(lines) if line.startswith("pair_coeff")) + 1
    lines.insert(at, f"compute c all {style}")
    assert _first_error("\n".join(lines) + "\n", tmp_path) == (
        f"in.deck:{at + 1}:1", f"compute {style} with a liquid-bridge cohesion model is not supported yet")
