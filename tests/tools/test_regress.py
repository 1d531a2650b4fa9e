"""`pyliggghts regress`: the no-binary path, the comparison machinery driven by a stand-in
`liggghts` script that writes known outputs (so the FAIL, ERROR and extra-dump paths are tested
without the real program), and (marked liggghts) live runs of a handful of inputs/ cases."""

from __future__ import annotations

import io
import json
import os
import pathlib
import shutil
import stat

import pytest

from pyliggghts.interp.interpreter import run_file
from pyliggghts.tools.regress import regress, regress_main

ROOT = pathlib.Path(__file__).resolve().parents[2]

DECK = """# case: tiny
# tolerance: 1e-12
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 2 reg
neighbor 0.002 bin
neigh_modify delay 0 every 1 check yes
fix m1 all property/global youngsModulus peratomtype 5.e6 1.e7
fix m2 all property/global poissonsRatio peratomtype 0.45 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.7 0.7 0.9
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.3 0.3 0.4
pair_style {pair}
pair_coeff * *
timestep 1e-06
create_atoms 1 single -0.0045 0 0 units box
create_atoms 2 single 0.0045 0 0 units box
set atom 1 diameter 0.01 density 2500 vx 0.5
set atom 2 diameter 0.008 density 2000 vx -0.5
fix integr all nve/sphere
thermo 100
thermo_style custom step atoms ke
dump d all custom 100 dump.tiny id type x y z vx vy vz fx fy fz
dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"
run 400
"""


def _script(path: pathlib.Path, body: str) -> str:
    path.write_text("#!/bin/sh\n" + body)
    path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return str(path)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny deck (3.x and 2.x) and pyliggghts's own outputs of it, to feed the stand-in."""
    base = tmp_path_factory.mktemp("tiny")
    deck_dir = base / "deck"
    deck_dir.mkdir()
    (deck_dir / "in.tiny").write_text(DECK.format(pair="gran model hertz tangential history"))
    two = base / "deck2x"
    two.mkdir()
    (two / "in.tiny").write_text(DECK.format(pair="gran/hertz/history"))
    out = base / "out"
    shutil.copytree(deck_dir, out)
    run_file("in.tiny", cwd=str(out), log_file=str(out / "log.liggghts"), screen=io.StringIO())
    lines = (out / "dump.tiny").read_text().splitlines()
    # perturb vx of atom 2 in the last frame by one part in 1e9
    k = len(lines) - 1
    words = lines[k].split()
    assert words[0] == "2"
    vx = float(words[5])
    words[5] = repr(vx * (1 + 1e-9))
    lines[k] = " ".join(words)
    (base / "dump.perturbed").write_text("\n".join(lines) + "\n")
    return {"deck": deck_dir / "in.tiny", "deck2x": two / "in.tiny", "out": out, "base": base,
            "vx": vx, "vx_new": float(words[5])}


def _fake(tiny, name, dump):
    """A stand-in `liggghts` that writes the given dump and pyliggghts's log into its cwd."""
    return _script(tiny["base"] / name, f'cp "{dump}" dump.tiny\ncp "{tiny["out"]}/log.liggghts" log.liggghts\n'
                                        'echo "LIGGGHTS (stand-in)"\n')


def test_without_the_binary_says_how_to_install_it(tiny, monkeypatch, capsys, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))          # no liggghts anywhere on PATH
    assert regress_main([str(tiny["deck"])]) == 2
    err = capsys.readouterr().err
    assert "apt-get install liggghts" in err and "--liggghts PATH" in err and "Traceback" not in err
    assert regress_main([str(tiny["deck"]), "--liggghts", str(tmp_path / "nope")]) == 2
    assert "not an executable program" in capsys.readouterr().err


def test_agreeing_outputs_exit_0_and_scratch_is_removed(tiny, capsys):
    fake = _fake(tiny, "same.sh", tiny["out"] / "dump.tiny")
    res = regress(str(tiny["deck"]), liggghts=fake)
    assert res.ok and res.rtol == 1e-12 and not res.translated
    labels = [label for label, _ in res.comparisons]
    assert labels == ["dump dump.tiny", "thermo table (log.liggghts)"]
    dump_rep = res.comparisons[0][1]
    assert len(dump_rep.frames) == 5 and dump_rep.max_norm() == 0.0
    assert not os.path.exists(res.scratch)


def test_a_known_difference_fails_with_its_column_and_step(tiny, capsys, tmp_path):
    fake = _fake(tiny, "perturbed.sh", tiny["base"] / "dump.perturbed")
    keep = tmp_path / "keep"
    rc = regress_main([str(tiny["deck"]), "--liggghts", fake, "--keep", str(keep), "--json", str(tmp_path / "r.json")])
    assert rc == 1
    out = capsys.readouterr().out
    assert "column vx: 1 values above tolerance, first at step 400" in out
    assert "regress " + str(tiny["deck"]) + ": FAIL" in out
    rep = json.loads((tmp_path / "r.json").read_text())
    vx = next(c for c in rep["comparisons"][0]["columns"] if c["column"] == "vx")
    assert vx["max_abs"] == abs(tiny["vx_new"] - tiny["vx"]) and vx["worst_id"] == 2
    assert (keep / "liggghts" / "dump.tiny").exists() and (keep / "pyliggghts" / "dump.tiny").exists()
    # a looser tolerance accepts it
    assert regress_main([str(tiny["deck"]), "--liggghts", fake, "--rtol", "1e-8"]) == 0


def test_2x_deck_is_translated_for_liggghts_only(tiny, tmp_path, capsys):
    fake = _fake(tiny, "same2.sh", tiny["out"] / "dump.tiny")
    res = regress(str(tiny["deck2x"]), liggghts=fake, keep=str(tmp_path / "k"))
    assert res.ok and res.translated
    assert "pair_style gran model hertz tangential history\n" in (tmp_path / "k/liggghts/in.tiny").read_text()
    assert "pair_style gran/hertz/history\n" in (tmp_path / "k/pyliggghts/in.tiny").read_text()
    assert any("shear history" in w and ":17:" in w for w in res.warnings)


def test_liggghts_error_and_extra_dump(tiny, capsys):
    err = _script(tiny["base"] / "err.sh", 'echo "ERROR: Invalid pair style (./src/force.cpp:247)"\nexit 1\n')
    assert regress_main([str(tiny["deck"]), "--liggghts", err, "--keep", str(tiny["base"] / "k_err")]) == 2
    assert "LIGGGHTS stopped: ERROR: Invalid pair style" in capsys.readouterr().err
    extra = _script(tiny["base"] / "extra.sh",
                    f'cp "{tiny["out"]}/dump.tiny" dump.tiny\ncp "{tiny["out"]}/dump.tiny" dump.extra\n'
                    f'cp "{tiny["out"]}/log.liggghts" log.liggghts\n')
    res = regress(str(tiny["deck"]), liggghts=extra)   # no --keep: a failure keeps the temporary folder
    assert not res.ok and res.problems == ["dumps written only by LIGGGHTS: dump.extra"]
    assert os.path.isdir(res.scratch)   # kept for a look after a failure
    shutil.rmtree(res.scratch)


def test_help_names_the_subcommand(capsys):
    assert regress_main(["--help"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: pyliggghts regress") and "apt-get install liggghts" in out


# ---------------------------------------------------------------------------------------------
# live: the real program against pyliggghts on a handful of the committed cases

LIVE = ["hertz_headon", "wall_cdt_2x", "hooke_stiffness_positional_2x", "many_periodic",
        "two_runs_pre_no"]


@pytest.mark.liggghts
@pytest.mark.parametrize("case", LIVE)
def test_regress_live(case, tmp_path):
    if shutil.which("liggghts") is None:
        pytest.skip("liggghts not installed (apt-get install liggghts)")
    deck = next((ROOT / "inputs" / case).glob("in.*"))
    manifest = json.loads((ROOT / "reference_outputs" / case / "case.json").read_text())
    res = regress(str(deck), keep=str(tmp_path / "scratch"))
    assert res.ok, res.summary() + "\n" + "\n".join(r.table() for _, r in res.comparisons)
    assert res.translated == (manifest["syntax"] == "2.x")
    dumps = [rep for label, rep in res.comparisons if label.startswith("dump ")]
    assert len(dumps) == 1 and dumps[0].max_norm() <= manifest["tolerance"]
    ref = manifest.get("reference", case)
    frames = json.loads((ROOT / "reference_outputs" / ref / "case.json").read_text())["frames"]
    assert len(dumps[0].frames) == sum(frames.values())


# ---------------------------------------------------------------------------------------------
# --against: the committed references stand for the real program (no binary needed)

@pytest.mark.parametrize("case,ref", [("wall_cdt_2x", "wall_cdt"), ("many_periodic", "many_periodic")])
def test_against_committed_references_without_the_binary(case, ref, monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))
    deck = next((ROOT / "inputs" / case).glob("in.*"))
    res = regress(str(deck), against=str(ROOT / "reference_outputs" / ref), keep=str(tmp_path / "s"))
    assert res.ok, res.summary()
    assert "liggghts" not in res.seconds
    label, rep = res.comparisons[0]
    manifest = json.loads((ROOT / "reference_outputs" / ref / "case.json").read_text())
    assert label == "dump " + manifest["dumps"][0].removesuffix(".gz")     # x.gz matched with x
    assert len(rep.frames) == manifest["frames"][manifest["dumps"][0]] and rep.max_norm() == 0.0


def test_against_a_changed_reference_fails(tiny, tmp_path, capsys):
    ref = tmp_path / "ref"
    ref.mkdir()
    shutil.copy(tiny["base"] / "dump.perturbed", ref / "dump.tiny")
    shutil.copy(tiny["out"] / "log.liggghts", ref / "log.liggghts")
    assert regress_main([str(tiny["deck"]), "--against", str(ref), "--keep", str(tmp_path / "k")]) == 1
    assert "column vx: 1 values above tolerance, first at step 400" in capsys.readouterr().out
    assert regress_main([str(tiny["deck"]), "--against", str(tmp_path / "missing")]) == 2
    assert "no such folder" in capsys.readouterr().err


def test_pyliggghts_can_run_the_translated_deck(tiny, tmp_path):
    fake = _fake(tiny, "same3.sh", tiny["out"] / "dump.tiny")
    res = regress(str(tiny["deck2x"]), liggghts=fake, keep=str(tmp_path / "k"), pyliggghts_deck="translated")
    assert res.ok and res.translated
    assert "pair_style gran model hertz tangential history\n" in (tmp_path / "k/pyliggghts/in.tiny").read_text()


def test_an_internal_pyliggghts_error_is_a_reported_failure(tiny, monkeypatch, tmp_path, capsys):
    import pyliggghts.interp.interpreter as interpreter

    def broken(*args, **kwargs):
        raise ZeroDivisionError("simulated bug")

    monkeypatch.setattr(interpreter, "run_file", broken)
    fake = _fake(tiny, "same4.sh", tiny["out"] / "dump.tiny")
    assert regress_main([str(tiny["deck"]), "--liggghts", fake, "--keep", str(tmp_path / "k")]) == 1
    out = capsys.readouterr().out
    assert "internal error (ZeroDivisionError: simulated bug)" in out
    assert "dumps written only by LIGGGHTS: dump.tiny" in out
    assert "simulated bug" in (tmp_path / "k/pyliggghts/screen.pyliggghts").read_text()


# every committed case, live: about as long as
# the whole regression suite again, so it runs only on request:
#     PYLIGGGHTS_REGRESS_ALL=1 PYTHONPATH=src python -m pytest tests/tools/test_regress.py -m liggghts
ALL_DECKS = sorted(ROOT.glob("inputs/*/in.*"))


@pytest.mark.liggghts
@pytest.mark.parametrize("deck", ALL_DECKS, ids=[d.parent.name for d in ALL_DECKS])
def test_regress_every_case_live(deck, tmp_path):
    if not os.environ.get("PYLIGGGHTS_REGRESS_ALL"):
        pytest.skip("set PYLIGGGHTS_REGRESS_ALL=1 to regress every inputs/ case against the real program")
    if shutil.which("liggghts") is None:
        pytest.skip("liggghts not installed (apt-get install liggghts)")
    res = regress(str(deck), keep=str(tmp_path / "scratch"))
    assert res.ok, res.summary() + "\n" + "\n".join(r.table() for _, r in res.comparisons if not r.ok)


def test_star_dump_series_in_a_subfolder_is_one_comparison(tmp_path):
    deck_dir = tmp_path / "deck"
    (deck_dir / "post").mkdir(parents=True)
    deck = DECK.format(pair="gran model hertz tangential history").replace(
        "dump d all custom 100 dump.tiny", "dump d all custom 100 post/dump*.tiny")
    (deck_dir / "in.tiny").write_text(deck)
    made = tmp_path / "made"
    shutil.copytree(deck_dir, made)
    run_file("in.tiny", cwd=str(made), log_file=str(made / "log.liggghts"), screen=io.StringIO())
    series = sorted(p.name for p in (made / "post").iterdir())
    assert series == ["dump0.tiny", "dump100.tiny", "dump200.tiny", "dump300.tiny", "dump400.tiny"]
    (made / "post" / "dump300.tiny").unlink()          # the stand-in misses one file of the series
    fake = _script(tmp_path / "fake.sh", f'mkdir -p post\ncp "{made}"/post/* post/\ncp "{made}/log.liggghts" .\n')
    res = regress(str(deck_dir / "in.tiny"), liggghts=fake, keep=str(tmp_path / "k"))
    label, rep = res.comparisons[0]
    assert label == "dump post/dump*.tiny"
    assert len(rep.frames) == 4 and rep.frames_only_in_b == [300] and rep.max_norm() == 0.0
    assert res.problems == ["dumps written only by pyliggghts: post/dump300.tiny"] and not res.ok


def test_variables_reach_both_programs(tiny, tmp_path, capsys):
    deck_dir = tmp_path / "deck"
    deck_dir.mkdir()
    (deck_dir / "in.tiny").write_text(tiny["deck"].read_text().replace("run 400", "run ${n}"))
    # the stand-in records its arguments, then writes the 400-step outputs
    fake = _script(tmp_path / "fake.sh", f'echo "$@" > args.txt\ncp "{tiny["out"]}/dump.tiny" .\n'
                                         f'cp "{tiny["out"]}/log.liggghts" .\n')
    keep = tmp_path / "k"
    assert regress_main([str(deck_dir / "in.tiny"), "--liggghts", fake, "--keep", str(keep), "-var", "n", "400"]) == 0
    assert (keep / "liggghts/args.txt").read_text().split() == ["-in", "in.tiny", "-log", "log.liggghts",
                                                                "-var", "n", "400"]
    assert "time: liggghts" in capsys.readouterr().out
    assert regress_main([str(deck_dir / "in.tiny"), "--liggghts", fake, "--var", "n"]) == 2


def test_every_output_is_compared_and_wall_clock_columns_are_skipped(tmp_path, capsys):
    deck_dir = tmp_path / "deck"
    (deck_dir / "post").mkdir(parents=True)
    deck = DECK.format(pair="gran model hertz tangential history").replace(
        "thermo_style custom step atoms ke", "thermo_style custom step atoms ke cpu tpcpu spcpu").replace(
        "run 400", "dump v all custom/vtk 200 post/tiny_*.vtk id type x y z vx vy vz radius\n"
                   "write_data data.tiny\nrun 400")
    (deck_dir / "in.tiny").write_text(deck)
    made = tmp_path / "made"
    shutil.copytree(deck_dir, made)
    run_file("in.tiny", cwd=str(made), log_file=str(made / "log.liggghts"), screen=io.StringIO())
    log = (made / "log.liggghts").read_text().splitlines()
    head = next(k for k, line in enumerate(log) if line.split()[:4] == ["Step", "Atoms", "KinEng", "CPU"])
    for k in range(head + 1, head + 6):  # another machine's timings
        words = log[k].split()
        log[k] = " ".join(words[:3] + ["12.5", "3e6", "99"])
    (made / "log.liggghts").write_text("\n".join(log) + "\n")
    fake = _script(tmp_path / "fake.sh", f'cp -r "{made}"/post "{made}"/dump.tiny "{made}"/data.tiny '
                                         f'"{made}"/log.liggghts .\n')
    res = regress(str(deck_dir / "in.tiny"), liggghts=fake, keep=str(tmp_path / "k"))
    assert res.ok, res.summary()
    assert [label for label, _ in res.comparisons] == ["dump post/tiny_*.vtk", "dump dump.tiny",
                                                       "thermo table (log.liggghts)"]
    vtk = res.comparisons[0][1]
    assert [f.timestep for f in vtk.frames] == [0, 200, 400]
    summary = res.summary()
    assert "    compared: 3 frames, 6 atoms, columns type x y z vx vy vz radius\n" in summary
    assert ("    compared: 1 thermo runs, 5 rows, columns Atoms KinEng; wall-clock columns not compared: "
            "CPU T/CPU S/CPU\n") in summary
    assert "not compared (neither dumps nor the log): data.tiny" in summary
