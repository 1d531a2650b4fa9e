"""Thermo keywords inside variable formulas, as LIGGGHTS 3.8 evaluates them.

`ke` in a formula is thermo's `ke`: divided by the atom count when the last thermo row was
(norm yes, the lj default), and between runs the value of that row, stale after `velocity set`
and with that row's normalisation after a `thermo_modify norm` [obs]. Golden lines in
data/ke_var/golden.<units>.<normkw>.<normval> are LIGGGHTS 3.8's log of in.ke_var (thermo rows
and prints, %.20g); the error messages below are what the binary printed for the same decks.
"""

from __future__ import annotations

import io
import pathlib
import re
import shutil
import subprocess

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file
from pyliggghts.output import thermo

DATA = pathlib.Path(__file__).parent / "data" / "ke_var"
CASES = [("si", "lost", "ignore"), ("si", "norm", "yes"), ("si", "norm", "no"),
         ("lj", "lost", "ignore"), ("lj", "norm", "yes"), ("lj", "norm", "no")]
LINES = re.compile(r"^( +\d+ +\d+ .*|(after|stale|fresh|final) .*|ERROR.*)$", re.M)


def log_lines(text: str) -> list[str]:
    return [m.group(0) for m in LINES.finditer(text)]


def run_deck(tmp_path, deck: str, variables=None):
    work = tmp_path / "work"
    if not work.exists():
        shutil.copytree(DATA, work)
    (work / "in.deck").write_text(deck)
    sim = run_file(str(work / "in.deck"), variables=variables, log_file=str(work / "log.p"), screen=io.StringIO(),
                   cwd=str(work))
    return sim, (work / "log.p").read_text()


def ke_var_variables(units, normkw, normval):
    return {"units": [units], "normkw": [normkw], "normval": [normval]}


@pytest.mark.parametrize("case", CASES, ids=["-".join(c) for c in CASES])
def test_ke_in_variables_prints_what_liggghts_prints(tmp_path, case):
    _, log = run_deck(tmp_path, (DATA / "in.ke_var").read_text(), ke_var_variables(*case))
    golden = (DATA / ("golden.%s.%s.%s" % case)).read_text().splitlines()
    assert log_lines(log) == golden


def test_lj_variable_gets_thermo_normalisation(tmp_path):
    # the bug this fixes: v_k printed the undivided sum (0.389685...) next to KinEng 0.002435...
    _, log = run_deck(tmp_path, (DATA / "in.ke_var").read_text(), ke_var_variables("lj", "lost", "ignore"))
    first = log_lines(log)[0].split()
    assert first[2] == first[3] == "0.002435533073318717559"
    assert first[4] == "0.0048710661466374351181" and first[5] == "0.0014290331737416216932"


def test_between_runs_a_formula_reads_the_last_row(tmp_path):
    lines = log_lines(run_deck(tmp_path, (DATA / "in.ke_var").read_text(), ke_var_variables("si", "norm", "yes"))[1])
    row20 = "0.0024355286645999225763"
    assert lines[4].split()[3] == row20
    # $(v_k) reads v_k through its %.15g text (LIGGGHTS's v_ reference), $(ke) the row's value
    assert "%.20g" % float("%.15g" % float(row20)) == "0.0024355286645999199742"
    assert lines[5] == "after 0.0024355286645999199742 %s 0.38968458633598762608" % row20
    # after `velocity all set 0 0 0` and `thermo_modify norm no`: the step-20 row, still divided
    assert lines[6] == "stale 0.0024355286645999199742"
    assert lines[8] == "fresh 0"


def test_compute_ke_on_a_group_is_the_numba_sum(tmp_path):
    sim, _ = run_deck(tmp_path, (DATA / "in.ke_var").read_text(), ke_var_variables("si", "norm", "no"))
    state = sim.system.state
    sel = np.nonzero(sim.system.group_mask("half"))[0]
    total = 0.0
    for i in sel:  # the order-fixed loop compute ke ran before (same bits)
        total += state.rmass[i] * (state.v[i, 0] * state.v[i, 0] + state.v[i, 1] * state.v[i, 1]
                                   + state.v[i, 2] * state.v[i, 2])
    from pyliggghts.interp.fixes import compute_scalar_or_vector

    value, extensive = compute_scalar_or_vector(sim, sim.computes["kh"], False)
    assert extensive and value == 0.5 * total and len(sel) == 80
    assert value == thermo.group_ke(state.v, state.rmass, state.mask, 1 << sim.system.groups["half"], "si")


HEAD = (DATA / "in.ke_var").read_text().split("fix integ")[0].replace("${units}", "lj")

# (deck tail, line of the error counted from the tail's first line, LIGGGHTS 3.8's message, the
# source line 3.8 names with it)
ERRORS = [
    ('variable k equal ke\nprint "K ${k}"\n', 2,
     "Thermo keyword in variable requires thermo to use/init ke", "thermo.cpp:974"),  # before any run
    ('variable k equal ke\nthermo_style custom step atoms\nrun 0\nprint "K ${k}"\n', 4,
     "Thermo keyword in variable requires thermo to use/init ke", "thermo.cpp:974"),  # thermo has no ke
    ('variable k equal ke\nthermo_style custom step atoms v_k\nrun 0\n', 3,
     "Thermo keyword in variable requires thermo to use/init ke", "thermo.cpp:974"),  # in the run's first row
    ('variable k equal ke\nrun 0\nthermo_style custom step atoms ke\nprint "K ${k}"\n', 4,
     "Thermo keyword in variable requires thermo to use/init ke", "thermo.cpp:974"),  # a new thermo_style drops it
    ('variable k equal ke\nrun 0\nreset_timestep 5\nprint "K ${k}"\n', 4,
     "Compute used in variable thermo keyword between runs is not current", "thermo.cpp:978"),
    ('variable t equal temp\nrun 0\nprint "T ${t}"\n', 3, "Invalid thermo keyword 'temp' in variable formula", "variable.cpp:1490"),
    ('variable t equal pe\nrun 0\nprint "T ${t}"\n', 3, "Invalid thermo keyword 'pe' in variable formula", "variable.cpp:1490"),
    ('variable t equal etotal+1\nrun 0\nprint "T ${t}"\n', 3, "Invalid thermo keyword 'etotal' in variable formula", "variable.cpp:1490"),
    ('variable t equal press\nrun 0\nprint "T ${t}"\n', 3, "Invalid thermo keyword 'press' in variable formula", "variable.cpp:1490"),
    ('variable c equal cpu\nrun 0\nprint "C ${c}"\n', 3, "This variable thermo keyword cannot be used between runs",
     "thermo.cpp:936"),
    ('variable c equal elapsed\nrun 0\nprint "C ${c}"\n', 3,
     "This variable thermo keyword cannot be used between runs", "thermo.cpp:916"),
    ('variable c equal omegax\nrun 0\nprint "C ${c}"\n', 3, "Atom vector in equal-style variable formula", "variable.cpp:3524"),
    ('variable c equal density\nrun 0\nprint "C ${c}"\n', 3, "Atom vector in equal-style variable formula", "variable.cpp:3524"),
]


# pyliggghts names the keyword; LIGGGHTS's own text is the rest
LIGGGHTS_TEXT = {"Invalid thermo keyword '": "Invalid thermo keyword in variable formula"}


@pytest.mark.parametrize("tail, line, message, _where", ERRORS)
def test_errors_match_liggghts_and_name_file_and_line(tmp_path, tail, line, message, _where):
    with pytest.raises(DeckError) as info:
        run_deck(tmp_path, HEAD + tail)
    diag = info.value.diagnostics[0]
    assert diag.message.startswith(message)
    assert (pathlib.Path(diag.span.file).name, diag.span.line) == ("in.deck", HEAD.count("\n") + line)


def test_formula_before_the_box_is_an_error(tmp_path):
    with pytest.raises(DeckError) as info:
        run_deck(tmp_path, 'variable v equal step+atoms\nprint "V ${v}"\n')
    diag = info.value.diagnostics[0]
    assert diag.message == "Variable evaluation before simulation box is defined" and diag.span.line == 2


def test_keywords_that_work_between_runs(tmp_path):
    # LIGGGHTS 3.8 printed this line for the same deck
    _, log = run_deck(tmp_path, HEAD + 'run 0\nprint "T $(vol) $(lx) $(step) $(atoms) $(dt)"\n')
    assert "\nT 1 1 0 160 1.0000000000000000818e-05\n" in log


def test_thermo_style_verdicts_of_run_and_check_are_one(tmp_path):
    from pyliggghts.interp.vocabulary import thermo_keyword_problem

    for key in ("temp", "erotate", "kee"):
        message, _ = thermo_keyword_problem(key)
        with pytest.raises(DeckError) as info:
            run_deck(tmp_path, HEAD + f"thermo_style custom step {key}\n")
        assert info.value.diagnostics[0].message == message
    assert thermo_keyword_problem("kee")[0].endswith("did you mean 'ke'?")
    assert all(thermo_keyword_problem(k) is None for k in thermo.HEADERS)


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs the liggghts binary")
@pytest.mark.parametrize("case", [CASES[3], CASES[1]], ids=["lj-default", "si-norm-yes"])
def test_live_liggghts_prints_the_golden_lines(tmp_path, case):
    work = tmp_path / "live"
    shutil.copytree(DATA, work)
    args = ["liggghts", "-in", "in.ke_var", "-screen", "/dev/null", "-log", "log.l"]
    for name, value in zip(("units", "normkw", "normval"), case):
        args += ["-var", name, value]
    subprocess.run(args, cwd=work, check=True, capture_output=True, timeout=120)
    live = log_lines((work / "log.l").read_text(errors="replace"))
    assert live == (DATA / ("golden.%s.%s.%s" % case)).read_text().splitlines()


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs the liggghts binary")
def test_live_liggghts_stops_with_the_same_errors(tmp_path):
    work = tmp_path / "live"
    shutil.copytree(DATA, work)
    for tail, _, message, where in ERRORS:
        expected = next((v for k, v in LIGGGHTS_TEXT.items() if message.startswith(k)), message)
        (work / "in.err").write_text(HEAD + tail)
        out = subprocess.run(["liggghts", "-in", "in.err", "-log", "none"], cwd=work, capture_output=True,
                             text=True, errors="replace", timeout=60).stdout
        last = out.rstrip().splitlines()[-1]
        # 3.8 often prints these messages garbled (freed memory), the source line stays right [obs]
        assert last.endswith(f" (./src/{where})"), (tail, last)
        if last.startswith("ERROR: "):
            assert last == f"ERROR: {expected} (./src/{where})", tail


def test_formulas_on_steps_without_a_thermo_row_and_a_compute_between_runs(tmp_path):
    """in.ke_steps: v_a = ke (thermo's, divided: lj) and v_c = c_kall (never divided) dumped at
    every step while thermo prints every 5; after the run c_kh is the compute's stored value."""
    work = tmp_path / "work"
    shutil.copytree(DATA, work)
    run_file(str(work / "in.ke_steps"), log_file=str(work / "log.p"), screen=io.StringIO(), cwd=str(work))
    log = (work / "log.p").read_text()
    golden = (DATA / "golden.ke_steps").read_text().splitlines()
    assert [l for l in log.splitlines() if re.match(r"^( +\d+ +\d+ |[AB] )", l)] == golden
    assert golden[-1] == "B 0.22864746307356076382 0.0024355315131828836686"  # after velocity all set 0 0 0
    frames = (work / "dump.ke_steps").read_text().split("ITEM: TIMESTEP\n")[1:]
    ours = [f"{f.split()[0]} {' '.join(f.rstrip().splitlines()[-1].split()[1:])}" for f in frames]
    assert ours == (DATA / "golden.ke_steps.dump").read_text().splitlines()
    assert len(ours) == 8


@pytest.mark.parametrize("units, normval", [("si", "yes"), ("si", "no"), ("lj", "yes"), ("lj", "no")])
def test_compute_erotate_sphere_is_liggghts_sum(tmp_path, units, normval):
    """in.erot: random spins; c_er/c_erh columns divided with norm yes, the formulas never."""
    work = tmp_path / "work"
    shutil.copytree(DATA, work)
    run_file(str(work / "in.erot"), variables={"units": [units], "normval": [normval]}, log_file=str(work / "log.p"),
             screen=io.StringIO(), cwd=str(work))
    lines = [l for l in (work / "log.p").read_text().splitlines() if re.match(r"^( +\d+ +\d+ |E )", l)]
    assert lines == (DATA / f"golden.erot.{units}.{normval}").read_text().splitlines()
    assert lines[-1] == "E 0.00041030570645950978402 0.00029386638676926098157"


def test_reduce_sum_kernel_is_the_left_to_right_loop():
    from pyliggghts.output.reductions import ordered_sum

    x = np.random.default_rng(3).normal(size=20_000) * np.logspace(-8, 8, 20_000)
    plain = 0.0
    for v in x.tolist():
        plain += v
    assert ordered_sum(x) == plain
    assert ordered_sum(x) != float(np.sum(x))  # pairwise summation rounds differently
    assert ordered_sum(np.zeros(0)) == 0.0


def test_compute_reduce_has_the_modes_of_3_8(tmp_path):
    # sumsq/avesq: "ERROR: Illegal compute reduce command (./src/compute_reduce.cpp:100)" [obs]
    for mode in ("sumsq", "avesq"):
        with pytest.raises(DeckError) as info:
            run_deck(tmp_path, HEAD + f"compute r all reduce {mode} vx\n")
        diag = info.value.diagnostics[0]
        assert diag.message.startswith("Illegal compute reduce command: LIGGGHTS 3.8 has no")
        assert (diag.span.line, diag.span.column) == (HEAD.count("\n") + 1, 22)


def test_compute_reduce_columns_equal_liggghts(tmp_path):
    work = tmp_path / "work"
    shutil.copytree(DATA, work)
    run_file(str(work / "in.reduce"), log_file=str(work / "log.p"), screen=io.StringIO(), cwd=str(work))
    lines = [l for l in (work / "log.p").read_text().splitlines() if re.match(r"^ +\d+ ", l)]
    assert lines == (DATA / "golden.reduce").read_text().splitlines()
