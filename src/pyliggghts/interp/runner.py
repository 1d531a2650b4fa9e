"""`run N [upto] [pre no] [post no]`: the engine run with LIGGGHTS's run banner, thermo rows,
dumps, summary block and the closing line on lost particles.
"""

from __future__ import annotations

import time

from pyliggghts.deck.errors import DeckError
from pyliggghts.output import log as logout
from pyliggghts.output import thermo as thermomod

from pyliggghts.interp.words import _choice, _int, _word, _yes_no, handler
from pyliggghts.interp.fixes import build_materials
from pyliggghts.interp.outputs import _row_text, write_dumps


# ---- run ------------------------------------------------------------------------------------


@handler("run")
def do_run_command(sim, cmd):
    n = _int(_word(cmd, 0, "run N"), "number of steps")
    opts = {"upto": False, "pre": True, "post": True}
    rest = cmd.args[1:]
    k = 0
    while k < len(rest):
        key = _choice(rest[k], ("upto", "pre", "post", "start", "stop", "every"), "run keyword")
        if key == "upto":
            opts["upto"] = True
            k += 1
        elif key in ("pre", "post"):
            opts[key] = _yes_no(_word(cmd, k + 2, f"{key} yes|no"), key)
            k += 2
        elif key in ("start", "stop"):
            _int(_word(cmd, k + 2, f"{key} N"), key)
            k += 2
        else:
            raise DeckError.at(rest[k].span, "run every is not supported")
    if opts["upto"]:
        if n < sim.system.step:
            raise DeckError.at(cmd.args[0].span, f"Invalid run command upto value: step {n} is before "
                                                 f"the current step {sim.system.step}")
        n -= sim.system.step
    if n < 0:
        raise DeckError.at(cmd.args[0].span, "Invalid run command N value (must be >= 0)")
    do_run(sim, n, pre=opts["pre"], post=opts["post"])


def _engine_run():
    from pyliggghts.engine import loop

    return loop.run


def _memory_mbytes(sim) -> float:
    nbytes = sum(a.nbytes for a in sim.system.state.arrays.values())
    return 4.0 + nbytes / 1048576.0


def _message(sim, line: str) -> None:
    text = line.rstrip("\n") + "\n"
    if logout.is_screen_only(line):
        sim.out.screen_only(text)
    else:
        sim.out.both(text)


def do_run(sim, nsteps: int, *, pre: bool = True, post: bool = True) -> None:
    """Run `nsteps` with thermo/dump output, LIGGGHTS's run banner and summary."""
    s = sim.system
    if s.domain is None:
        raise DeckError.at(sim.current_span, "Run command before simulation box is defined")
    if sim.engine_run is not None:
        engine = sim.engine_run
    else:
        try:
            engine = _engine_run()
        except ImportError as exc:
            raise DeckError.at(sim.current_span, f"the time-integration engine is not available ({exc})") from None
    s.materials = build_materials(sim)
    s.engine["on_message"] = lambda line: _message(sim, line)
    start = s.step
    sim.run_bounds_steps = (start, start + nsteps)
    if not hasattr(sim, "atimestep"):
        sim.atime, sim.atimestep = 0.0, 0
    # `pre no` on the first run still does LIGGGHTS's init and setup (with their messages)
    setup_output = pre or not getattr(sim, "has_run", False)
    if setup_output:
        if s.pair is not None and s.neighbor.delay != 0:
            sim.out.both(logout.warning_line("It is heavily recommended to use 'neigh_modify delay 0' with "
                                             "granular pair styles", "./src/pair_gran.cpp:237"))
    sim.has_run = True
    if setup_output:
        sim.out.both(logout.setup_start())
    state = {"setup_done": False, "natoms": s.state.n, "output_time": 0.0}
    sim.lost = type(sim.lost)()  # lost atoms of this run only
    sim.run_started = time.perf_counter()
    sim.in_run = True
    show_progress = nsteps >= 1000 and sim.out.screen_is_terminal()
    state["shown"] = sim.run_started

    def output_setup():
        state["setup_done"] = True
        if setup_output:  # after the messages of the fix setups, as LIGGGHTS orders them
            sim.out.both(logout.memory_line(_memory_mbytes(sim)))
        sim.out.both(thermomod.header_line(sim.thermo.keywords) + "\n")
        state["output_time"] += write_dumps(sim, setup=True)
        sim.in_run = False  # the first row's cpu is 0, as LIGGGHTS prints it
        sim.out.both(_row_text(sim) + "\n")
        sim.out.flush()
        sim.in_run = True
        sim.run_started = time.perf_counter()

    def on_step(step: int) -> None:
        lost = state["natoms"] - s.state.n
        if lost > 0:
            sim.lost.add(lost, step)
            # LIGGGHTS 3.8 prints no per-loss WARNING even with `lost warn` [obs]: its atom count is
            # updated where atoms are deleted, so thermo's check never sees a difference
        state["natoms"] = s.state.n
        if not state["setup_done"]:
            output_setup()
            if step == start:
                return
        state["output_time"] += write_dumps(sim)
        if show_progress and time.perf_counter() - state["shown"] > 0.5:
            state["shown"] = time.perf_counter()
            sim.out.progress(logout.progress_text(step, start, start + nsteps, state["shown"] - sim.run_started))
        if step == start + nsteps or (sim.thermo.every > 0 and step % sim.thermo.every == 0):
            sim.out.both(_row_text(sim) + "\n")
            sim.out.flush()

    try:
        stats = engine(s, nsteps, pre=pre, on_step=on_step)
    finally:
        sim.in_run = False
    if not state["setup_done"]:
        output_setup()
    seconds = getattr(stats, "loop_time", 0.0) or time.perf_counter() - sim.run_started
    sim.last_stats = stats
    timings = getattr(stats, "timings", {}) or {}
    sim.out.both(logout.run_summary(
        seconds, nsteps, s.state.n, pair_time=timings.get("pair", 0.0), neigh_time=timings.get("neigh", 0.0),
        comm_time=timings.get("comm", 0.0), output_time=state["output_time"],
        nghost=getattr(stats, "n_ghosts", 0), neighbors=getattr(stats, "n_neighbors", 0),
        builds=getattr(stats, "neighbor_builds", 0), dangerous=getattr(stats, "dangerous_builds", 0), post=post))
    if sim.lost.count:
        sim.out.both(logout.lost_line(sim.lost.count, sim.lost.first_step, sim.lost.last_step))
    sim.out.flush()
