"""`pyliggghts translate`: exact 3.8 text for every 2.x form of the seed, layout kept byte for byte,
the same ContactSpec before and after, physics warnings on the right lines, the LAMMPS positional
form with inserted property lines, refusals with reasons, and (marked liggghts) that Debian's
LIGGGHTS accepts every translated inputs/*_2x deck and reproduces its 3.x twin's reference."""

from __future__ import annotations

import json
import pathlib
import shutil
import subprocess

import pytest

from pyliggghts.tools.compare import compare_dumps
from pyliggghts.config.validate import contact_from_pair_style, wall_from_fix
from pyliggghts.deck.errors import DeckError
from pyliggghts.deck.parser import parse_line
from pyliggghts.deck.source import read_deck
from pyliggghts.tools.translate import needs_translation, translate_deck, translate_main

ROOT = pathlib.Path(__file__).resolve().parents[2]

HEAD = "units si\nregion reg block -1 1 -1 1 -1 1 units box\ncreate_box 2 reg\n"

# every 2.x pair style and keyword value of the seed (seeds/000_df30945e38513cf8.txt)
PAIR_FORMS = [
    ("gran/hooke", "gran model hooke tangential no_history"),
    ("gran/hooke/history", "gran model hooke tangential history"),
    ("gran/hertz/history", "gran model hertz tangential history"),
    ("gran/hooke/history/stiffness", "gran model hooke/stiffness tangential history"),
    ("gran/hertz/history/stiffness", "gran model hertz/stiffness tangential history"),
    ("gran/hooke/stiffness", "gran model hooke/stiffness tangential no_history"),
    ("gran/hertz/history rolling_friction cdt", "gran model hertz tangential history rolling_friction cdt"),
    ("gran/hertz/history rolling_friction epsd", "gran model hertz tangential history rolling_friction epsd"),
    ("gran/hertz/history rolling_friction epsd2", "gran model hertz tangential history rolling_friction epsd2"),
    ("gran/hertz/history rolling_friction off", "gran model hertz tangential history rolling_friction off"),
    ("gran/hertz/history cohesion sjkr", "gran model hertz tangential history cohesion sjkr"),
    ("gran/hertz/history cohesion sjkr2", "gran model hertz tangential history cohesion sjkr2"),
    ("gran/hertz/history cohesion off", "gran model hertz tangential history cohesion off"),
    # keyword order fixed: cohesion before rolling_friction, selectors before on/off keywords
    ("gran/hertz/history rolling_friction epsd tangential_damping off cohesion sjkr",
     "gran model hertz tangential history cohesion sjkr rolling_friction epsd tangential_damping off"),
    ("gran/hertz/history tangential_damping on", "gran model hertz tangential history tangential_damping on"),
    ("gran/hooke/history tangential_damping off", "gran model hooke tangential history tangential_damping off"),
    ("gran/hooke/history viscous stokes", "gran model hooke tangential history viscous on"),
    ("gran/hooke/history viscous off", "gran model hooke tangential history viscous off"),
    ("gran/hooke/history/stiffness absolute_damping on",
     "gran model hooke/stiffness tangential history absolute_damping on"),
    ("gran/hooke/history/stiffness absolute_damping off",
     "gran model hooke/stiffness tangential history absolute_damping off"),
    # 'off' of a keyword 3.8 rejects for this model is a no-op: dropped (with a note)
    ("gran/hertz/history viscous off absolute_damping off", "gran model hertz tangential history"),
]

WALL_FORMS = [
    ("wall/gran/hertz/history primitive type 2 zplane 0.0",
     "wall/gran model hertz tangential history primitive type 2 zplane 0.0"),
    ("wall/gran/hooke primitive type 1 xplane -0.05",
     "wall/gran model hooke tangential no_history primitive type 1 xplane -0.05"),
    ("wall/gran/hertz/history primitive type 2 zplane 0.0 rolling_friction cdt",
     "wall/gran model hertz tangential history rolling_friction cdt primitive type 2 zplane 0.0"),
    ("wall/gran/hertz/history cohesion sjkr primitive type 2 zcylinder 0.05 0 0 tangential_damping off",
     "wall/gran model hertz tangential history cohesion sjkr primitive type 2 zcylinder 0.05 0 0 "
     "tangential_damping off"),
    ("wall/gran/hooke/history/stiffness primitive type 2 zplane 0.0 shear x 0.5 absolute_damping on",
     "wall/gran model hooke/stiffness tangential history primitive type 2 zplane 0.0 shear x 0.5 "
     "absolute_damping on"),
    ("wall/gran/hooke/history viscous stokes primitive type 2 yplane 0.1 store_force no",
     "wall/gran model hooke tangential history primitive type 2 yplane 0.1 store_force no viscous on"),
]


def _one_command(text: str):
    return parse_line([ln for ln in read_deck("<t>", text=text) if ln.text.split()[0] in ("pair_style", "fix")][-1])


@pytest.mark.parametrize("old,new", PAIR_FORMS, ids=[p[0] for p in PAIR_FORMS])
def test_pair_style_forms(old, new):
    deck = HEAD + f"pair_style {old}\npair_coeff * *\n"
    out, diags = translate_deck(deck, "in.t")
    assert out == HEAD + f"pair_style {new}\npair_coeff * *\n"
    # the same contact law before and after
    assert contact_from_pair_style(_one_command(out)) == contact_from_pair_style(_one_command(deck))
    assert any(d.severity == "note" and d.line == 4 and d.message == f"rewritten to 3.8 syntax: pair_style {new}"
               for d in diags)


@pytest.mark.parametrize("old,new", WALL_FORMS, ids=[w[0] for w in WALL_FORMS])
def test_wall_forms(old, new):
    deck = HEAD + f"fix w0 all {old}\n"
    out, _ = translate_deck(deck, "in.t")
    assert out == HEAD + f"fix w0 all {new}\n"
    assert wall_from_fix(_one_command(out), 2) == wall_from_fix(_one_command(deck), 2)


def test_layout_comments_and_line_endings_kept_byte_for_byte():
    deck = ("# a 2.x deck\r\n"
            "units si   # SI\r\n"
            "create_box 2 reg\r\n"
            "\r\n"
            "\tpair_style   gran/hertz/history  cohesion sjkr   # old style, keep this comment\r\n"
            "pair_coeff * *\r\n"
            "fix w all wall/gran/hertz/history &\r\n"
            "    primitive type 2 zplane 0.0   # floor\r\n"
            "run 10\r\n")
    out, diags = translate_deck(deck, "in.t")
    assert out == ("# a 2.x deck\r\n"
                   "units si   # SI\r\n"
                   "create_box 2 reg\r\n"
                   "\r\n"
                   "\tpair_style   gran model hertz tangential history cohesion sjkr   # old style, keep this comment\r\n"
                   "pair_coeff * *\r\n"
                   "fix w all wall/gran model hertz tangential history primitive type 2 zplane 0.0   # floor\r\n"
                   "run 10\r\n")
    assert any("joined onto one line" in d.message and d.line == 7 for d in diags)


def test_a_3x_deck_is_returned_unchanged():
    deck = (ROOT / "inputs/hertz_cdt/in.hertz_cdt").read_text()
    out, diags = translate_deck(deck, "in.hertz_cdt")
    assert out == deck and diags == []
    assert not needs_translation(deck)
    assert needs_translation((ROOT / "inputs/hertz_cdt_2x/in.hertz_cdt_2x").read_text())


def _warnings(deck):
    _, diags = translate_deck(deck, "in.t")
    return [(d.line, d.message) for d in diags if d.severity == "warning"]


def test_physics_warnings_cite_the_line_of_each_difference():
    deck = HEAD + ("pair_style gran/hooke/history viscous stokes cohesion sjkr\n"      # line 4
                   "pair_coeff * *\n"
                   "fix w all wall/gran/hertz/history primitive type 2 zplane 0 rolling_friction cdt\n")  # line 6
    w = _warnings(deck)
    lines4 = [m for ln, m in w if ln == 4]
    lines6 = [m for ln, m in w if ln == 6]
    assert len(lines4) == 3 and len(lines6) == 1
    assert any("shear history" in m and "neighbour-list rebuild" in m for m in lines4)
    assert any("Coulomb friction limit" in m and "tangential_reduce on" in m for m in lines4)
    assert any("Stokes number" in m for m in lines4)
    assert "lever arm" in lines6[0] and "R - delta/2" in lines6[0]


def test_no_history_pair_has_no_history_warning_and_cgs_is_flagged():
    deck = "units cgs\nregion reg block -1 1 -1 1 -1 1 units box\ncreate_box 1 reg\npair_style gran/hooke\n"
    w = _warnings(deck)
    assert [ln for ln, _ in w] == [1]
    assert "5e7" in w[0][1]


def test_lammps_positional_form_inserts_exact_property_lines():
    deck = HEAD + "  pair_style gran/hertz/history 20000.0 NULL 500.0 NULL 0.3 0\npair_coeff * *\n"
    out, diags = translate_deck(deck, "in.t")
    kt = repr(20000.0 * 2.0 / 7.0)
    assert kt == "5714.285714285715"
    expected = HEAD + (
        "  # pyliggghts translate: LAMMPS 'pair_style gran/hertz/history 20000.0 NULL 500.0 NULL 0.3 0' = these "
        "per-type-pair tables (Kt NULL = 2/7 Kn, gamma_t NULL = gamma_n/2, xmu = coefficientFriction)\n"
        "  fix pyl_kn all property/global kn peratomtypepair 2 20000.0 20000.0 20000.0 20000.0\n"
        f"  fix pyl_kt all property/global kt peratomtypepair 2 {kt} {kt} {kt} {kt}\n"
        "  fix pyl_gamman all property/global gamman peratomtypepair 2 500.0 500.0 500.0 500.0\n"
        "  fix pyl_gammat all property/global gammat peratomtypepair 2 250.0 250.0 250.0 250.0\n"
        "  fix pyl_coefficientFriction all property/global coefficientFriction peratomtypepair 2 0.3 0.3 0.3 0.3\n"
        "  pair_style gran model hertz/stiffness tangential history tangential_damping off\n"
        "pair_coeff * *\n")
    assert out == expected   # gamma_t NULL = gamma_n/2; 3.8 asks for gammat even with damping off
    assert any("LAMMPS positional" in m for _, m in _warnings(deck))


def test_positional_type_count_from_read_data(tmp_path):
    (tmp_path / "data.two").write_text("LAMMPS data\n\n2 atoms\n3 atom types\n\n-1 1 xlo xhi\n")
    deck = "units si\nread_data data.two\npair_style gran/hooke 1000 NULL 10 NULL 0.5 1\n"
    (tmp_path / "in.t").write_text(deck)
    out, _ = translate_deck(deck, str(tmp_path / "in.t"))
    assert "fix pyl_kn all property/global kn peratomtypepair 3 " + " ".join(["1000.0"] * 9) + "\n" in out
    assert "pair_style gran model hooke/stiffness tangential no_history\n" in out


@pytest.mark.parametrize("deck,where,reason", [
    (HEAD + "fix k all property/global kn peratomtypepair 2 1 1 1 1\n"
            "pair_style gran/hooke/history 1000 NULL 10 NULL 0.5 1\n", 5, "also defines kn"),
    ("units si\nread_data data.${n}\npair_style gran/hooke/history 1000 NULL 10 NULL 0.5 1\n", 3,
     "number of atom types is not known"),
    (HEAD + "fix w all wall/gran 2e5 NULL 50 NULL 0.5 1 zplane 0.0 NULL\n", 4, "positional fix wall/gran"),
    (HEAD + "pair_style gran/hertz/history rolling_friction ${rf}\n", 4, "use a variable"),
    (HEAD + "pair_style gran/hertz/history rolling_friction epsd3\n", 4, "epsd3"),
    (HEAD + "pair_style gran/hertz/history viscous stokes\n", 4, "viscous"),
    (HEAD + "pair_style gran/hertz/history frobnicate on\n", 4, "unknown keyword 'frobnicate'"),
])
def test_untranslatable_input_is_a_deck_error_with_the_line(deck, where, reason):
    with pytest.raises(DeckError) as exc:
        translate_deck(deck, "in.t")
    first = exc.value.diagnostics[0]
    assert first.file == "in.t" and first.line == where
    assert reason in str(exc.value)


def test_translate_main_writes_the_file_and_reports(tmp_path, capsys):
    src = ROOT / "inputs/wall_sjkr_2x/in.wall_sjkr_2x"
    out = tmp_path / "in.38"
    assert translate_main([str(src), "-o", str(out)]) == 0
    text = out.read_text()
    assert "pair_style gran model hertz tangential history cohesion sjkr\n" in text
    assert "fix wall0 all wall/gran model hertz tangential history cohesion sjkr primitive type 2 zplane 0.0\n" in text
    err = capsys.readouterr().err
    assert "2 lines rewritten" in err and ":24:" in err and ":32:" in err and "warning:" in err


def test_translate_main_bad_input_exits_2_without_traceback(tmp_path, capsys):
    bad = tmp_path / "in.bad"
    bad.write_text(HEAD + "pair_style gran/hertz/history cohesion sjrk\n")
    assert translate_main([str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:4:" in err and "sjkr" in err and "Traceback" not in err
    assert translate_main([str(tmp_path / "missing")]) == 2


# ---------------------------------------------------------------------------------------------
# the real program accepts every translated 2.x deck and reproduces the 3.x twin's reference

TWO_X = sorted(ROOT.glob("inputs/*_2x/in.*"))


@pytest.mark.liggghts
@pytest.mark.parametrize("deck", TWO_X, ids=[d.parent.name for d in TWO_X])
def test_liggghts_runs_translated_2x_deck_like_its_3x_twin(deck, tmp_path):
    binary = shutil.which("liggghts")
    if binary is None:
        pytest.skip("liggghts not installed (apt-get install liggghts)")
    manifest = json.loads((ROOT / "reference_outputs" / deck.parent.name / "case.json").read_text())
    twin_dir = ROOT / "reference_outputs" / manifest["reference"]
    twin = json.loads((twin_dir / "case.json").read_text())
    work = tmp_path / "w"
    shutil.copytree(deck.parent, work)
    new, _ = translate_deck(deck.read_text(), str(deck))
    (work / deck.name).write_text(new)
    proc = subprocess.run([binary, "-in", deck.name], cwd=work, capture_output=True, text=True,
                          errors="replace", timeout=300)
    assert proc.returncode == 0 and "ERROR" not in proc.stdout, proc.stdout[-1500:]
    for name in twin["dumps"]:
        rep = compare_dumps(twin_dir / name, work / name.removesuffix(".gz"), rtol=float(twin["tolerance"]))
        assert rep.ok, rep.table()
        assert rep.frames and len(rep.frames) == twin["frames"][name]


# ---------------------------------------------------------------------------------------------
# LAMMPS positional fix wall/gran (the contactModels tutorial's in.oldModels form)

POS_PAIR = "pair_style gran/hertz/history 20000.0 NULL 50.0 NULL 0.4 1\n"


def test_positional_walls_become_3x_walls_of_type_1():
    deck = HEAD + POS_PAIR + ("fix\t\tzw all wall/gran 20000.0 NULL 50.0 NULL 0.4 1 zplane 0.0 0.05   # box\n"
                              "fix cw all wall/gran 20000.0 NULL 50.0 NULL 0.4 1 zcylinder 0.009 shear z 0.1\n"
                              "fix lo all wall/gran 20000.0 NULL 50.0 NULL 0.4 1 xplane NULL 0.07\n")
    out, diags = translate_deck(deck, "in.t")
    walls = out.splitlines()[-4:]
    model = "wall/gran model hertz/stiffness tangential history primitive type 1"
    assert walls == [f"fix\t\tzw all {model} zplane 0.0",
                     f"fix zw_hi all {model} zplane 0.05   # box",
                     f"fix cw all {model} zcylinder 0.009 0 0 shear z 0.1",
                     f"fix lo all {model} xplane 0.07"]
    assert any(d.line == 5 and "became two fixes, zw and zw_hi" in d.message for d in diags)
    for text in walls:
        cmd = _one_command(HEAD + text + "\n")
        assert wall_from_fix(cmd, 2).contact == contact_from_pair_style(_one_command(HEAD + POS_PAIR))


@pytest.mark.parametrize("walls,reason", [
    ("fix zw all wall/gran 20000.0 NULL 50.0 NULL 0.5 1 zplane 0.0 NULL\n", "differ from the pair_style's"),
    ("fix zw all wall/gran 20000.0 NULL 50.0 NULL 0.4 1 zplane 0.0 NULL wiggle z 0.01 1\n", "'wiggle'"),
    ("fix zw all wall/gran 20000.0 NULL 50.0 NULL 0.4 1 zplane NULL NULL\n", "both walls are NULL"),
])
def test_positional_walls_that_cannot_map_exactly(walls, reason):
    with pytest.raises(DeckError) as exc:
        translate_deck(HEAD + POS_PAIR + walls, "in.t")
    assert exc.value.diagnostics[0].line == 5 and reason in str(exc.value)


def test_positional_wall_without_positional_pair_is_refused():
    with pytest.raises(DeckError) as exc:
        translate_deck(HEAD + "pair_style gran/hertz/history\n"
                              "fix zw all wall/gran 2e4 NULL 50 NULL 0.4 1 zplane 0.0 NULL\n", "in.t")
    assert exc.value.diagnostics[0].line == 5 and "type-pair tables" in str(exc.value)


POS_DECK = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 2 reg
neighbor 0.002 bin
neigh_modify delay 0 every 1 check yes
""" + POS_PAIR + """pair_coeff * *
timestep 1e-06
create_atoms 1 single 0.0005 0 0.0052 units box
create_atoms 2 single 0.001 0.0 0.016 units box
set atom 1 diameter 0.01 density 2500 vx 0.3 vy -0.1 vz -0.5 omegax 10
set atom 2 diameter 0.008 density 2000 vx -0.2 vz -0.3
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix zw all wall/gran 20000.0 NULL 50.0 NULL 0.4 1 zplane 0.0 0.05
fix cw all wall/gran 20000.0 NULL 50.0 NULL 0.4 1 zcylinder 0.0058
fix integr all nve/sphere
thermo 1000
thermo_style custom step atoms ke
dump d all custom 100 dump.pw id type x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz
dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"
run 3000
"""


@pytest.mark.liggghts
def test_liggghts_accepts_translated_positional_deck_and_pyliggghts_matches_it(tmp_path):
    import io

    import numpy as np

    from pyliggghts.interp.interpreter import run_file
    from pyliggghts.io.dump import read_dump

    binary = shutil.which("liggghts")
    if binary is None:
        pytest.skip("liggghts not installed (apt-get install liggghts)")
    new, _ = translate_deck(POS_DECK, "in.pw")
    for side in ("l", "p"):
        (tmp_path / side).mkdir()
        (tmp_path / side / "in.pw").write_text(new)
    proc = subprocess.run([binary, "-in", "in.pw"], cwd=tmp_path / "l", capture_output=True, text=True,
                          errors="replace", timeout=300)
    assert proc.returncode == 0 and "ERROR" not in proc.stdout, proc.stdout[-1500:]
    run_file("in.pw", cwd=str(tmp_path / "p"), log_file=str(tmp_path / "p/log.liggghts"), screen=io.StringIO())
    rep = compare_dumps(tmp_path / "l/dump.pw", tmp_path / "p/dump.pw", rtol=1e-12)
    assert rep.ok and len(rep.frames) == 31, rep.table()
    frames = read_dump(tmp_path / "l/dump.pw")
    # the spheres really touch the floor (fz) and the cylinder mantle (fx) during the run
    assert max(abs(f.column("fx")[0]) for f in frames) > 1e-3
    assert max(float(np.max(f.column("fz"))) for f in frames) > 1e-2


def _contact_laws(text: str) -> list:
    """Every pair_style ContactSpec and wall/gran fix of a deck, in order."""
    out = []
    for line in read_deck("<t>", text=text):
        words = line.text.split()
        if words[0] == "pair_style":
            out.append(contact_from_pair_style(parse_line(line)))
        elif words[0] == "fix" and len(words) > 3 and words[3].startswith("wall/gran"):
            out.append(wall_from_fix(parse_line(line), 2))
    return out


@pytest.mark.parametrize("deck", TWO_X, ids=[d.parent.name for d in TWO_X])
def test_translated_2x_deck_has_the_same_contact_laws_and_passes_check(deck, tmp_path):
    from pyliggghts.checker import analyse

    text = deck.read_text()
    new, diags = translate_deck(text, str(deck))
    assert new != text and not any("gran/h" in ln.text for ln in read_deck("<t>", text=new))  # comments kept
    laws = _contact_laws(text)
    assert laws and _contact_laws(new) == laws
    # only the rewritten lines (and inserted property lines) differ
    old_lines, new_lines = text.splitlines(), new.splitlines()
    inserted = [ln for ln in new_lines if ln.startswith(("# pyliggghts translate:", "fix pyl_"))]
    assert len(new_lines) == len(old_lines) + len(inserted)
    changed = [a for a in old_lines if a not in new_lines]
    assert all(a.startswith(("pair_style", "fix wall")) for a in changed)
    (tmp_path / deck.name).write_text(new)
    for data in deck.parent.glob("data.*"):
        shutil.copy(data, tmp_path)
    report = analyse(str(tmp_path / deck.name), text=new)
    assert report.ok, "\n".join(d.render() for d in report.diagnostics)


def test_mesh_wall_form_is_translated_for_liggghts():
    deck = HEAD + ("fix cad all mesh/surface file plane.stl type 2\n"
                   "fix w all wall/gran/hertz/history mesh n_meshes 1 meshes cad rolling_friction cdt "
                   "store_force no\n")
    out, diags = translate_deck(deck, "in.t")
    assert out.splitlines()[-1] == ("fix w all wall/gran model hertz tangential history rolling_friction cdt "
                                    "mesh n_meshes 1 meshes cad store_force no")
    assert not any("not run by pyliggghts" in d.message for d in diags)  # mesh walls run
    with pytest.raises(DeckError) as exc:
        translate_deck(HEAD + "fix w all wall/gran/hertz/history mesh n_meshes 2 meshes cad\n", "in.t")
    assert exc.value.diagnostics[0].line == 4 and "mesh n_meshes N meshes" in str(exc.value)


STL = """solid plane
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0
vertex 0.05 -0.05 0
vertex 0.05 0.05 0
endloop
endfacet
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0
vertex 0.05 0.05 0
vertex -0.05 0.05 0
endloop
endfacet
endsolid plane
"""


@pytest.mark.liggghts
def test_liggghts_accepts_a_translated_mesh_wall(tmp_path):
    from pyliggghts.io.dump import read_dump

    binary = shutil.which("liggghts")
    if binary is None:
        pytest.skip("liggghts not installed (apt-get install liggghts)")
    deck = (ROOT / "inputs/wall_hertz_2x/in.wall_hertz_2x").read_text()
    old = "fix wall0 all wall/gran/hertz/history primitive type 2 zplane 0.0"
    assert old in deck
    deck = deck.replace(old, "fix plane all mesh/surface file plane.stl type 2\n"
                             "fix wall0 all wall/gran/hertz/history mesh n_meshes 1 meshes plane")
    new, _ = translate_deck(deck, "in.mesh")
    assert "fix wall0 all wall/gran model hertz tangential history mesh n_meshes 1 meshes plane\n" in new
    (tmp_path / "in.mesh").write_text(new)
    (tmp_path / "plane.stl").write_text(STL)
    proc = subprocess.run([binary, "-in", "in.mesh"], cwd=tmp_path, capture_output=True, text=True,
                          errors="replace", timeout=300)
    assert proc.returncode == 0 and "ERROR" not in proc.stdout, proc.stdout[-1500:]
    dump = next(p for p in tmp_path.glob("dump.*"))
    assert max(float(f.column("fz").max()) for f in read_dump(dump)) > 0.01   # it lands on the mesh


ALL_PROPERTIES = """fix p1 all property/global youngsModulus peratomtype 5.e6 1.e7
fix p2 all property/global poissonsRatio peratomtype 0.45 0.3
fix p3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.7 0.7 0.9
fix p4 all property/global coefficientFriction peratomtypepair 2 0.5 0.3 0.3 0.4
fix p5 all property/global characteristicVelocity scalar 1.0
fix p6 all property/global kn peratomtypepair 2 20000.0 30000.0 30000.0 40000.0
fix p7 all property/global kt peratomtypepair 2 10000.0 15000.0 15000.0 20000.0
fix p8 all property/global gamman peratomtypepair 2 500.0 400.0 400.0 300.0
fix p9 all property/global gammat peratomtypepair 2 250.0 200.0 200.0 150.0
fix p10 all property/global gamman_abs peratomtypepair 2 0.3 0.25 0.25 0.2
fix p11 all property/global gammat_abs peratomtypepair 2 0.15 0.1 0.1 0.05
fix p12 all property/global FluidViscosity peratomtypepair 2 0.001 0.001 0.001 0.001
fix p13 all property/global CriticalStokes peratomtypepair 2 10.0 8.0 8.0 12.0
fix p14 all property/global MaximumRestitution peratomtypepair 2 0.9 0.85 0.85 0.8
fix p15 all property/global coefficientRollingFriction peratomtypepair 2 0.05 0.04 0.04 0.03
fix p16 all property/global coefficientRollingViscousDamping peratomtypepair 2 0.3 0.2 0.2 0.1
fix p17 all property/global rollingStiffness scalar 3.0
fix p18 all property/global cohesionEnergyDensity peratomtypepair 2 300000.0 200000.0 200000.0 100000.0
"""


@pytest.mark.liggghts
def test_liggghts_accepts_every_translated_form(tmp_path):
    """Every translated pair_style line of PAIR_FORMS (one after the other, a 2-step run after
    each) and every wall line of WALL_FORMS (all at once), run by Debian's LIGGGHTS 3.8 with all
    properties defined: no ERROR."""
    binary = shutil.which("liggghts")
    if binary is None:
        pytest.skip("liggghts not installed (apt-get install liggghts)")
    head = ("atom_style granular\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes\n"
            "units si\nregion reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box\ncreate_box 2 reg\n"
            "neighbor 0.002 bin\nneigh_modify delay 0 every 1 check yes\n" + ALL_PROPERTIES +
            "timestep 1e-06\ncreate_atoms 1 single 0 0 0.0049 units box\n"
            "create_atoms 2 single 0 0 -0.0046 units box\n"
            "set atom 1 diameter 0.01 density 2500 vz -0.5\nset atom 2 diameter 0.008 density 2000\n"
            "fix integr all nve/sphere\n")
    pairs = "".join(f"pair_style {old}\npair_coeff * *\nrun 2\n" for old, _ in PAIR_FORMS)
    walls = "pair_style gran/hertz/history\npair_coeff * *\n" + "".join(
        f"fix w{k} all {old}\n" for k, (old, _) in enumerate(WALL_FORMS)) + "run 2\n"
    for name, body in (("pairs", pairs), ("walls", walls)):
        new, _ = translate_deck(head + body, "in." + name)
        assert new.count("gran model") == (len(PAIR_FORMS) if name == "pairs" else 1 + len(WALL_FORMS))
        work = tmp_path / name
        work.mkdir()
        (work / "in.t").write_text(new)
        proc = subprocess.run([binary, "-in", "in.t"], cwd=work, capture_output=True, text=True,
                              errors="replace", timeout=120)
        assert proc.returncode == 0 and "ERROR" not in proc.stdout, proc.stdout[-1500:]
        runs = len(PAIR_FORMS) if name == "pairs" else 1
        assert proc.stdout.count("Loop time of") == runs
