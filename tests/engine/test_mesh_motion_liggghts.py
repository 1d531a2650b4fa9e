"""Mesh kinematics against Debian's `liggghts`, bit for bit, without any contact.

3.8 prints mesh nodes only with %g (dump mesh/stl), but `dump mesh/stl ... region R` writes a
triangle only when its centroid lies in R. A region block of zero size at the centroid
pyliggghts computed selects the triangle exactly when 3.8's centroid is the same double; the
centroid of a rotated mesh is recomputed from its nodes every step, that of a translated one
is carried along, so this checks the node arithmetic of every mover and import keyword.
The spheres-on-moving-mesh cases of reference_outputs/mesh_* check the contact side.
"""

from __future__ import annotations

import io
import shutil
import subprocess

import numpy as np
import pytest

from pyliggghts.api import Simulation

pytestmark = [pytest.mark.liggghts, pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs liggghts")]

STL = """solid t
  facet normal 0 0 1
    outer loop
      vertex 0.1 0.2 0.05
      vertex 0.7 0.15 0.1
      vertex 0.3 0.8 -0.05
    endloop
  endfacet
  facet normal 0 0 1
    outer loop
      vertex 0.7 0.15 0.1
      vertex 0.9 0.75 0.0
      vertex 0.3 0.8 -0.05
    endloop
  endfacet
endsolid t
"""
HEAD = """atom_style granular
atom_modify map array sort 0 0.0
boundary m m m
newton off
communicate single vel yes
units si
region reg block -3 3 -3 3 -3 3 units box
create_box 1 reg
neighbor 0.01 bin
neigh_modify delay 0
timestep 0.001
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.9
fix m4 all property/global coefficientFriction peratomtypepair 1 0.05
pair_style gran model hertz tangential history
pair_coeff * *
"""
CASES = {
    "linear": ("", "fix mv all move/mesh mesh cad linear 0.3 -0.2 0.1\nrun 400\n"),
    "rotate": ("", "fix mv all move/mesh mesh cad rotate origin 0.2 0.1 0 axis 0.1 0.2 1 period 0.7\nrun 400\n"),
    "wiggle": ("", "fix mv all move/mesh mesh cad wiggle amplitude 0.1 0.2 -0.1 period 0.3\nrun 400\n"),
    "wiggle_two_runs": ("", "fix mv all move/mesh mesh cad wiggle amplitude 0.1 0.2 -0.1 period 0.3\n"
                            "run 200\nrun 200\n"),
    "linear_then_rotate": ("", "fix a all move/mesh mesh cad linear 1 0 0\n"
                               "fix b all move/mesh mesh cad rotate origin 0 0 0 axis 0 0 1 period 1\nrun 400\n"),
    "rotate_then_linear": ("", "fix b all move/mesh mesh cad rotate origin 0 0 0 axis 0 0 1 period 1\n"
                               "fix a all move/mesh mesh cad linear 1 0 0\nrun 400\n"),
    "rotate_then_rotate": ("", "fix a all move/mesh mesh cad rotate origin 0 0 0 axis 0 0 1 period 2.0\n"
                               "fix b all move/mesh mesh cad rotate origin 0.5 0 0 axis 0 0 1 period 0.5\nrun 500\n"),
    "linear_then_riggle": ("", "fix a all move/mesh mesh cad linear 1 0 0\nfix b all move/mesh mesh cad riggle "
                               "origin 0 0 0 axis 0 0 1 period 0.5 amplitude 30\nrun 400\n"),
    "viblin_vibrot": ("", "fix a all move/mesh mesh cad viblin axis 1 1 0 order 2 amplitude 0.1 0.05 phase 0 0.3 "
                          "period 0.5 0.2\nfix b all move/mesh mesh cad vibrot origin 0.1 0 0 axis 0 1 1 order 1 "
                          "amplitude 0.4 phase 0.2 period 0.5\nrun 400\n"),
    "variables": ("", "variable vx equal 0.5*time\nvariable vy equal 0.1\nvariable vz equal -0.2\n"
                      "variable w equal 2+time\nfix a all move/mesh mesh cad linear/variable v_vx v_vy v_vz\n"
                      "fix b all move/mesh mesh cad rotate/variable origin 0.1 0 0 axis 0 0 1 omega v_w\nrun 400\n"),
    "unfix_then_rotate": ("", "fix a all move/mesh mesh cad linear 1 0 0\nrun 200\nunfix a\n"
                              "fix b all move/mesh mesh cad rotate origin 0 0 0 axis 0 0 1 period 1\nrun 200\n"),
    "import_move_scale_rotate": (" move 0.1 0.2 0.3 scale 2 rotate axis 1 0 1 angle 30", "run 10\n"),
    "import_rotate_scale_move": (" rotate axis 1 0 1 angle 30 scale 2 move 0.1 0.2 0.3", "run 10\n"),
}


def mesh_line(keywords: str) -> str:
    return f"fix cad all mesh/surface file tri.stl type 1{keywords}\n"


def our_centroids(tmp_path, keywords: str, body: str):
    (tmp_path / "tri.stl").write_text(STL)
    sim = Simulation(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    sim.commands(HEAD + mesh_line(keywords) + body)
    return sim.system.step, sim.system.meshes["cad"].center.copy()


def selected_by_liggghts(tmp_path, keywords: str, body: str, step: int, centroids) -> list[int]:
    """How many facets each zero-size region at a centroid selects in 3.8's dump at `step`."""
    lines = [HEAD, mesh_line(keywords)]
    for t, c in enumerate(centroids):
        c = ["%.17g" % x for x in c]
        lines.append(f"region r{t} block {c[0]} {c[0]} {c[1]} {c[1]} {c[2]} {c[2]} units box\n")
        lines.append(f"dump d{t} all mesh/stl {step} d{t}_*.stl cad region r{t}\n")
    (tmp_path / "in.centroids").write_text("".join(lines) + body)
    proc = subprocess.run(["liggghts", "-in", "in.centroids"], cwd=tmp_path, capture_output=True, text=True,
                          errors="replace", timeout=300)
    assert "ERROR" not in proc.stdout, proc.stdout[-2000:]
    return [(tmp_path / f"d{t}_{step}.stl").read_text().count("facet normal") for t in range(len(centroids))]


@pytest.mark.parametrize("name", CASES)
def test_centroids_are_the_binarys_doubles(name, tmp_path):
    keywords, body = CASES[name]
    step, centroids = our_centroids(tmp_path, keywords, body)
    assert selected_by_liggghts(tmp_path, keywords, body, step, centroids) == [1] * len(centroids)


def test_one_ulp_off_selects_nothing(tmp_path):
    keywords, body = CASES["rotate"]
    step, centroids = our_centroids(tmp_path, keywords, body)
    off = np.nextafter(centroids, np.inf)
    assert selected_by_liggghts(tmp_path, keywords, body, step, off) == [0] * len(centroids)
