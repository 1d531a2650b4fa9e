"""The Python API: Simulation, check, read_dump / read_log, contacts, the CLI on top."""

from __future__ import annotations

import gzip
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pyliggghts
from pyliggghts import Simulation, check, read_dump, read_log

ROOT = Path(__file__).resolve().parents[2]
INPUTS = ROOT / "inputs"
REFS = ROOT / "reference_outputs"
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}

FMT = "%d %d" + " %.17g" * 17
COLUMNS = "id type mass radius x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz"

# two spheres on a head-on course, one of them spinning (hertz + history, no walls, no gravity)
PAIR_HEAD = f"""atom_style granular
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
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-06
create_atoms 1 single -0.005 0 0 units box
create_atoms 2 single 0.005 0.001 0 units box
set atom 1 diameter 0.01 density 2500 vx 0.5 vy 0 vz 0 omegaz 20
set atom 2 diameter 0.008 density 2000 vx -0.5 vy 0 vz 0
fix integr all nve/sphere
thermo 500
thermo_style custom step atoms ke
thermo_modify lost ignore norm no
dump d all custom 250 dump.pair {COLUMNS}
dump_modify d sort id format "{FMT}"
"""


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def dump_rows(frame) -> np.ndarray:
    return frame.sorted_by_id().data


# ---- API and CLI: one engine -------------------------------------------------------------

@pytest.mark.parametrize("case", ["hertz_headon", "many_periodic"])
def test_api_and_cli_write_bit_identical_dumps(case, tmp_path):
    deck_dir = INPUTS / case
    deck = next(deck_dir.glob("in.*"))
    cli_dir, api_dir = tmp_path / "cli", tmp_path / "api"
    for d in (cli_dir, api_dir):
        shutil.copytree(deck_dir, d)
    proc = subprocess.run([sys.executable, "-m", "pyliggghts", "-in", deck.name, "-screen", "none"],
                          cwd=cli_dir, env=ENV, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    with Simulation.from_deck(deck.name, cwd=str(api_dir)) as sim:
        assert sim.step == 3000 if case == "hertz_headon" else sim.step == 5000
    name = f"dump.{case}"
    a, b = (cli_dir / name).read_bytes(), (api_dir / name).read_bytes()
    assert len(a) > 1000 and a == b
    # the log is the same too, but for the timings and dates
    volatile = re.compile(r"(Loop time|Pair  time|Neigh time|Comm  time|Outpt time|Other time|Setting up run|"
                          r"Memory usage|.*finish time)")
    la = [l for l in (cli_dir / "log.liggghts").read_text().splitlines() if not volatile.match(l)]
    lb = [l for l in (api_dir / "log.liggghts").read_text().splitlines() if not volatile.match(l)]
    assert la == lb


def test_cli_runs_through_run_file_only():
    """No second code path: cli.py reaches the engine only through interpreter.run_file."""
    text = (ROOT / "src" / "pyliggghts" / "tools" / "cli.py").read_text()
    assert "engine" not in re.sub(r'""".*?"""', "", text, flags=re.S).replace("engine_run", "")
    assert "run_file(path" in text


def test_the_api_holds_an_interpreter_and_the_interpreter_never_imports_the_api(tmp_path):
    from pyliggghts.interp.interpreter import Interpreter

    sim = pyliggghts.run_file(write(tmp_path, "in.pair", PAIR_HEAD + "run 10\n"), cwd=str(tmp_path),
                              log_file=None, screen=None)
    assert isinstance(sim, Simulation) and isinstance(sim.interpreter, Interpreter)
    assert sim.system is sim.interpreter.system and sim.step == 10
    assert sim.thermo["Step"].tolist() == [0, 10]
    # that interp never imports the api is checked with the import graph (tests/architecture)


# ---- views, thermo, running step by step -------------------------------------------------

def test_views_follow_each_run_and_match_the_dump(tmp_path):
    deck = write(tmp_path, "in.pair", PAIR_HEAD + "run 1000\n")
    sim = Simulation.from_deck(deck, until_run=True, cwd=str(tmp_path), log_file=None)
    assert sim.step == 0 and sim.natoms == 2
    assert sim.type.tolist() == [1, 2] and sim.id.tolist() == [1, 2]
    assert sim.radius.tolist() == [0.005, 0.004]
    assert sim.mass[0] == pytest.approx(2500 * 4.0 / 3.0 * math.pi * 0.005 ** 3, rel=1e-15)
    for view in (sim.x, sim.v, sim.omega, sim.f, sim.torque, sim.radius, sim.mass, sim.type, sim.id):
        with pytest.raises(ValueError):
            view[0] = 0
    sim.resume()  # the deck's own `run 1000`
    assert sim.step == 1000
    sim.run(500)
    sim.run(1000, pre=False)
    assert sim.step == 2500
    x_now, v_now, f_now = sim.x.copy(), sim.v.copy(), sim.f.copy()
    sim.close()
    frames = {fr.timestep: fr for fr in read_dump(tmp_path / "dump.pair")}
    assert sorted(frames) == [0, 250, 500, 750, 1000, 1250, 1500, 1750, 2000, 2250, 2500]
    last = dump_rows(frames[2500])
    order = sim.order_by_id()
    np.testing.assert_array_equal(last[:, 4:7], x_now[order])
    np.testing.assert_array_equal(last[:, 7:10], v_now[order])
    np.testing.assert_array_equal(last[:, 10:13], f_now[order])
    # the pair collided: atom 2 bounced back, momentum is conserved
    m = sim.mass[order]
    assert v_now[order][1, 0] > 0.1
    assert m @ v_now[order][:, 0] == pytest.approx(m @ np.array([0.5, -0.5]), rel=1e-12)


def test_thermo_rows_are_the_logged_ones_at_full_precision(tmp_path):
    deck = write(tmp_path, "in.pair", PAIR_HEAD + "run 1000\nthermo_style custom step atoms ke vol\nrun 500\n")
    with Simulation.from_deck(deck, cwd=str(tmp_path)) as sim:
        table = sim.thermo
    assert table.dtype.names == ("run", "Step", "Atoms", "KinEng", "Volume")
    assert table["run"].tolist() == [0, 0, 0, 1, 1]
    assert table["Step"].tolist() == [0, 500, 1000, 1000, 1500]
    assert table["Atoms"].tolist() == [2] * 5
    assert np.isnan(table["Volume"][:3]).all() and (table["Volume"][3:] == 0.2 ** 3).all()
    logged = read_log(tmp_path / "log.liggghts")
    assert [r.columns for r in logged] == [("Step", "Atoms", "KinEng"), ("Step", "Atoms", "KinEng", "Volume")]
    ke_logged = np.concatenate([r.column("KinEng") for r in logged])
    assert [float("%.8g" % v) for v in table["KinEng"]] == ke_logged.tolist()
    m1, m2 = 2500 * 4 / 3 * math.pi * 0.005 ** 3, 2000 * 4 / 3 * math.pi * 0.004 ** 3
    assert table["KinEng"][0] == pytest.approx(0.5 * (m1 + m2) * 0.25, rel=1e-15)


def test_thermo_frame_needs_pandas_or_says_so(tmp_path):
    sim = Simulation.from_deck(write(tmp_path, "in.pair", PAIR_HEAD + "run 10\n"), cwd=str(tmp_path),
                               log_file=None)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pip install pandas"):
            sim.thermo_frame()
    else:
        assert list(sim.thermo_frame()["Step"]) == [0, 10]


# ---- changing the state between runs -------------------------------------------------------

def test_set_velocities_between_runs_equals_the_set_command(tmp_path):
    deck_dir, api_dir, plain_dir = tmp_path / "deck", tmp_path / "api", tmp_path / "plain"
    for d in (deck_dir, api_dir, plain_dir):
        d.mkdir()
    write(deck_dir, "in.pair", PAIR_HEAD + "run 1000\nset atom 1 vx 0.3 vy 0.05 vz 0\n"
                                           "set atom 2 vx -0.2 vy 0 vz 0.01\nrun 2000\n")
    subprocess.run([sys.executable, "-m", "pyliggghts", "-in", "in.pair", "-screen", "none", "-log", "none"],
                   cwd=deck_dir, env=ENV, check=True, timeout=300)
    write(api_dir, "in.pair", PAIR_HEAD + "run 1000\n")
    with Simulation.from_deck("in.pair", cwd=str(api_dir), log_file=None) as sim:
        sim.set_velocities([2, 1], [[-0.2, 0, 0.01], [0.3, 0.05, 0]])
        assert sim.v[sim.order_by_id()].tolist() == [[0.3, 0.05, 0.0], [-0.2, 0.0, 0.01]]
        sim.run(2000)
    with Simulation.from_deck(write(plain_dir, "in.pair", PAIR_HEAD + "run 1000\nrun 2000\n"),
                              cwd=str(plain_dir), log_file=None):
        pass
    expected = (deck_dir / "dump.pair").read_bytes()
    assert (api_dir / "dump.pair").read_bytes() == expected
    assert (plain_dir / "dump.pair").read_bytes() != expected  # the change did something


def test_set_positions_and_types_take_effect_in_the_next_run(tmp_path):
    sim = Simulation.from_deck(write(tmp_path, "in.pair", PAIR_HEAD), cwd=str(tmp_path), log_file=None)
    sim.set_velocities(None, [0.0, 0.0, 0.0])
    sim.set_angular_velocities(None, 0.0)
    sim.set_positions([1, 2], [[-0.0045, 0, 0], [0.0035, 0, 0]])  # 0.001 overlap
    sim.set_types(2, 1)
    sim.run(0)
    c = sim.contacts()
    assert len(c) == 1 and c.overlap[0] == pytest.approx(0.001, rel=1e-12)
    # one material now (type 1): Y* = Y / (2 (1 - nu^2))
    y_star = 1.0 / (2.0 * (1.0 - 0.45 ** 2) / 5e6)
    r_star = 0.005 * 0.004 / 0.009
    assert c.normal_force[0] == pytest.approx(4.0 / 3.0 * y_star * math.sqrt(r_star * 0.001) * 0.001, rel=1e-12)
    with pytest.raises(ValueError, match="no atom with id 7"):
        sim.set_velocities([7], [0, 0, 0])
    with pytest.raises(ValueError, match="types must be 1..2"):
        sim.set_types([1], 3)
    with pytest.raises(ValueError, match="finite"):
        sim.set_positions([1], [math.nan, 0, 0])
    sim.close()


# ---- contacts --------------------------------------------------------------------------------

def test_contacts_match_the_analytic_hertz_force(tmp_path):
    """Two spheres overlapping by delta, approaching at speed u: F_n = k_n delta + gamma_n u with
    k_n = 4/3 Y* sqrt(R* delta), gamma_n = -2 sqrt(5/6) beta sqrt(2 Y* sqrt(R* delta) m*)."""
    deck = PAIR_HEAD.replace("create_atoms 2 single 0.005 0.001 0", "create_atoms 2 single 0.0035 0 0")
    deck = deck.replace("vx 0.5 vy 0 vz 0 omegaz 20", "vx 0.01 vy 0 vz 0").replace("vx -0.5", "vx -0.01")
    sim = Simulation.from_deck(write(tmp_path, "in.pair", deck + "run 0\n"), cwd=str(tmp_path), log_file=None)
    c = sim.contacts()
    assert c.step == 0 and c.id_i.tolist() == [1] and c.id_j.tolist() == [2]
    delta = (0.005 + 0.004) - (0.0035 - (-0.005))
    assert c.overlap[0] == pytest.approx(delta, rel=1e-12)
    y_star = 1.0 / ((1 - 0.45 ** 2) / 5e6 + (1 - 0.3 ** 2) / 1e7)
    r_star = 0.005 * 0.004 / 0.009
    m1, m2 = 2500 * 4 / 3 * math.pi * 0.005 ** 3, 2000 * 4 / 3 * math.pi * 0.004 ** 3
    m_star = m1 * m2 / (m1 + m2)
    s = math.sqrt(r_star * delta)
    e = 0.7
    beta = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi ** 2)
    gamma_n = -2 * math.sqrt(5 / 6) * beta * math.sqrt(2 * y_star * s * m_star)
    expected = 4 / 3 * y_star * s * delta + gamma_n * 0.02
    assert c.normal_force[0] == pytest.approx(expected, rel=1e-12)
    np.testing.assert_allclose(c.normal[0], [-1.0, 0.0, 0.0], atol=0)
    np.testing.assert_allclose(c.force[0], [-expected, 0, 0], rtol=1e-12)
    assert np.abs(c.force_tangential).max() < 1e-12 * expected
    # `run 0` computed its forces from the same state: the engine's own force on atom 1
    assert c.force[0].tolist() == sim.f[sim.order_by_id()][0].tolist()


def test_contacts_sum_to_the_pair_forces_with_periodic_ghosts(tmp_path):
    """many_periodic (300 spheres, p p f, sjkr + cdt): after `run 0` without walls and gravity,
    the contact forces summed per atom (−force on j) are the engine's forces; pairs across the
    periodic boundary are listed once."""
    shutil.copytree(INPUTS / "many_periodic", tmp_path / "d")
    with Simulation.from_deck("in.many_periodic", cwd=str(tmp_path / "d"), log_file=None) as sim:
        sim.commands("unfix gravi\nunfix w0\nunfix w1\n")
        sim.run(0)
        c = sim.contacts()
        assert len(c) > 20 and 0 < c.periodic.sum() < len(c)
        assert len({tuple(sorted(p)) for p in zip(c.id_i, c.id_j)}) == len(c)
        assert (c.overlap > 0).all()
        index = {int(t): k for k, t in enumerate(sim.id)}
        rows_i = np.array([index[t] for t in c.id_i])
        rows_j = np.array([index[t] for t in c.id_j])
        total = np.zeros((sim.natoms, 3))
        pairs = np.stack([rows_i, rows_j], axis=1).ravel()
        values = np.stack([c.force, -c.force], axis=1).reshape(-1, 3)
        np.add.at(total, pairs, values)
        np.testing.assert_allclose(total, sim.f, rtol=1e-9, atol=1e-12 * np.abs(sim.f).max())
        np.testing.assert_allclose(c.force_normal + c.force_tangential, c.force, rtol=0, atol=1e-15)
        assert np.abs(np.einsum("ij,ij->i", c.force_tangential, c.normal)).max() < 1e-9 * np.abs(c.force).max()


def test_contacts_need_a_run_and_an_unchanged_state(tmp_path):
    sim = Simulation.from_deck(write(tmp_path, "in.pair", PAIR_HEAD), cwd=str(tmp_path), log_file=None)
    with pytest.raises(RuntimeError, match="run 0"):
        sim.contacts()
    sim.run(0)
    assert len(sim.contacts()) == 0
    sim.set_positions([2], [0.0, 0.0, 0.0])
    with pytest.raises(RuntimeError, match="run 0 first"):
        sim.contacts()


# ---- commands and errors -----------------------------------------------------------------------

def test_commands_and_errors_point_at_the_command(tmp_path):
    sim = Simulation.from_deck(write(tmp_path, "in.pair", PAIR_HEAD + "run 10\n"), cwd=str(tmp_path),
                               log_file=None)
    sim.commands("variable n loop 3\nlabel again\nrun 10\nnext n\njump SELF again\n")
    assert sim.step == 40
    sim.command("variable k equal 5*2")
    sim.command("run ${k}")
    assert sim.step == 50
    with pytest.raises(pyliggghts.DeckError) as err:
        sim.command("fix g all gravty 9.81 vector 0 0 -1")
    assert "<command>:1" in str(err.value) and "gravty" in str(err.value)
    with pytest.raises(pyliggghts.DeckError, match="<command>:2"):
        sim.commands("run 1\nfrobnicate\n")
    assert sim.step == 51


def test_from_deck_bad_input_is_a_deck_error_at_file_and_line(tmp_path):
    deck = write(tmp_path, "in.bad", PAIR_HEAD + "frobnicate 1\n")
    with pytest.raises(pyliggghts.DeckError) as err:
        Simulation.from_deck(deck, cwd=str(tmp_path), log_file=None)
    assert f"in.bad:{PAIR_HEAD.count(chr(10)) + 1}" in str(err.value)


# ---- check ------------------------------------------------------------------------------------------

def test_check_returns_what_dash_dash_check_prints(tmp_path):
    deck = write(tmp_path, "in.bad", PAIR_HEAD.replace("coefficientFriction peratomtypepair 2",
                                                       "coefficientFrction peratomtypepair 2")
                 + "fix w all wall/gran model hertz tangential history primitive type 5 zplane 0\nrun 10\n")
    diagnostics = check(deck)
    assert diagnostics and all(isinstance(d, pyliggghts.Diagnostic) for d in diagnostics)
    assert any(d.severity == "error" for d in diagnostics)
    proc = subprocess.run([sys.executable, "-m", "pyliggghts", "--check", str(deck)], env=ENV,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    rendered = "\n".join(d.render() for d in diagnostics)
    assert proc.stderr.startswith(rendered)
    messages = " | ".join(d.message for d in diagnostics)
    assert "coefficientFriction" in messages and "got 5" in messages, messages
    assert check(INPUTS / "hertz_headon" / "in.hertz_headon") == []


# ---- read_dump / read_log ------------------------------------------------------------------------

def test_read_dump_reads_the_real_programs_dump_and_our_gz_series_and_unsorted_atoms(tmp_path):
    ref = read_dump(REFS / "hertz_headon" / "dump.hertz_headon")
    assert [f.timestep for f in ref] == list(range(0, 3001, 100))
    assert ref[0].columns == tuple(COLUMNS.split()) and ref[0].natoms == 2
    assert ref[0].column("x").tolist() == [-0.005, 0.005]
    assert ref[0].column("vx").tolist() == [0.5, -0.5]
    np.testing.assert_array_equal(ref[0].box, [[-0.1, 0.1]] * 3)
    ours = read_dump(REFS / "many_periodic" / "dump.many_periodic")  # finds the .gz
    assert len(ours) == 11 and ours[-1].natoms == 300
    # a series of gz files with shuffled atoms reads back as the same frames
    rng = np.random.default_rng(1)
    for frame in ours[:3]:
        lines = (f"ITEM: TIMESTEP\n{frame.timestep}\nITEM: NUMBER OF ATOMS\n{frame.natoms}\n"
                 f"ITEM: BOX BOUNDS {frame.boundary}\n"
                 + "".join(f"{float(lo)!r} {float(hi)!r}\n" for lo, hi in frame.box)
                 + "ITEM: ATOMS " + " ".join(frame.columns) + "\n")
        rows = frame.data[rng.permutation(frame.natoms)]
        lines += "".join(" ".join(repr(float(v)) for v in row) + "\n" for row in rows)
        with gzip.open(tmp_path / f"dump.{frame.timestep}.gz", "wt") as fh:
            fh.write(lines)
    back = read_dump(tmp_path / "dump.*.gz")
    assert [f.timestep for f in back] == [f.timestep for f in ours[:3]]
    for a, b in zip(back, ours[:3]):
        np.testing.assert_array_equal(a.sorted_by_id().data, b.sorted_by_id().data)
        np.testing.assert_array_equal(a.box, b.box)


def test_read_log_reads_a_debian_liggghts_log():
    runs = read_log(REFS / "tutorial_cohesion" / "log.liggghts")
    assert [r.columns for r in runs] == [("Step", "Atoms", "KinEng", "rke", "Volume")] * 2
    assert runs[0].rows.tolist() == [[0, 0, 0, 0, 0.0015], [1, 250, 0.00017680128, 0, 0.0015]]
    assert runs[1].column("Step")[:3].tolist() == [1, 1000, 2000]
    assert runs[1].column("KinEng")[1] == 0.00039245822
    assert runs[1].summary["steps"] == 5000 and runs[1].summary["atoms"] == 500


# ---- plots -----------------------------------------------------------------------------------------

def test_thermo_series_uses_the_logged_timestep_and_finds_rotational_energy():
    from pyliggghts.viz.thermo import thermo_series

    runs = read_log(REFS / "tutorial_cohesion" / "log.liggghts")
    x, label, series, rotational = thermo_series(runs, REFS / "tutorial_cohesion" / "log.liggghts")
    assert label == "time" and rotational == {"rke"}
    steps = np.concatenate([r.column("Step") for r in runs])
    np.testing.assert_allclose(x, steps * 1e-5, rtol=1e-12)
    assert series["Atoms"][-1] == 500


def test_plot_command_and_read_log_plot(tmp_path):
    pytest.importorskip("matplotlib")
    from pyliggghts.viz import plot_thermo

    log = REFS / "tutorial_cohesion" / "log.liggghts"
    out = tmp_path / "thermo.png"
    proc = subprocess.run([sys.executable, "-m", "pyliggghts", "plot", str(log), "-o", str(out)],
                          env=ENV, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    png = plot_thermo(read_log(log), str(tmp_path / "api.png"), columns=["Volume"])
    assert Path(png).stat().st_size > 5000
    # two files: the difference plot of viz/difference.py
    proc = subprocess.run([sys.executable, "-m", "pyliggghts", "plot", str(log), str(log), "-o",
                           str(tmp_path / "diff.png")], env=ENV, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "diff.png").stat().st_size > 1000
    proc = subprocess.run([sys.executable, "-m", "pyliggghts", "plot", str(log), "-o", str(out), "--columns",
                           "Nope"], env=ENV, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "no thermo column Nope" in proc.stderr


def test_plot_without_matplotlib_says_how_to_install(monkeypatch, tmp_path):
    import builtins

    real_import = builtins.__import__

    def no_matplotlib(name, *args, **kwargs):
        if name.startswith("matplotlib"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    from pyliggghts.viz import PlotUnavailable, plot_thermo

    with pytest.raises(PlotUnavailable, match=r"pip install pyliggghts\[plot\]"):
        plot_thermo(read_log(REFS / "tutorial_cohesion" / "log.liggghts"), str(tmp_path / "x.png"))


def test_repr_names_atoms_box_models_step_and_last_thermo():
    from pyliggghts import Simulation

    sim = Simulation.from_deck("in.hertz_headon", cwd=str(ROOT / "inputs" / "hertz_headon"), until_run=True,
                               log_file=None)
    try:
        sim.command("undump d")
        sim.run(100)
        text = repr(sim)
        assert text.splitlines()[0] == "<Simulation step 100: 2 atoms, 2 atom types, dt 1e-06 (si units)"
        assert "  box [-0.1, 0.1] x [-0.1, 0.1] x [-0.1, 0.1], boundary ff ff ff" in text
        assert "  pair: gran model hertz tangential history" in text
        assert text.endswith("last thermo: Step 100  Atoms 2  KinEng 0.00023064526>")
        html = sim._repr_html_()
        assert "<th>KinEng</th>" in html and "<td>0.00023064526</td>" in html
        assert "gran model hertz tangential history" in html and "[-0.1, 0.1] &times;" in html
        assert sim.summary()["models"] == [("pair", "gran model hertz tangential history")]
    finally:
        sim.close()


def test_plot_draws_the_thermo_rows(tmp_path):
    pytest.importorskip("matplotlib")
    from pyliggghts import Simulation

    sim = Simulation.from_deck("in.hertz_headon", cwd=str(ROOT / "inputs" / "hertz_headon"), until_run=True,
                               log_file=None)
    try:
        sim.command("undump d")
        sim.command("thermo 100")
        with pytest.raises(ValueError, match="no thermo rows yet"):
            sim.plot()
        sim.run(300)
        fig = sim.plot(out=str(tmp_path / "thermo.png"))
        assert [ax.get_ylabel() for ax in fig.axes] == ["energy", "atoms"]
        assert list(fig.axes[0].lines[0].get_xdata()) == [0, 100, 200, 300]
        assert (tmp_path / "thermo.png").stat().st_size > 1000
        with pytest.raises(KeyError, match="no thermo column Press"):
            sim.plot(columns=["Press"])
    finally:
        sim.close()
