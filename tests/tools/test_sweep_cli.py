"""`pyliggghts sweep`: the same six cases on the local pool, on a Dask LocalCluster and one by
one as `pyliggghts -var ...` give the same table and the same dump bytes; a failing case is
recorded and the rest complete; --resume runs nothing again.

The deck (data/sweep/in.pair: two spheres colliding, 200 steps, hertz + history) includes
materials.in and dumps into post/, so the case folders must get both. The rebound values
and dump digests were written by LIGGGHTS 3.8 (Debian) for the same -var values. Of the
single runs two are fresh `python -m pyliggghts` processes and four go through the same
`main()` in this process (a fresh process per case costs seconds of start-up each)."""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pyliggghts.tools.cli import main
from pyliggghts.tools.sweep import SweepResult, read_table, sweep
from pyliggghts.tools.sweep_case import CaseResult, printed_values
from pyliggghts.tools.sweep_cases import (SweepSpecError, VarSpec, case_key, deck_inputs, grid,
                                          latin_hypercube, parse_var, zipped)

DATA = Path(__file__).parent / "data" / "sweep"
DECK = DATA / "in.pair"
VARS = ["--var", "e=0.3:0.9:3", "--var", "mu=0.2,0.5"]
CASES = [(e, mu) for e in ("0.3", "0.6", "0.9") for mu in ("0.2", "0.5")]
# LIGGGHTS 3.8: `print "rebound = ${rebound}"` and md5 of post/dump.pair per (e, mu)
LIGGGHTS = {
    ("0.3", "0.2"): (0.14758459826254, "abbbef4dd417c202895f418595ce6028"),
    ("0.3", "0.5"): (0.147720870092179, "da4102c0c8948979b7f52b142ca36dcb"),
    ("0.6", "0.2"): (0.0917694635307475, "dc58f589594536c2127a681986b13b05"),
    ("0.6", "0.5"): (0.0933120725169566, "aaac81d0e0fd84afe96a70615ac2ed6d"),
    ("0.9", "0.2"): (0.0307089440467333, "a0a580f36f5c717e6ede65f7bf0bd55a"),
    ("0.9", "0.5"): (0.0370350199267806, "7ec08d89f82745c7d93d126c015e9c60"),
}
SRC = str(Path(__file__).resolve().parents[2] / "src")


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = SRC + os.pathsep + env.get("PYTHONPATH", "")
    return env


FRESH = CASES[:2]  # run in their own `pyliggghts` processes; the others through the same main() here


def _argv(e: str, mu: str) -> list[str]:
    return ["-var", "e", e, "-var", "mu", mu, "-in", "in.pair", "-screen", "screen.txt"]


@pytest.fixture(scope="module")
def single_runs(tmp_path_factory) -> dict:
    """Each case run alone, `pyliggghts -var e E -var mu MU in.pair` in a copy of the deck's folder."""
    root = tmp_path_factory.mktemp("single")
    procs, out = {}, {}
    for e, mu in CASES:
        work = root / f"e{e}_mu{mu}"
        shutil.copytree(DATA, work)
        if (e, mu) in FRESH:
            procs[(e, mu)] = subprocess.Popen([sys.executable, "-m", "pyliggghts", *_argv(e, mu)], cwd=work,
                                              env=_env())
    here = os.getcwd()
    try:
        for e, mu in CASES:
            if (e, mu) not in FRESH:
                os.chdir(root / f"e{e}_mu{mu}")
                assert main(_argv(e, mu)) == 0
    finally:
        os.chdir(here)
    for proc in procs.values():
        assert proc.wait(timeout=300) == 0
    for e, mu in CASES:
        work = root / f"e{e}_mu{mu}"
        out[(e, mu)] = ((work / "post" / "dump.pair").read_bytes(),
                        printed_values((work / "screen.txt").read_text())["rebound"])
    return out


def _dumps(result_dir: Path) -> dict:
    table = read_table(str(result_dir / "sweep.csv"))
    return {(f"{row['e']:.10g}", f"{row['mu']:.10g}"): (result_dir / row["folder"] / "post" / "dump.pair").read_bytes()
            for row in table}


def _same_but_times(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal tables but for the run times (NaN equal to NaN)."""
    if a.dtype.names != b.dtype.names:
        return False
    return all(np.array_equal(a[n], b[n], equal_nan=a[n].dtype.kind == "f") for n in a.dtype.names if n != "seconds")


def test_pool_and_dask_give_the_table_and_dumps_of_single_runs(tmp_path, single_runs, capsys):
    distributed = pytest.importorskip("distributed")
    pool_out, dask_out = tmp_path / "pool", tmp_path / "dask"
    assert main(["sweep", str(DECK), *VARS, "--workers", "2", "--out", str(pool_out), "-q"]) == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        assert main(["sweep", str(DECK), *VARS, "--scheduler", cluster.scheduler_address,
                     "--out", str(dask_out), "-q"]) == 0
    assert "6 cases (6 run, 0 resumed), 0 failed" in capsys.readouterr().out

    pool, dask = read_table(str(pool_out / "sweep.csv")), read_table(str(dask_out / "sweep.csv"))
    assert list(pool.dtype.names) == ["case", "key", "e", "mu", "status", "seconds", "Step", "Atoms", "KinEng",
                                      "rebound", "error", "folder"]
    assert _same_but_times(pool, dask)
    assert list(pool["status"]) == ["ok"] * 6 and len(set(pool["key"])) == 6
    assert [(f"{e:.10g}", f"{mu:.10g}") for e, mu in zip(pool["e"], pool["mu"])] == CASES
    assert (pool["Step"] == 200).all() and (pool["Atoms"] == 2).all()
    # the printed value, read back from each case's screen text, is LIGGGHTS's
    assert list(pool["rebound"]) == [LIGGGHTS[c][0] for c in CASES]
    assert (np.diff(pool["KinEng"][::2]) > 0).all()  # more restitution, more energy kept

    pool_dumps, dask_dumps = _dumps(pool_out), _dumps(dask_out)
    for case in CASES:
        dump, rebound = single_runs[case]
        assert pool_dumps[case] == dump and dask_dumps[case] == dump, case
        assert rebound == LIGGGHTS[case][0]
        assert hashlib.md5(dump).hexdigest() == LIGGGHTS[case][1], case  # and LIGGGHTS's bytes
    folder = pool_out / pool["folder"][0]
    assert sorted(p.name for p in folder.iterdir()) == ["case.json", "log.liggghts", "materials.in", "post",
                                                       "result.json", "screen.txt"]


def test_a_failing_case_is_recorded_the_rest_complete_and_resume_runs_nothing(tmp_path, capsys):
    out = tmp_path / "s"
    cases = [{"e": 0.5, "mu": 0.3}, {"e": 1.5, "mu": 0.3}, {"e": 0.7, "mu": 0.3}]
    result = sweep(DECK, cases, executor="serial", out=str(out), progress=False)
    assert [c.status for c in result.cases] == ["ok", "failed", "ok"]
    (bad,) = result.failed
    assert bad.error == (f"{bad.folder}/materials.in:3:69: error: 0.05 < coefficientRestitution <= 1 "
                         "required (types 1-1: 1.5)")
    assert bad.thermo == {} and "rebound" not in bad.printed
    assert [c.thermo["Step"] for c in result.cases if c.ok] == [200, 200]
    table = result.table
    assert np.isnan(table["rebound"][1]) and np.isfinite(table["rebound"][[0, 2]]).all()
    assert table["error"][1] == bad.error and table["error"][0] == ""

    stamps = {p: p.stat().st_mtime_ns for p in out.glob("case_*/*")}
    assert main(["sweep", str(DECK), "--var", "e=0.5,1.5,0.7", "--var", "mu=0.3", "--zip", "--resume",
                 "--out", str(out), "--workers", "0"]) == 1  # a case failed (before): exit 1
    captured = capsys.readouterr()
    assert "3 cases (0 run, 3 resumed), 1 failed" in captured.out
    assert "sweep: 3/3 done, 0 running, 1 failed, 3 resumed" in captured.err
    assert {p: p.stat().st_mtime_ns for p in out.glob("case_*/*")} == stamps
    again = read_table(str(out / "sweep.csv"))
    assert _same_but_times(again, table)

    retried = sweep(DECK, cases, executor="serial", out=str(out), resume=True, retry_failed=True, progress=False)
    assert retried.resumed == 2 and retried.cases[1].status == "failed"


def test_a_case_listed_twice_runs_once(tmp_path):
    result = sweep(DECK, [{"e": "0.5"}, {"e": "0.5"}], executor="serial", out=str(tmp_path), progress=False)
    assert len(result.cases) == 2 and result.cases[0] is result.cases[1]
    assert len(list(tmp_path.glob("case_*"))) == 1
    assert result.table["rebound"][0] == result.table["rebound"][1]


def test_var_specs_and_their_combinations():
    assert parse_var("e=0.3:0.9:7").grid_values() == ("0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9")
    assert parse_var("mu=0.2,0.4,0.6") == VarSpec("mu", values=("0.2", "0.4", "0.6"))
    assert parse_var("n=3").values == ("3",)
    for bad in ("e", "e=", "1e=2", "e=1:2:0", "e=a:b:3", "e=1,,2", "e=1:2:3:4"):
        with pytest.raises(SweepSpecError):
            parse_var(bad)
    with pytest.raises(SweepSpecError, match="needs a count"):
        parse_var("e=0:1").grid_values()
    specs = [parse_var("a=1,2"), parse_var("b=x,y,z")]
    assert grid(specs) == [{"a": "1", "b": "x"}, {"a": "1", "b": "y"}, {"a": "1", "b": "z"},
                           {"a": "2", "b": "x"}, {"a": "2", "b": "y"}, {"a": "2", "b": "z"}]
    assert zipped([parse_var("a=1,2,3"), parse_var("b=x,y,z"), parse_var("c=7")])[1] == {"a": "2", "b": "y", "c": "7"}
    with pytest.raises(SweepSpecError, match="equally many"):
        zipped(specs)
    with pytest.raises(SweepSpecError, match="more than once"):
        grid([parse_var("a=1"), parse_var("a=2")])
    lhs = latin_hypercube([parse_var("u=0:1"), parse_var("v=10:20:5")], 8, seed=3)
    assert lhs == latin_hypercube([parse_var("u=0:1"), parse_var("v=10:20:5")], 8, seed=3)
    for name, lo, hi in (("u", 0, 1), ("v", 10, 20)):
        strata = sorted(int((float(c[name]) - lo) / (hi - lo) * 8) for c in lhs)
        assert strata == list(range(8))  # every eighth of the range used once


def test_printed_values_are_the_name_value_lines_only():
    screen = """Setting up run at Thu Dec 17 21:33:58 2026
Memory usage per processor = 4.00262 Mbytes
    Step    Atoms         KinEng
     200        2  9.3099737e-05
Loop time of 0.037796 on 1 procs for 200 steps with 2 atoms
Nlocal:    2 ave 2 max 2 min
Total # of neighbors = 1
Dangerous builds = 0
angle 31.25
height: 0.012
a = 1 b=-2.5e-3, c = 4
the angle is 30 degrees
angle 32.5
"""
    assert printed_values(screen) == {"angle": 32.5, "height": 0.012, "a": 1.0, "b": -2.5e-3, "c": 4.0}


def test_the_key_follows_the_deck_its_includes_and_the_variables(tmp_path):
    work = tmp_path / "deck"
    shutil.copytree(DATA, work)
    (work / "post" / "dump.pair").write_text("an old output\n")
    deck = str(work / "in.pair")
    inputs = deck_inputs(deck, {"e": "0.5"})
    assert inputs.files == ("materials.in",) and inputs.folders == ("post",)
    key = case_key(deck, inputs, {"e": "0.5", "mu": "0.3"})
    assert key == case_key(deck, inputs, {"mu": "0.3", "e": "0.5"})
    assert key != case_key(deck, inputs, {"e": "0.50", "mu": "0.3"})
    (work / "post" / "dump.pair").write_text("another output\n")
    assert case_key(deck, inputs, {"e": "0.5", "mu": "0.3"}) == key
    with open(work / "materials.in", "a") as fh:
        fh.write("# changed\n")
    assert case_key(deck, inputs, {"e": "0.5", "mu": "0.3"}) != key


def test_table_columns_keep_variables_apart_from_thermo_and_printed_names(tmp_path):
    case = CaseResult(key="k", variables={"KinEng": "1"}, status="ok", seconds=0.5, folder=str(tmp_path / "c"),
                      thermo={"Step": 10, "KinEng": 2.0}, printed={"KinEng": 3.0, "angle": 30.0})
    result = SweepResult(deck="in.x", out=str(tmp_path), names=["KinEng"], cases=[case])
    assert result.columns() == ["case", "key", "KinEng", "status", "seconds", "Step", "thermo.KinEng",
                                "print.KinEng", "angle", "error", "folder"]
    row = result.table[0]
    assert (row["KinEng"], row["thermo.KinEng"], row["print.KinEng"], row["angle"]) == (1.0, 2.0, 3.0, 30.0)
    path = result.write_csv()
    assert _same_but_times(read_table(path), result.table)
    assert json.loads(case.to_json())["printed"] == {"KinEng": 3.0, "angle": 30.0}


@pytest.mark.skipif(importlib.util.find_spec("mpi4py") is None, reason="mpi4py is not installed")
def test_mpi_executor_gives_the_same_dumps(tmp_path, single_runs):
    from mpi4py.futures import MPIPoolExecutor

    with MPIPoolExecutor(max_workers=1) as pool:
        result = sweep(DECK, [{"e": "0.3", "mu": "0.2"}, {"e": "0.9", "mu": "0.5"}], pool, out=str(tmp_path),
                       progress=False)
    assert result.ok
    for case in result.cases:
        values = (case.variables["e"], case.variables["mu"])
        assert (Path(case.folder) / "post" / "dump.pair").read_bytes() == single_runs[values][0]
