"""`pyliggghts sweep in.deck --var NAME=SPEC ...`: run a deck over many `-var` values
(tools/sweep.py) and write `<out>/sweep.csv`; exit 0 when every case ran, 1 when some failed,
2 for bad options, 130 when interrupted (the table of the finished cases is written)."""

from __future__ import annotations

import argparse
import os
import sys

from pyliggghts.tools.sweep_cases import SweepSpecError, grid, latin_hypercube, parse_var, zipped


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="pyliggghts sweep",
        description="Run a deck once per combination of -var values, each case in its own folder "
                    "(its log, screen text and dumps), on a local process pool, a Dask cluster or MPI; "
                    "gather the variables, exit status, run time, last thermo row and the values the deck "
                    "prints ('NAME = VALUE' lines) into OUT/sweep.csv.",
        epilog="--var forms: NAME=lo:hi:n (n values, ends included; lo:hi for --lhs), NAME=a,b,c, NAME=value. "
               "Exit status: 0 every case ran, 1 some failed, 2 bad options, 130 interrupted.")
    ap.add_argument("deck", help="the input deck (relative file names in it are read from its folder)")
    ap.add_argument("--var", action="append", default=[], metavar="NAME=SPEC", required=True,
                    help="a swept variable (repeatable)")
    how = ap.add_mutually_exclusive_group()
    how.add_argument("--grid", action="store_true", help="every combination (the default)")
    how.add_argument("--zip", action="store_true", help="the k-th value of every variable together")
    how.add_argument("--lhs", type=int, metavar="N", help="N cases by Latin hypercube sampling of the ranges")
    ap.add_argument("--seed", type=int, default=0, help="seed of --lhs (default 0)")
    ap.add_argument("--workers", type=int, metavar="N",
                    help="N local worker processes (default: the CPU count), or N spawned MPI workers "
                         "with --executor mpi; 0: run in this process")
    where = ap.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://host:8786")
    where.add_argument("--executor", choices=("local", "mpi", "serial"), help="local pool, mpi4py.futures or serial")
    ap.add_argument("--out", metavar="DIR", help="output folder (default: ./<deck>.sweep)")
    ap.add_argument("--resume", action="store_true", help="skip the cases whose folder holds their result")
    ap.add_argument("--retry-failed", action="store_true", help="with --resume: run the failed cases again")
    ap.add_argument("--list", action="store_true", help="print the cases and exit")
    ap.add_argument("--quiet", "-q", action="store_true", help="no progress line")
    return ap


def cases_from(args) -> list[dict[str, str]]:
    specs = [parse_var(word) for word in args.var]
    if args.lhs is not None:
        return latin_hypercube(specs, args.lhs, args.seed)
    return zipped(specs) if args.zip else grid(specs)


def _executor(args):
    if args.scheduler:
        return args.scheduler
    if args.executor:
        return args.executor
    if args.workers == 0:
        return "serial"
    return None


def sweep_main(argv: list[str]) -> int:
    from pyliggghts.tools.sweep import sweep

    ap = build_parser()
    args = ap.parse_args(argv)
    if args.workers is not None and args.workers < 0:
        ap.error("--workers takes a number >= 0")
    if args.workers is not None and (args.scheduler or (args.workers == 0 and args.executor)):
        ap.error("--workers goes with the local pool or --executor mpi (a Dask cluster has its own workers)")
    try:
        cases = cases_from(args)
    except SweepSpecError as exc:
        ap.error(str(exc))
    if args.list:
        for k, case in enumerate(cases):
            print(k, " ".join(f"{n}={v}" for n, v in case.items()))
        return 0
    if not os.path.isfile(args.deck):
        print(f"pyliggghts sweep: error: deck '{args.deck}' does not exist", file=sys.stderr)
        return 2
    try:
        result = sweep(args.deck, cases, _executor(args), out=args.out, resume=args.resume,
                       retry_failed=args.retry_failed, workers=args.workers or None,
                       progress=False if args.quiet else None)
    except SweepSpecError as exc:
        print(f"pyliggghts sweep: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # the output folder cannot be made or written
        print(f"pyliggghts sweep: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pyliggghts sweep: interrupted (sweep.csv holds the finished cases)", file=sys.stderr)
        return 130
    n_failed = len(result.failed)
    ran = len(result.cases) - result.resumed
    print(f"{len(result.cases)} cases ({ran} run, {result.resumed} resumed), {n_failed} failed: "
          f"{os.path.join(result.out, 'sweep.csv')}")
    return 1 if n_failed else 0
