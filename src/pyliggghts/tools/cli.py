"""`pyliggghts`: run a LIGGGHTS deck, or check it without running (`--check`, `-sr`).

    pyliggghts [deck] [-in/-i F] [-var/-v NAME V...] [-log/-l F|none] [-screen/-sc F|none]
               [-echo/-e none|screen|log|both] [-threads N] [-progress no|yes|auto] [-mode exact|fast]
               [-nocite/-nc]
               [--check | -sr | -skiprun]
               [--version] [-h]

    pyliggghts compare A B ... | convert DUMP... | plot LOG [A B] | regress in.deck ... | translate in.deck [-o out]
    pyliggghts sweep in.deck --var NAME=SPEC ... [--grid|--zip|--lhs N] [--workers N|--scheduler A]
    pyliggghts warmup [NAME ...] [--list]

The LIGGGHTS single-dash flags are parsed by hand (argparse cannot express `-var NAME V...`
ending at the next dash word). Bad input prints `file:line:col: error: ...` with a caret and
exits 2; Ctrl-C exits 130. A first word naming a subcommand runs that tool (its own
options follow); a deck file of that name is still reachable as `-in compare` or `./compare`.
"""

from __future__ import annotations

import os
import sys
import tempfile
from dataclasses import dataclass, field

from pyliggghts import __version__
from pyliggghts.deck.errors import DeckError
from pyliggghts.output.log import same_file

USAGE = """usage: pyliggghts [deck] [options]

Run a LIGGGHTS 3.8 input script with the pyliggghts engine, or check it without running.

options:
  -in, -i FILE          read the deck from FILE (default: the positional deck, else stdin)
  -var, -v NAME V...    define index-style variable NAME with values V... (repeatable)
  -log, -l FILE|none    log file (default log.liggghts)
  -screen, -sc FILE|none
                        screen output (default: the terminal)
  -echo, -e none|screen|log|both
                        echo input lines (default log)
  -threads N            engine threads (default $PYLIGGGHTS_THREADS, else 1); every
                        thread count gives the same results, bit for bit; decks under
                        8000 atoms run serially
  -progress no|yes|auto
                        a live line per run on the terminal (steps, particle-steps/s,
                        atoms, ETA; never in the log); auto (default): when the screen is
                        a terminal; yes: also when the screen is redirected (on stderr)
  -mode exact|fast      exact (default): bit-identical to LIGGGHTS 3.8; fast: pair and
                        primitive-wall kernels compiled with fastmath (FMA, reordered
                        sums): faster, results differ in the last digits and then grow
                        apart chaotically (bench/speed_vs_error.md); sets $PYLIGGGHTS_MODE
  -nocite, -nc          accepted and ignored
  -nonbuf               accepted and ignored
  --check, -sr, -skiprun
                        a dry run: every command through the run's own handlers,
                        each run's setup built; no step run, no file written
  --version             print the version and exit
  -h, -help, --help     print this help and exit

subcommands (each has its own -h):
  compare A B           compare two dumps, dump series or logs
  convert DUMP...       a dump series as .vtp/.vtu files plus a .pvd time index
  plot LOG [-o F.png]   plot a log's thermo columns (energies, atoms, ...) against time;
                        plot A B: the difference plot of two dumps or logs;
                        plot A B --overlay: two logs in the same panels
  regress in.deck       run a deck in pyliggghts and in LIGGGHTS and compare the outputs
  translate in.deck     rewrite LIGGGHTS 2.x / LAMMPS granular syntax as LIGGGHTS 3.8
  sweep in.deck --var NAME=SPEC ...
                        run the deck over many -var values (local pool, Dask, MPI);
                        the results in one table, sweep.csv
  warmup [NAME...]      compile the common kernels (hertz, hooke, mesh walls) into numba's
                        cache once, so that first runs start without compiling
"""

# LAMMPS-only options LIGGGHTS 3.8 does not have (its Section_start.html lists the options it takes)
LAMMPS_ONLY = ("-restart2data", "-r2data", "-restart2dump", "-kokkos", "-k", "-package", "-pk", "-suffix",
               "-sf", "-mpicolor", "-cite", "-mdi", "-restart", "-r")
# LIGGGHTS multi-partition (MPI world) options: real, but not implemented here
PARTITION = ("-partition", "-p", "-plog", "-pl", "-pscreen", "-ps", "-reorder")


# subcommand → "module:function" taking argv (the words after the subcommand) → exit status
SUBCOMMANDS = {
    "compare": "pyliggghts.tools.compare_cli:compare_main",
    "convert": "pyliggghts.tools.convert:convert_main",
    "plot": "pyliggghts.tools.plot_cli:plot_main",
    "regress": "pyliggghts.tools.regress:regress_main",
    "translate": "pyliggghts.tools.translate:translate_main",
    "sweep": "pyliggghts.tools.sweep_cli:sweep_main",
    "warmup": "pyliggghts.tools.warmup:warmup_main",
}


class UsageError(Exception):
    pass


def _subcommand(name: str, argv: list[str]) -> int:
    import importlib

    module, function = SUBCOMMANDS[name].split(":")
    try:
        return int(getattr(importlib.import_module(module), function)(argv) or 0)
    except DeckError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pyliggghts: interrupted", file=sys.stderr)
        return 130


@dataclass
class Options:
    deck: str | None = None
    variables: dict[str, list[str]] = field(default_factory=dict)
    log: str | None = "log.liggghts"
    screen: str | None = "-"
    echo: str = "log"
    check: bool = False
    threads: int | None = None
    progress: str = "auto"
    mode: str | None = None
    version: bool = False
    help: bool = False


def _value(argv: list[str], k: int, flag: str) -> str:
    if k + 1 >= len(argv):
        raise UsageError(f"option {flag} needs a value")
    return argv[k + 1]


def parse_args(argv: list[str]) -> Options:
    opts = Options()
    k = 0
    while k < len(argv):
        arg = argv[k]
        if arg in ("-h", "-help", "--help"):
            opts.help = True
            k += 1
        elif arg == "--version":
            opts.version = True
            k += 1
        elif arg in ("--check", "-sr", "-skiprun"):
            opts.check = True
            k += 1
        elif arg in ("-in", "-i"):
            opts.deck = _value(argv, k, arg)
            k += 2
        elif arg in ("-var", "-v"):
            name = _value(argv, k, arg)
            if k + 2 >= len(argv):
                raise UsageError(f"option {arg} {name} needs at least one value")
            values = [argv[k + 2]]  # the first value may start with '-' (e.g. -var x -1)
            k += 3
            while k < len(argv) and not argv[k].startswith("-"):
                values.append(argv[k])
                k += 1
            opts.variables[name] = values
        elif arg in ("-log", "-l"):
            value = _value(argv, k, arg)
            opts.log = None if value == "none" else value
            k += 2
        elif arg in ("-screen", "-sc"):
            value = _value(argv, k, arg)
            opts.screen = None if value == "none" else value
            k += 2
        elif arg in ("-echo", "-e"):
            value = _value(argv, k, arg)
            if value not in ("none", "screen", "log", "both"):
                raise UsageError(f"-echo takes none, screen, log or both, not '{value}'")
            opts.echo = value
            k += 2
        elif arg in ("-threads", "--threads"):
            value = _value(argv, k, arg)
            try:
                opts.threads = int(value)
            except ValueError:
                opts.threads = 0
            if opts.threads < 1:
                raise UsageError(f"{arg} takes a positive integer, not '{value}'")
            k += 2
        elif arg in ("-progress", "--progress"):
            value = _value(argv, k, arg)
            if value not in ("no", "yes", "auto"):
                raise UsageError(f"-progress takes no, yes or auto, not '{value}'")
            opts.progress = value
            k += 2
        elif arg in ("-mode", "--mode"):
            value = _value(argv, k, arg)
            if value not in ("exact", "fast"):
                raise UsageError(f"-mode takes exact or fast, not '{value}'")
            opts.mode = value
            k += 2
        elif arg in ("-nocite", "-nc", "-nonbuf"):
            k += 1
        elif arg in LAMMPS_ONLY:
            raise UsageError(f"option {arg} is not supported (LAMMPS-only)")
        elif arg in PARTITION:
            raise UsageError(f"not supported yet: option {arg} (multi-partition runs)")
        elif arg.startswith("-") and arg != "-":
            raise UsageError(f"unknown option '{arg}' (see pyliggghts -h)")
        else:
            if opts.deck is not None:
                raise UsageError(f"only one deck can be given (got '{opts.deck}' and '{arg}')")
            opts.deck = arg
            k += 1
    return opts


def _run_check(path: str, opts: Options, out, err, text: str | None = None) -> int:
    from pyliggghts.checker import analyse

    report = analyse(path, opts.variables, text=text)
    for diagnostic in report.diagnostics:
        print(diagnostic.render(), file=err)
    if not report.ok:
        n = len(report.errors)
        print(f"{path}: {n} error{'s' if n != 1 else ''}", file=err)
        return 2
    print(f"{path}: OK", file=out)
    for line in report.summary:
        print("  " + line, file=out)
    return 0


def _output_over_input(path: str, opts: Options) -> str | None:
    """Why an output named on the command line would overwrite the deck (None if none does)."""
    for flag, out in (("-log", opts.log), ("-screen", opts.screen if opts.screen != "-" else None)):
        if out is not None and same_file(out, path):
            return f"{flag} {out} is the input deck {path}: writing it would destroy the deck"
    return None


def _release_stdout() -> OSError | None:
    """Flush stdout; if it cannot be written (a closed pipe, a full disk) point it at /dev/null
    so that the interpreter's own flush at exit stays quiet, and return the error."""
    try:
        sys.stdout.flush()
        return None
    except OSError as exc:
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)
        except (OSError, ValueError):
            pass
        return exc


def _run_deck(path: str, opts: Options) -> int:
    from pyliggghts.interp.interpreter import run_file
    from pyliggghts.output.log import OutputFileError, open_output

    clash = _output_over_input(path, opts)
    if clash is not None:  # refused before anything is opened
        print(f"pyliggghts: error: {clash}", file=sys.stderr)
        return 2
    try:
        from pyliggghts.interp.runner import mpi_engine_run

        engine_run = mpi_engine_run()
    except RuntimeError as exc:  # mpirun without mpi4py
        print(f"pyliggghts: error: {exc}", file=sys.stderr)
        return 2
    screen = sys.stdout
    handle = None
    sim = None
    try:
        if opts.screen is None:
            screen = None
        elif opts.screen != "-":
            handle = screen = open_output(opts.screen, "w", "screen file")
        if opts.mode is not None:  # read where the contact kernels are built
            os.environ["PYLIGGGHTS_MODE"] = opts.mode
        log_file = opts.log
        if engine_run is not None and engine_run.quiet:  # ranks > 0: rank 0 writes every output
            screen, log_file = None, None
        sim = run_file(path, variables=opts.variables, log_file=log_file, screen=screen, echo=opts.echo,
                       threads=opts.threads, progress=opts.progress, engine_run=engine_run)
    except OutputFileError as exc:  # -screen or -log cannot be opened
        print(f"pyliggghts: error: {exc.strerror}", file=sys.stderr)
        return 2
    finally:
        if handle is not None:
            handle.close()
        lost = (sim.out.screen_error if sim is not None else None) or (
            _release_stdout() if screen is sys.stdout else None)
        if screen is sys.stdout and lost is not None:
            _release_stdout()
        if lost is not None and not isinstance(lost, BrokenPipeError) and sim is not None:
            # a reader that closed the pipe (`| head`) wanted no more; anything else is news
            print(f"pyliggghts: the screen output could not be written ({lost.strerror}); the log and "
                  f"the other output files are complete", file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in SUBCOMMANDS:
        return _subcommand(argv[0], argv[1:])
    try:
        opts = parse_args(argv)
    except UsageError as exc:
        print(f"pyliggghts: error: {exc}", file=sys.stderr)
        return 2
    if opts.help:
        print(USAGE, end="")
        return 0
    if opts.version:
        print(f"pyliggghts {__version__}")
        return 0
    stdin_copy = None
    try:
        path = opts.deck
        if path is None or path == "-":
            text = sys.stdin.read()
            if opts.check:
                return _run_check("<stdin>", opts, sys.stdout, sys.stderr, text=text)
            # the interpreter reads files: give the stdin deck one
            handle = tempfile.NamedTemporaryFile("w", suffix=".in", prefix="stdin-", delete=False)
            with handle:
                handle.write(text)
            stdin_copy = path = handle.name
        if opts.check:
            return _run_check(path, opts, sys.stdout, sys.stderr)
        return _run_deck(path, opts)
    except DeckError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pyliggghts: interrupted", file=sys.stderr)
        return 130
    finally:
        if stdin_copy is not None:
            try:
                os.unlink(stdin_copy)
            except OSError:
                pass
