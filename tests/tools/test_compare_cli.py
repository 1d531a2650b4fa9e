"""`pyliggghts compare` on constructed dumps and logs with known differences (a changed value,
a missing atom, a missing frame, reordered atoms, `*` series), exit codes, JSON, and --plot."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from pyliggghts.tools.compare import compare_dumps
from pyliggghts.tools.compare_cli import compare_main, detect_kind
from pyliggghts.viz.difference import difference_series, log_difference_series

COLUMNS = ("id", "type", "x", "vx", "fx")


def atoms(step):
    """Three atoms whose values depend on the step (id, type, x, vx, fx)."""
    return [[1, 1, 0.001 * step, 0.5, -2.0],
            [2, 1, -0.25, 0.125 + step, 3.0],
            [3, 2, 0.75, -1.5, 1e-3 * step]]


def dump_text(frames):
    out = []
    for step, rows in frames:
        out += ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", str(len(rows)),
                "ITEM: BOX BOUNDS ff ff ff", "-1 1", "-1 1", "-1 1", "ITEM: ATOMS " + " ".join(COLUMNS)]
        out += [" ".join(repr(float(v)) if k > 1 else str(int(v)) for k, v in enumerate(r)) for r in rows]
    return "\n".join(out) + "\n"


STEPS = (0, 10, 20, 30)


def write(path, frames=None):
    path.write_text(dump_text(frames if frames is not None else [(s, atoms(s)) for s in STEPS]))
    return str(path)


def run(argv, capsys):
    rc = compare_main(argv)
    return rc, capsys.readouterr()


def test_identical_dumps_exit_0(tmp_path, capsys):
    a, b = write(tmp_path / "a"), write(tmp_path / "b")
    rc, out = run([a, b], capsys)
    assert rc == 0
    assert "result: OK (bit-identical)" in out.out
    assert "frames: 4 matched, 0 only in A, 0 only in B; atoms: 12 matched, 0 missing" in out.out


def test_one_changed_value_is_found_with_its_size_and_step(tmp_path, capsys):
    frames = [(s, atoms(s)) for s in STEPS]
    frames[1][1][1][3] = 10.125 + 3e-9      # step 10, atom 2, vx (was 10.125)
    a, b = write(tmp_path / "a"), write(tmp_path / "b", frames)
    rc, out = run([a, b, "--json"], capsys)
    assert rc == 1
    rep = json.loads(out.out)
    vx = next(c for c in rep["columns"] if c["column"] == "vx")
    diff = abs((10.125 + 3e-9) - 10.125)
    assert vx["max_abs"] == diff
    assert vx["max_norm"] == diff / (10.125 + 3e-9)   # |a-b| / max(|a|, |b|, column scale)
    assert (vx["n_values"], vx["n_identical"], vx["n_exceeded"]) == (12, 11, 1)
    assert (vx["worst_step"], vx["worst_id"], vx["first_exceeded_step"]) == (10, 2, 10)
    assert rep["first_exceeded"] == [10, ["vx"]]
    others = [c for c in rep["columns"] if c["column"] != "vx"]
    assert all(c["max_abs"] == 0.0 and c["n_identical"] == 12 for c in others)
    # within a looser tolerance it passes
    assert run([a, b, "--rtol", "1e-9"], capsys)[0] == 0
    assert run([a, b, "--atol", "1e-8"], capsys)[0] == 0


def test_missing_atom_missing_frame_and_reordered_atoms(tmp_path, capsys):
    frames = [(s, atoms(s)[::-1]) for s in STEPS if s != 30]        # reordered, no step 30
    frames[2] = (20, [r for r in atoms(20) if r[0] != 3])           # atom 3 missing at step 20
    a, b = write(tmp_path / "a"), write(tmp_path / "b", frames)
    rc, out = run([a, b, "--json", str(tmp_path / "r.json")], capsys)
    assert rc == 1
    rep = json.loads((tmp_path / "r.json").read_text())
    assert rep["frames_only_in_a"] == [30] and rep["frames_only_in_b"] == []
    assert rep["missing_atoms"] == [[20, 3, "b"]]
    assert rep["max_norm"] == 0.0                     # the matched values are all identical
    assert "steps only in A" in out.out and "1 atoms missing, first: step 20 id 3 not in B" in out.out
    # reordering alone is no difference
    b2 = write(tmp_path / "b2", [(s, atoms(s)[::-1]) for s in STEPS])
    assert run([a, b2], capsys)[0] == 0


def test_dump_series_with_star(tmp_path, capsys):
    for folder in ("A", "B"):
        (tmp_path / folder).mkdir()
        for s in STEPS:
            rows = atoms(s)
            if folder == "B" and s == 20:
                rows[0][4] = -2.0 * (1 + 1e-6)
            (tmp_path / folder / f"dump.{s}.txt").write_text(dump_text([(s, rows)]))
    a, b = str(tmp_path / "A" / "dump.*.txt"), str(tmp_path / "B" / "dump.*.txt")
    assert detect_kind(a) == "dump"
    rc, out = run([a, b, "--rtol", "1e-7", "--json"], capsys)
    assert rc == 1
    rep = json.loads(out.out)
    assert len(rep["frames"]) == 4 and rep["first_exceeded"] == [20, ["fx"]]
    assert run([a, b, "--rtol", "1e-5"], capsys)[0] == 0


LOG = """LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, compiled ...)
run 2000
Step Atoms KinEng 
       0        2 {k0} 
    1000        2 {k1} 
    2000        2 0.0015 
Loop time of 0.1 on 1 procs for 2000 steps with 2 atoms
"""


def test_logs_are_detected_and_compared_with_8_digit_default(tmp_path, capsys):
    a = tmp_path / "log.a"
    b = tmp_path / "log.b"
    a.write_text(LOG.format(k0="0.0051234567", k1="0.0031234567"))
    b.write_text(LOG.format(k0="0.0051234567", k1="0.0031234568"))
    assert detect_kind(str(a)) == "log"
    rc, out = run([str(a), str(b)], capsys)       # 1 in the 8th digit: below the 2e-7 default
    assert rc == 0 and "compare logs" in out.out
    rc, out = run([str(a), str(b), "--rtol", "1e-9", "--json"], capsys)
    assert rc == 1
    rep = json.loads(out.out)
    ke = next(c for c in rep["columns"] if c["column"] == "KinEng")
    assert ke["max_abs"] == pytest.approx(1e-10, rel=1e-6) and ke["worst_id"] == 1000
    steps, series = log_difference_series(str(a), str(b))
    assert list(steps) == [0, 1000, 2000]
    assert series["KinEng"][0] == 0.0 and series["KinEng"][2] == 0.0
    assert series["KinEng"][1] == abs(0.0031234568 - 0.0031234567) / 0.0051234567   # column scale


def test_unreadable_or_mixed_inputs_exit_2(tmp_path, capsys):
    a = write(tmp_path / "a")
    log = tmp_path / "log"
    log.write_text(LOG.format(k0="1", k1="2"))
    rc, out = run([a, str(log)], capsys)
    assert rc == 2 and "not the same kind" in out.err
    rc, out = run([a, str(tmp_path / "nope")], capsys)
    assert rc == 2 and "nope" in out.err and "Traceback" not in out.err
    bad = tmp_path / "bad"
    bad.write_text("ITEM: TIMESTEP\nten\n")
    rc, out = run([a, str(bad)], capsys)
    assert rc == 2 and "bad:2" in out.err


def test_plot_writes_a_png_of_the_per_frame_differences(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    frames = [(s, atoms(s)) for s in STEPS]
    frames[2][1][0][2] = 0.02 + 1e-12               # step 20, atom 1, x
    a, b = write(tmp_path / "a"), write(tmp_path / "b", frames)
    steps, series = difference_series(compare_dumps(a, b))
    assert list(steps) == list(STEPS)
    x = series["x"]
    assert x[2] == abs((0.02 + 1e-12) - 0.02) / 0.75 and x[0] == x[1] == x[3] == 0.0   # scale: max |x| = 0.75
    assert all(np.all(series[c] == 0.0) for c in ("vx", "fx", "type"))
    png = tmp_path / "d.png"
    rc, out = run([a, b, "--plot", str(png)], capsys)
    assert rc == 1
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000


def test_plot_without_matplotlib_says_how_to_install_it(tmp_path, capsys, monkeypatch):
    for name in ("matplotlib", "matplotlib.figure", "matplotlib.backends.backend_agg"):
        monkeypatch.setitem(sys.modules, name, None)   # import of these now raises ImportError
    a, b = write(tmp_path / "a"), write(tmp_path / "b")
    rc, out = run([a, b, "--plot", str(tmp_path / "p.png")], capsys)
    assert rc == 2
    assert "pip install pyliggghts[plot]" in out.err and "Traceback" not in out.err
    assert not (tmp_path / "p.png").exists()


def test_help_names_the_subcommand(capsys):
    assert compare_main(["--help"]) == 0
    assert capsys.readouterr().out.startswith("usage: pyliggghts compare")


def test_plot_subcommand_writes_the_image_whatever_the_differences(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    from pyliggghts.tools.plot_cli import difference_main as plot_main

    frames = [(s, atoms(s)) for s in STEPS]
    frames[3][1][2][4] = 0.5                     # a large difference: still exit 0, the plot is the product
    a, b = write(tmp_path / "a"), write(tmp_path / "b", frames)
    out = tmp_path / "x.png"
    assert plot_main([a, b, "-o", str(out)]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert plot_main([a, str(tmp_path / "missing"), "-o", str(out)]) == 2
    assert plot_main(["--help"]) == 0


def test_dump_with_its_last_frame_cut_compares_the_complete_frames_and_says_so(tmp_path, capsys):
    a = write(tmp_path / "a")
    text = dump_text([(s, atoms(s)) for s in STEPS])
    (tmp_path / "b").write_text(text[:-10])  # the run was killed while writing step 30
    rc, out = run([a, str(tmp_path / "b")], capsys)
    assert rc == 1
    assert "frames: 3 matched, 1 only in A, 0 only in B" in out.out
    assert f"note: {tmp_path / 'b'}:48: the last frame (from line 37) is cut short: the file ends where the " \
           f"rest of atom line 3 should be" in out.out
    rc, out = run([str(tmp_path / "b"), str(tmp_path / "b")], capsys)
    assert rc == 0 and "result: OK (bit-identical)" in out.out
