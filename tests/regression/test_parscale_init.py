"""The ParScale tutorial's init deck (reference case parscale_init, bit-identical to 3.8 by the
generic runner) ends with write_restart. pyliggghts writes its own restart format there, says so
in the log, and reads it back: the tutorial's next stage started from that file continues
exactly as the same run continued in one process."""

from __future__ import annotations

import io
import pathlib
import shutil

from pyliggghts.interp.interpreter import run_file
from pyliggghts.io.liggghts_restart import is_liggghts_restart
from pyliggghts.tools.compare import compare_dumps

CASE = pathlib.Path(__file__).resolve().parents[2] / "inputs" / "parscale_init"
RESTART = "post/restart/liggghts.restart"

# the next stage: the settled bed read back, 1000 more steps, dumped every 250
NEXT = """thermo_style    custom step atoms ke c_rke vol
thermo          250
thermo_modify   lost ignore norm no
dump            next all custom 250 post/dump.next id type x y z vx vy vz fx fy fz omegax omegay omegaz radius
run             1000
"""


def run_in(folder: pathlib.Path, deck: str, text: str) -> str:
    (folder / deck).write_text(text)
    run_file(deck, cwd=str(folder), log_file=str(folder / "log.liggghts"), screen=io.StringIO())
    return (folder / "log.liggghts").read_text()


def test_the_init_decks_restart_is_ours_and_continues_as_one_run(tmp_path):
    """One process runs the init deck (which writes the restart at step 3001) and goes on for the
    next stage; a second one starts from that restart file alone."""
    together, apart = tmp_path / "together", tmp_path / "apart"
    shutil.copytree(CASE, together)
    (apart / "post" / "restart").mkdir(parents=True)

    log = run_in(together, "in.together", (CASE / "in.parscale_init").read_text() + NEXT)
    restart = apart / RESTART
    shutil.copy(together / RESTART, restart)
    assert not is_liggghts_restart(str(restart))
    assert ("Writing restart file liggghts.restart: pyliggghts's own format, step 3001, 10 atoms "
            "(pyliggghts reads it back; LIGGGHTS 3.8 cannot)") in log
    continued = run_in(apart, "in.next", "read_restart " + RESTART + "\n" + NEXT)
    assert "Reading restart file liggghts.restart: step 3001, 10 atoms" in continued

    dumps = compare_dumps(together / "post/dump.next", apart / "post/dump.next", rtol=0.0, atol=0.0)
    assert dumps.ok and [f.timestep for f in dumps.frames] == [3250, 3500, 3750, 4000], dumps.table()
    # the thermo rows of the continued run, as printed
    rows = [line for line in log.splitlines()
            if line.split()[:1] in (["3001"], ["3250"], ["3500"], ["3750"], ["4000"], ["4001"])][-6:]
    assert len(rows) == 6 and all(row in continued.splitlines() for row in rows), rows
