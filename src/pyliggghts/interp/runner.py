"""`run N [upto] [pre no] [post no]`: the engine run with LIGGGHTS's run banner, thermo rows,
dumps, summary block and the closing line on lost particles.
"""

from __future__ import annotations

import math
import os
import signal
import threading
import time

import numpy as np

from pyliggghts.advisor import advise_system
from pyliggghts.deck.errors import DeckError, Diagnostic
from pyliggghts.engine.errors import RunError
from pyliggghts.engine.fixes import WallGranFix
from pyliggghts.walls.mesh_fixes import MeshWallFix
from pyliggghts.engine.plan import contact_coefficients, make_plan
from pyliggghts.output import log as logout
from pyliggghts.output import progress
from pyliggghts.output.progress import ProgressMeter
from pyliggghts.output import thermo as thermomod

from pyliggghts.config.registry import history_size
from pyliggghts.interp.dryrun import warn
from pyliggghts.interp.liggghts_restart import claim_pair_history
from pyliggghts.interp.words import _choice, _int, _word, _yes_no, handler
from pyliggghts.interp.pair import build_materials, pair_setup_problems
from pyliggghts.interp import ave_time
from pyliggghts.interp.fixes import compute_init_warnings, setup_computes
from pyliggghts.interp.local import local_init_problems, virial_schedule
from pyliggghts.interp.heat import heat_tables, set_up_properties
from pyliggghts.interp.liquid import liquid_setup
from pyliggghts.motion.styles import init_problems as motion_init_problems
from pyliggghts.interp.outputs import _row_text, write_dumps
from pyliggghts.interp.restart import write_periodic
from pyliggghts.io.restart import RestartError


# ---- run ------------------------------------------------------------------------------------


MAX_RUN_STEPS = 2**31 - 1


@handler("run")
def do_run_command(sim, cmd):
    n = _int(_word(cmd, 0, "run N"), "number of steps")
    if not 0 <= n <= MAX_RUN_STEPS:  # LIGGGHTS reads N as a bigint and caps it at a 32-bit int
        raise DeckError.at(cmd.args[0].span, f"Invalid run command N value: {cmd.args[0].text} is not in "
                                             f"0..{MAX_RUN_STEPS}")
    opts = {"upto": False, "pre": True, "post": True, "start": None, "stop": None}
    rest = cmd.args[1:]
    every, commands = 0, []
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
            opts[key] = _int(_word(cmd, k + 2, f"{key} N"), key)
            k += 2
        else:  # every M c1 c2 ...: the rest of the line are commands
            _word(cmd, k + 3, "every M command ...")
            every = _int(rest[k + 1], "every")
            if every <= 0:
                raise DeckError.at(rest[k + 1].span, "Illegal run command: every needs M > 0")
            commands = [w.text for w in rest[k + 2:]]
            if commands == ["NULL"]:
                commands = []
            break
    if opts["upto"]:
        if n < sim.system.step:
            raise DeckError.at(cmd.args[0].span, f"Invalid run command upto value: step {n} is before "
                                                 f"the current step {sim.system.step}")
        n -= sim.system.step
    if opts["start"] is not None and opts["start"] > sim.system.step:
        raise DeckError.at(cmd.span, "Run command start value is after start of run")
    if opts["stop"] is not None and opts["stop"] < sim.system.step + n:
        raise DeckError.at(cmd.span, "Run command stop value is before end of run")
    if not every:
        do_run(sim, n, pre=opts["pre"], post=opts["post"], start=opts["start"], stop=opts["stop"])
        return
    # LIGGGHTS 3.8: runs of min(left, M) steps, a full setup only for the first unless `pre yes`,
    # the full summary for the last unless `post yes`, the commands after each
    left, first = n, True
    while left > 0 or first:
        steps = min(left, every)
        do_run(sim, steps, pre=opts["pre"] or first, post=opts["post"] or left <= steps,
               start=opts["start"], stop=opts["stop"])
        for text in commands:
            sim.command(text)
        sim.current_span = cmd.span
        left -= steps
        first = False


# a lost atom stops the run when the time step is above the Rayleigh time and the kinetic
# energy has grown this much since the run began
BLOW_UP_RAYLEIGH = 1.0
BLOW_UP_GROWTH = 10.0
KE_SAMPLE_EVERY = 50


def _kinetic_energy(state) -> float:
    v = state.v
    return float(0.5 * np.sum(state.rmass * np.einsum("ij,ij->i", v, v))) if state.n else 0.0


class RunStopped(RunError, DeckError):
    """A blow-up during `run`: still a RunError (step, atom ids), and a DeckError at the `run`
    line so the CLI prints `file:line: error: ...` and exits 2 instead of a traceback. `text`
    adds the time step as a fraction of the Rayleigh time (the usual cause)."""

    def __init__(self, exc: RunError, span, note: str):
        self.step, self.message, self.atom_ids = exc.step, exc.message + note, exc.atom_ids
        ids = f" (atoms {', '.join(map(str, self.atom_ids))})" if self.atom_ids else ""
        # atoms first: "step 3: overlap ... (atoms 1, 2); time step ... of the Rayleigh time"
        self.text = f"step {self.step}: {exc.message}{ids}{note}"
        self.args = (self.text,)
        self.diagnostics = [Diagnostic(span, f"run stopped: {self.text}", "error")]

    __str__ = DeckError.__str__


def _advice(s):
    """advisor.Advice for the run, or None: the advisor must never stop a run by itself."""
    try:
        return advise_system(s)
    except (ValueError, TypeError, AttributeError, IndexError, FloatingPointError):
        return None


def _blow_up_note(advice) -> str:
    if advice is None or advice.rayleigh_fraction is None:
        return ""
    fraction = advice.rayleigh_fraction
    verdict = (" — reduce the time step" if fraction > 0.2 else
               " — the time step is not the cause; look for initial overlaps or extreme velocities")
    return (f"; time step {advice.dt:g}{advice.unit} = {100.0 * fraction:.3g} % of the Rayleigh time "
            f"{advice.rayleigh_time:.4g}{advice.unit}{verdict}")


class _DeferInterrupt:
    """Ctrl-C during a run takes effect after the current step's output (whole dump frames),
    as a KeyboardInterrupt from `check()`; a second Ctrl-C interrupts at once."""

    def __init__(self):
        self.pending = False
        self.previous = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.previous = signal.getsignal(signal.SIGINT)
            if self.previous is signal.default_int_handler:
                signal.signal(signal.SIGINT, self._handler)
            else:
                self.previous = None  # someone else handles SIGINT: leave it alone
        return self

    def _handler(self, signum, frame):
        if self.pending:
            raise KeyboardInterrupt
        self.pending = True

    def check(self) -> None:
        if self.pending:
            self.pending = False
            raise KeyboardInterrupt

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
        return False


def _check_fix_frequencies(sim) -> None:
    """A fix computing its values every N steps (`global_freq`, e.g. check/timestep/gran) can
    only be in thermo when the thermo interval is a multiple of N (LIGGGHTS's Thermo::init)."""
    every = sim.thermo_style.every
    bases = {key.split("[")[0][2:] for key in sim.thermo_style.keywords if key.startswith("f_")}
    for fix in sim.system.fixes:
        freq = fix.global_freq
        if freq and fix.id in bases and every % freq:
            raise DeckError.at(sim.current_span, "Thermo and fix not computed at compatible times "
                                                 f"(thermo every {every} steps, fix {fix.id} every {freq}) "
                                                 "(./src/thermo.cpp:288)")
    for dump in sim.dumps.values():  # a per-atom fix with values every N steps (fix ave/atom): DumpCustom::init
        bases = {c.split("[")[0][2:] for c in getattr(dump, "columns", ()) if c.startswith("f_")}
        for fix in sim.system.fixes:
            freq = getattr(fix, "peratom_freq", 1)
            if fix.id in bases and dump.every and freq > 1 and dump.every % freq:
                raise DeckError.at(sim.current_span, "Dump custom and fix not computed at compatible times "
                                                     f"(dump {dump.id} every {dump.every} steps, fix {fix.id} every "
                                                     f"{freq})")


def _check_finite(sim) -> None:
    """Values that would reach the engine as inf/nan and make no sense there: the skin and
    the particle sizes (an infinite radius means an infinite neighbour cutoff)."""
    s = sim.system
    if not math.isfinite(s.neighbor.skin):
        raise DeckError.at(sim.current_span, f"the neighbor skin is {s.neighbor.skin:g}: it must be finite")
    st = s.state
    bad = ~np.isfinite(st.radius[: st.n]) | np.isnan(st.rmass[: st.n])
    if bad.any():
        ids = ", ".join(str(t) for t in st.tag[: st.n][bad][:10])
        raise DeckError.at(sim.current_span, f"atoms {ids}: radius or mass is not a finite number")


class _NoWatch:
    spans = ()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> bool:
        return False


def _compile_watch(sim, meter: ProgressMeter | None):
    """A watch on numba compiling during the run (engine/compile_watch.py); it tells the
    progress terminal, never the log, that the first run of a deck compiles its kernels, and
    keeps the compile out of the progress line's rate."""
    try:
        from pyliggghts.engine.compile_watch import CompileWatch
    except ImportError:
        return _NoWatch()

    def compiled(seconds: float) -> None:
        if meter is not None:
            meter.skip(seconds, time.perf_counter())

    return CompileWatch(on_start=lambda: sim.out.terminal_note_once(progress.compile_notice()), on_end=compiled)


def without_compile(seconds: float, parts: list[float], compile_seconds: float) -> tuple[float, list[float]]:
    """`Loop time` and its pair/neigh/comm/output parts less a compile during the steps. Which
    timer held the compile is not known: it is taken from the untimed rest ("Other") first,
    then from the parts in order, so that the parts still add up to at most the loop time."""
    compile_seconds = min(max(compile_seconds, 0.0), seconds)
    excess = compile_seconds - (seconds - sum(parts))
    parts = list(parts)
    for k in range(len(parts)):
        if excess <= 0.0:
            break
        cut = min(parts[k], excess)
        parts[k] -= cut
        excess -= cut
    return seconds - compile_seconds, parts


def _next_multiple(step: int, every: int) -> int:
    return (step // every + 1) * every


def next_output_step(sim, step: int, last: int) -> int:
    """The first step after `step` (at most `last`, the run's end) at which a run's on_step
    does more than draw the progress line: a dump, a restart file, a thermo row, a
    kinetic-energy sample."""
    stops = [last, _next_multiple(step, KE_SAMPLE_EVERY)]
    if sim.thermo_style.every > 0:
        stops.append(_next_multiple(step, sim.thermo_style.every))
    for dump in sim.dumps.values():
        if dump.every_var is not None:
            stops.append(dump.next_step if dump.next_step is not None and dump.next_step > step else step + 1)
        elif dump.every > 0:
            stops.append(_next_multiple(step, dump.every))
        else:
            stops.append(step + 1)
    schedule = sim.periodic_restart
    if schedule is not None:
        stops += [_next_multiple(step, plan[0]) for plan in (schedule.single, schedule.toggle)
                  if plan is not None and plan[0] > 0]
    return max(step + 1, min(stops))


def mpi_engine_run():
    """Under `mpirun -np P` (P > 1) the decomposed engine over MPI, else None (a serial run
    never imports mpi4py). Ranks above 0 keep their numba cache in a folder of their own, so
    no two processes write one cache file."""
    from pyliggghts.engine.comm import launched_by_mpirun, launcher_rank

    if launched_by_mpirun() <= 1:
        return None
    rank = launcher_rank()
    if rank > 0:
        base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(os.path.expanduser("~"), ".cache",
                                                                 "pyliggghts-numba")
        os.environ["NUMBA_CACHE_DIR"] = os.path.join(base, f"rank-{rank}")
    from pyliggghts.engine.comm import MpiTransport
    from pyliggghts.engine.decompose import DecomposedRun

    return DecomposedRun(MpiTransport())


def _engine_run():
    from pyliggghts.engine.numba_context import load_numba_context

    load_numba_context()  # before the first kernel: numba's tables without its optional probes
    from pyliggghts.engine import loop

    return loop.run


def _memory_mbytes(sim) -> float:
    nbytes = sum(a.nbytes for a in sim.system.state.arrays.values())
    return 4.0 + nbytes / 1048576.0


def _message(sim, line) -> None:
    if isinstance(line, tuple):  # (screen text, log text): LIGGGHTS prints them differently
        sim.out.screen_only(line[0].rstrip("\n") + "\n")
        sim.out.log_only(line[1].rstrip("\n") + "\n")
        return
    text = line.rstrip("\n") + "\n"
    if logout.is_screen_only(line):
        sim.out.screen_only(text)
    else:
        sim.out.both(text)


def _wear_tables(sim) -> list[Diagnostic]:
    """`wear finnie` meshes read k_finnie (property/global peratomtypepair) at each run."""
    problems = []
    n = sim.system.n_types
    for f in sim.system.fixes:
        loads = getattr(f, "loads", None)
        if loads is None or not loads.wear:
            continue
        cmd = sim.properties.get("k_finnie")
        words = [w.text for w in cmd.args[5:]] if cmd is not None else []
        values = None
        if len(words) == n * n + 1 and words[0] == str(n):
            try:
                values = np.array([float(w) for w in words[1:]]).reshape(n, n)
            except ValueError:
                values = None
        if values is None:
            problems.append(Diagnostic(sim.current_span, "Could not locate a fix/property storing value(s) for "
                                                         "k_finnie as requested by meshmodule/stress."))
            continue
        loads.k_finnie = values
    return problems


def setup_run(sim) -> None:
    """Everything a run checks and builds before its first step, as pure Python (a dry run
    stops after it): LIGGGHTS's pair and neighbour init, the material table, the walls."""
    s = sim.system
    problems = pair_setup_problems(sim, sim.current_span)
    try:
        s.materials = build_materials(sim)
    except DeckError as exc:
        problems.extend(exc.diagnostics)
    problems.extend(_wear_tables(sim))
    problems.extend(heat_tables(sim))
    problems.extend(liquid_setup(sim))
    if any(p.severity == "error" for p in problems):
        raise DeckError(problems)
    _check_finite(sim)
    _check_fix_frequencies(sim)
    motion_init_problems(sim)
    local_init_problems(sim)


def _dry_run(sim, nsteps: int) -> None:
    """A run without steps: the kernel plans and coefficients the engine would compile, the
    setup warnings; afterwards the atoms are UNKNOWN."""
    s = sim.system
    span = sim.current_span
    specs = [s.pair] if s.pair is not None else []
    specs += [f.contact for f in s.fixes if isinstance(f, (WallGranFix, MeshWallFix))]
    for spec in specs:
        make_plan(spec)
        contact_coefficients(spec, s.materials)
    advice = None if sim.dry.atoms_unknown else _advice(s)
    if advice is not None and advice.rayleigh_time is not None:
        for message in advice.warnings():
            warn(sim, Diagnostic(span, message, "warning"))
    sim.dry.runs += 1
    sim.foreign_restart = None  # a LIGGGHTS restart file's state lasts until the first run
    set_up_properties(sim)  # the setup gives new property/atom fixes their defaults: `set` may follow
    sim.run_bounds_steps = (s.step, s.step + nsteps)
    s.step += nsteps
    sim.has_run = True
    if nsteps > 0:
        sim.dry.atoms_unknown = True


def do_run(sim, nsteps: int, *, pre: bool = True, post: bool = True, start: int | None = None,
           stop: int | None = None) -> None:
    """Run `nsteps` with thermo/dump output, LIGGGHTS's run banner and summary."""
    s = sim.system
    if s.domain is None:
        raise DeckError.at(sim.current_span, "Run command before simulation box is defined")
    if sim.dry is not None and s.pair is not None and s.neighbor.delay != 0:  # the setup's warning
        warn(sim, Diagnostic(sim.neigh_modify_span or sim.current_span, "It is heavily recommended to use "
                             "'neigh_modify delay 0' with granular pair styles", "warning"))
    setup_run(sim)
    if sim.dry is not None:
        sim.run_ramp_steps = (s.step if start is None else start, s.step + nsteps if stop is None else stop)
        _dry_run(sim, nsteps)
        return
    if sim.engine_run is not None:
        engine = sim.engine_run
        if hasattr(engine, "quiet"):  # a decomposed run: what its gathered output cannot give yet
            if sim.periodic_restart is not None:
                raise DeckError.at(sim.current_span, "restart files during a run are not supported under mpirun yet")
            listed = [c.id for c in sim.computes.values() if c.style in ("contact/atom", "contact/atom/gran")]
            if listed:
                raise DeckError.at(sim.current_span, f"compute {listed[0]} (contact counts from the neighbour list) "
                                                     "is not supported under mpirun yet")
    else:
        try:
            engine = _engine_run()
        except ImportError as exc:
            raise DeckError.at(sim.current_span, f"the time-integration engine is not available ({exc})") from None
    s.run_state.on_message = lambda line: _message(sim, line)
    s.run_state.virial_due = virial_schedule(sim, s.step + nsteps)
    advice = _advice(s)
    if advice is not None and advice.rayleigh_time is not None:
        # screen only: the log stays line-for-line LIGGGHTS's
        sim.out.screen_only("Time step advisor: " + advice.line() + "\n")
        for warning in advice.warnings():
            sim.out.screen_only(logout.warning_line(warning))
    begin = start
    start = s.step
    sim.run_bounds_steps = (start, start + nsteps)
    sim.run_ramp_steps = (start if begin is None else begin, start + nsteps if stop is None else stop)
    # `pre no` on the first run still does LIGGGHTS's init and setup (with their messages)
    setup_output = pre or not sim.has_run
    if setup_output:
        if s.pair is not None and s.neighbor.delay != 0:
            sim.out.both(logout.warning_line("It is heavily recommended to use 'neigh_modify delay 0' with "
                                             "granular pair styles", "./src/pair_gran.cpp:237"))
        for line in compute_init_warnings(sim):
            sim.out.both(line)
    if setup_output:
        ave_time.run_init(sim)
    sim.has_run = True
    sim.run_count += 1  # thermo rows of the API are tagged by run
    if sim.foreign_restart is not None:  # a LIGGGHTS restart file: the pair's history, then it is gone
        claim_pair_history(sim, history_size(s.pair) if s.pair is not None else 0)
        sim.foreign_restart = None
    if setup_output:
        sim.out.both(logout.setup_start())
    state = {"setup_done": False, "natoms": s.state.n, "output_time": 0.0}
    sim.lost = type(sim.lost)()  # lost atoms of this run only
    sim.run_started = time.perf_counter()
    sim.in_run = True
    # the progress line: a terminal only (never the log), redrawn at most twice a second
    meter = ProgressMeter(start, start + nsteps, sim.run_started) if sim.out.progress_to is not None else None

    def output_setup():
        state["setup_done"] = True
        if setup_output:  # Modify::setup: computes count their atoms, then the fixes' setup
            setup_computes(sim)
            ave_time.setup_sample(sim)
        if setup_output:  # after the messages of the fix setups, as LIGGGHTS orders them
            sim.out.both(logout.memory_line(_memory_mbytes(sim)))
        sim.out.both(thermomod.header_line(sim.thermo_style.keywords) + "\n")
        state["output_time"] += write_dumps(sim, setup=True)
        sim.in_run = False  # the first row's cpu is 0, as LIGGGHTS prints it
        sim.out.both(_row_text(sim) + "\n")
        sim.out.flush()
        sim.in_run = True
        sim.run_started = time.perf_counter()
        if meter is not None:
            meter.restart(sim.run_started, s.state.n)

    def on_step(step: int) -> None:
        lost = state["natoms"] - s.state.n
        if lost > 0:
            sim.lost.add(lost, step)
            # atoms lost at the setup (before the first sample) come with no energy history
            ke_max = max(state.get("ke_max", 0.0), _kinetic_energy(s.state))
            growth = ke_max / state["ke0"] if state.get("ke0", 0.0) > 0.0 else 0.0
            if (advice is not None and (advice.rayleigh_fraction or 0.0) > BLOW_UP_RAYLEIGH
                    and growth > BLOW_UP_GROWTH):
                # energy from nowhere and atoms leaving at a time step above the Rayleigh time:
                # a blow-up, not physics
                raise RunError(step, f"{lost} atom{'s' if lost > 1 else ''} thrown out of the box after the "
                                     f"kinetic energy grew {growth:.3g}-fold in this run (the contacts "
                                     "gain energy at this time step)")
            # LIGGGHTS 3.8 prints no per-loss WARNING even with `lost warn` [obs]: its atom count is
            # updated where atoms are deleted, so thermo's check never sees a difference
        state["natoms"] = s.state.n
        if "ke0" not in state:
            state["ke0"] = state["ke_max"] = _kinetic_energy(s.state)
        elif step % KE_SAMPLE_EVERY == 0:  # the largest kinetic energy of the run, sampled
            state["ke_max"] = max(state["ke_max"], _kinetic_energy(s.state))
        if not state["setup_done"]:
            output_setup()
            if step == start:
                return
        state["output_time"] += write_dumps(sim)
        if sim.periodic_restart is not None:  # `restart N file`: after the dumps
            try:
                write_periodic(sim, step)
            except (OSError, RestartError) as exc:
                raise DeckError.at(sim.current_span, f"restart file at step {step}: {exc}") from None
        if meter is not None:
            now = time.perf_counter()
            if meter.due(now):
                sim.out.progress(meter.line(step, s.state.n, now))
        if step == start + nsteps or (sim.thermo_style.every > 0 and step % sim.thermo_style.every == 0):
            sim.out.both(_row_text(sim) + "\n")
            sim.out.flush()
        interrupt.check()

    def output_due(step: int) -> bool:
        """Whether on_step(step) writes or samples anything (a decomposed run gathers the atoms
        on rank 0 only for such steps; lost atoms are its own reason)."""
        return (not state["setup_done"] or step == start + nsteps or step % KE_SAMPLE_EVERY == 0
                or (sim.thermo_style.every > 0 and step % sim.thermo_style.every == 0)
                or any(d.due(step) for d in sim.dumps.values()))

    on_step.output_due = output_due

    def next_output(step: int) -> int:
        return next_output_step(sim, step, start + nsteps)

    # the engine's own loop may run the steps between two of these in one compiled call
    quiet = {"next_output": next_output} if sim.engine_run is None else {}
    interrupt = _DeferInterrupt()
    watch = _compile_watch(sim, meter)
    try:
        with interrupt, watch:
            stats = engine(s, nsteps, pre=pre, on_step=on_step, **quiet)
    except RunError as exc:
        if isinstance(exc, RunStopped):
            raise
        raise RunStopped(exc, sim.current_span, _blow_up_note(advice)) from None
    except (ValueError, ArithmeticError, MemoryError, IndexError) as exc:
        # the last line of defence: a value the checks above did not foresee; the user gets the
        # step and the cause at the run line, not a traceback (dumps and log are closed after it)
        raise DeckError.at(sim.current_span, f"run stopped at step {s.step}: the engine failed "
                                             f"({type(exc).__name__}: {exc}); this is a pyliggghts bug "
                                             f"or an extreme input value") from None
    finally:
        sim.in_run = False
        sim.out.end_progress()
    if not state["setup_done"] and not getattr(engine, "quiet", False):  # ranks > 0 of mpirun write nothing
        output_setup()
    seconds = getattr(stats, "loop_time", 0.0) or time.perf_counter() - sim.run_started
    sim.last_stats = stats
    timings = getattr(stats, "timings", {}) or {}
    parts = [timings.get("pair", 0.0), timings.get("neigh", 0.0), timings.get("comm", 0.0), state["output_time"]]
    if watch.spans:  # like the setup, a compile during the steps is not in `Loop time`
        seconds, parts = without_compile(seconds, parts, watch.seconds_after(sim.run_started))
        sim.out.terminal_note(progress.compiled_line(watch.seconds))
    sim.out.both(logout.run_summary(
        seconds, nsteps, s.state.n, pair_time=parts[0], neigh_time=parts[1], comm_time=parts[2],
        output_time=parts[3],
        nghost=getattr(stats, "n_ghosts", 0), neighbors=getattr(stats, "n_neighbors", 0),
        builds=getattr(stats, "neighbor_builds", 0), dangerous=getattr(stats, "dangerous_builds", 0), post=post,
        procs=getattr(getattr(engine, "transport", None), "size", 1)))
    if sim.lost.count:
        sim.out.both(logout.lost_line(sim.lost.count, sim.lost.first_step, sim.lost.last_step))
    sim.out.flush()
