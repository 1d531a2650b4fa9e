"""Bad insertion commands give a DeckError at the offending word, naming the keyword."""

import shutil
import subprocess

import numpy as np
import pytest

from deckutil import DATA, BlockRegion, command_from_line, read_dump
from pyliggghts.deck.errors import DeckError
from pyliggghts.insert import Distribution, InsertPack, InsertRateRegion, ParticleTemplate

TEMPLATE = "fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.005"
DIST = "fix pdd1 all particledistribution/discrete 32452843 1 pts1 1.0"
PACK = "fix ins all insert/pack seed 49979687 distributiontemplate pdd1 {} region ins {}"


def fixes():
    t = ParticleTemplate.from_command(command_from_line(TEMPLATE))
    d = Distribution.from_command(command_from_line(DIST), {"pts1": t})
    return {"pts1": t, "pdd1": d}


REGIONS = {"ins": BlockRegion("ins", (-0.03, -0.03, 0.01), (0.03, 0.03, 0.05))}


def error_of(line, build):
    with pytest.raises(DeckError) as info:
        build(command_from_line(line, "in.bad", 7))
    return info.value


def pack(cmd):
    return InsertPack.from_command(cmd, fixes(), REGIONS)


def test_non_prime_seed():
    err = error_of(TEMPLATE.replace("15485863", "15485864"), ParticleTemplate.from_command)
    d = err.diagnostics[0]
    assert d.line == 7 and d.column == TEMPLATE.index("15485863") + 1
    assert "random seed 15485864 must be a prime number > 10000" in d.message
    assert "32452843" in d.hint


def test_unknown_template_keyword_suggests_the_right_one():
    err = error_of(TEMPLATE.replace("atom_type", "atomtype"), ParticleTemplate.from_command)
    assert "unknown keyword 'atomtype' — did you mean 'atom_type'?" in str(err)


def test_bad_radius_style():
    err = error_of(TEMPLATE.replace("radius constant", "radius constnt"), ParticleTemplate.from_command)
    assert "Fix particletemplate/sphere (id pts1): invalid radius random style" in str(err)


def test_distribution_needs_existing_templates():
    err = error_of(DIST.replace("pts1", "pts9"), lambda c: Distribution.from_command(c, fixes()))
    assert "particle template fix 'pts9' does not exist" in str(err)
    err = error_of(DIST.replace(" 1 pts1", " 2 pts1"), lambda c: Distribution.from_command(c, fixes()))
    assert "2 templates announced but only 1 template/weight pairs given" in str(err)


def test_general_keyword_after_pack_keywords_is_rejected():
    err = error_of(PACK.format("", "particles_in_region 20 random_distribute uncorrelated"), pack)
    assert "unknown keyword 'random_distribute' here: general insert keywords must come before" in str(err)


def test_pack_needs_exactly_one_target():
    err = error_of(PACK.format("", ""), pack)
    assert "exactly one of particles_in_region, volumefraction_region, mass_in_region" in str(err)
    err = error_of(PACK.format("", "particles_in_region 5 mass_in_region 1.0"), pack)
    assert "exactly one of" in str(err)


def test_missing_region_and_distribution():
    err = error_of(PACK.format("", "particles_in_region 5").replace("region ins", "region nowhere"), pack)
    assert "region 'nowhere' does not exist" in str(err)
    err = error_of(PACK.format("", "particles_in_region 5").replace("pdd1", "pts1"), pack)
    assert "distributiontemplate 'pts1' is not a particledistribution/discrete" in str(err)


def test_bad_values_name_their_keyword():
    err = error_of(PACK.format("maxattempt many", "particles_in_region 5"), pack)
    assert "'maxattempt' expects an integer, got 'many'" in str(err)
    err = error_of(PACK.format("", "volumefraction_region 1.5"), pack)
    assert "'volumefraction_region' must be between 0 and 1" in str(err)
    err = error_of(PACK.format("vel constant 0 0", "particles_in_region 5"), pack)
    assert "'vel constant' expects a number, got 'region'" in str(err)
    err = error_of(PACK.format("", "particles_in_region 5 ntry_mc 10"), pack)
    assert "'ntry_mc' must be >= 1000" in str(err)


def test_rate_region_needs_count_and_rate():
    line = "fix ins all insert/rate/region seed 49979687 distributiontemplate pdd1 {} insert_every 100 region ins"
    build = lambda c: InsertRateRegion.from_command(c, fixes(), REGIONS, dt=1e-5)
    assert "exactly one of 'nparticles' or 'mass'" in str(error_of(line.format("particlerate 10"), build))
    assert "exactly one of 'particlerate' or 'massrate'" in str(error_of(line.format("nparticles 10"), build))
    fix = build(command_from_line(line.format("nparticles INF particlerate 1000")))
    assert fix.total_particles == float("inf") and fix.particles_per_event == 1000 * 100 * 1e-5


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs Debian's liggghts")
def test_reference_dump_is_reproduced_by_liggghts(tmp_path):
    deck = (DATA / "in.two").read_text().replace("dump.two", str(tmp_path / "dump.two"))
    (tmp_path / "in.two").write_text(deck)
    subprocess.run(["liggghts", "-in", "in.two", "-log", "none"], cwd=tmp_path,
                   capture_output=True, check=True, timeout=60)
    fresh = read_dump(tmp_path / "dump.two")[1]
    assert np.array_equal(fresh, read_dump(DATA / "dump.two")[1])


def test_region_outside_a_fixed_box_face_is_refused():
    from pyliggghts.engine.state import Domain
    fix = InsertPack.from_command(command_from_line(PACK.format("", "particles_in_region 5"), "in.bad", 9),
                                  fixes(), {"ins": BlockRegion("ins", (-0.08, -0.03, 0.0), (0.0, 0.03, 0.05))})
    box = Domain(np.array([-0.05, -0.05, 0.0]), np.array([0.05, 0.05, 0.1]), (("f", "f"),) * 3)
    with pytest.raises(DeckError) as info:
        fix.prepare(box, 0)
    assert info.value.diagnostics[0].line == 9
    assert "extends outside the simulation box through the fixed xlo boundary" in str(info.value)
    shrink = Domain(box.lo, box.hi, (("m", "m"),) * 3)
    assert fix.prepare(shrink, 0)[0] == "INFO: Resetting random generator for region ins"


def test_build_fix_dispatches_on_the_style():
    from pyliggghts.insert import build_fix
    made = {}
    for line in (TEMPLATE, DIST, PACK.format("", "particles_in_region 5")):
        cmd = command_from_line(line)
        made[cmd.args[0].text] = build_fix(cmd, fixes=made, regions=REGIONS, groups={"all": 0})
    assert isinstance(made["pts1"], ParticleTemplate)
    assert isinstance(made["pdd1"], Distribution)
    assert isinstance(made["ins"], InsertPack) and made["ins"].mask == 1


def test_overlap_test_sees_periodic_images_of_existing_atoms():
    from pyliggghts.engine.state import Domain, ParticleState
    from pyliggghts.insert.pack import existing_partners
    state = ParticleState()
    state.append(2, tag=np.array([1, 2]), x=np.array([[0.049, 0.0, 0.05], [0.0, 0.0, 0.05]]),
                 radius=np.array([0.005, 0.005]))
    periodic = Domain(np.array([-0.05, -0.05, 0.0]), np.array([0.05, 0.05, 0.1]),
                      (("p", "p"), ("f", "f"), ("f", "f")))
    x, r = existing_partners(state, periodic, 0.01)
    assert len(r) == 3 and x[2, 0] == 0.049 - 0.1  # the image of atom 1 across xlo
    fixed = Domain(periodic.lo, periodic.hi, (("f", "f"),) * 3)
    assert len(existing_partners(state, fixed, 0.01)[1]) == 2
    # an insertion next to xlo then never overlaps the image
    fix = InsertPack.from_command(command_from_line(PACK.format("", "particles_in_region 30")), fixes(),
                                  {"ins": BlockRegion("ins", (-0.05, -0.01, 0.04), (-0.03, 0.01, 0.06))})
    fix.prepare(periodic, 0)
    fix.maybe_insert(1, state, periodic)
    new = state.x[2:]
    d = np.linalg.norm(new - np.array([0.049 - 0.1, 0.0, 0.05]), axis=1)
    assert len(new) > 0 and np.all(d > 0.005 + state.radius[2:])


def test_side_out_region_and_all_in_without_surface_test_are_deck_errors():
    regions = pytest.importorskip("pyliggghts.geometry.regions")
    from pyliggghts.engine.state import Domain

    class Torus:  # a shape the fallback has no surface test for
        lo, hi = (-0.03, -0.03, 0.01), (0.03, 0.03, 0.05)

        def inside(self, x):
            return np.ones(len(x), bool)

        def extent(self):
            return np.array(self.lo), np.array(self.hi)

    box = Domain(np.array([-0.05, -0.05, 0.0]), np.array([0.05, 0.05, 0.1]), (("m", "m"),) * 3)
    side_out = regions.Region("ins", regions.Block((-0.03, -0.03, 0.01), (0.03, 0.03, 0.05)), side_in=False)
    cmd = command_from_line(PACK.format("", "particles_in_region 5"), "in.bad", 3)
    with pytest.raises(DeckError) as info:
        InsertPack.from_command(cmd, fixes(), {"ins": side_out}).prepare(box, 0)
    assert "inserting into the 'side out' region 'ins' is not supported" in str(info.value)
    outside = regions.Region("ins", Torus())
    cmd = command_from_line(PACK.format("all_in yes", "particles_in_region 5"), "in.bad", 4)
    fix = InsertPack.from_command(cmd, fixes(), {"ins": outside})
    with pytest.raises(DeckError) as info:
        fix.prepare(box, 0)
    assert "'all_in yes' is not supported for this region" in str(info.value)
    assert info.value.diagnostics[0].line == 4
