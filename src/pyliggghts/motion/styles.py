"""The force and motion fix styles (addforce, setforce, aveforce, lineforce, planeforce,
viscous, spring, spring/self, buoyancy, momentum, nve/limit, nve/noforce, move): their words
parsed as LIGGGHTS 3.8 parses them, into the fixes of motion/fixes.py.

Variables named by these fixes are looked up at every run's setup (3.8's init), by
`init_problems`, so a variable defined after the fix but before the run is fine and `--check`
reports a missing one at the run line, as the run does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pyliggghts.deck.errors import DeckError, did_you_mean
from pyliggghts.motion import fixes as mf
from pyliggghts.engine.fixes import GravityFix, ViscousFix
from pyliggghts.variables import VariableError


@dataclass
class FixValues:
    """The interpreter's variables as a fix reads them during a run."""

    sim: Any
    fix_id: str
    style_name: str

    def style(self, name: str) -> str:
        return self.sim.variables.variables[name].style

    def _fail(self, exc) -> DeckError:
        return DeckError.at(self.sim.current_span, f"fix {self.fix_id} {self.style_name}: {exc}")

    def equal(self, name: str) -> float:
        try:
            return float(self.sim.variables.evaluate(name, self.sim))
        except (VariableError, TypeError) as exc:  # reported at the run line that evaluated it
            raise self._fail(exc) from None

    def atom(self, name: str, n: int) -> np.ndarray:
        try:
            value = self.sim.variables.evaluate(name, self.sim, per_atom=True)
        except VariableError as exc:
            raise self._fail(exc) from None
        return np.broadcast_to(np.asarray(value, dtype=np.float64), (n,)).copy()


def _illegal(word_or_cmd, style: str, why: str) -> DeckError:
    span = getattr(word_or_cmd, "span", None)
    return DeckError.at(span, f"Illegal fix {style} command: {why}")


def _number(word, style: str, what: str) -> float:
    """A plain number (3.8's force->numeric: no variables here)."""
    try:
        return float(word.text)
    except ValueError:
        raise DeckError.at(word.span, f"Illegal fix {style} command: {what} must be a number, not "
                                      f"'{word.text}' (Expected floating point parameter)") from None


def _integer(word, style: str, what: str) -> int:
    try:
        return int(word.text)
    except ValueError:
        raise DeckError.at(word.span, f"Illegal fix {style} command: {what} must be an integer, not "
                                      f"'{word.text}'") from None


def _component(word, style: str, allow_null: bool) -> mf.Component:
    text = word.text
    if text.startswith("v_"):
        return mf.Component(variable=text[2:])
    if allow_null and text == "NULL":
        return mf.Component(null=True)
    return mf.Component(value=_number(word, style, "a force component"))


def _region(sim, words, k: int, style: str):
    if k + 1 >= len(words):
        raise _illegal(words[k], style, "'region' needs a region ID")
    rid = words[k + 1].text
    region = sim.regions.get(rid)
    if region is None:
        raise DeckError.at(words[k + 1].span, f"Region ID for fix {style} does not exist ('{rid}')"
                                              f"{did_you_mean(rid, sim.regions)}")
    return region


def _force_fix(sim, cmd, fid, group, style: str):
    words = cmd.args
    if len(words) < 6:
        raise _illegal(cmd, style, f"expected fix ID group {style} fx fy fz [keyword value ...]")
    comps = [_component(words[3 + k], style, allow_null=style != "addforce") for k in range(3)]
    region, energy = None, None
    k = 6
    while k < len(words):
        key = words[k].text
        if key == "region":
            region = _region(sim, words, k, style)
        elif key == "energy" and style == "addforce":
            if k + 1 >= len(words) or not words[k + 1].text.startswith("v_"):
                raise _illegal(words[k], style, "'energy' needs an atom-style variable v_name")
            energy = words[k + 1].text[2:]
        else:
            raise _illegal(words[k], style, f"unknown keyword '{key}'"
                                            f"{did_you_mean(key, ('region', 'energy') if style == 'addforce' else ('region',))}")
        k += 2
    values = FixValues(sim, fid, style)
    if style == "addforce":
        return mf.AddForceFix(fid, group, comps, region, values, energy)
    if style == "setforce":
        return mf.SetForceFix(fid, group, comps, region, values)
    return mf.AveForceFix(fid, group, comps, region, values)


def fix_addforce(sim, cmd, fid, group):
    return _force_fix(sim, cmd, fid, group, "addforce")


def fix_setforce(sim, cmd, fid, group):
    return _force_fix(sim, cmd, fid, group, "setforce")


def fix_aveforce(sim, cmd, fid, group):
    return _force_fix(sim, cmd, fid, group, "aveforce")


def _direction_fix(sim, cmd, fid, group, style: str):
    words = cmd.args
    if len(words) != 6:
        raise _illegal(cmd, style, f"expected fix ID group {style} x y z")
    d = [_number(words[3 + k], style, "a direction component") for k in range(3)]
    if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] == 0.0:
        raise _illegal(words[3], style, "the direction vector is zero")
    return mf.ProjectForceFix(fid, group, mf.unit(d), style == "lineforce")


def fix_lineforce(sim, cmd, fid, group):
    return _direction_fix(sim, cmd, fid, group, "lineforce")


def fix_planeforce(sim, cmd, fid, group):
    return _direction_fix(sim, cmd, fid, group, "planeforce")


def fix_viscous(sim, cmd, fid, group):
    words = cmd.args
    if len(words) < 4:
        raise _illegal(cmd, "viscous", "expected fix ID group viscous gamma [scale type factor ...]")
    gamma = _number(words[3], "viscous", "gamma")
    ntypes = sim.system.n_types
    per_type = [gamma] * ntypes
    scaled = False
    k = 4
    while k < len(words):
        if words[k].text != "scale":
            raise _illegal(words[k], "viscous", f"unknown keyword '{words[k].text}' (scale)")
        if k + 3 > len(words):
            raise _illegal(words[k], "viscous", "'scale' needs a type and a factor")
        itype = _integer(words[k + 1], "viscous", "the scale type")
        factor = _number(words[k + 2], "viscous", "the scale factor")
        if not 1 <= itype <= ntypes:
            raise _illegal(words[k + 1], "viscous", f"type {itype} is not in 1..{ntypes}")
        per_type[itype - 1] = gamma * factor
        scaled = True
        k += 3
    if not scaled:
        return ViscousFix(fid, group, gamma)
    return mf.ViscousByTypeFix(fid, group, tuple(per_type))


def _null_or_number(word, style: str, what: str):
    return None if word.text == "NULL" else _number(word, style, what)


def fix_spring(sim, cmd, fid, group):
    words = cmd.args
    usage = "fix ID group spring tether K x y z R0 | couple group2 K x y z R0"
    if len(words) < 9:
        raise _illegal(cmd, "spring", f"expected {usage}")
    kind = words[3].text
    if kind == "tether":
        if len(words) != 9:
            raise _illegal(cmd, "spring", f"expected {usage}")
        first, group2 = 4, None
    elif kind == "couple":
        if len(words) != 10:
            raise _illegal(cmd, "spring", f"expected {usage}")
        name = words[4].text
        if name not in sim.system.groups:
            raise DeckError.at(words[4].span, f"Fix spring couple group ID does not exist ('{name}')"
                                              f"{did_you_mean(name, sim.system.groups)}")
        if name == group:
            raise DeckError.at(words[4].span, "Two groups cannot be the same in fix spring couple")
        first, group2 = 5, name
    else:
        raise _illegal(words[3], "spring", f"unknown style '{kind}' (tether or couple)")
    k_spring = _number(words[first], "spring", "K")
    center = tuple(_null_or_number(words[first + 1 + j], "spring", "a position component") for j in range(3))
    r0 = _number(words[first + 4], "spring", "R0")
    if r0 < 0:
        raise DeckError.at(words[first + 4].span, "R0 < 0 for fix spring command")
    return mf.SpringFix(fid, group, k_spring, center, r0, group2)


_SELF_FLAGS = {"xyz": (1, 1, 1), "xy": (1, 1, 0), "xz": (1, 0, 1), "yz": (0, 1, 1),
               "x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}


def _origins(sim, group) -> mf.AtomOrigins:
    st = sim.system.state
    rows = mf.unwrapped_positions(st, sim.system.domain, sim.system.group_mask(group))
    return mf.AtomOrigins(st.tag.copy(), rows)


def fix_spring_self(sim, cmd, fid, group):
    words = cmd.args
    if not 4 <= len(words) <= 5:
        raise _illegal(cmd, "spring/self", "expected fix ID group spring/self K [xyz|xy|xz|yz|x|y|z]")
    k_spring = _number(words[3], "spring/self", "K")
    if k_spring <= 0.0:
        raise _illegal(words[3], "spring/self", "K must be > 0")
    flags = (1, 1, 1)
    if len(words) == 5:
        if words[4].text not in _SELF_FLAGS:
            raise _illegal(words[4], "spring/self", f"unknown dimensions '{words[4].text}' "
                                                    f"(xyz, xy, xz, yz, x, y, z)")
        flags = _SELF_FLAGS[words[4].text]
    return mf.SpringSelfFix(fid, group, _origins(sim, group), k_spring, flags)


def fix_buoyancy(sim, cmd, fid, group):
    words = cmd.args
    density, level, dim, region = 0.0, 0.0, -1, None
    k = 3
    while k < len(words):
        key = words[k].text
        if k + 1 >= len(words):
            raise DeckError.at(words[k].span, f"Fix buoyancy (id {fid}): not enough arguments for '{key}'")
        value = words[k + 1]
        if key == "density":
            density = _number(value, "buoyancy", "density")
            if density <= 0.0:
                raise DeckError.at(value.span, f"Fix buoyancy (id {fid}): 'density' > 0 required")
        elif key == "level":
            level = _number(value, "buoyancy", "level")
            if level <= 0.0:
                raise DeckError.at(value.span, f"Fix buoyancy (id {fid}): 'level' > 0 required")
        elif key == "dim":
            if value.text not in ("x", "y", "z"):
                raise DeckError.at(value.span, f"Fix buoyancy (id {fid}): expecting 'x' or 'y' or 'z' after 'dim'")
            dim = "xyz".index(value.text)
        elif key == "region":
            region = _region(sim, words, k, "buoyancy")
        else:
            raise DeckError.at(words[k].span, f"Fix buoyancy (id {fid}): expecting 'density' or 'region' "
                                              f"(keywords: density, level, dim, region)")
        k += 2
    if dim == -1:
        raise DeckError.at(cmd.span, f"Fix buoyancy (id {fid}): you have to specify 'dim'")
    if abs(density) < 1e-6:
        raise DeckError.at(cmd.span, f"Fix buoyancy (id {fid}): you have to specify 'density'")
    return mf.BuoyancyFix(fid, group, density, level, dim, region)


def fix_momentum(sim, cmd, fid, group):
    words = cmd.args
    if len(words) < 4:
        raise _illegal(cmd, "momentum", "expected fix ID group momentum N [linear xflag yflag zflag] [angular]")
    every = _integer(words[3], "momentum", "N")
    if every <= 0:
        raise _illegal(words[3], "momentum", "N must be > 0")
    linear, angular = None, False
    k = 4
    while k < len(words):
        key = words[k].text
        if key == "linear":
            if k + 4 > len(words):
                raise _illegal(words[k], "momentum", "'linear' needs three flags (0 or 1)")
            flags = tuple(_integer(words[k + 1 + j], "momentum", "a linear flag") for j in range(3))
            if any(fl not in (0, 1) for fl in flags):
                raise _illegal(words[k], "momentum", "the linear flags must be 0 or 1")
            linear = flags
            k += 4
        elif key == "angular":
            angular = True
            k += 1
        else:
            raise _illegal(words[k], "momentum", f"unknown keyword '{key}' (linear, angular)")
    if linear is None and not angular:
        raise _illegal(cmd, "momentum", "needs 'linear' or 'angular'")
    atoms_unknown = sim.dry is not None and sim.dry.atoms_unknown  # --check after a run: no verdict
    if not atoms_unknown and not sim.system.group_mask(group).any():
        raise DeckError.at(cmd.args[1].span, "Fix momentum group has no atoms")
    return mf.MomentumFix(fid, group, every, linear, angular)


def fix_nve_limit(sim, cmd, fid, group):
    words = cmd.args
    if len(words) != 5:
        raise _illegal(cmd, "nve/limit", "expected fix ID group nve/limit absolute|radius_ratio X")
    kind = words[3].text
    if kind not in ("absolute", "radius_ratio"):
        raise DeckError.at(words[3].span, f"Fix nve/limit (id {fid}): expecting keyword 'absolute' or "
                                          f"'radius_ratio'")
    return mf.NveLimitFix(fid, group, _number(words[4], "nve/limit", "X"), kind == "radius_ratio")


def fix_nve_noforce(sim, cmd, fid, group):
    if len(cmd.args) != 3:
        raise _illegal(cmd.args[3], "nve/noforce", "takes no arguments")
    return mf.NveNoforceFix(fid, group)


def _move_variable(word):
    text = word.text
    if text == "NULL":
        return None
    if text.startswith("v_"):
        return text[2:]
    raise _illegal(word, "move", f"'{text}' must be NULL or v_name")


def fix_move(sim, cmd, fid, group):
    words = cmd.args
    need = {"linear": 7, "wiggle": 8, "rotate": 11, "variable": 10}
    if len(words) < 4 or words[3].text not in need:
        where = words[3] if len(words) > 3 else cmd
        got = words[3].text if len(words) > 3 else ""
        raise _illegal(where, "move", f"unknown style '{got}'{did_you_mean(got, need)} "
                                      "(linear, wiggle, rotate, variable)")
    kind = words[3].text
    if len(words) < need[kind]:
        raise _illegal(cmd, "move", f"'{kind}' needs {need[kind] - 4} values")
    if kind == "linear":
        style = mf.MoveStyle(kind, vector=tuple(_null_or_number(words[4 + j], "move", "a velocity") for j in range(3)))
    elif kind == "wiggle":
        style = mf.MoveStyle(kind, vector=tuple(_null_or_number(words[4 + j], "move", "an amplitude")
                                                for j in range(3)),
                             period=_number(words[7], "move", "the period"))
    elif kind == "rotate":
        nums = [_number(words[4 + j], "move", "a point/axis component or the period") for j in range(7)]
        style = mf.MoveStyle(kind, point=tuple(nums[:3]), axis=tuple(nums[3:6]), period=nums[6])
        if nums[3] * nums[3] + nums[4] * nums[4] + nums[5] * nums[5] == 0.0:
            raise DeckError.at(words[7].span, "Zero length rotation vector with fix move")
    else:
        names = [_move_variable(words[4 + j]) for j in range(6)]
        style = mf.MoveStyle(kind, displacements=tuple(names[:3]), velocities=tuple(names[3:]))
    k = need[kind]
    while k < len(words):
        if words[k].text != "units" or k + 1 >= len(words) or words[k + 1].text not in ("box", "lattice"):
            raise _illegal(words[k], "move", "the only keyword is 'units box|lattice'")
        if words[k + 1].text == "lattice" and kind != "variable":
            raise DeckError.at(words[k + 1].span, "fix move units lattice is not supported (use units box)")
        k += 2
    dim2 = sim.system.dimension == 2
    if dim2 and kind in ("linear", "wiggle") and style.vector[2] not in (None, 0.0):
        raise DeckError.at(words[6].span, f"Fix move cannot set {kind} z motion for 2d problem")
    return mf.MoveFix(fid, group, _origins(sim, group), style, sim.system.step, FixValues(sim, fid, "move"))


@dataclass
class ElapsedTime:
    """Books the elapsed time up to `step` at the old time step before fix dt/reset changes
    it (Update::update_time): thermo `time` = atime + (step − atimestep)·dt."""

    sim: Any

    def __call__(self, step: int, dt: float) -> None:
        sim = self.sim
        sim.atime = sim.atime + (step - sim.atimestep) * sim.system.dt
        sim.atimestep = step


def fix_dt_reset(sim, cmd, fid, group):
    words = cmd.args
    if len(words) < 7:
        raise _illegal(cmd, "dt/reset", "expected fix ID group dt/reset N Tmin Tmax Xmax [units box|lattice]")
    every = _integer(words[3], "dt/reset", "N")
    if every <= 0:
        raise _illegal(words[3], "dt/reset", "N must be > 0")
    tmin = _null_or_number(words[4], "dt/reset", "Tmin")
    tmax = _null_or_number(words[5], "dt/reset", "Tmax")
    xmax = _number(words[6], "dt/reset", "Xmax")
    if (tmin is not None and tmin < 0.0) or (tmax is not None and tmax < 0.0) or \
            (tmin is not None and tmax is not None and tmin >= tmax) or xmax <= 0.0:
        raise _illegal(words[4], "dt/reset", "needs 0 <= Tmin < Tmax and Xmax > 0")
    k = 7
    while k < len(words):
        if words[k].text != "units" or k + 1 >= len(words) or words[k + 1].text not in ("box", "lattice"):
            raise _illegal(words[k], "dt/reset", "the only keyword is 'units box|lattice'")
        if words[k + 1].text == "lattice":
            if sim.lattice is None:
                raise DeckError.at(words[k + 1].span, "Use of fix dt/reset with undefined lattice")
            xmax *= sim.lattice.spacing[0]
        k += 2

    fix = mf.DtResetFix(fid, group, every, tmin, tmax, xmax, ElapsedTime(sim))
    fix.laststep = sim.system.step
    return fix


@dataclass
class RunSteps:
    """(firststep, beginstep, endstep) of the run being set up, as fix deform reads them."""

    sim: Any

    def __call__(self) -> tuple[int, int, int]:
        return self.sim.run_bounds_steps[0], *self.sim.run_ramp_steps


_DEFORM_COUNTS = {"final": 2, "delta": 2, "scale": 1, "vel": 1, "erate": 1, "trate": 1}


def fix_deform(sim, cmd, fid, group):
    words = cmd.args
    if len(words) < 4:
        raise _illegal(cmd, "deform", "expected fix ID group deform N x|y|z style args ... [keyword value]")
    every = _integer(words[3], "deform", "N")
    if every <= 0:
        raise _illegal(words[3], "deform", "N must be > 0")
    dims, remap, scale, k = {}, True, 1.0, 4
    while k < len(words):
        key = words[k].text
        if key in ("x", "y", "z"):
            style = words[k + 1].text if k + 1 < len(words) else ""
            if style in ("volume", "wiggle", "variable"):
                raise DeckError.at(words[k + 1].span, f"fix deform {style} is not supported yet")
            count = _DEFORM_COUNTS.get(style)
            if count is None or k + 2 + count > len(words):
                raise _illegal(words[k], "deform", f"{key} needs final lo hi | delta dlo dhi | scale f | vel v | "
                                                   "erate r | trate r")
            values = tuple(_number(w, "deform", f"a {style} value") for w in words[k + 2:k + 2 + count])
            dims["xyz".index(key)] = mf.DeformDim(style, values)
            k += 2 + count
        elif key in ("xy", "xz", "yz"):
            raise DeckError.at(words[k].span, "Cannot use fix deform tilt on an orthogonal box")
        elif key in ("remap", "units", "flip") and k + 1 < len(words):
            value = words[k + 1].text
            if key == "remap":
                if value == "v":
                    raise DeckError.at(words[k + 1].span, "fix deform remap v is not supported yet (x or none)")
                if value not in ("x", "none"):
                    raise _illegal(words[k + 1], "deform", "remap x|v|none")
                remap = value == "x"
            elif key == "units":
                if value not in ("box", "lattice"):
                    raise _illegal(words[k + 1], "deform", "units box|lattice")
                if value == "lattice":
                    raise DeckError.at(words[k + 1].span, "fix deform units lattice is not supported (use units box)")
            k += 2
        else:
            raise _illegal(words[k], "deform", f"unknown keyword '{key}'")
    dom = sim.system.domain
    if any(dom.periodic):
        raise DeckError.at(cmd.args[2].span, "fix deform of a periodic box is not supported yet (pyliggghts deforms "
                                             "boxes with f/s/m boundaries)")
    if any(side in "sm" for d in dims for side in dom.boundary[d]):
        raise DeckError.at(cmd.args[2].span, "Cannot use fix deform on a shrink-wrapped boundary")
    if any(f.id != fid and isinstance(f, mf.DeformFix) for f in sim.system.fixes):
        raise DeckError.at(cmd.args[2].span, "More than one fix deform")
    box0 = (np.array(dom.lo, float), np.array(dom.hi, float))
    return mf.DeformFix(fid, group, every, dims, remap, box0, RunSteps(sim))


STYLES = {
    "deform": fix_deform,
    "dt/reset": fix_dt_reset,
    "addforce": fix_addforce,
    "setforce": fix_setforce,
    "aveforce": fix_aveforce,
    "lineforce": fix_lineforce,
    "planeforce": fix_planeforce,
    "viscous": fix_viscous,
    "spring": fix_spring,
    "spring/self": fix_spring_self,
    "buoyancy": fix_buoyancy,
    "momentum": fix_momentum,
    "nve/limit": fix_nve_limit,
    "nve/noforce": fix_nve_noforce,
    "move": fix_move,
}


# ---- what a run's setup checks (3.8's init of these fixes) --------------------------------


def _variable_names(fix) -> list[tuple[str, tuple[str, ...]]]:
    """(variable, allowed styles) of a fix."""
    if isinstance(fix, (mf.AddForceFix, mf.SetForceFix)):
        out = [(c.variable, ("equal", "atom")) for c in fix.comps if c.variable]
        if isinstance(fix, mf.AddForceFix) and fix.energy:
            out.append((fix.energy, ("atom",)))
        return out
    if isinstance(fix, mf.AveForceFix):
        return [(c.variable, ("equal",)) for c in fix.comps if c.variable]
    if isinstance(fix, mf.MoveFix) and fix.motion.kind == "variable":
        return [(name, ("equal", "atom")) for name in fix.motion.displacements + fix.motion.velocities if name]
    return []


_STYLE_NAMES = {mf.AddForceFix: "addforce", mf.SetForceFix: "setforce", mf.AveForceFix: "aveforce",
                mf.MoveFix: "move"}


def init_problems(sim) -> None:
    """Raise 3.8's init errors of these fixes at the run line: missing variables, variables of
    the wrong style, fix buoyancy without exactly one fix gravity along its axis."""
    span = sim.current_span
    store = sim.variables.variables
    for fix in sim.system.fixes:
        style = _STYLE_NAMES.get(type(fix))
        for name, allowed in _variable_names(fix):
            var = store.get(name)
            if var is None:
                raise DeckError.at(span, f"Variable name for fix {style} does not exist ('{name}', fix {fix.id})")
            if var.style not in allowed:
                raise DeckError.at(span, f"Variable for fix {style} is invalid style ('{name}' is {var.style}; "
                                         f"{' or '.join(allowed)} needed)")
        if isinstance(fix, mf.AddForceFix) and fix.energy and not any(c.variable for c in fix.comps):
            raise DeckError.at(span, "Cannot use variable energy with constant force in fix addforce")
        if isinstance(fix, mf.BuoyancyFix):
            gravities = [f for f in sim.system.fixes if isinstance(f, GravityFix)]
            if len(gravities) != 1:
                raise DeckError.at(span, f"Fix buoyancy (id {fix.id}): need exactly one fix gravity")
            g = gravities[0].acceleration
            if abs(sum(g[k] for k in range(3) if k != fix.dim)) > 0.0:
                raise DeckError.at(span, f"Fix buoyancy (id {fix.id}): fix gravity direction is not equal to 'dim'")
