"""read_dump / read_log on constructed files and on the real program's output."""

from __future__ import annotations

import gzip
import pathlib

import numpy as np
import pytest

from pyliggghts.io.dump import DumpFormatError, read_dump, read_log
from pyliggghts.tools.compare_cli import detect_kind

REFS = pathlib.Path(__file__).resolve().parents[2] / "reference_outputs"


def frame_text(step, rows, columns="id type x vx", bounds="ff ff ff"):
    head = [f"ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", str(len(rows)),
            f"ITEM: BOX BOUNDS {bounds}", "-0.1 0.1", "-0.2 0.2", "0 0.15", f"ITEM: ATOMS {columns} "]
    return "\n".join(head + [" ".join(repr(v) if isinstance(v, float) else str(v) for v in r) + " "
                             for r in rows]) + "\n"


def test_full_precision_values_round_trip_bit_for_bit(tmp_path):
    x = 0.1 + 0.2          # 0.30000000000000004: needs 17 digits
    p = tmp_path / "dump.one"
    p.write_text(frame_text(0, [(1, 1, x, -0.0), (2, 1, 1e-300, 5e-324)]))
    (f,) = read_dump(p)
    assert f.timestep == 0 and f.natoms == 2
    assert f.columns == ("id", "type", "x", "vx")
    assert f.boundary == "ff ff ff"
    np.testing.assert_array_equal(f.box, [[-0.1, 0.1], [-0.2, 0.2], [0.0, 0.15]])
    assert f.column("x")[0] == x
    assert f.column("vx")[1] == 5e-324
    assert np.signbit(f.column("vx")[0])           # -0 kept


def test_unsorted_atoms_are_kept_in_file_order_and_sort_by_id(tmp_path):
    p = tmp_path / "dump.u"
    p.write_text(frame_text(100, [(3, 2, 0.3, 3.0), (1, 1, 0.1, 1.0), (2, 1, 0.2, 2.0)]))
    (f,) = read_dump(p)
    assert list(f.ids) == [3, 1, 2]
    s = f.sorted_by_id()
    assert list(s.ids) == [1, 2, 3]
    assert list(s.column("vx")) == [1.0, 2.0, 3.0]


def test_star_series_is_ordered_by_timestep_not_by_name(tmp_path):
    for step in (0, 500, 1000, 10000):
        (tmp_path / f"dump.{step}.txt").write_text(frame_text(step, [(1, 1, float(step), 0.0)]))
    frames = read_dump(tmp_path / "dump.*.txt")
    assert [f.timestep for f in frames] == [0, 500, 1000, 10000]


def test_gzip_and_star_gzip_series(tmp_path):
    text = frame_text(0, [(1, 1, 0.5, 0.0)]) + frame_text(10, [(1, 1, 0.25, 0.0)])
    with gzip.open(tmp_path / "dump.z.gz", "wt") as fh:
        fh.write(text)
    assert [f.column("x")[0] for f in read_dump(tmp_path / "dump.z.gz")] == [0.5, 0.25]
    # asking for the plain name finds the committed .gz
    assert len(read_dump(tmp_path / "dump.z")) == 2
    for step in (0, 20):
        with gzip.open(tmp_path / f"d.{step}.gz", "wt") as fh:
            fh.write(frame_text(step, [(1, 1, 1.0, 0.0)]))
    assert [f.timestep for f in read_dump(tmp_path / "d.*.gz")] == [0, 20]


def test_triclinic_box_and_periodic_boundary_string(tmp_path):
    text = ("ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS xy xz yz pp pp ff\n"
            "0 1 0.1\n0 2 0.2\n0 3 0.3\nITEM: ATOMS id x\n1 0.5\n")
    (tmp_path / "t").write_text(text)
    (f,) = read_dump(tmp_path / "t")
    assert f.boundary == "pp pp ff"
    assert f.box.shape == (3, 3) and f.box[2, 2] == 0.3


def test_truncated_frame_names_file_and_line(tmp_path):
    p = tmp_path / "dump.bad"
    p.write_text(frame_text(0, [(1, 1, 0.5, 0.0), (2, 1, 0.6, 0.0)]).rsplit("\n", 2)[0] + "\n")
    with pytest.raises(DumpFormatError, match=r"dump\.bad:\d+: file ends inside a frame"):
        read_dump(p)
    p.write_text(frame_text(0, [(1, 1, 0.5)]) )
    with pytest.raises(DumpFormatError, match=r"dump\.bad:10: expected 4 values per atom line"):
        read_dump(p)
    p.write_text("hello\n")
    with pytest.raises(DumpFormatError, match=r"dump\.bad:1: expected 'ITEM: TIMESTEP'"):
        read_dump(p)


def test_reads_the_real_programs_dump():
    frames = read_dump(REFS / "hertz_headon" / "dump.hertz_headon")
    assert len(frames) == 31 and [f.timestep for f in frames[:3]] == [0, 100, 200]
    f0 = frames[0]
    assert f0.columns[:4] == ("id", "type", "mass", "radius")
    # mass of a 10 mm, 2500 kg/m^3 sphere as LIGGGHTS computes it: (((4 pi/3) R) R) R rho
    r = 0.005
    assert f0.column("mass")[0] == 4.0 * np.pi / 3.0 * r * r * r * 2500.0
    assert f0.column("vx").tolist() == [0.5, -0.5]


def test_reads_a_gzipped_many_body_reference_with_lost_atoms():
    frames = read_dump(REFS / "many_cylinder_lost" / "dump.many_cylinder_lost.gz")
    counts = [f.natoms for f in frames]
    assert counts[0] == 200 and counts[-1] < 200          # atoms left the box
    assert all(a >= b for a, b in zip(counts, counts[1:]))


def test_read_log_of_the_real_program_two_runs():
    runs = read_log(REFS / "two_runs_pre_no" / "log.liggghts")
    assert len(runs) == 2
    assert runs[0].columns == ("Step", "Atoms", "KinEng")
    assert runs[0].column("Step").tolist() == [0, 1000, 1300]
    # the `pre no` run prints its table without a "Memory usage" line
    assert runs[1].column("Step").tolist() == [1300, 2000, 3000, 4000]
    assert runs[1].column("KinEng")[0] == 0.00015787479
    assert runs[0].column("KinEng")[-1] == runs[1].column("KinEng")[0]
    assert runs[0].summary == {"steps": 1300, "atoms": 2, "neighbor_builds": 0, "dangerous_builds": 0}
    assert runs[1].summary["neighbor_builds"] == 1


def test_read_log_counts_lost_atoms_and_skips_warnings(tmp_path):
    runs = read_log(REFS / "many_cylinder_lost" / "log.liggghts")
    assert len(runs) == 1
    assert runs[0].column("Atoms").tolist() == [200, 200, 169, 126, 85, 39]
    log = tmp_path / "log.liggghts"
    log.write_text("LIGGGHTS (Version x)\nthermo_style custom step atoms ke\n"
                   "Memory usage per processor = 4 Mbytes\n"
                   "    Step    Atoms         KinEng \n       0       20              0 \n"
                   "WARNING: time-step is 30 % of rayleigh time\n"
                   "     500       20  3.1430235e-05 \n"
                   "Loop time of 0.004 on 1 procs for 500 steps with 20 atoms\n")
    (run,) = read_log(log)
    assert run.rows.shape == (2, 3) and run.column("KinEng")[1] == 3.1430235e-05


def test_read_log_with_a_compute_column_printed_as_a_number():
    """thermo_style custom step atoms ke c_1 vol prints the header `Step Atoms KinEng 1 Volume`."""
    runs = read_log(REFS / "tutorial_packing" / "log.liggghts")
    assert [r.columns for r in runs] == [("Step", "Atoms", "KinEng", "1", "Volume")] * 3
    assert runs[0].column("Atoms").tolist() == [0, 338]       # INFO lines between the rows skipped
    assert runs[1].column("Step").tolist() == [1, 1000, 2000, 2001]
    assert runs[2].column("1")[-1] == 0.0046074118


@pytest.mark.parametrize("cut_at", ["mid_row", "missing_rows", "after_header", "after_timestep"])
def test_last_frame_cut_short_keeps_the_complete_frames_and_reports_the_cut(tmp_path, cut_at):
    whole = frame_text(0, [(1, 1, 0.5, 0.0), (2, 1, 0.6, 0.0)]) + frame_text(10, [(1, 1, 0.25, 0.0)])
    last = frame_text(20, [(1, 1, 0.125, 1.5), (2, 1, 0.75, 2.5)])
    tail = {"mid_row": last[:-6], "missing_rows": last.rsplit("\n", 2)[0] + "\n",
            "after_header": last.split("ITEM: ATOMS")[0], "after_timestep": "ITEM: TIMESTEP\n20\n"}[cut_at]
    p = tmp_path / "dump.7"
    p.write_text(whole + tail)
    frames = read_dump(p)
    assert [f.timestep for f in frames] == [0, 10] and frames[1].column("x").tolist() == [0.25]
    n_lines = (whole + tail).count("\n") + (not tail.endswith("\n"))
    assert frames.cut == [f"{p}:{n_lines}: the last frame (from line 22) is cut short: the file ends where "
                          + {"mid_row": "the rest of atom line 2", "missing_rows": "atom line 2 of 2",
                             "after_header": "the atoms section", "after_timestep": "the atoms section"}[cut_at]
                          + " should be"]
    assert read_dump(tmp_path / "dump.*").cut == frames.cut  # a series reports it too


def test_damage_before_the_last_frame_is_still_an_error(tmp_path):
    p = tmp_path / "dump.bad"
    rows = frame_text(0, [(1, 1, 0.5, 0.0), (2, 1, 0.6, 0.0)])
    p.write_text(rows.replace("2 1 0.6 0.0 \n", "2 1 0.6\n") + frame_text(10, [(1, 1, 0.25, 0.0)]))
    with pytest.raises(DumpFormatError, match=r"dump\.bad:11: expected 4 values per atom line"):
        read_dump(p)


def test_gzip_bomb_and_endless_line_are_refused_without_reading_them_whole(tmp_path):
    p = tmp_path / "dump.bomb.gz"
    with gzip.open(p, "wb") as fh:  # 256 MB of zeros in ~250 kB: one endless line
        for _ in range(256):
            fh.write(b"\0" * (1 << 20))
    with pytest.raises(DumpFormatError, match=r"dump\.bomb\.gz:1: line longer than 1048576 characters"):
        read_dump(p)


def test_log_gzip_bomb_is_refused_after_one_line(tmp_path):
    p = tmp_path / "log.bomb.gz"
    with gzip.open(p, "wb") as fh:
        for _ in range(64):
            fh.write(b"x" * (1 << 20))
    with pytest.raises(DumpFormatError, match=r"log\.bomb\.gz:1: more than 50000000 lines or a line longer"):
        read_log(p)
    assert detect_kind(str(p)) == "log"  # the kind is told from a bounded first read


def test_to_pandas_of_the_real_programs_dump():
    pandas = pytest.importorskip("pandas")
    frames = read_dump(REFS / "hertz_headon" / "dump.hertz_headon")  # LIGGGHTS 3.8's, 31 frames of 2 atoms
    table = frames.to_pandas()
    assert list(table.columns[:4]) == ["timestep", "id", "type", "mass"] and len(table) == 2 * len(frames)
    assert table["id"].dtype == np.int64 and table["timestep"].dtype == np.int64
    last = frames[-1]
    np.testing.assert_array_equal(table[table.timestep == last.timestep]["vx"].to_numpy(), last.column("vx"))
    one = last.to_pandas()
    assert one.attrs["timestep"] == last.timestep and list(one.columns) == list(last.columns)
    assert isinstance(one, pandas.DataFrame)


def test_to_pandas_without_pandas_says_how_to_get_it(tmp_path, monkeypatch):
    import builtins

    p = tmp_path / "dump.one"
    p.write_text(frame_text(0, [(1, 1, 0.5, 0.0)]))
    frames = read_dump(p)
    real_import = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas":
            raise ImportError("No module named 'pandas'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(ImportError, match=r"to_pandas\(\) needs pandas.*pip install pandas"):
        frames.to_pandas()
