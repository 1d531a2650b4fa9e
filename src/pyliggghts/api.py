"""The Python side of `Simulation`: build from a deck, drive it, read and change its state.

    sim = Simulation.from_deck("in.settle", variables={"e": "0.5"}, until_run=True)
    sim.command("fix grav all gravity 9.81 vector 0 0 -1")     # any deck command
    sim.run(1000)                                               # == sim.command("run 1000")
    sim.x, sim.v, ...                                           # read-only views (storage order)
    sim.set_velocities(ids, v)                                  # takes effect in the next run
    sim.thermo                                                  # every thermo row, full precision
    sim.contacts()                                              # pairs in contact and their forces

A `Simulation` holds the deck's `interp.interpreter.Interpreter` (`sim.interpreter`); the
interpreter never sees this module. There is one way into the engine: every run, from a deck
or from Python, goes through the interpreter's `run` command (`interp/runner.do_run`), so the
API and the CLI write the same log and dumps bit for bit.

Atom order: the views are in local storage order, which the spatial sort and lost atoms change
at every neighbour rebuild (as in LIGGGHTS). `sim.id[k]` is the atom of row k;
`sim.order_by_id()` gives the permutation that sorts rows by id (`sim.x[sim.order_by_id()]`).
`sim.type` is 1-based, as in the deck.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass

import numpy as np

from pyliggghts.engine.system import System
from pyliggghts.interp import interpreter as interp
from pyliggghts.interp.interpreter import Interpreter
from pyliggghts.output.thermo import INT_KEYWORDS, header_cell


def _number(value) -> str:
    return f"{value:.8g}" if isinstance(value, float) else str(value)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = a.view()
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class Contacts:
    """Particle pairs in contact (overlap > 0) at `step`; arrays of length `len(self)`.

    id_i, id_j: atom ids (id_i is the atom that owns the pair in the half list);
    overlap: radius_i + radius_j − distance; normal: unit vector from j to i;
    force: the contact force on i (−force acts on j); normal_force: its signed magnitude along
    `normal` (> 0 pushes the spheres apart); force_normal / force_tangential: the split of
    `force` along and across `normal`; torque: the contact torque on i; periodic: True where
    j is the periodic image of atom id_j across the box (its position is shifted by a box
    length). Each physical contact is listed once.
    """

    step: int
    id_i: np.ndarray
    id_j: np.ndarray
    overlap: np.ndarray
    normal: np.ndarray
    force: np.ndarray
    normal_force: np.ndarray
    force_normal: np.ndarray
    force_tangential: np.ndarray
    torque: np.ndarray
    periodic: np.ndarray

    def __len__(self) -> int:
        return len(self.id_i)


class Simulation:
    """A deck being run, from Python: holds the `interp.interpreter.Interpreter` executing it
    (`sim.interpreter`, with the System as `sim.system`). `Simulation(**options)` opens a new
    interpreter (the options of `from_deck` but the path); `Simulation.from_deck`, `run_file`
    and `run_text` open one and read a deck into it."""

    def __init__(self, interpreter: Interpreter | None = None, **options):
        self.interpreter = interpreter if interpreter is not None else Interpreter(**options)
        self.closed = False  # after close(): views still read, commands are refused

    def _open(self) -> Interpreter:
        """The interpreter, for a command; a closed Simulation would reopen its dumps and log
        from the start (mode "w"), so it refuses."""
        if self.closed:
            raise RuntimeError("this Simulation is closed (its dumps and log are finished): "
                               "start a new one to run more")
        return self.interpreter

    # ---- construction ------------------------------------------------------------------
    @classmethod
    def from_deck(cls, path, *, variables: dict | None = None, until_run: bool = False,
                  log_file: str | None = "log.liggghts", screen=None, echo: str = "log",
                  cwd: str | None = None, threads: int | None = None, progress: str = "auto") -> Simulation:
        """Read and execute the deck at `path` (relative names in it resolve against `cwd`,
        default the current directory, as `liggghts -in path`). With `until_run=True` it stops
        before the deck's first `run`; `sim.resume()` executes the rest of the deck.

        The simulation stays open (log and dumps keep being written by later commands):
        call `sim.close()` or use `with Simulation.from_deck(...) as sim:`. Bad input raises
        DeckError (after closing the outputs). `screen=None` keeps the terminal quiet;
        pass `sys.stdout` to see what `pyliggghts` prints. `threads`: engine threads (default
        $PYLIGGGHTS_THREADS, else 1; results are bit-identical for any count). `progress`: the
        live progress line of each run, on a terminal only (no | yes | auto: when `screen` is one)."""
        path = os.fspath(path)
        sim = cls(variables=variables, log_file=log_file, screen=screen, echo=echo, cwd=cwd, threads=threads,
                  progress=progress)
        full = path if os.path.isabs(path) or cwd is None else os.path.join(cwd, path)
        sim.interpreter.push_file(full)
        sim.interpreter.drive(stop_before="run" if until_run else None)
        return sim

    def resume(self) -> None:
        """Execute the rest of a deck opened with `until_run=True` (its runs included)."""
        self._open().drive(stop_before=None)

    def close(self) -> None:
        """Close every dump and the log; later commands, runs and setters are refused."""
        if not self.closed:
            self.interpreter.close()
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False

    @property
    def system(self) -> System:
        """The engine's System (units, box, particles, fixes, ...): the interpreter's, live."""
        return self.interpreter.system

    # ---- commands ----------------------------------------------------------------------
    def commands(self, text: str) -> None:
        """Execute deck text (several lines; `include`, `jump SELF`, `label` work as in a deck).
        Errors raise DeckError located at `<command>:line`. A deck paused by `until_run`
        stays paused: its remaining lines are not run."""
        self._open().commands(text)

    def command(self, text: str) -> None:
        """Execute one deck command given as text, e.g. `"fix g all gravity 9.81 vector 0 0 -1"`
        (variables substituted, echoed to the log). It runs in the context of the deck being
        read, which is what `if ... then "jump SELF loop"` needs; for several lines or flow
        control of their own use `commands`."""
        self._open().command(text)

    def run(self, nsteps: int, *, pre: bool = True, post: bool = True) -> None:
        """`run nsteps [pre no] [post no]`: the deck command (same log lines, thermo, dumps)."""
        nsteps = int(nsteps)
        words = [f"run {nsteps}"]
        if not pre:
            words.append("pre no")
        if not post:
            words.append("post no")
        self.commands(" ".join(words))

    # ---- read-only views ---------------------------------------------------------------
    def _view(self, name: str) -> np.ndarray:
        return _readonly(getattr(self.system.state, name))

    x = property(lambda self: self._view("x"), doc="positions float64[n, 3] (storage order)")
    v = property(lambda self: self._view("v"), doc="velocities float64[n, 3]")
    omega = property(lambda self: self._view("omega"), doc="angular velocities float64[n, 3]")
    f = property(lambda self: self._view("f"), doc="forces of the last step float64[n, 3]")
    torque = property(lambda self: self._view("torque"), doc="torques of the last step float64[n, 3]")
    radius = property(lambda self: self._view("radius"), doc="radii float64[n]")
    mass = property(lambda self: self._view("rmass"), doc="masses float64[n]")
    id = property(lambda self: self._view("tag"), doc="atom ids int64[n]")

    @property
    def type(self) -> np.ndarray:
        """Atom types int32[n], 1-based as in the deck (a read-only copy)."""
        return _readonly(self.system.state.type + np.int32(1))

    @property
    def step(self) -> int:
        return self.system.step

    @property
    def natoms(self) -> int:
        return self.system.state.n

    @property
    def box(self) -> np.ndarray:
        """float64[3, 2]: (lo, hi) per axis of the current box."""
        dom = self.system.domain
        if dom is None:
            raise RuntimeError("the simulation box does not exist yet (no create_box / read_data)")
        return np.column_stack([np.asarray(dom.lo, float), np.asarray(dom.hi, float)])

    def order_by_id(self) -> np.ndarray:
        """Row permutation that sorts the views by atom id: `sim.x[sim.order_by_id()]`."""
        return np.argsort(self.system.state.tag, kind="stable")

    # ---- changing the state between runs -------------------------------------------------
    def _rows(self, ids) -> np.ndarray:
        self._open()
        st = self.system.state
        if ids is None:
            return np.arange(st.n)
        given = np.atleast_1d(np.asarray(ids))
        if given.ndim != 1 or given.dtype == object or not (
                np.issubdtype(given.dtype, np.integer)
                or (np.issubdtype(given.dtype, np.floating) and np.all(np.isfinite(given))
                    and np.all(given == np.round(given)))):
            raise ValueError(f"atom ids must be whole numbers (a list of ids), got {ids!r}")
        ids = given.astype(np.int64)
        sorter = np.argsort(st.tag, kind="stable")
        pos = np.minimum(np.searchsorted(st.tag, ids, sorter=sorter), max(st.n - 1, 0))
        rows = sorter[pos] if st.n else pos
        missing = ids[(st.tag[rows] != ids) if st.n else np.ones(len(ids), bool)]
        if len(missing):
            raise ValueError(f"no atom with id {', '.join(map(str, missing[:10]))}")
        return rows

    def _set_vectors(self, name: str, ids, values) -> None:
        rows = self._rows(ids)
        values = np.asarray(values, dtype=np.float64)
        if values.shape not in ((), (3,), (len(rows), 3)):  # one value, one vector or one per atom
            raise ValueError(f"{name}: expected one number, shape (3,) or ({len(rows)}, 3), got {values.shape}")
        values = np.broadcast_to(values, (len(rows), 3))
        if not np.isfinite(values).all():
            raise ValueError(f"{name}: values must be finite")
        getattr(self.system.state, name)[rows] = values

    def _invalidate_list(self) -> None:
        """Positions or types changed: the next run must rebuild (even with `pre no`)."""
        self.system.run_state.valid = False

    def set_positions(self, ids, x) -> None:
        """Move atoms `ids` (None = all, storage order) to `x` (float64[3] or [len(ids), 3]).
        The next run rebuilds the neighbour list; a `run pre no` is run with a full setup."""
        self._set_vectors("x", ids, x)
        self._invalidate_list()

    def set_velocities(self, ids, v) -> None:
        """Set the velocity of atoms `ids` (None = all) like the deck's `set atom ID vx vy vz`."""
        self._set_vectors("v", ids, v)

    def set_angular_velocities(self, ids, omega) -> None:
        """Set the angular velocity of atoms `ids` (None = all), like `set atom ID omegax ...`."""
        self._set_vectors("omega", ids, omega)

    def set_types(self, ids, types) -> None:
        """Set the (1-based) type of atoms `ids` (None = all), like `set atom ID type T`."""
        rows = self._rows(ids)
        t = np.broadcast_to(np.asarray(types), (len(rows),))
        if not np.issubdtype(t.dtype, np.integer):
            raise ValueError(f"types must be integers, got {t.dtype}")
        n_types = self.system.n_types
        if np.any((t < 1) | (t > n_types)):
            raise ValueError(f"types must be 1..{n_types}")
        self.system.state.type[rows] = (t - 1).astype(np.int32)
        self._invalidate_list()

    # ---- thermo --------------------------------------------------------------------------
    @property
    def thermo(self) -> np.ndarray:
        """Every thermo row printed so far as a numpy structured array: field `run` (0-based
        index of the run), then one field per column named as in the log header (`Step`,
        `Atoms`, `KinEng`, `c_name` → `name`, ...). Values are full precision, not the 8 digits
        printed. A column missing from some run (thermo_style changed) is NaN there (-1 for
        Step/Atoms). The last row of a run and the first of the next share their step, as in
        the log."""
        rows = self.interpreter.thermo_rows
        names, kinds = [], {}
        for _, keywords, _ in rows:
            for key in keywords:
                name = header_cell(key).strip()
                if name not in kinds:
                    names.append(name)
                    kinds[name] = np.int64 if key in INT_KEYWORDS else np.float64
        dtype = np.dtype([("run", np.int64)] + [(n, kinds[n]) for n in names])
        out = np.zeros(len(rows), dtype)
        for name in names:
            out[name] = -1 if kinds[name] is np.int64 else np.nan
        for k, (run, keywords, values) in enumerate(rows):
            out["run"][k] = run
            for key, value in zip(keywords, values):
                out[header_cell(key).strip()][k] = value
        return out

    def thermo_frame(self):
        """`sim.thermo` as a pandas DataFrame (ImportError with a hint when pandas is missing)."""
        try:
            import pandas
        except ImportError:
            raise ImportError("thermo_frame() needs pandas (pip install pandas); sim.thermo gives the "
                              "same table as a numpy structured array") from None
        return pandas.DataFrame(self.thermo)

    def plot(self, columns=None, *, title: str = "", out: str | None = None):
        """The thermo rows so far as a matplotlib Figure (a notebook shows it): kinetic (and
        rotational) energy, atom count, then `columns` (default: every other column) against
        the step. `out`: also write it to that file. Needs matplotlib (PlotUnavailable)."""
        from pyliggghts.viz.thermo import thermo_figure

        table = self.thermo
        if not len(table):
            raise ValueError("no thermo rows yet: run first")
        names = [n for n in table.dtype.names if n != "run"]
        series = {n: table[n].astype(np.float64) for n in names}
        x, xlabel = (series["Time"], "time") if "Time" in series else (series.get("Step", np.arange(len(table))),
                                                                        "step")
        rotational = {header_cell(f"c_{c.id}").strip() for c in self.interpreter.computes.values()
                      if getattr(c, "style", "") == "erotate/sphere"}
        fig = thermo_figure(x, xlabel, series, rotational=rotational & set(series), columns=columns,
                            title=title or f"thermo, {self.natoms} atoms, step {self.step}")
        if out is not None:
            fig.savefig(out)
        return fig

    # ---- notebook display ------------------------------------------------------------------
    def summary(self) -> dict:
        """What the repr shows: atoms, types, step, box, boundary, contact models, last thermo."""
        s = self.system
        dom = s.domain
        models = []
        if s.pair is not None:
            models.append(("pair", f"gran {s.pair.describe()}"))
        for fix in s.fixes:
            contact = getattr(fix, "contact", None)
            if contact is None:
                continue
            if hasattr(fix, "geometry"):
                where = " ".join(f"{g:g}" if isinstance(g, float) else str(g) for g in fix.geometry)
            else:
                where = "mesh " + " ".join(getattr(fix, "meshes", ()))
            models.append((f"fix {fix.id}", f"wall/gran {contact.describe()} ({where})"))
        rows = self.interpreter.thermo_rows
        last = {}
        if rows:
            _, keywords, values = rows[-1]
            last = {header_cell(k).strip(): v for k, v in zip(keywords, values)}
        return {"step": s.step, "atoms": s.state.n, "types": s.n_types, "timestep": s.dt, "units": s.units,
                "box": None if dom is None else self.box,
                "boundary": None if dom is None else " ".join("".join(b) for b in dom.boundary),
                "models": models, "last_thermo": last}

    def __repr__(self) -> str:
        info = self.summary()
        lines = [f"<Simulation step {info['step']}: {info['atoms']} atoms, {info['types']} atom types, "
                 f"dt {info['timestep']:g} ({info['units']} units)"]
        if info["box"] is not None:
            box = " x ".join(f"[{lo:g}, {hi:g}]" for lo, hi in info["box"])
            lines.append(f"  box {box}, boundary {info['boundary']}")
        lines += [f"  {name}: {model}" for name, model in info["models"]]
        if info["last_thermo"]:
            lines.append("  last thermo: " + "  ".join(f"{k} {_number(v)}" for k, v in info["last_thermo"].items()))
        return "\n".join(lines) + ">"

    def _repr_html_(self) -> str:
        from html import escape

        info = self.summary()
        cells = [("step", info["step"]), ("atoms", f"{info['atoms']} ({info['types']} types)"),
                 ("time step", f"{info['timestep']:g} ({info['units']} units)")]
        if info["box"] is not None:
            cells.append(("box", " &times; ".join(f"[{lo:g}, {hi:g}]" for lo, hi in info["box"])
                          + f" &nbsp; boundary {escape(info['boundary'])}"))
        cells += [(name, escape(model)) for name, model in info["models"]]
        body = "".join(f"<tr><th style='text-align:left'>{escape(str(k))}</th><td style='text-align:left'>{v}</td></tr>"
                       for k, v in cells)
        thermo = ""
        if info["last_thermo"]:
            head = "".join(f"<th>{escape(k)}</th>" for k in info["last_thermo"])
            vals = "".join(f"<td>{_number(v)}</td>" for v in info["last_thermo"].values())
            thermo = f"<p style='margin:4px 0'>last thermo row</p><table><tr>{head}</tr><tr>{vals}</tr></table>"
        return f"<div><b>pyliggghts Simulation</b><table>{body}</table>{thermo}</div>"

    # ---- contacts ------------------------------------------------------------------------
    def contacts(self) -> Contacts:
        """Particle–particle pairs in contact now, with the force of each contact.

        The forces are re-evaluated by the engine's own pair kernel on the current state:
        positions x(n), velocities v(n) and ω(n) at the end of step n (what a dump of step n
        shows) and the tangential (shear) history as stored after step n, which is used but not
        advanced. The run itself computed step n's forces from v(n − ½), so these forces are
        not `sim.f`; with zero relative velocity they are the same law exactly. Walls are not
        included. Needs a finished run with a pair style (`run 0` is enough) and unchanged
        atoms since (RuntimeError otherwise)."""
        from pyliggghts.engine.periodic import update_ghosts

        s = self.system
        eng = s.run_state
        st = s.state
        if s.pair is None or eng.first is None or eng.pair_kernel is None:
            raise RuntimeError("contacts() needs a pair style and a finished run (run 0 is enough)")
        if not eng.valid or eng.tags_end is None or not np.array_equal(eng.tags_end, st.tag):
            raise RuntimeError("the atoms changed since the last run (positions, types or atoms were set): "
                               "run 0 first to rebuild the neighbour list")
        n = st.n
        ntotal = n + eng.nghost
        a = st.arrays
        x, v, omega = (a[k][:ntotal].copy() for k in ("x", "v", "omega"))
        if eng.nghost:  # ghosts take the owners' end-of-step values
            update_ghosts(x, v, omega, n, eng.ghost_owner, eng.ghost_shift,
                          np.ascontiguousarray(eng.box_hold[0]), np.ascontiguousarray(eng.box_hold[1]))
        radius, rmass, type_ = a["radius"][:ntotal], a["rmass"][:ntotal], a["type"][:ntotal]
        first, neighbors = eng.first, eng.neighbors
        owner = np.repeat(np.arange(n), np.diff(first[: n + 1]))
        delta = x[owner] - x[neighbors]
        rsq = (delta[:, 0] * delta[:, 0] + delta[:, 1] * delta[:, 1]) + delta[:, 2] * delta[:, 2]
        radsum = radius[owner] + radius[neighbors]
        tags = a["tag"][:ntotal]
        touching = rsq < radsum * radsum
        # newton off: a pair across a periodic boundary is in both atoms' lists (each with the
        # other's image); keep the copy owned by the smaller id
        touching &= (neighbors < n) | (tags[owner] <= tags[neighbors])
        sel = np.nonzero(touching)[0]
        ii, jj = owner[sel], neighbors[sel]
        m = len(sel)
        # one isolated two-atom system per contact: atom 2k is i, 2k + 1 is j, one list entry
        pair = np.empty(2 * m, np.int64)
        pair[0::2], pair[1::2] = ii, jj
        px, pv, pw = (np.ascontiguousarray(arr[pair]) for arr in (x, v, omega))
        pfirst = (np.arange(2 * m + 1, dtype=np.int64) + 1) // 2
        pneigh = np.arange(1, 2 * m, 2, dtype=np.int64)
        history = np.ascontiguousarray(eng.history[sel]).reshape(m, eng.history.shape[1])
        touch = np.zeros(m, np.uint8)
        f = np.zeros((2 * m, 3))
        torque = np.zeros((2 * m, 3))
        eng.pair_kernel.compute(px, pv, pw, np.ascontiguousarray(radius[pair]), np.ascontiguousarray(rmass[pair]),
                                np.ascontiguousarray(type_[pair]), np.ascontiguousarray(eng.frozen[pair]),
                                2 * m, pfirst, pneigh, history, touch, s.dt, False, f, torque)
        r = np.sqrt(rsq[sel])
        normal = delta[sel] / r[:, None] if m else np.zeros((0, 3))
        force = f[0::2]
        fn = np.einsum("ij,ij->i", force, normal)
        f_normal = fn[:, None] * normal
        return Contacts(step=s.step, id_i=tags[ii].copy(), id_j=tags[jj].copy(), overlap=radsum[sel] - r,
                        normal=normal, force=force, normal_force=fn, force_normal=f_normal,
                        force_tangential=force - f_normal, torque=torque[0::2], periodic=jj >= n)


def run_file(path, *, variables=None, log_file="log.liggghts", screen=sys.stdout, echo="log", cwd=None,
             engine_run=None, threads: int | None = None, progress: str = "auto") -> Simulation:
    """Run a deck like `liggghts -in path` and return the finished Simulation (outputs closed);
    DeckError on bad input. `threads`: engine threads (default: $PYLIGGGHTS_THREADS, else 1);
    `progress`: no | yes | auto, the live line of each run on a terminal (never in the log)."""
    return Simulation(interp.run_file(path, variables=variables, log_file=log_file, screen=screen, echo=echo,
                                      cwd=cwd, engine_run=engine_run, threads=threads, progress=progress))


def run_text(text: str, *, variables=None, log_file=None, screen=None, echo="log", cwd=None, name="<text>",
             engine_run=None, threads: int | None = None) -> Simulation:
    """Run deck text (`jump SELF` re-reads the same text) and return the finished Simulation."""
    return Simulation(interp.run_text(text, variables=variables, log_file=log_file, screen=screen, echo=echo,
                                      cwd=cwd, name=name, engine_run=engine_run, threads=threads))
