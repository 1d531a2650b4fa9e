"""`fix ID group check/timestep/gran nevery fraction_r fraction_h [warn yes|no] [error yes|no] [vmax v]`.

Every `nevery` steps, at the end of the step (after final_integrate, before dumps and thermo, as
LIGGGHTS's end_of_step), over the group's atoms [obs, Debian LIGGGHTS 3.8.0, /tmp/h12 decks]:

    v_rel  = 2 max(max_i |v_i|, vmax)                     (a head-on pair of the fastest atoms)
    t_R    = min_i pi r_i sqrt(rho_i / G_i) / (0.1631 nu_i + 0.8766),   G = Y / (2 (1 + nu))
    t_H    = min_i 2.87 (m_i^2 / ((r_i / 2) Y*_i^2 v_rel))^(1/5),        Y* = Y / (2 (1 - nu^2))
    vector = (dt / t_R, dt / t_H, v_rel dt / skin)      (f_ID[1], f_ID[2], f_ID[3])

Both minima start at 1e6 (a standing bed gives f_ID[2] = dt / 1e6 [obs: 1e-11 at dt 1e-5]); the
vector is zero until the first check. A fraction above its limit (or a skin fraction above 1)
prints the real program's WARNING line (or stops the run with its ERROR line under `error yes`).
The two times are physics/timescales.py's (t_H with the particle mass m, as 3.8 prints it).
"""

from __future__ import annotations

import math

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.fix import Fix
from pyliggghts.output import log as logout
from pyliggghts.physics.timescales import liggghts_hertz_time as hertz_time
from pyliggghts.physics.timescales import rayleigh_time

from pyliggghts.interp.words import _float, _int, _need, _yes_no

_BIG = 1.0e6  # starting value of both minima
_WHERE = "./src/fix_check_timestep_gran.cpp"
# source lines the real program names: (warning, error) per criterion
_LINES = {"rayleigh": (200, 198), "hertz": (208, 206), "skin": (217, 215)}


class FixCheckTimestepGran(Fix):
    """The fix; its end_of_step hook checks every `every` steps. `sim` (the interpreter) takes
    its warnings and gives the deck line of an error."""

    def __init__(self, sim, fid: str, group: str, every: int, fraction_r: float, fraction_h: float,
                 warn: bool = True, error: bool = False, vmax: float = 0.0):
        self.sim = sim
        self.id, self.group, self.style = fid, group, "check/timestep/gran"
        self.every, self.fraction_r, self.fraction_h = every, fraction_r, fraction_h
        self.warn, self.error, self.vmax = warn, error, vmax
        self.vector = np.zeros(3)

    @property
    def global_freq(self) -> int:
        """Steps between two evaluations of the vector (thermo must print at multiples of it)."""
        return self.every

    def global_vector(self):
        return self.vector

    def evaluate(self, system) -> tuple[float, float, float, float]:
        """(dt/t_R, dt/t_H, v_rel dt/skin, v_rel) for the system as it is now."""
        st = system.state
        table = system.materials
        youngs = np.asarray(table.get("youngs_modulus"), dtype=np.float64).reshape(-1)
        poisson = np.asarray(table.get("poisson_ratio"), dtype=np.float64).reshape(-1)
        idx = np.nonzero(system.group_mask(self.group)[: st.n])[0].tolist()
        v = st.v
        vmax_sq = 0.0
        for i in idx:
            vmax_sq = max(vmax_sq, v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2])
        v_rel = 2.0 * max(math.sqrt(vmax_sq), self.vmax)
        t_r, t_h = _BIG, _BIG
        for i in idx:
            t = int(st.type[i])
            t_r = min(t_r, rayleigh_time(float(st.radius[i]), float(st.density[i]), youngs[t], poisson[t]))
            r, rho = float(st.radius[i]), float(st.density[i])
            # 3.8 takes the sphere's mass from radius and density, not rmass (a clump member's
            # rmass is its body's)
            mass = 4.0 * r * r * r * math.pi / 3.0 * rho
            t_h = min(t_h, hertz_time(r, mass, youngs[t], poisson[t], v_rel))
        dt = system.dt
        return dt / t_r, dt / t_h, v_rel * dt / system.neighbor.skin, v_rel

    def end_of_step(self, system, run) -> None:
        if self.every <= 0 or system.step % self.every:
            return
        sim = self.sim
        if system.materials is None or system.materials.get("youngs_modulus") is None:
            raise DeckError.at(sim.current_span, f"fix {self.id} check/timestep/gran needs the "
                                                 "youngsModulus and poissonsRatio properties")
        f_r, f_h, f_skin, v_rel = self.evaluate(system)
        self.vector = np.array([f_r, f_h, f_skin])
        problems = []
        if f_r > self.fraction_r:
            problems.append(("rayleigh", "time-step is %f %% of rayleigh time" % (100.0 * f_r)))
        if f_h > self.fraction_h:
            problems.append(("hertz", "time-step is %f %% of hertz time" % (100.0 * f_h)))
        if f_skin > 1.0:
            skin = system.neighbor.skin
            problems.append(("skin", "time step too large or skin too small - particles may relatively "
                                     "travel a distance of %f per time-step, but skin is %f" % (v_rel * system.dt, skin)))
        for kind, message in problems:
            warn_line, error_line = _LINES[kind]
            if self.error:
                raise DeckError.at(sim.current_span, f"Fix check/timestep/gran (id {self.id}): {message} "
                                                     f"({_WHERE}:{error_line})")
            if self.warn:
                sim.out.both(logout.warning_line(message, f"{_WHERE}:{warn_line}"))


def make_fix(sim, cmd, fid: str, group: str) -> FixCheckTimestepGran:
    """Parse `fix ID group check/timestep/gran nevery fraction_r fraction_h [keywords]`."""
    _need(cmd, 6, "fix ID group check/timestep/gran nevery fraction_r fraction_h")
    every = _int(cmd.args[3], "check/timestep/gran nevery")
    if every <= 0:
        raise DeckError.at(cmd.args[3].span, "Illegal fix check/timestep/gran command: nevery must be > 0")
    fraction_r = _float(sim, cmd.args[4], "fraction_r")
    fraction_h = _float(sim, cmd.args[5], "fraction_h")
    options = {"warn": True, "error": False, "vmax": 0.0}
    rest = cmd.args[6:]
    k = 0
    while k < len(rest):
        key = rest[k].text
        if key not in options:
            raise DeckError.at(rest[k].span, f"Illegal fix check/timestep/gran command: unknown keyword "
                                             f"'{key}' (warn, error, vmax)")
        if k + 1 >= len(rest):
            raise DeckError.at(rest[k].span, f"fix check/timestep/gran: {key} needs a value")
        value = rest[k + 1]
        options[key] = _float(sim, value, "vmax") if key == "vmax" else _yes_no(value, key)
        k += 2
    return FixCheckTimestepGran(sim, fid, group, every, fraction_r, fraction_h, **options)
