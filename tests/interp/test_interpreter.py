"""The interpreter end to end: flow control, messages, errors with file:line, run output."""

from __future__ import annotations

import io
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from pyliggghts.api import run_file, run_text
from pyliggghts.deck.errors import DeckError

DATA = Path(__file__).parent / "data"

HEAD = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 2 reg
"""

VARYING = re.compile(r"^(LIGGGHTS \(Version|Setting up run at|Memory usage|Loop time|Pair  time|Neigh time|"
                     r"Comm  time|Outpt time|Other time).*$", re.M)


def masked(text: str) -> str:
    return VARYING.sub(r"\1", text)


def run_in(tmp_path, deck: str, **kw):
    (tmp_path / "in.deck").write_text(deck)
    screen = io.StringIO()
    sim = run_file("in.deck", cwd=str(tmp_path), screen=screen, **kw)
    return sim, (tmp_path / "log.liggghts").read_text(), screen.getvalue()


def test_flow_control_log_matches_liggghts(tmp_path):
    for name in ("in.e", "inc.e"):
        shutil.copy(DATA / name, tmp_path / name)
    run_file("in.e", cwd=str(tmp_path), screen=io.StringIO())
    ours = (tmp_path / "log.liggghts").read_text()
    assert masked(ours) == masked((DATA / "log.flow.liggghts").read_text())
    assert "third=0.333333333333333\n" in ours and "big 3\n" in ours


def test_box_atoms_set_group_messages_match_liggghts(tmp_path):
    deck = HEAD + """lattice sc 0.02
region r2 block -0.05 0.05 -0.05 0.05 -0.05 0.05
create_atoms 1 region r2
set group all diameter 0.01 density 2500 vx 0.5
group g3 id 1 2 3 10:20
group g4 id <> 5 9
group g5 subtract all g4
"""
    sim, log, screen = run_in(tmp_path, deck)
    assert "Created orthogonal box = (-0.1 -0.1 -0.1) to (0.1 0.1 0.1)\n  1 by 1 by 1 MPI processor grid\n" in log
    assert "lattice sc 0.02\nLattice spacing in x,y,z = 0.02 0.02 0.02\n" in log
    assert "create_atoms 1 region r2\nCreated 125 atoms\n" in log
    assert "  125 settings made for diameter\n  125 settings made for density\n" in log
    assert "\n14 atoms in group g3\ngroup g4 id <> 5 9\n5 atoms in group g4\n" in log
    assert "\n120 atoms in group g5\n" in log
    assert "Setting atom values ...\n" in screen and "Setting atom values ..." not in log
    # lattice order: x fastest, then y, then z
    assert sim.x[:3].tolist() == [[-0.04, -0.04, -0.04], [-0.02, -0.04, -0.04], [0.0, -0.04, -0.04]]
    assert sim.mass[0] == 4.0 * np.pi / 3.0 * 0.005 * 0.005 * 0.005 * 2500.0
    assert np.all(sim.v[:, 0] == 0.5)


def test_set_density_then_diameter_recomputes_the_mass(tmp_path):
    deck = HEAD + """create_atoms 1 single 0.0 0.0 0.05
create_atoms 1 single 0.01 0.0 0.05
set atom 1 density 2500 diameter 0.01
set atom 2 diameter 0.01 density 2500
set atom 2 mass 0.3
"""
    sim, _, _ = run_in(tmp_path, deck)
    assert sim.mass.tolist() == [0.001308996938995747, 0.3]


def test_velocity_set_with_variables_and_sum(tmp_path):
    deck = HEAD + """create_atoms 1 single 0.0 0.0 0.05
create_atoms 1 single 0.01 0.0 0.05
variable vz equal 2*3
variable ax atom 10*x
velocity all set 0.1 NULL v_vz
velocity all set v_ax NULL NULL sum yes
"""
    sim, _, _ = run_in(tmp_path, deck)
    assert sim.v.tolist() == [[0.1, 0.0, 6.0], [0.1 + 0.1, 0.0, 6.0]]


@pytest.mark.parametrize("line, message", [
    ("atom_stlye granular", "unknown command 'atom_stlye' — did you mean 'atom_style'?"),
    ("create_atoms 3 single 0 0 0", "Invalid atom type in create_atoms command (type 3; the box has 2 types)"),
    ("region r sphere 0 0 0 x", "radius must be a number, not 'x'"),
    ("group g region nowhere", "could not find region ID 'nowhere'"),
    ("fix 1 all gravty 9.81 vector 0 0 -1", "unknown fix style 'gravty' — did you mean 'gravity'?"),
    ("dump d all custom 10 d.txt id x vel", "Invalid attribute 'vel' in dump custom command"),
    ("thermo_style custom step kee", "Invalid keyword 'kee' in thermo_style custom command — did you mean 'ke'?"),
    ("velocity all create 1.0 4928459", "velocity create does not exist in LIGGGHTS 3.8"),
    ("print \"${nope}\"", "undefined variable 'nope'"),
])
def test_errors_point_at_file_and_line(tmp_path, line, message):
    deck = HEAD + line + "\n"
    (tmp_path / "in.bad").write_text(deck)
    with pytest.raises(DeckError) as info:
        run_file("in.bad", cwd=str(tmp_path), screen=io.StringIO())
    diag = info.value.diagnostics[0]
    assert message in diag.message
    assert (Path(diag.span.file).name, diag.span.line) == ("in.bad", 9)
    log = (tmp_path / "log.liggghts").read_text()
    assert log.rstrip().splitlines()[-1].startswith(f"ERROR: {diag.message} (")


class FakeEngine:
    """Moves atom 1 by 1e-3 per step and loses atom 2 at step 7; calls on_step like engine.loop."""

    def __init__(self):
        self.calls = []

    def __call__(self, system, nsteps, *, pre=True, on_step=None):
        self.calls.append((system.step, nsteps, pre))
        on_step(system.step)
        for _ in range(nsteps):
            system.step += 1
            if system.state.n:
                system.state.x[0, 2] += 1e-3
            if system.step == 7 and system.state.n == 2:
                system.state.take(np.array([0]))
            on_step(system.step)
        return None


def test_thermo_and_dump_schedule_across_runs(tmp_path):
    deck = HEAD + """create_atoms 1 single 0.0 0.0 0.05
create_atoms 2 single 0.01 0.0 0.05
thermo_style custom step atoms
thermo 4
dump d all custom 5 dump.txt id z
run 10
run 3 pre no post no
"""
    engine = FakeEngine()
    (tmp_path / "in.deck").write_text(deck)
    run_file("in.deck", cwd=str(tmp_path), screen=io.StringIO(), engine_run=engine)
    log = (tmp_path / "log.liggghts").read_text()
    rows = [line for line in log.splitlines() if re.fullmatch(r" +\d+ +\d+ ", line)]
    assert rows == ["%8d %8d " % r for r in [(0, 2), (4, 2), (8, 1), (10, 1), (10, 1), (12, 1), (13, 1)]]
    assert engine.calls == [(0, 10, True), (10, 3, False)]
    frames = (tmp_path / "dump.txt").read_text().split("ITEM: TIMESTEP\n")[1:]
    assert [int(f.split("\n", 1)[0]) for f in frames] == [0, 5, 10]  # step 10 is not written twice
    assert log.count("Setting up run at") == 1
    assert "Lost atoms: 1 particle left the domain at step 7\n" in log
    assert "Loop time of" in log and log.count("Neighbor list builds") == 1


def test_run_upto_and_its_error(tmp_path):
    engine = FakeEngine()
    deck = HEAD + "run 5\nrun 8 upto\nrun 3 upto\n"
    with pytest.raises(DeckError, match="Invalid run command upto value: step 3 is before the current step 8"):
        run_in(tmp_path, deck, engine_run=engine)
    assert engine.calls == [(0, 5, True), (5, 3, True)]


@pytest.mark.slow
def test_cylinder_wall_deck_with_lost_atoms_matches_liggghts(tmp_path):
    """185 spheres from a data file in a zcylinder wall, falling out of the box; 3500 steps."""
    for name in ("in.cyl", "data.cyl"):
        shutil.copy(DATA / name, tmp_path / name)
    run_file("in.cyl", cwd=str(tmp_path), screen=io.StringIO())
    assert (tmp_path / "dump.cyl").read_bytes() == (DATA / "dump.cyl.liggghts").read_bytes()
    ours = (tmp_path / "log.liggghts").read_text()
    lost = [line for line in ours.splitlines() if line.startswith("Lost atoms:")]
    assert lost == ["Lost atoms: 96 particles left the domain between steps 124 and 2983",
                    "Lost atoms: 10 particles left the domain between steps 3073 and 3496"]
    ours = "".join(line + "\n" for line in ours.splitlines() if not line.startswith("Lost atoms:"))
    assert masked(ours) == masked((DATA / "log.cyl.liggghts").read_text())


class ExplodingEngine(FakeEngine):
    """Raises engine.loop.RunError at step 3 after two complete dump frames."""

    def __call__(self, system, nsteps, *, pre=True, on_step=None):
        from pyliggghts.engine.errors import RunError

        on_step(system.step)
        for _ in range(nsteps):
            system.step += 1
            if system.step == 3:
                raise RunError(3, "NaN in the position of an atom", (2,))
            on_step(system.step)


def test_blow_up_keeps_complete_dumps_and_says_why_in_the_log(tmp_path):
    from pyliggghts.engine.errors import RunError

    deck = HEAD + """create_atoms 1 single 0.0 0.0 0.05
create_atoms 2 single 0.01 0.0 0.05
dump d all custom 1 dump.txt id z
run 10
"""
    (tmp_path / "in.deck").write_text(deck)
    with pytest.raises(RunError):
        run_file("in.deck", cwd=str(tmp_path), screen=io.StringIO(), engine_run=ExplodingEngine())
    text = (tmp_path / "dump.txt").read_text()
    assert text.count("ITEM: TIMESTEP") == 3 and text.endswith("ITEM: ATOMS id z \n1 0.05 \n2 0.05 \n")
    last = (tmp_path / "log.liggghts").read_text().splitlines()[-1]
    assert last == "ERROR: run stopped: step 3: NaN in the position of an atom (atoms 2)"


def test_progress_line_is_cleared_before_other_output():
    from pyliggghts.output import log
    from pyliggghts.output.progress import progress_line

    class Tty(io.StringIO):
        def isatty(self):
            return True

    out = log.Output(screen=Tty())
    assert out.screen_is_terminal()
    line = progress_line(250, 0, 1000, 2, 1.0, 500.0)
    assert line == "step 250/1000  25% [#####               ] 2 atoms  500 particle-steps/s  1.0 s, ETA 3.0 s"
    out.progress(line)
    out.both("row\n")  # cleared, the row, the line again below it
    out.end_progress()
    assert out.screen.getvalue() == f"\r{line}\033[K\r\033[Krow\n\r{line}\033[K\r\033[K"


def test_python_api_command_run_and_read_only_views(tmp_path):
    engine = FakeEngine()
    sim = run_text(HEAD + "create_atoms 1 single 0.0 0.0 0.05\n", engine_run=engine)
    sim.interpreter.out = type(sim.interpreter.out)(screen=io.StringIO())  # reopen output after the deck closed it
    sim.command("create_atoms 2 single 0.01 0.0 0.05")
    sim.command("set atom 2 diameter 0.004 density 1000")
    sim.run(4)
    assert sim.step == 4 and sim.natoms == 2
    assert sim.id.tolist() == [1, 2] and sim.type.tolist() == [1, 2]  # 1-based, as in the deck
    assert sim.x[0, 2] == pytest.approx(0.054)
    assert sim.radius[1] == 0.002
    with pytest.raises(ValueError):
        sim.x[0, 0] = 1.0
    assert "  1 settings made for diameter\n" in sim.interpreter.out.screen.getvalue()


def test_minus_var_overrides_index_and_jump_to_another_file(tmp_path):
    (tmp_path / "other.in").write_text("print \"other ${n}\"\nlabel here\nprint after\n")
    deck = "variable n index 1\nprint \"n=${n}\"\njump other.in here\nprint never\n"
    sim, log, _ = run_in(tmp_path, deck, variables={"n": ["5"]})
    assert "n=5\n" in log and "print after\nafter\n" in log
    assert "other 5" not in log and "never" not in log  # lines before the label and after the jump are skipped


def test_dump_every_variable_asks_for_the_next_step_after_each_frame(tmp_path):
    deck = HEAD + """create_atoms 1 single 0.0 0.0 0.05
variable nd equal step+3
dump d all custom 1 dump.txt id
dump_modify d every v_nd
run 10
"""
    run_in(tmp_path, deck, engine_run=FakeEngine())
    frames = (tmp_path / "dump.txt").read_text().split("ITEM: TIMESTEP\n")[1:]
    # no frame at setup (LAMMPS writes a variable-interval dump at setup only with `first yes`)
    assert [int(f.split("\n", 1)[0]) for f in frames] == [3, 6, 9]


INSERT_DATA = Path(__file__).parent.parent / "insert" / "data"


@pytest.mark.parametrize("name", ["rate", "periodic"])
def test_insertion_decks_reproduce_liggghts_frames(tmp_path, name):
    """insert/rate/region and insert/pack run through the fix handler and the engine: every
    insertion-step frame LIGGGHTS wrote is reproduced byte for byte."""
    shutil.copy(INSERT_DATA / f"in.{name}", tmp_path)
    run_file(f"in.{name}", cwd=str(tmp_path), screen=io.StringIO())
    ref = (INSERT_DATA / f"dump.{name}").read_text().split("ITEM: TIMESTEP\n")[1:]
    ours = set()
    for path in tmp_path.glob("dump.*"):
        ours.update(path.read_text().split("ITEM: TIMESTEP\n")[1:])
    assert len(ref) >= 4 and all(frame in ours for frame in ref)


def test_time_column_follows_timestep_changes_and_reset_timestep(tmp_path):
    """Rows LIGGGHTS 3.8 printed for the same sequence: time 0.0001, 0.0003, then 0.0019 at step 100."""
    deck = HEAD + """timestep 1e-05
thermo_style custom step time dt
run 10
timestep 2e-05
run 10
reset_timestep 100
run 10
"""
    _, log, _ = run_in(tmp_path, deck, engine_run=FakeEngine())
    rows = [line for line in log.splitlines() if re.fullmatch(r" +\d+ +[\d.e-]+ +[\d.e-]+ ", line)]
    assert rows == ["       0              0          1e-05 ", "      10         0.0001          1e-05 ",
                    "      10         0.0001          2e-05 ", "      20         0.0003          2e-05 ",
                    "     100         0.0019          2e-05 ", "     110         0.0021          2e-05 "]


def test_lattice_create_atoms_positions_match_liggghts_write_data(tmp_path):
    """fcc box (periodic faces counted once), bcc with origin in a sphere, sc outside a
    y-cylinder: the data file LIGGGHTS 3.8 wrote, byte for byte after the header."""
    shutil.copy(DATA / "in.lattice", tmp_path)
    _, log, _ = run_in(tmp_path, (DATA / "in.lattice").read_text())
    assert [line for line in log.splitlines() if line.startswith("Created ")][1:] == [
        "Created 32 atoms", "Created 9 atoms", "Created 44 atoms"]
    ours = (tmp_path / "data.lattice").read_text().split("\n", 1)[1]
    assert ours == (DATA / "data.lattice").read_text().split("\n", 1)[1]


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs Debian's liggghts")
def test_flow_control_and_lattice_decks_against_live_liggghts(tmp_path):
    import subprocess

    for name in ("in.e", "inc.e", "in.lattice"):
        shutil.copy(DATA / name, tmp_path / name)
    for deck in ("in.e", "in.lattice"):
        theirs_dir = tmp_path / ("lg_" + deck)
        theirs_dir.mkdir()
        for name in ("in.e", "inc.e", "in.lattice"):
            shutil.copy(DATA / name, theirs_dir / name)
        subprocess.run(["liggghts", "-in", deck], cwd=theirs_dir, capture_output=True, timeout=120, check=True)
        run_file(deck, cwd=str(tmp_path), screen=io.StringIO())
        assert masked((tmp_path / "log.liggghts").read_text()) == masked((theirs_dir / "log.liggghts").read_text())


def test_per_atom_values_in_equal_formulas_and_thermo_are_deck_errors(tmp_path):
    deck = HEAD + """create_atoms 1 single 0.0 0.0 0.05
compute r all property/atom radius
variable bad equal c_r*2
print "${bad}"
"""
    with pytest.raises(DeckError, match="Per-atom value in equal-style variable formula 'c_r\\*2'"):
        run_in(tmp_path, deck)
    deck = HEAD + "create_atoms 1 single 0.0 0.0 0.05\ncompute r all property/atom radius\nthermo_style custom step c_r\nrun 1\n"
    with pytest.raises(DeckError, match="Thermo compute 'r' is per-atom"):
        run_in(tmp_path, deck, engine_run=FakeEngine())


def test_group_functions_and_zero_linear_print_what_liggghts_printed(tmp_path):
    _, log, _ = run_in(tmp_path, (DATA / "in.groupfunctions").read_text())
    lines = log.splitlines()
    printed = [lines[k + 1] for k, line in enumerate(lines) if line.startswith("print ")]
    assert printed == ["0.16362461737446701293 0.049500000000000397848 0.022092679945596299662 "
                       "0.006565127926018140235 1000", "-1.2520535115193700271e-15"]


def test_norm_yes_divides_extensive_columns_only(tmp_path):
    deck = HEAD + """create_atoms 1 single 0.0 0.0 0.05
create_atoms 1 single 0.01 0.0 0.05
set atom 1 diameter 0.01 density 2500 vz -0.5
set atom 2 diameter 0.01 density 2500
compute tot all reduce sum vz
compute mx all reduce max vz
variable two equal 2.0
thermo_style custom step ke c_tot c_mx v_two
thermo_modify norm yes
run 0
"""
    _, log, _ = run_in(tmp_path, deck, engine_run=FakeEngine())
    m = 4.0 * np.pi / 3.0 * 0.005 * 0.005 * 0.005 * 2500.0
    row = [line for line in log.splitlines() if line.startswith("       0 ")][0]
    # ke and the sum are divided by the 2 atoms; max and the variable are not
    assert row == "%8d %14.8g %14.8g %14.8g %14.8g " % (0, 0.5 * m * 0.25 / 2, -0.25, 0.0, 2.0)


def test_atom_style_variable_in_thermo_is_rejected(tmp_path):
    deck = HEAD + "variable m atom mass\nthermo_style custom step v_m\n"
    with pytest.raises(DeckError, match="Thermo custom variable is not equal-style variable"):
        run_in(tmp_path, deck)


def test_keyboard_interrupt_closes_dumps_and_logs_the_step(tmp_path):
    class Interrupted(FakeEngine):
        def __call__(self, system, nsteps, *, pre=True, on_step=None):
            on_step(system.step)
            system.step += 2
            on_step(system.step)
            raise KeyboardInterrupt

    deck = HEAD + "create_atoms 1 single 0.0 0.0 0.05\ndump d all custom 1 dump.txt id\nrun 10\n"
    (tmp_path / "in.deck").write_text(deck)
    with pytest.raises(KeyboardInterrupt):
        run_file("in.deck", cwd=str(tmp_path), screen=io.StringIO(), engine_run=Interrupted())
    assert (tmp_path / "dump.txt").read_text().count("ITEM: TIMESTEP") == 2
    assert (tmp_path / "log.liggghts").read_text().endswith("ERROR: interrupted by the user at step 2\n")


def test_fix_adapt_keeps_density_through_the_mass_round_trip(tmp_path):
    deck = HEAD + """create_atoms 1 single 0.0 0.0 0.05
create_atoms 1 single 0.02 0.0 0.05
set atom 1 diameter 0.01 density 2500
set atom 2 diameter 0.008 density 2000
group one id 1
compute rad all property/atom radius
variable g equal 1.00026291903569
variable d atom ${g}*2.*c_rad
fix grow one adapt 40 atom diameter v_d
"""
    sim, log, _ = run_in(tmp_path, deck)
    fix = next(f for f in sim.system.fixes if f.id == "grow")
    assert fix.varies_radius and "variable d atom 1.00026291903569*2.*c_rad" in log  # echo after substitution
    r0, m0 = sim.radius.copy(), sim.mass.copy()
    sim.system.step = 39  # not an adapt step
    fix.pre_force(sim.system, sim.system.run_state)
    assert sim.radius.tolist() == r0.tolist()
    sim.system.step = 40
    fix.pre_force(sim.system, sim.system.run_state)
    g = 1.00026291903569
    r = 0.5 * ((g * 2.0) * 0.005)
    rho = m0[0] / (4.0 * np.pi / 3.0 * 0.005 * 0.005 * 0.005)
    assert sim.radius.tolist() == [r, 0.004]  # atom 2 is outside the fix group
    assert sim.mass.tolist() == [4.0 * np.pi / 3.0 * r * r * r * rho, m0[1]]
