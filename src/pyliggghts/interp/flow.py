"""Variables and flow control: `variable`, `next`, `jump`, `label`, `print`, `if`, `log`,
`echo`, `include`, `clear`, `quit`, `shell`.
"""

from __future__ import annotations

import os

from pyliggghts.deck.commands import Word
from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.state import QuitDeck
from pyliggghts.interp.variables import VariableError, evaluate_formula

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
    target = _word(cmd, 0, "jump file|SELF [label]").text
    label = cmd.args[1].text if len(cmd.args) > 1 else None
    sim.jump(target, label, cmd.span)


@handler("label")
def do_label(sim, cmd):
    _word(cmd, 0, "label ID")


def _resubstitute(sim, word: Word) -> str:
    """print/if arguments are substituted again (deck_conventions §2.2)."""
    from pyliggghts.deck.parser import substitute
    from pyliggghts.deck.source import LogicalLine

    line = LogicalLine(word.text, word.span)
    return substitute(line, sim.lookup).text


@handler("print")
def do_print(sim, cmd):
    text = " ".join(_resubstitute(sim, w) for w in cmd.args)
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


@handler("quit")
def do_quit(sim, cmd):
    raise QuitDeck()


@handler("shell")
def do_shell(sim, cmd):
    raise DeckError.at(cmd.span, "shell commands are not run by pyliggghts")
