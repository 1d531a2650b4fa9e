"""`pyliggghts regress in.deck`: run a deck in the real LIGGGHTS 3.8 and in pyliggghts, each in
its own scratch copy of the deck's folder, and compare every dump both wrote (`dump custom`, the
particle files of `custom/vtk`) and the thermo table (without its wall-clock columns CPU, T/CPU,
S/CPU, CPULeft); the summary says what each comparison covered and which files were not compared.

Data flow:  deck ──translate.translate_deck (if it has 2.x lines)──▶ 3.8 deck for `liggghts`
            scratch/liggghts:   `liggghts -in <deck> -log log.liggghts`   (translated deck)
            scratch/pyliggghts: interp.interpreter.run_file(<deck>)       (the deck as written)
            ──new files that are dumps, matched by name (a `*` dump is one series)──▶
            compare.compare_dumps / compare_logs ──▶ tables, exit status.

`--against DIR` takes the real program's outputs from DIR (e.g. the committed
reference_outputs/<case>/) instead of running it, so the regression suite and a user without
the binary use the same comparison; `--pyliggghts-deck translated` runs pyliggghts on the 3.8
translation too (for decks whose old syntax pyliggghts does not read, e.g. LAMMPS walls).

Exit status: 0 every comparison within tolerance; 1 a difference (or pyliggghts rejected or
stopped on a deck LIGGGHTS ran, or a dump only one program wrote); 2 nothing to compare
(no binary, unreadable deck, LIGGGHTS itself stopped with an ERROR).
The tolerance is `--rtol`, else the deck's `# tolerance:` header line, else 1e-12; the thermo
table is compared with at least 2e-7 because the log prints 8 significant digits.
"""

from __future__ import annotations

import argparse
import fnmatch
import gzip
import io
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import textwrap
import time
from dataclasses import dataclass, field

from pyliggghts.tools.compare import compare_dumps, compare_logs
from pyliggghts.deck.errors import DeckError
from pyliggghts.deck.source import read_deck, read_text
from pyliggghts.io.dump import DumpFormatError

DEFAULT_RTOL = 1e-12
LOG_RTOL = 2e-7
LOG_NAME = "log.liggghts"
INSTALL_HELP = ("the real LIGGGHTS program was not found. On Debian/Ubuntu install it with\n"
                "    sudo apt-get install liggghts\n"
                "or point to it with --liggghts PATH.")
_TOLERANCE = re.compile(r"^#\s*tolerance:\s*(\S+)", re.M)


class LiggghtsNotFound(RuntimeError):
    pass


class RegressError(RuntimeError):
    """A run that cannot be compared (the message says why)."""


@dataclass
class RegressResult:
    deck: str
    scratch: str
    translated: bool
    rtol: float
    atol: float
    comparisons: list = field(default_factory=list)   # (label, Report)
    problems: list = field(default_factory=list)      # sentences: what fails besides the reports
    not_compared: list = field(default_factory=list)  # files both wrote that are not dumps or the log
    warnings: list = field(default_factory=list)      # rendered translation diagnostics
    seconds: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.problems and bool(self.comparisons) and all(r.ok for _, r in self.comparisons)

    def summary(self) -> str:
        lines = []
        for label, rep in self.comparisons:
            lines.append(f"{label:<40} {'OK  ' if rep.ok else 'FAIL'} max norm diff {rep.max_norm():.3g}")
            lines.append(f"    compared: {rep.compared()}")
        if self.not_compared:
            lines.append(f"not compared (neither dumps nor the log): {', '.join(self.not_compared)}")
        lines += [f"problem: {p}" for p in self.problems]
        if self.seconds:
            lines.append("time: " + ", ".join(f"{k} {v:.2f} s" for k, v in self.seconds.items()))
        lines.append(f"regress {self.deck}: {'OK' if self.ok else 'FAIL'}")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"deck": self.deck, "scratch": self.scratch, "translated": self.translated, "rtol": self.rtol,
                "atol": self.atol, "ok": self.ok, "problems": self.problems, "warnings": self.warnings,
                "not_compared": self.not_compared,
                "seconds": self.seconds,
                "comparisons": [{"label": label, **rep.to_dict()} for label, rep in self.comparisons]}


def find_liggghts(path: str | None = None) -> str:
    """The binary to run: `path` (a file or a name on PATH), else `liggghts` on PATH."""
    name = path or "liggghts"
    if os.sep in name and os.path.isfile(name) and os.access(name, os.X_OK):
        return os.path.abspath(name)
    found = shutil.which(name)
    if found is None:
        raise LiggghtsNotFound(INSTALL_HELP if path is None else f"{path}: not an executable program.\n"
                               + INSTALL_HELP)
    return found


def deck_tolerance(text: str) -> float | None:
    m = _TOLERANCE.search(text)
    try:
        return float(m.group(1)) if m else None
    except ValueError:
        return None


def dump_patterns(text: str, file: str) -> list[str]:
    """File names of the deck's `dump ID group style N file` commands (as written)."""
    out = []
    try:
        lines = read_deck(file, text=text)
    except DeckError:
        return out
    for line in lines:
        words = line.text.split()
        if len(words) >= 6 and words[0] == "dump":
            out.append(words[5].strip("\"'"))
    return out


def _snapshot(folder: str) -> dict[str, tuple[int, int]]:
    out = {}
    for root, _, files in os.walk(folder):
        for name in files:
            p = os.path.join(root, name)
            st = os.stat(p)
            out[os.path.relpath(p, folder)] = (st.st_size, st.st_mtime_ns)
    return out


def _written(folder: str, before: dict) -> set[str]:
    after = _snapshot(folder)
    return {name for name, stat in after.items() if before.get(name) != stat}


def _is_dump(path: str) -> bool:
    """A `dump custom` text file or a custom/vtk particle file (not its boundingBox file)."""
    try:
        opener = gzip.open if path.endswith(".gz") else open
        with opener(path, "rb") as fh:
            head = fh.read(512)
    except OSError:
        return False
    if head.startswith(b"ITEM: TIMESTEP"):
        return True
    if head.startswith(b"# vtk DataFile Version"):
        return b"\nDATASET POLYDATA" in head
    return path.endswith(".vtu") and b"UnstructuredGrid" in head


def _prepare(src_dir: str, dst: str) -> None:
    if os.path.exists(dst):
        shutil.rmtree(dst)
    shutil.copytree(src_dir, dst, ignore=shutil.ignore_patterns(".git", "__pycache__", ".pytest_cache"),
                    symlinks=True)


def run_liggghts(binary: str, folder: str, deck_name: str, timeout: float, variables=None) -> str:
    """Run the real program; its screen output goes to screen.liggghts. RegressError if it stops
    with an ERROR (the line is quoted) or a non-zero status. variables: {name: [values]} → -var."""
    argv = [binary, "-in", deck_name, "-log", LOG_NAME]
    for name, values in (variables or {}).items():
        argv += ["-var", name, *values]
    try:
        proc = subprocess.run(argv, cwd=folder, capture_output=True, text=True, errors="replace", timeout=timeout)
    except subprocess.TimeoutExpired:
        raise RegressError(f"LIGGGHTS did not finish within {timeout:g} s") from None
    with open(os.path.join(folder, "screen.liggghts"), "w", encoding="utf-8") as fh:
        fh.write(proc.stdout + proc.stderr)
    errors = [line for line in (proc.stdout + proc.stderr).splitlines() if line.startswith("ERROR")]
    if errors or proc.returncode != 0:
        why = errors[0] if errors else f"exit status {proc.returncode}"
        raise RegressError(f"LIGGGHTS stopped: {why} (see {os.path.join(folder, 'screen.liggghts')})")
    return proc.stdout


def run_pyliggghts(folder: str, deck_name: str, variables=None) -> str | None:
    """Run pyliggghts in-process; None on success, else why it stopped."""
    from pyliggghts.engine.errors import RunError
    from pyliggghts.interp.interpreter import run_file

    screen = io.StringIO()
    try:
        run_file(deck_name, variables=variables or None, cwd=folder, log_file=os.path.join(folder, LOG_NAME),
                 screen=screen)
        return None
    except DeckError as exc:
        return f"pyliggghts rejected the deck:\n{exc}"
    except RunError as exc:
        return f"pyliggghts stopped: {exc}"
    except Exception as exc:  # an internal error is a failed regression, reported, not a traceback
        import traceback

        screen.write(traceback.format_exc())
        return (f"pyliggghts failed with an internal error ({type(exc).__name__}: {exc}); the traceback "
                f"is in {os.path.join(folder, 'screen.pyliggghts')}")
    finally:
        with open(os.path.join(folder, "screen.pyliggghts"), "w", encoding="utf-8") as fh:
            fh.write(screen.getvalue())


def _pairs(dir_a: str, new_a: set, dir_b: str, new_b: set, patterns: list[str]):
    """(label, path a, path b) for every dump both wrote (`x` and `x.gz` are the same dump);
    the names only one side wrote."""
    gz_a = {n.removesuffix(".gz"): n for n in new_a if _is_dump(os.path.join(dir_a, n))}
    gz_b = {n.removesuffix(".gz"): n for n in new_b if _is_dump(os.path.join(dir_b, n))}
    dumps_a, dumps_b = set(gz_a), set(gz_b)
    pairs, only_a, only_b = [], [], []
    for pat in patterns:
        if "*" not in os.path.basename(pat):
            continue
        ma = {n for n in dumps_a if fnmatch.fnmatch(n, pat)}
        mb = {n for n in dumps_b if fnmatch.fnmatch(n, pat)}
        if ma and mb:
            pairs.append((pat, os.path.join(dir_a, pat), os.path.join(dir_b, pat)))
            only_a += sorted(ma - mb)   # the series comparison reports the missing frames too
            only_b += sorted(mb - ma)
            dumps_a -= ma
            dumps_b -= mb
    for name in sorted(dumps_a & dumps_b):
        pairs.append((name, os.path.join(dir_a, gz_a[name]), os.path.join(dir_b, gz_b[name])))
    only_a += sorted(dumps_a - dumps_b)
    only_b += sorted(dumps_b - dumps_a)
    return pairs, only_a, only_b


def regress(deck: str, *, liggghts: str | None = None, keep: str | None = None, rtol: float | None = None,
            atol: float = 0.0, log_rtol: float = LOG_RTOL, timeout: float = 600.0, against: str | None = None,
            pyliggghts_deck: str = "original", variables: dict | None = None, out=None) -> RegressResult:
    """Run `deck` in both programs and compare (see the module docstring).

    against: a folder with LIGGGHTS outputs already made (e.g. reference_outputs/<case>): its
    dumps and log.liggghts stand for the real program's, which is then not run.
    pyliggghts_deck: "original" (the deck as written) or "translated" (the 3.8 text LIGGGHTS gets).
    variables: {name: [values]}, given to both programs as `-var name values...`.
    LiggghtsNotFound without the binary, DeckError for a deck that cannot be read or translated,
    RegressError when LIGGGHTS itself stops. `out` (a stream) receives progress lines."""
    from pyliggghts.tools.translate import translate_deck

    if pyliggghts_deck not in ("original", "translated"):
        raise ValueError(f"pyliggghts_deck must be 'original' or 'translated', not {pyliggghts_deck!r}")
    if against is not None and not os.path.isdir(against):
        raise RegressError(f"--against {against}: no such folder")
    binary = find_liggghts(liggghts) if against is None else None
    shown, deck = deck, os.path.abspath(deck)
    text = read_text(deck)
    new_text, diags = translate_deck(text, deck)
    tol = rtol if rtol is not None else (deck_tolerance(text) if deck_tolerance(text) is not None else DEFAULT_RTOL)
    scratch = os.path.abspath(keep) if keep else tempfile.mkdtemp(prefix="pyliggghts-regress-")
    os.makedirs(scratch, exist_ok=True)
    result = RegressResult(shown, scratch, new_text != text, tol, atol,
                           warnings=[d.render(caret=False) for d in diags if d.severity != "note"])
    dir_l, dir_p = os.path.join(scratch, "liggghts"), os.path.join(scratch, "pyliggghts")
    name = os.path.basename(deck)
    folders = (dir_p,) if against is not None else (dir_l, dir_p)
    for folder in folders:
        _prepare(os.path.dirname(deck), folder)
    if result.translated:
        for folder in folders if pyliggghts_deck == "translated" else folders[:-1]:
            with open(os.path.join(folder, name), "w", encoding="utf-8", newline="") as fh:
                fh.write(new_text)
    if against is not None:
        dir_l = os.path.abspath(against)
        before_l = {}
    else:
        before_l = _snapshot(dir_l)
    before_p = _snapshot(dir_p)

    def say(msg):
        if out is not None:
            print(msg, file=out, flush=True)

    for w in result.warnings:
        say(w)
    if against is None:
        say(f"LIGGGHTS:   {binary} -in {name}   in {dir_l}"
            + ("   (translated to 3.8 syntax)" if result.translated else ""))
        t0 = time.perf_counter()
        run_liggghts(binary, dir_l, name, timeout, variables)
        result.seconds["liggghts"] = round(time.perf_counter() - t0, 3)
    else:
        say(f"LIGGGHTS:   outputs already in {dir_l} (not run)")
    say(f"pyliggghts: run_file {name}   in {dir_p}"
        + ("   (translated to 3.8 syntax)" if result.translated and pyliggghts_deck == "translated" else ""))
    t0 = time.perf_counter()
    failure = run_pyliggghts(dir_p, name, variables)
    result.seconds["pyliggghts"] = round(time.perf_counter() - t0, 3)
    if failure:
        result.problems.append(failure)
    new_l, new_p = _written(dir_l, before_l), _written(dir_p, before_p)
    pairs, only_l, only_p = _pairs(dir_l, new_l, dir_p, new_p, dump_patterns(new_text, deck))
    result.not_compared = sorted(n for n in new_l & new_p if n != LOG_NAME and not n.startswith("screen.")
                                 and not _is_dump(os.path.join(dir_p, n)))
    if only_l:
        result.problems.append(f"dumps written only by LIGGGHTS: {', '.join(only_l)}")
    if only_p:
        result.problems.append(f"dumps written only by pyliggghts: {', '.join(only_p)}")
    for label, a, b in pairs:
        try:
            result.comparisons.append((f"dump {label}", compare_dumps(a, b, rtol=tol, atol=atol)))
        except (DumpFormatError, OSError) as exc:
            result.problems.append(f"dump {label}: {exc}")
    log_l, log_p = os.path.join(dir_l, LOG_NAME), os.path.join(dir_p, LOG_NAME)
    if os.path.exists(log_l) and os.path.exists(log_p):
        try:
            result.comparisons.append(("thermo table (log.liggghts)",
                                       compare_logs(log_l, log_p, rtol=max(tol, log_rtol), atol=atol)))
        except (DumpFormatError, OSError) as exc:
            result.problems.append(f"log: {exc}")
    elif not failure:
        result.problems.append("log.liggghts was not written by " + ("LIGGGHTS" if not os.path.exists(log_l)
                                                                     else "pyliggghts"))
    if not keep and result.ok:
        shutil.rmtree(scratch, ignore_errors=True)  # never `against`: it lies outside scratch
    return result


# ---------------------------------------------------------------------------------------------
# command line

def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="pyliggghts regress",
        description=textwrap.fill(
            "Run a deck in the real LIGGGHTS 3.8 and in pyliggghts (each in a scratch copy of the deck's "
            "folder) and compare every dump both wrote and the thermo table. A deck in the LIGGGHTS 2.x "
            "syntax is translated for LIGGGHTS first (see 'pyliggghts translate'); pyliggghts runs it as "
            "written.", 79),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="exit status:\n"
               "  0  every dump and the thermo table within tolerance\n"
               "  1  a difference, a dump only one program wrote, or pyliggghts failed where LIGGGHTS ran\n"
               "  2  nothing to compare: bad deck, LIGGGHTS stopped with an ERROR, or no liggghts\n"
               "     binary (install it with: apt-get install liggghts)")
    ap.add_argument("deck", help="the input deck")
    ap.add_argument("--liggghts", metavar="PATH", help="the LIGGGHTS program (default: liggghts on PATH)")
    ap.add_argument("--keep", metavar="DIR",
                    help="run in DIR/liggghts and DIR/pyliggghts and keep them (default: a temporary "
                         "folder, removed when everything agrees)")
    ap.add_argument("--rtol", type=float, default=None,
                    help=f"normalised tolerance for dumps (default: the deck's '# tolerance:' line, else "
                         f"{DEFAULT_RTOL:g})")
    ap.add_argument("--atol", type=float, default=0.0, help="absolute tolerance (default 0)")
    ap.add_argument("--log-rtol", type=float, default=LOG_RTOL,
                    help=f"smallest tolerance for the thermo table, printed with 8 digits (default {LOG_RTOL:g})")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds LIGGGHTS may run (default 600)")
    ap.add_argument("--against", metavar="DIR",
                    help="compare with LIGGGHTS outputs already in DIR (e.g. reference_outputs/<case>) "
                         "instead of running LIGGGHTS")
    ap.add_argument("--pyliggghts-deck", choices=("original", "translated"), default="original",
                    help="which deck pyliggghts runs: the one given (default) or its 3.8 translation")
    ap.add_argument("--var", "-var", nargs="+", action="append", metavar=("NAME", "VALUE"), default=[],
                    help="define a deck variable for both programs, like liggghts -var NAME VALUE... "
                         "(repeatable)")
    ap.add_argument("--per-frame", action="store_true", help="print one line per frame in the tables")
    ap.add_argument("--json", metavar="FILE", help="also write the whole result as JSON to FILE")
    return ap


def regress_main(argv=None) -> int:
    """`pyliggghts regress in.deck [--liggghts PATH] [--keep DIR] [--rtol R]`: the exit status."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2, message already printed)
        return int(exc.code or 0)
    bad = [v[0] for v in args.var if len(v) < 2]
    if bad:
        print(f"pyliggghts regress: --var {bad[0]} needs at least one value", file=sys.stderr)
        return 2
    try:
        result = regress(args.deck, liggghts=args.liggghts, keep=args.keep, rtol=args.rtol, atol=args.atol,
                         log_rtol=args.log_rtol, timeout=args.timeout, against=args.against,
                         pyliggghts_deck=args.pyliggghts_deck, out=sys.stdout,
                         variables={v[0]: v[1:] for v in args.var})
    except LiggghtsNotFound as exc:
        print(f"pyliggghts regress: {exc}", file=sys.stderr)
        return 2
    except DeckError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    except RegressError as exc:
        print(f"pyliggghts regress: {exc}", file=sys.stderr)
        return 2
    for label, rep in result.comparisons:
        print()
        print(f"== {label}")
        print(rep.table(per_frame=args.per_frame))
    print()
    print(result.summary())
    if not result.ok:
        print(f"scratch folders kept in {result.scratch}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(result.to_dict(), fh, indent=2, allow_nan=False)
            fh.write("\n")
    return 0 if result.ok else 1
