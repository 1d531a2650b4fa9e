"""particletemplate/multisphere: the Monte-Carlo mass, inertia and principal frame against the
values LIGGGHTS 3.8 gives its body (data/multisphere_templates.txt), the closed form of a
dumbbell, the Jacobi solver, and the errors of bad templates."""

import math

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.insert import Distribution
from pyliggghts.insert.multisphere_template import MultisphereTemplate, compute_shape
from pyliggghts.insert.random import ParkMiller
from pyliggghts.physics import rigid_body

from deckutil import DATA, command_from_line

STONE = ("fix pts1 all particletemplate/multisphere 15485863 atom_type 1 density constant 2500 nspheres 50 "
         f"ntry 100000 spheres file {DATA / 'stone1.multisphere'} scale 0.001 type 1")
DUMBBELL = ("fix pts1 all particletemplate/multisphere 15485863 atom_type 1 density constant 2500 nspheres 2 "
            "ntry 100000 spheres 0.001 0.002 -0.0005 0.002 0.0045 0.0025 0.0005 0.0015 type 1")


def reference(name):
    for line in (DATA / "multisphere_templates.txt").read_text().splitlines():
        if line.startswith(name + " "):
            return [float(w) for w in line.split()[1:]]
    raise KeyError(name)


def body_values(t: MultisphereTemplate):
    s = t.shape
    q = np.zeros(4)
    rigid_body.exyz_to_q(s.ex, s.ey, s.ez, q)
    return [s.mass, *s.inertia, *s.ex, *s.ey, *s.ez, *s.xcm_to_xbound, s.r_bound, *q]


@pytest.mark.parametrize("name,line", [("stone", STONE), ("dumbbell", DUMBBELL)])
def test_template_body_is_bit_identical_to_liggghts(name, line):
    t = MultisphereTemplate.from_command(command_from_line(line))
    assert body_values(t) == reference(name)


def test_stone_log_summary_matches_liggghts_log():
    # the same deck's summary as 3.8 wrote it to log.liggghts
    t = MultisphereTemplate.from_command(command_from_line(STONE))
    lines = t.log_lines()
    assert lines[1] == ("   mass = 4.595247e-02, radius of bounding sphere = 2.864948e-02, "
                        "radius of equivalent sphere = 1.637169e-02")
    assert lines[4] == "   Principal moments of inertia_: 3.947139e-06, 9.520270e-06, 7.327829e-06"
    assert lines[9] == "     Inertia tensor: -3.000336e-07, 9.364332e-06, 5.806810e-07"


def test_dumbbell_inertia_against_closed_form():
    """The Monte-Carlo tensor of two disjoint spheres against I = Σ 2/5·m r² + μ d² (across the
    line of centres). 3.8 averages I_yz with the already averaged I_xz (symmetrise), which
    splits the two equal moments; the plain average of the same sums reproduces the closed form."""
    from pyliggghts.insert import multisphere_kernels as mk
    from pyliggghts.insert.multisphere_template import box_measure

    r1, r2, rho, ntry = 0.002, 0.0015, 2500.0, 400000
    c1, c2 = np.array([0.001, 0.002, -0.0005]), np.array([0.0045, 0.0025, 0.0005])
    shape = compute_shape(np.array([c1, c2]), np.array([r1, r2]), rho, ntry, ParkMiller(15485863))
    m1, m2 = rho * 4.0 / 3.0 * math.pi * r1 ** 3, rho * 4.0 / 3.0 * math.pi * r2 ** 3
    d = np.linalg.norm(c2 - c1)
    axial = 0.4 * (m1 * r1 ** 2 + m2 * r2 ** 2)
    across = axial + m1 * m2 / (m1 + m2) * d ** 2
    assert shape.mass == pytest.approx(m1 + m2, rel=5e-3)
    centre = (m1 * shape.x_sphere[0] + m2 * shape.x_sphere[1]) / (m1 + m2)
    assert np.abs(centre).max() < 2e-3 * d

    sums, _ = mk.inertia_sums(np.int64(12345701), shape.x_sphere, shape.radius, shape.box_lo, shape.box_hi, ntry)
    tensor = sums * box_measure(rho / ntry, shape.box_lo, shape.box_hi)
    tensor = 0.5 * (tensor + tensor.T)
    values, vectors = np.linalg.eigh(tensor)
    assert values == pytest.approx([axial, across, across], rel=1e-2)
    assert abs(abs(vectors[:, 0] @ (c2 - c1)) / d - 1.0) < 1e-3
    # 3.8's moments: its averaging splits the two across moments by > 10 %
    moments = np.sort(shape.inertia)
    assert moments[2] / moments[1] > 1.1


def test_jacobi_diagonalises_and_keeps_the_lower_triangle():
    a = np.array([[4.0, -1.0, 0.5], [-1.0, 3.0, 0.25], [0.5, 0.25, 2.0]])
    m = a.copy()
    values, vectors = np.zeros(3), np.zeros((3, 3))
    assert rigid_body.jacobi(m, values, vectors) == 0
    assert np.allclose(a @ vectors, vectors * values, atol=1e-14)
    assert np.allclose(np.sort(values), np.linalg.eigvalsh(a), atol=1e-14)
    assert m[1, 0] == a[1, 0] and m[2, 1] == a[2, 1] and m[0, 0] == a[0, 0]


def test_given_mass_and_inertia_use_density():
    t = MultisphereTemplate.from_command(command_from_line(
        "fix pts1 all particletemplate/multisphere 15485863 atom_type 1 density constant 2000 nspheres 2 ntry 1000 "
        "spheres -0.001 0 0 0.0012 0.001 0 0 0.0012 type 1 mass 2e-5 inertia_tensor 1e-11 0 0 2e-11 0 2e-11 "
        "use_density"))
    assert t.expected_mass() == 2e-5
    assert t.expected_volume() == 2e-5 / 2000.0
    assert list(t.shape.inertia) == [1e-11, 2e-11, 2e-11]
    assert t.shape.displace[0].tolist() == [-0.001, 0.0, 0.0]


def test_distribution_takes_a_clump_template():
    t = MultisphereTemplate.from_command(command_from_line(DUMBBELL))
    d = Distribution.from_command(command_from_line(
        "fix pdd1 all particledistribution/discrete 15485867 1 pts1 1.0"), {"pts1": t})
    assert d.has_clumps and d.max_radius == t.shape.r_bound


@pytest.mark.parametrize("tail,message", [
    ("nspheres 1 ntry 100000 spheres 0 0 0 1 type 1", "illegal number of spheres"),
    ("nspheres 2 ntry 100 spheres 0 0 0 1 1 0 0 1 type 1", "ntry is too low"),
    ("nspheres 2 ntry 100000 spheres 0 0 0 1 1 0 0 -1 type 1", "radius must be > 0"),
    ("nspheres 2 ntry 100000 spheres 0 0 0 1 1 0 0 1", "have to provide a type >=1"),
    ("nspheres 2 ntry 100000 spheres 0 0 0 1 1 0 0 1 type 1 mass 1", "both 'mass' and 'inertia_tensor'"),
    ("nspheres 2 ntry 100000 type 1", "need to define spheres"),
    ("nspheres 2 ntry 100000 spheres 0 0 0 1 1 0 0 1 type 1 colour red", "unknown keyword 'colour'"),
    ("nspheres 3 ntry 100000 spheres file nowhere.txt scale 1 type 1", "cannot read clump file"),
])
def test_bad_templates_are_refused_at_the_word(tail, message):
    line = "fix pts1 all particletemplate/multisphere 15485863 atom_type 1 density constant 2500 " + tail
    with pytest.raises(DeckError) as err:
        MultisphereTemplate.from_command(command_from_line(line))
    assert message in str(err.value)


def test_insert_stream_takes_clumps_with_constant_velocity_only():
    from pyliggghts.geometry.mesh import TriMesh
    from pyliggghts.insert.stream import InsertStream

    t = MultisphereTemplate.from_command(command_from_line(DUMBBELL))
    d = Distribution.from_command(command_from_line(
        "fix pdd1 all particledistribution/discrete 15485867 1 pts1 1.0"), {"pts1": t})
    square = np.array([[[-0.1, -0.1, 0.15], [0.1, -0.1, 0.15], [0.1, 0.1, 0.15]],
                       [[-0.1, -0.1, 0.15], [0.1, 0.1, 0.15], [-0.1, 0.1, 0.15]]])
    face = {"face": TriMesh(square, np.array([2, 9]))}
    head = "fix ins all insert/stream seed 32452843 distributiontemplate pdd1 nparticles 6 particlerate 100 "
    tail = " insert_every 1000 insertion_face face"

    def build(middle):
        return InsertStream.from_command(command_from_line(head + middle + tail), {"pdd1": d}, face, dt=1e-5)

    assert build("vel constant 0.2 0.1 -5. overlapcheck no").distribution is d
    assert build("vel constant 0.2 0.1 -5. overlapcheck yes").options.overlapcheck
    with pytest.raises(DeckError) as err:
        build("vel uniform 0.2 0.1 -5. 0.1 0.1 0.1 overlapcheck no")
    assert "only supports constant velocity" in str(err.value)
