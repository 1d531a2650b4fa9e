"""The `pyliggghts` command line: --check output and exit codes, options, stdin."""

import io
import subprocess
import sys
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest

from pyliggghts.tools.cli import main, parse_args, UsageError
from deck_helpers import deck


def run(argv, stdin=None):
    out, err = io.StringIO(), io.StringIO()
    old = sys.stdin
    if stdin is not None:
        sys.stdin = io.StringIO(stdin)
    try:
        with redirect_stdout(out), redirect_stderr(err):
            code = main(argv)
    finally:
        sys.stdin = old
    return code, out.getvalue(), err.getvalue()


def test_check_valid_deck_exits_0_with_summary(tmp_path):
    path = tmp_path / "in.ok"
    path.write_text(deck())
    code, out, err = run(["--check", str(path)])
    assert (code, err) == (0, "")
    needs = ("    needs: youngsModulus (peratomtype), poissonsRatio (peratomtype), coefficientRestitution "
             "(peratomtypepair), coefficientFriction (peratomtypepair)")
    assert out.splitlines()[1:10] == [
        "  units si, 2 atom type(s), 1 run command(s) checked",
        "  pair_style gran: model hertz tangential history",
        "    normal hertz",
        "    tangential history (history: shear_history x3)",
        needs,
        "  fix wall wall/gran (zplane 0, wall type 2): model hertz tangential history",
        "    normal hertz",
        "    tangential history (history: shear_history x3)",
        needs,
    ]
    assert "    coefficientRestitution             0.5 0.7 / 0.7 0.9" in out.splitlines()
    # r = 5 mm, rho = 2500, type 1: Y = 5e6, nu = 0.45 → t_R = 6.296e-4 s; dt = 1e-6
    assert out.splitlines()[-1] == ("  time step 1e-06 s = 0.159 % of the Rayleigh time 0.0006296 s of the "
                                    "smallest particle (r = 0.005, density 2500, type 1)")


def test_check_bad_deck_exits_2_with_caret_and_hint(tmp_path):
    path = tmp_path / "in.bad"
    path.write_text(deck({15: "pair_style gran model herz tangential history"}))
    code, out, err = run(["-sr", str(path)])
    assert code == 2 and out == ""
    assert err.splitlines() == [
        f"{path}:15:23: error: unknown normal model 'herz' — did you mean 'hertz'?",
        "    pair_style gran model herz tangential history",
        "                          ^~~~",
        "    hint: choices: hooke, hertz, hooke/stiffness, hertz/stiffness, hooke/hysteresis",
        f"{path}: 1 error",
    ]


def test_var_option_feeds_the_check(tmp_path):
    path = tmp_path / "in.var"
    path.write_text(deck({17: "timestep ${dt}"}))
    assert run(["-skiprun", "-in", str(path), "-var", "dt", "1e-6"])[0] == 0
    code, _, err = run(["--check", str(path)])
    assert code == 2 and "undefined variable 'dt'" in err


def test_check_reads_stdin():
    code, out, _ = run(["--check"], stdin=deck())
    assert code == 0 and out.splitlines()[0] == "<stdin>: OK"
    code, _, err = run(["--check"], stdin="units si\npair_stlye gran\n")
    assert code == 2 and err.splitlines()[0] == (
        "<stdin>:2:1: error: unknown command 'pair_stlye' — did you mean 'pair_style'?")


def test_var_values_end_at_next_option():
    opts = parse_args(["-v", "a", "1", "2", "-v", "b", "x", "-echo", "both", "-nc", "in.x", "-l", "none"])
    assert opts.variables == {"a": ["1", "2"], "b": ["x"]}
    assert (opts.echo, opts.log, opts.deck) == ("both", None, "in.x")
    assert parse_args(["-var", "x", "-1", "-in", "in.y"]).variables == {"x": ["-1"]}


@pytest.mark.parametrize("argv, message", [
    (["-echo", "loud"], "pyliggghts: error: -echo takes none, screen, log or both, not 'loud'"),
    (["-kokkos", "on"], "pyliggghts: error: option -kokkos is not supported (LAMMPS-only)"),
    (["-partition", "2x1"], "pyliggghts: error: not supported yet: option -partition (multi-partition runs)"),
    (["-var", "a"], "pyliggghts: error: option -var a needs at least one value"),
    (["--chek"], "pyliggghts: error: unknown option '--chek' (see pyliggghts -h)"),
    (["-in"], "pyliggghts: error: option -in needs a value"),
])
def test_usage_errors_exit_2(argv, message):
    code, _, err = run(argv)
    assert (code, err.strip()) == (2, message)


def test_version_and_help():
    assert run(["--version"])[1].strip() == "pyliggghts 0.1.0"
    code, out, _ = run(["-h"])
    assert code == 0 and "--check, -sr, -skiprun" in out


def test_python_dash_m_entry_point(tmp_path):
    path = tmp_path / "in.bad"
    path.write_text("units si\npair_stlye gran\n")
    src = Path(__file__).resolve().parents[2] / "src"
    result = subprocess.run([sys.executable, "-m", "pyliggghts", "--check", str(path)], capture_output=True,
                            text=True, env={"PYTHONPATH": str(src), "PATH": "/usr/bin:/bin"}, timeout=120)
    assert result.returncode == 2
    assert result.stderr.splitlines()[0] == (
        f"{path}:2:1: error: unknown command 'pair_stlye' — did you mean 'pair_style'?")
    assert "Traceback" not in result.stderr


def test_subcommand_translate_is_dispatched(tmp_path):
    old = tmp_path / "in.old"
    old.write_text(deck({15: "pair_style gran/hertz/history rolling_friction cdt"}))
    new = tmp_path / "in.new"
    code, _, err = run(["translate", str(old), "-o", str(new)])
    assert code == 0, err
    assert "pair_style gran model hertz tangential history rolling_friction cdt" in new.read_text()


def test_subcommand_errors_exit_2_without_traceback(tmp_path):
    code, _, err = run(["translate", str(tmp_path / "missing")])
    assert code == 2 and "Traceback" not in err


def test_check_compiles_nothing(tmp_path):
    # --check never imports numba or the kernels: it must stay instant and side-effect free
    path = tmp_path / "in.ok"
    path.write_text(deck())
    src = Path(__file__).resolve().parents[2] / "src"
    code = ("import sys; from pyliggghts.tools.cli import main; rc = main(['--check', sys.argv[1]]); "
            "assert 'numba' not in sys.modules and 'pyliggghts.engine.kernels' not in sys.modules; "
            "raise SystemExit(rc)")
    result = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True,
                            env={"PYTHONPATH": str(src), "PATH": "/usr/bin:/bin"}, timeout=120)
    assert result.returncode == 0, result.stderr
