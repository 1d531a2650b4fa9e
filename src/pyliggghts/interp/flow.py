"""Variables and flow control: `variable`, `next`, `jump`, `label`, `print`, `if`, `log`,
`echo`, `include`, `clear`, `quit`, `shell`.
"""

from __future__ import annotations

import dataclasses
import os
import subprocess

from pyliggghts.deck.commands import Word
from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.state import QuitDeck
from pyliggghts.variables import UNKNOWN, UnknownValue, VariableError, evaluate_formula

from pyliggghts.interp.words import _choice, _need, _word, handler
from pyliggghts.output import log as logout


# ---- variables and flow control --------------------------------------------------------------


@handler("variable")
def do_variable(sim, cmd):
    name = _word(cmd, 0, "variable name style args").text
    style = _word(cmd, 1, "variable name style args").text
    try:
        sim.variables.define(name, style, [a.text for a in cmd.args[2:]])
    except VariableError as exc:
        raise DeckError.at(cmd.args[1].span, str(exc)) from None


@handler("next")
def do_next(sim, cmd):
    _need(cmd, 1, "next variable ...")
    try:
        if sim.variables.next([a.text for a in cmd.args]):
            sim.skip_jump = True
    except VariableError as exc:
        raise DeckError.at(cmd.args[0].span, str(exc)) from None


@handler("jump")
def do_jump(sim, cmd):
    target = _word(cmd, 0, "jump file|SELF [label]")
    label = cmd.args[1].text if len(cmd.args) > 1 else None
    if target.text != "SELF" and not os.path.isfile(sim._path(target.text)):
        raise DeckError.at(target.span, f"Cannot open input script '{target.text}'")
    if sim.dry is not None and not sim.skip_jump:
        # a dry run takes each jump once: a loop's body is read twice (its second pass with the
        # loop variables advanced), since whether it goes on is known only while running
        where = (cmd.span.file, cmd.span.line) if cmd.span else None
        if where in sim.dry.jumps_taken:
            return
        sim.dry.jumps_taken.add(where)
    sim.jump(target.text, label, cmd.span)


@handler("label")
def do_label(sim, cmd):
    _word(cmd, 0, "label ID")


def _resubstitute(sim, word: Word) -> str:
    """print/if arguments are substituted again (LIGGGHTS substitutes them when the command runs)."""
    from pyliggghts.deck.parser import substitute
    from pyliggghts.deck.source import LogicalLine

    span = word.span
    if word.quoted and span is not None:  # positions inside the quotes
        span = dataclasses.replace(span, column=span.column + 1)
    return substitute(LogicalLine(word.text, span), sim.lookup).text


@handler("print")
def do_print(sim, cmd):
    try:
        text = " ".join(_resubstitute(sim, w) for w in cmd.args)
    except UnknownValue:  # a dry run: the text holds a value known only while running
        return
    sim.out.both(text + "\n")


@handler("if")
def do_if(sim, cmd):
    """`if "c" then cmds... [elif "c" cmds...]... [else cmds...]` (3.8: no 'then' after elif)."""
    _need(cmd, 3, "if \"condition\" then \"command\" ...")
    args = cmd.args
    if args[1].text != "then":
        raise DeckError.at(args[1].span, "Illegal if command: expected 'then' after the condition")
    k, first = 0, 2
    while True:
        j = first
        while j < len(args) and args[j].text not in ("elif", "else"):
            j += 1
        try:
            value = evaluate_formula(_resubstitute(sim, args[k]), sim.variables, sim)
        except VariableError as exc:
            raise DeckError.at(args[k].span, str(exc)) from None
        except UnknownValue:
            value = UNKNOWN
        if value is UNKNOWN:  # a dry run: which branch runs is known only while running
            for c in args[2:]:  # a variable a branch defines may exist afterwards
                words = c.text.split()
                if c.quoted and len(words) > 1 and words[0] == "variable":
                    sim.dry.maybe_defined.add(words[1])
            return
        if value != 0.0:
            for c in args[first:j]:
                sim.command(c.text)
            return
        if j >= len(args):
            return
        if args[j].text == "else":
            for c in args[j + 1:]:
                sim.command(c.text)
            return
        if j + 1 >= len(args):
            raise DeckError.at(args[j].span, "Illegal if command: elif needs a condition")
        k, first = j + 1, j + 2


@handler("log")
def do_log(sim, cmd):
    name = _word(cmd, 0, "log file|none [append]").text
    append = len(cmd.args) > 1 and cmd.args[1].text == "append"
    if name != "none" and any(logout.same_file(sim._path(name), frame.path) for frame in sim.frames):
        raise DeckError.at(cmd.args[0].span, f"log {name} is an input deck being read: writing it would destroy it")
    if sim.dry is not None:
        return
    sim.out.switch_log(None if name == "none" else sim._path(name), append)


@handler("echo")
def do_echo(sim, cmd):
    sim.out.echo_mode = _choice(_word(cmd, 0, "echo none|screen|log|both"), ("none", "screen", "log", "both"), "echo style")


@handler("include")
def do_include(sim, cmd):
    word = _word(cmd, 0, "include file")
    path = sim._path(word.text)
    if not os.path.exists(path):
        raise DeckError.at(word.span, f"Cannot open input script '{word.text}'")
    if len(sim.frames) > sim.max_include_depth:
        chain = " -> ".join(os.path.basename(f.path) for f in sim.frames[-4:])
        raise DeckError.at(word.span, f"include nesting deeper than {sim.max_include_depth} files "
                                      f"(... {chain} -> {word.text}): an include cycle?")
    sim.push_file(path)


@handler("clear")
def do_clear(sim, cmd):
    for dump in sim.dumps.values():
        dump.close()
    sim.reset()
    if sim.dry is not None:
        sim.dry.clear()


@handler("quit")
def do_quit(sim, cmd):
    raise QuitDeck()


@handler("shell")
def do_shell(sim, cmd):
    """LIGGGHTS 3.8's `shell`: cd, mkdir, mv, rm, rmdir and putenv are done here (relative to
    the deck's folder, `cd` changes it), anything else goes to the system shell. A dry run
    runs none of them."""
    _need(cmd, 1, "shell command args ...")
    name, args = cmd.args[0].text, [a.text for a in cmd.args[1:]]
    if sim.dry is not None:
        return
    if name == "cd":
        target = _word(cmd, 1, "shell cd folder")
        if not os.path.isdir(sim._path(target.text)):
            raise DeckError.at(target.span, f"Shell command 'cd {target.text}' failed: no such folder")
        sim.cwd = sim._path(target.text)
        return
    actions = {"mkdir": os.mkdir, "rm": os.unlink, "rmdir": os.rmdir}
    if name != "putenv" and getattr(sim.engine_run, "quiet", False):
        return  # under mpirun rank 0 alone changes files and runs commands
    if name in actions:
        for arg in args:
            try:
                actions[name](sim._path(arg))
            except OSError as exc:
                sim.out.both(f"WARNING: Shell command '{name} {arg}' failed: {exc.strerror}\n")
    elif name == "mv":
        _need(cmd, 3, "shell mv old new")
        os.replace(sim._path(args[0]), sim._path(args[1]))
    elif name == "putenv":
        for arg in args:
            key, _, value = arg.partition("=")
            os.environ[key] = value
    else:
        sim.out.flush()
        subprocess.run(" ".join(a.text for a in cmd.args), shell=True, cwd=sim.cwd, check=False)
