"""Ctrl-C during a run: the current step's output is finished, every file is closed, the log
says why it stopped and the exit status is 130 (a real subprocess and a real SIGINT)."""

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

from .hostile import ROOT, assert_dump_complete, deck_text


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_sigint_finishes_the_frame_and_closes_the_files(tmp_path):
    # a run far longer than the test waits (the deck's own run ends in about a second, and
    # a SIGINT sent after it would find the process already done)
    text = re.sub(r"(?m)^run\s+\d+", "run 10000000", deck_text("hertz_e1", 10**7))
    text = text.replace("dump d all custom 100", "dump d all custom 10")
    text = text.replace("thermo 1000", "thermo 100")
    (tmp_path / "in.deck").write_text(text)
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    # a test run started in the background of a non-interactive shell (`pytest &`) ignores SIGINT,
    # and a child inherits that: give the child the default, as an interactive terminal would
    proc = subprocess.Popen([sys.executable, "-m", "pyliggghts", "-in", "in.deck", "-screen", "none"],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)
    dump = tmp_path / "dump.hertz_e1"
    try:
        deadline = time.time() + 120
        while time.time() < deadline and (not dump.exists() or dump.stat().st_size < 20000):
            assert proc.poll() is None, proc.communicate()[1][-2000:]
            time.sleep(0.1)
        assert dump.exists() and dump.stat().st_size >= 20000, "the run never got going"
        proc.send_signal(signal.SIGINT)
        # generous: on a cold kernel cache, with other test workers busy, the end of the run may
        # still compile its last kernels after the signal
        out, err = proc.communicate(timeout=180)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err
    frames = assert_dump_complete(dump)
    last = (tmp_path / "log.liggghts").read_text().splitlines()[-1]
    assert last.startswith("ERROR: interrupted by the user at step ")
    step = int(last.split("at step ")[1])
    # the frame of the last dump step before the interrupt is in the file, whole
    assert frames == step // 10 + 1


def _cli(args, cwd):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run([sys.executable, "-m", "pyliggghts", *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=300)


def test_subprocess_bad_input_and_blow_up_exit_2_with_file_line(tmp_path):
    bad = deck_text("hertz_e1", 20).replace("timestep 1e-06", "timestep 1e")
    blow = deck_text("hertz_e1", 20).replace("timestep 1e-06", "timestep 1e-3")
    (tmp_path / "in.bad").write_text(bad)
    (tmp_path / "in.blow").write_text(blow)
    for args in (["--check", "in.bad"], ["-in", "in.bad", "-screen", "none"]):
        proc = _cli(args, tmp_path)
        assert proc.returncode == 2 and proc.stderr.startswith("in.bad:24:10: error: ") and "Traceback" not in proc.stderr
    proc = _cli(["-in", "in.blow", "-screen", "none"], tmp_path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("in.blow:39:1: error: run stopped: step 3: ")
    assert "323 % of the Rayleigh time 0.0003096 s — reduce the time step" in proc.stderr
    proc = _cli(["--check", "in.blow"], tmp_path)
    assert proc.returncode == 0 and "in.blow:39:1: warning: time step 0.001 s is 323 % of the Rayleigh time" in proc.stderr
