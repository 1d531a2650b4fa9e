"""`fix_modify ID keyword value ...`, as LIGGGHTS 3.8 reads it (modify.cpp, fix.cpp,
fix_mesh_surface.cpp, mesh_module_stress_servo.cpp).

Every fix takes `energy yes|no`: in 3.8 it only adds the fix's energy to compute pe, which
pyliggghts does not have, so it changes no output here and is accepted as such. The other
keywords belong to one fix style each:

* a mesh/surface/stress/servo wall: `integrate start|stop`, `vel_max V`, `target_val F|v_name`,
  `ctrlParam kp ki kd`, `ratio R`, each also as `servo/<keyword>` (the bare form warns that it
  is deprecated, as 3.8 does). target_val and ctrlParam reset the controller's error sum;
  vel_max and ratio act from the next run's setup, where 3.8 derives the limits from them;
* fix multisphere's `fflag`/`tflag` and fix property/global's `file`: not supported yet;
* anything else (LAMMPS's `temp`, `press`, `virial`, ...): 3.8's "Illegal fix_modify command".
"""

from __future__ import annotations

from pyliggghts.deck.errors import DeckError, did_you_mean
from pyliggghts.interp.words import _word, handler
from pyliggghts.output import log as logout

SERVO_KEYWORDS = {"integrate": 1, "vel_max": 1, "target_val": 1, "ctrlParam": 3, "ratio": 1}
# where 3.8 refuses a keyword no fix of the style takes
ILLEGAL = "./src/fix.cpp:167"
NOT_YET = {"fflag": "fix multisphere", "tflag": "fix multisphere", "file": "fix property/global"}


@handler("fix_modify")
def do_fix_modify(sim, cmd):
    if len(cmd.args) < 2:
        raise DeckError.at(cmd.span, "Illegal fix_modify command: fix_modify ID keyword value ...")
    fid = _word(cmd, 0, "fix_modify ID keyword value").text
    fix = next((f for f in sim.system.fixes if f.id == fid), None)
    if fix is None:
        ids = [f.id for f in sim.system.fixes]
        raise DeckError.at(cmd.args[0].span, f"Could not find fix_modify ID '{fid}'{did_you_mean(fid, ids)}")
    words = cmd.args[1:]
    k = 0
    while k < len(words):
        k += _one_keyword(sim, fix, words, k)


def _style(fix) -> str:
    return getattr(fix, "style", type(fix).__name__)


def _one_keyword(sim, fix, words, k: int) -> int:
    """Apply the keyword at words[k]; returns the words it used."""
    key = words[k].text
    if key == "energy":
        if k + 1 >= len(words) or words[k + 1].text not in ("yes", "no"):
            raise DeckError.at(words[k].span, "Illegal fix_modify command: energy yes|no")
        return 2
    servo = getattr(fix, "servo", None)
    module, _, bare = key.rpartition("/")
    if module and _style(fix).startswith("mesh/surface"):
        if module != "servo" or servo is None:
            raise DeckError.at(words[k].span, f"Fix {_style(fix)} (id {fix.id}): Could not find appropriate mesh "
                                              f"module \"{module}\" in modify_param")
    if servo is not None and bare in SERVO_KEYWORDS and (module in ("", "servo")):
        if not module:
            sim.out.both(logout.warning_line(
                f"Using deprecated modify_param for attribute \"{key}\". Consider using servo/{key} in your input "
                "file to explicitly specify the mesh module the argument is used for.\n",
                "./src/fix_mesh_surface.cpp:1102"))
        return _servo_keyword(sim, servo, bare, words, k)
    if key in NOT_YET and f"fix {_style(fix)}" == NOT_YET[key]:
        raise DeckError.at(words[k].span, f"not supported yet: fix_modify {key} of {NOT_YET[key]}")
    takes = f"; fix {_style(fix)} takes energy" + (", servo/integrate, servo/vel_max, servo/target_val, "
                                                   "servo/ctrlParam, servo/ratio" if servo is not None else "")
    raise DeckError.at(words[k].span, f"Illegal fix_modify command: '{key}'{takes} ({ILLEGAL})")


def _servo_keyword(sim, servo, key: str, words, k: int) -> int:
    """One servo keyword (3.8's MeshModuleStressServo::modify_param)."""
    from pyliggghts.interp.move_mesh import _numeric

    count = SERVO_KEYWORDS[key]
    if k + count >= len(words):
        raise DeckError.at(words[k].span, f"not enough arguments for fix_modify '{key}'")
    args = words[k + 1:k + 1 + count]
    if key == "integrate":
        if args[0].text not in ("start", "stop"):
            raise DeckError.at(args[0].span, "wrong argument for fix_modify 'integrate' (start or stop)")
        servo.integrate = args[0].text == "start"
    elif key == "vel_max":
        value = _numeric(args[0])
        if value <= 0.0:
            raise DeckError.at(args[0].span, "vel_max > 0 required")
        servo.vel_max = value
    elif key == "target_val":
        _target(sim, servo, args[0])
        servo.sum_err = 0.0
    elif key == "ctrlParam":
        servo.kp, servo.ki, servo.kd = (_numeric(w) for w in args)
        servo.sum_err = 0.0
    elif key == "ratio":
        if not servo.auto:
            sim.out.both(logout.warning_line("Modifying 'ratio' makes sense only when mode='auto'",
                                             "./src/mesh_module_stress_servo.cpp:729"))
        servo.ratio = _numeric(args[0])
    return 1 + count


def _target(sim, servo, word) -> None:
    from pyliggghts.interp.move_mesh import _numeric

    if word.text.startswith("v_"):
        name = word.text[2:]
        var = sim.variables.variables.get(name)
        if var is None:
            raise DeckError.at(word.span, "Variable name does not exist")
        if not sim.variables.is_equal_style(name):
            raise DeckError.at(word.span, "Variable is invalid style")
        servo.target_name = name
        return
    set_point = -_numeric(word)  # the particles push against the wall
    if set_point == 0.0:
        raise DeckError.at(word.span, "'target_val' (desired force/torque) has to be != 0.0")
    servo.set_point, servo.target_name = set_point, None
