"""Hostile input never gives a Python traceback: bad numbers, broken data files, a 10 MB line,
deep and cyclic includes, an endless jump loop. Bad input exits 2 with `file:line:col: error:`;
the outputs written before the error are whole."""

import gzip

import pytest

from pyliggghts.deck import source
from pyliggghts.interp.interpreter import Interpreter

from .hostile import assert_clean_exit, assert_dump_complete, assert_outputs_whole, deck_text, main

BASE = deck_text("hertz_e1", 20).replace("dump d all custom 100", "dump d all custom 5")

# (name, old text, new text with {tok})
PLACES = [
    ("timestep", "timestep 1e-06", "timestep {tok}"),
    ("youngs", "peratomtype 5.e6 1.e7", "peratomtype {tok} 1.e7"),
    ("diameter", "set atom 1 diameter 0.01", "set atom 1 diameter {tok}"),
    ("position", "create_atoms 1 single -0.0045", "create_atoms 1 single {tok}"),
    ("run", "run 20", "run {tok}"),
    ("region", "block -0.1 0.1", "block {tok} 0.1"),
    ("skin", "neighbor 0.002", "neighbor {tok}"),
    ("velocity", "vx 0.5", "vx {tok}"),
    ("density", "density 2500", "density {tok}"),
]
TOKENS = ["1e", "nan", "inf", "-inf", "-0", "1e400", "0x10", "--1"]


@pytest.mark.parametrize("tok", TOKENS)
@pytest.mark.parametrize("place", PLACES, ids=[p[0] for p in PLACES])
def test_hostile_numbers_in_check_and_run(tmp_path, monkeypatch, place, tok):
    name, old, new = place
    assert old in BASE
    (tmp_path / "in.deck").write_text(BASE.replace(old, new.format(tok=tok)))
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["--check", "in.deck"])
    assert_clean_exit(rc, err)
    rc, out, err = main(["-in", "in.deck", "-screen", "none"])
    assert_clean_exit(rc, err)
    assert_outputs_whole(tmp_path)
    if rc == 2 and "run stopped" in err:  # a blow-up names the step and the Rayleigh fraction
        assert "% of the Rayleigh time" in err
        assert (tmp_path / "log.liggghts").read_text().splitlines()[-1].startswith("ERROR: run stopped: step ")


DATA_HEAD = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
read_data {name}
run 1
"""
GOOD_DATA = """LAMMPS data file

2 atoms
1 atom types

-0.1 0.1 xlo xhi
-0.1 0.1 ylo yhi
-0.1 0.1 zlo zhi

Atoms

1 1 0.01 2500 0.0 0.0 0.0
2 1 0.01 2500 0.02 0.0 0.0
"""
DATA_FILES = {
    "missing": None,
    "empty": b"",
    "blank": b"\n\n   \n",
    "binary": bytes(range(256)) * 4,
    "utf16": GOOD_DATA.encode("utf-16"),
    "truncated_header": GOOD_DATA[:40].encode(),
    "truncated_atoms": GOOD_DATA[: GOOD_DATA.index("2 1 0.01") + 9].encode(),
    "no_atoms_section": GOOD_DATA[: GOOD_DATA.index("Atoms")].encode(),
    "bad_number": GOOD_DATA.replace("2500 0.02", "2500 1e").encode(),
    "duplicate_id": GOOD_DATA.replace("2 1 0.01 2500 0.02", "1 1 0.01 2500 0.02").encode(),
}


@pytest.mark.parametrize("kind", list(DATA_FILES))
def test_broken_data_files_are_deck_errors_at_the_read_data_line(tmp_path, monkeypatch, kind):
    content = DATA_FILES[kind]
    if content is not None:
        (tmp_path / "data.bad").write_bytes(content)
    (tmp_path / "in.deck").write_text(DATA_HEAD.format(name="data.bad"))
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["-in", "in.deck", "-screen", "none"])
    assert rc == 2 and err.startswith("in.deck:7:"), err[:300]
    if kind == "duplicate_id":
        assert "atom ID 1 appears 2 times in Atoms (atom IDs must be unique)" in err
    assert_clean_exit(rc, err)
    assert (tmp_path / "log.liggghts").read_text().splitlines()[-1].startswith("ERROR: ")
    rc, out, err = main(["--check", "in.deck"])
    assert_clean_exit(rc, err)


def test_good_data_file_still_reads(tmp_path, monkeypatch):
    (tmp_path / "data.ok").write_text(GOOD_DATA)
    (tmp_path / "in.deck").write_text(DATA_HEAD.format(name="data.ok").replace("run 1\n", ""))
    monkeypatch.chdir(tmp_path)
    assert main(["-in", "in.deck", "-screen", "none"])[0] == 0


def test_ten_megabyte_line(tmp_path, monkeypatch):
    (tmp_path / "in.deck").write_text("units si\n#" + "x" * 10_000_000 + "\nno_such_command\n")
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["-in", "in.deck", "-screen", "none", "-log", "none"])
    assert rc == 2 and err.startswith("in.deck:3:1: error: unknown command 'no_such_command'")


def test_deep_include_and_include_cycle(tmp_path, monkeypatch):
    for k in range(12):  # 12 levels are fine
        (tmp_path / f"ok{k}.in").write_text(f"include ok{k + 1}.in\n" if k < 11 else "print deepest\n")
    for k in range(30):  # 30 are not
        (tmp_path / f"deep{k}.in").write_text(f"include deep{k + 1}.in\n" if k < 29 else "units si\n")
    (tmp_path / "a.in").write_text("units si\ninclude b.in\n")
    (tmp_path / "b.in").write_text("include a.in\n")
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["-in", "ok0.in", "-log", "none"])
    assert rc == 0 and "deepest" in out
    for deck in ("deep0.in", "a.in"):
        for mode in (["--check", deck], ["-in", deck, "-screen", "none", "-log", "none"]):
            rc, out, err = main(mode)
            assert rc == 2 and "include nesting deeper than 20 files" in err, err[:300]
            assert_clean_exit(rc, err)
    assert "cyclic" not in err and "a.in -> b.in" in err  # the message shows the chain


def test_endless_jump_loop_is_stopped_with_a_message(tmp_path, monkeypatch):
    monkeypatch.setattr(Interpreter, "max_jumps", 200)
    (tmp_path / "in.loop").write_text("label top\nprint again\njump SELF top\n")
    # a loop that ends: 5 passes of `next`
    (tmp_path / "in.ok").write_text("variable i loop 5\nlabel top\nprint pass$i\nnext i\njump SELF top\n")
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["-in", "in.loop", "-log", "none"])
    assert rc == 2 and err.startswith("in.loop:3:1: error: jump taken more than 200 times: the loop never ends")
    assert out.count("again") == 201
    rc, out, err = main(["-in", "in.ok", "-log", "none"])
    assert rc == 0 and [l for l in out.splitlines() if l.startswith("pass")] == [f"pass{k}" for k in range(1, 6)]


def test_binary_and_empty_decks(tmp_path, monkeypatch):
    (tmp_path / "in.bin").write_bytes(bytes(range(256)) * 8)
    (tmp_path / "in.empty").write_text("")
    monkeypatch.chdir(tmp_path)
    for mode in ([], ["--check"]):
        rc, out, err = main(mode + ["-in", "in.bin", "-screen", "none", "-log", "none"] if not mode else mode + ["in.bin"])
        assert rc == 2 and "not a text file" in err
        assert_clean_exit(rc, err)
    assert main(["-in", "in.empty", "-screen", "none", "-log", "none"])[0] == 0
    assert main(["-in", "missing.in", "-screen", "none", "-log", "none"])[0] == 2


def test_blow_up_keeps_every_dump_frame_whole(tmp_path, monkeypatch):
    # dt = 1e-3 s = 323 % of the Rayleigh time: the contact at step 3 shoots the spheres apart
    (tmp_path / "in.deck").write_text(BASE.replace("timestep 1e-06", "timestep 1e-3").replace("custom 5 ", "custom 1 "))
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["-in", "in.deck", "-screen", "none"])
    assert rc == 2 and "run stopped: step " in err and "% of the Rayleigh time" in err
    assert "step 3: " in err and "323 % of the Rayleigh time" in err and "(atoms 1)" in err
    assert assert_dump_complete(tmp_path / "dump.hertz_e1") == 3  # steps 0, 1, 2
    assert (tmp_path / "log.liggghts").read_text().splitlines()[-1].startswith("ERROR: run stopped: step ")


@pytest.mark.parametrize("word", ["xx", "%dx%d", "%"])
def test_dump_format_that_is_not_one_printf_value(tmp_path, monkeypatch, word):
    # found by the fuzz test: a TypeError traceback from the dump writer before
    (tmp_path / "in.deck").write_text(BASE.replace('format "%d %d %.17g', f'format "%d {word} %.17g'))
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["-in", "in.deck", "-screen", "none"])
    assert rc == 2 and f"Dump_modify format '{word}' for column 'type' is not a printf format" in err
    assert_clean_exit(rc, err)


def test_ten_megabyte_command_word_gives_a_short_message(tmp_path, monkeypatch):
    (tmp_path / "in.deck").write_text("units si\n" + "y" * 10_000_000 + "\n")
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["-in", "in.deck", "-screen", "none"])
    assert rc == 2 and err.startswith("in.deck:2:1: error: unknown command 'yyyy") and "(10000000 characters)" in err
    assert len(err) < 1000
    assert (tmp_path / "log.liggghts").read_text().splitlines()[-1].startswith("ERROR: unknown command 'yyyy")


HOSTILE_DATA = {
    "negative_radius": (GOOD_DATA.replace("2 1 0.01 2500 0.02", "2 1 -0.01 2500 0.02").encode(),
                        "data.bad:13: Invalid radius in Atoms section of data file"),
    "zero_id": (GOOD_DATA.replace("2 1 0.01 2500 0.02", "0 1 0.01 2500 0.02").encode(),
                "data.bad:13: Invalid atom ID 0 in Atoms section of data file"),
    "outside": (GOOD_DATA.replace("2500 0.02", "2500 0.5").encode(), "Did not assign all atoms correctly"),
    "nan": (GOOD_DATA.replace("2500 0.02", "2500 nan").encode(), "Did not assign all atoms correctly"),
    "velocity_id": ((GOOD_DATA + "\nVelocities\n\n1 0 0 0 0 0 0\n9 0 0 0 0 0 0\n").encode(),
                    "Invalid atom ID in Velocities section of data file: atom 9"),
    "1e12_atoms": (GOOD_DATA.replace("2 atoms", "1000000000000 atoms").encode(),
                   "data.bad:3: Per-processor system is too big"),
    "gzip": (gzip.compress(GOOD_DATA.encode()), "is gzip-compressed: unpack it first"),
    "gzip_bomb": (gzip.compress(b"\0" * (64 << 20)), "is gzip-compressed"),
}


@pytest.mark.parametrize("kind", list(HOSTILE_DATA))
def test_hostile_data_files_are_refused_with_the_reason(tmp_path, monkeypatch, kind):
    content, message = HOSTILE_DATA[kind]
    (tmp_path / "data.bad").write_bytes(content)
    (tmp_path / "in.deck").write_text(DATA_HEAD.format(name="data.bad"))
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["-in", "in.deck", "-screen", "none"])
    assert_clean_exit(rc, err)
    assert rc == 2 and err.startswith("in.deck:7:") and message in err.splitlines()[0], err[:300]


def test_read_data_dev_zero_fails_fast(tmp_path, monkeypatch):
    (tmp_path / "in.deck").write_text(DATA_HEAD.format(name="/dev/zero"))
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["-in", "in.deck", "-screen", "none"])
    assert rc == 2 and "data file '/dev/zero' contains NUL bytes" in err


def test_latin1_comment_in_a_data_file_reads(tmp_path, monkeypatch):
    (tmp_path / "data.ok").write_bytes(GOOD_DATA.replace("2 atoms\n", "2 atoms # \xe9t\xe9\n")
                                       .encode("latin-1"))
    (tmp_path / "in.deck").write_text(DATA_HEAD.format(name="data.ok"))
    monkeypatch.chdir(tmp_path)
    assert main(["-in", "in.deck", "-screen", "none"])[0] == 0


@pytest.mark.parametrize("kind", ["dev_zero", "gzip_bomb"])
def test_deck_that_is_a_device_or_a_gzip_bomb_fails_at_once(tmp_path, monkeypatch, kind):
    if kind == "gzip_bomb":
        monkeypatch.setattr(source, "MAX_DECK_BYTES", 4 << 20)  # the real cap is 256 MiB: kept quick here
        (tmp_path / "in.bomb.gz").write_bytes(gzip.compress(b"#" * (64 << 20)))  # 64 MiB in 64 kB
        (tmp_path / "in.deck").write_text("include in.bomb.gz\n")
        message = "error: cannot read deck '" + str(tmp_path / "in.bomb.gz") + "': larger than 4 MiB"
    else:
        (tmp_path / "in.deck").write_text("include /dev/zero\n")
        message = "'/dev/zero' is not a text file (it contains NUL bytes)"
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["-in", "in.deck", "-screen", "none", "-log", "none"])
    assert rc == 2 and "Traceback" not in err and message in err, err
