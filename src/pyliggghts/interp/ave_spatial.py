"""`fix ID group ave/spatial Nevery Nrepeat Nfreq dim origin delta [dim origin delta ...] value ...
[norm all|sample] [units box|lattice|reduced] [region R] [ave one|running|window M] [overwrite]
[write_ts yes|no] [file F] [title1|title2|title3 T]`: parsing, 3.8's checks and the per-atom
values; output/spatial_average.py holds the bins, the arithmetic and the file.

Values: vx vy vz fx fy fz density/number density/mass, c_ID[/i], f_ID[/i], v_name (atom-style).
Sampled at the end of the step on the ave/time sampling steps, and at a run's setup (which
first lays the bins over the box) when it is one. `units reduced` bins the atoms' fractional
coordinates: 3.8 converts every position to them and back, which can change the last bit of a
position, and pyliggghts does the same round trip; its periodic wrap there adds 0 and its
densities are 0 (3.8 divides by the fractional box length, which it leaves at 0).
"""

from __future__ import annotations

import os

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.fix import Fix
from pyliggghts.interp.atom_values import ATTRIBUTE, check_reference, is_reference, need_words, parse_reference
from pyliggghts.interp.atom_values import per_atom_value
from pyliggghts.interp.fixes import FIX_STYLES
from pyliggghts.interp.words import _float, _int
from pyliggghts.output.spatial_average import DENSITY_MASS, DENSITY_NUMBER, Axis, SpatialAverage, header_text
from pyliggghts.output.time_average import append_text, next_valid

ILLEGAL = "Illegal fix ave/spatial command"
ATTRIBUTES = {"vx": ("v", 0), "vy": ("v", 1), "vz": ("v", 2), "fx": ("f", 0), "fy": ("f", 1), "fz": ("f", 2)}
# force->mv2d: mass·volume⁻¹ to density
MV2D = {"si": 1.0, "cgs": 1.0, "lj": 1.0, "micro": 1.0, "nano": 1.0, "metal": 1.0 / 0.602214129,
        "real": 1.0 / 0.602214129, "electron": 1.0 / 0.602214129}


class FixAveSpatial(Fix):
    def __init__(self, sim, fid: str, group: str, nevery: int, nrepeat: int, nfreq: int, values: list,
                 average: SpatialAverage, *, reduced: bool, region: str | None, path: str | None,
                 overwrite: bool, write_step: bool):
        self.sim, self.id, self.group, self.style = sim, fid, group, "ave/spatial"
        self.nevery, self.nrepeat, self.nfreq, self.values, self.average = nevery, nrepeat, nfreq, values, average
        self.reduced, self.region, self.path = reduced, region, path
        self.overwrite, self.write_step = overwrite, write_step
        self.filepos = 0
        self.irepeat = 0
        self.nvalid = next_valid(sim.system.step, nevery, nrepeat, nfreq, 0)

    @property
    def global_freq(self) -> int:
        return self.nfreq

    def global_vector(self):
        return None

    def init_run(self, step: int) -> None:
        if self.region is not None and self.region not in self.sim.regions:
            raise DeckError.at(self.sim.current_span, "Region ID for fix ave/spatial does not exist")
        if self.nvalid < step:
            self.irepeat = 0
            self.nvalid = next_valid(step, self.nevery, self.nrepeat, self.nfreq, 0)

    def sample_at_setup(self, system) -> None:
        self._setup_bins(system)
        self.end_of_step(system, None)

    def _setup_bins(self, system) -> None:
        d = system.domain
        prd = d.hi - d.lo
        volume = prd[0] * prd[1] * prd[2] if system.dimension == 3 else prd[0] * prd[1]
        if self.reduced:  # fractional coordinates; 3.8's prd_lamda is 0 for an orthogonal box
            self.average.setup_bins(np.zeros(3), np.ones(3), np.zeros(3), volume)
        else:
            self.average.setup_bins(d.lo, d.hi, prd, volume)

    def end_of_step(self, system, run) -> None:
        step = system.step
        if step != self.nvalid:
            return
        av = self.average
        if self.irepeat == 0:
            av.start_period()
        state = system.state
        n = state.n
        chosen = system.group_mask(self.group)[:n].copy()
        x = state.arrays["x"][:n]
        if self.region is not None:
            chosen &= self.sim.regions[self.region].contains(x)
        coords = self._binned_coordinates(system, chosen)
        clamp = [1 if (self.region is not None and len(av.axes) == 2) else 0] * len(av.axes)
        bins = av.assign(coords, clamp)
        columns = [self._column(system, value, chosen) for value in self.values]
        av.add_sample(bins, columns)
        self.irepeat += 1
        if self.irepeat < self.nrepeat:
            self.nvalid += self.nevery
            return
        self.irepeat = 0
        self.nvalid = step + self.nfreq - (self.nrepeat - 1) * self.nevery
        av.finish_period(self.nrepeat, MV2D.get(system.units, 1.0))
        if self.path is not None:
            try:
                append_text(self.path, av.file_text(step, self.write_step),
                            overwrite_at=self.filepos if self.overwrite else None, truncate=True)
            except OSError as exc:
                raise DeckError.at(self.sim.current_span, f"fix {self.id} ave/spatial: cannot write {self.path}: "
                                                          f"{exc.strerror}") from None

    def _binned_coordinates(self, system, chosen) -> list[np.ndarray]:
        """The selected atoms' coordinates along the binned axes, wrapped where periodic."""
        d = system.domain
        state = system.state
        n = state.n
        x = state.arrays["x"][:n]
        lo, hi = d.lo.astype(np.float64), d.hi.astype(np.float64)
        prd = hi - lo
        if self.reduced:
            inv = 1.0 / prd
            lamda = (x - lo) * inv
            if self.region is None:  # 3.8 turns every position into fractions and back
                x[:] = prd * lamda + lo
            x, lo, hi, prd = lamda, np.zeros(3), np.ones(3), np.zeros(3)  # prd_lamda: 0 (3.8)
        coords = []
        for axis in self.average.axes:
            c = x[chosen, axis.dim].copy()
            if d.periodic[axis.dim]:
                c = np.where(c < lo[axis.dim], c + prd[axis.dim], c)
                c = np.where(c >= hi[axis.dim], c - prd[axis.dim], c)
            coords.append(c)
        return coords

    def _column(self, system, value, chosen) -> np.ndarray:
        kind, name, _ = value
        state = system.state
        n = state.n
        if kind == ATTRIBUTE and name == DENSITY_NUMBER:
            return np.ones(int(chosen.sum()))
        if kind == ATTRIBUTE and name == DENSITY_MASS:
            return state.arrays["rmass"][:n][chosen]
        if kind == ATTRIBUTE:
            array, column = ATTRIBUTES[name]
            return state.arrays[array][:n, column][chosen]
        sample = per_atom_value(self.sim, value, self.group)
        if kind == "v":  # 3.8's compute_atom: 0 outside the group, then the selected atoms
            sample = np.where(system.group_mask(self.group)[:n], sample, 0.0)
        return np.asarray(sample)[chosen]

    def global_array(self, i: int, j: int) -> float:
        return self.average.element(i - 1, j - 1)


def make_fix(sim, cmd, fid: str, group: str) -> FixAveSpatial:
    need_words(cmd, 6, "ave/spatial", "fix ID group ave/spatial Nevery Nrepeat Nfreq dim origin delta ... value ... "
                                      "[keyword value ...]")
    a = cmd.args
    nevery = _int(a[3], "ave/spatial Nevery")
    nrepeat = _int(a[4], "ave/spatial Nrepeat")
    nfreq = _int(a[5], "ave/spatial Nfreq")
    k = 6
    dims = []  # (dim, origin word, delta word)
    while k + 3 <= len(a) and len(dims) < 3 and a[k].text in ("x", "y", "z"):
        dims.append((a[k], a[k + 1], a[k + 2]))
        k += 3
    if not dims:
        raise DeckError.at(a[min(6, len(a) - 1)].span, f"{ILLEGAL}: expected a binning 'x|y|z origin delta'")
    axes_dims = ["xyz".index(w.text) for w, _, _ in dims]
    if len(set(axes_dims)) != len(axes_dims):
        raise DeckError.at(dims[-1][0].span, "Same dimension twice in fix ave/spatial")
    if sim.system.dimension == 2 and 2 in axes_dims:
        raise DeckError.at(dims[axes_dims.index(2)][0].span, "Cannot use fix ave/spatial z for 2 dimensional model")
    values, words = [], []
    while k < len(a):
        w = a[k]
        if w.text in ATTRIBUTES or w.text in (DENSITY_NUMBER, DENSITY_MASS):
            values.append((ATTRIBUTE, w.text, 0))
        elif is_reference(w.text):
            values.append(parse_reference(w, ILLEGAL))
        else:
            break
        words.append(w)
        k += 1
    opts = _options(sim, a[k:])
    if nevery <= 0 or nrepeat <= 0 or nfreq <= 0:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: Nevery, Nrepeat and Nfreq must be > 0")
    if nfreq % nevery or (nrepeat - 1) * nevery >= nfreq:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: Nfreq must be a multiple of Nevery and (Nrepeat-1)*Nevery < Nfreq")
    scale = _scale(sim, cmd, opts["units"])
    axes = []
    for (dim_word, origin_word, delta_word), dim in zip(dims, axes_dims):
        delta = _float(sim, delta_word, "ave/spatial delta")
        if delta <= 0.0:
            raise DeckError.at(delta_word.span, f"{ILLEGAL}: delta must be > 0")
        origin = origin_word.text if origin_word.text in ("lower", "center", "upper") else \
            _float(sim, origin_word, "ave/spatial origin") * scale[dim]
        axes.append(Axis(dim, origin, delta * scale[dim]))
    if opts["ave"] != "running" and opts["overwrite"]:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: overwrite needs ave running")
    for w, value in zip(words, values):
        if value[0] != ATTRIBUTE:
            check_reference(sim, w, value, "ave/spatial", nevery)
    average = SpatialAverage(axes, [v[1] if v[0] == ATTRIBUTE else v[0] for v in values],
                             norm_all=opts["norm"] == "all", ave=opts["ave"], nwindow=opts["nwindow"])
    path = sim._path(opts["file"].text) if opts["file"] is not None else None
    fix = FixAveSpatial(sim, fid, group, nevery, nrepeat, nfreq, values, average,
                        reduced=opts["units"] == "reduced", region=opts["region"], path=path,
                        overwrite=opts["overwrite"], write_step=opts["write_ts"])
    if path is not None:
        header = header_text(fid, a[1].text, len(axes), [w.text for w in words], opts["titles"])
        _create_file(sim, path, opts["file"], header)
        fix.filepos = len(header.encode())
    return fix


def _scale(sim, cmd, units: str) -> tuple[float, float, float]:
    if units != "lattice":
        return (1.0, 1.0, 1.0)
    lattice = sim.lattice
    return lattice.spacing if lattice is not None else (1.0, 1.0, 1.0)


def _create_file(sim, path: str, word, header: str) -> None:
    problem = f"Cannot open fix ave/spatial file {word.text}"
    if sim.dry is not None:  # --check creates nothing, but sees a file it could not
        folder = os.path.dirname(os.path.abspath(path))
        if not (os.path.isdir(folder) and os.access(folder, os.W_OK)) or os.path.isdir(path):
            raise DeckError.at(word.span, problem)
        return
    try:
        with open(path, "w") as fh:
            fh.write(header)
    except OSError:
        raise DeckError.at(word.span, problem) from None


KEYWORDS = ("norm", "units", "region", "file", "write_ts", "ave", "overwrite", "title1", "title2", "title3", "std")


def _options(sim, rest) -> dict:
    opts = {"norm": "all", "units": "box", "region": None, "file": None, "write_ts": True, "ave": "one",
            "nwindow": 0, "overwrite": False, "titles": {}}
    k = 0
    while k < len(rest):
        key = rest[k].text

        def value(n=1):
            if k + n >= len(rest):
                raise DeckError.at(rest[k].span, f"{ILLEGAL}: '{key}' needs a value")
            return rest[k + n]

        def choose(word, choices):
            if word.text not in choices:
                raise DeckError.at(word.span, f"{ILLEGAL}: {key} must be {' or '.join(choices)}")
            return word.text

        if key == "norm":
            opts["norm"] = choose(value(), ("all", "sample"))
        elif key == "units":
            opts["units"] = choose(value(), ("box", "lattice", "reduced"))
        elif key == "region":
            word = value()
            if word.text not in sim.regions:
                raise DeckError.at(word.span, "Region ID for fix ave/spatial does not exist")
            opts["region"] = word.text
        elif key == "file":
            opts["file"] = value()
        elif key == "write_ts":
            opts["write_ts"] = choose(value(), ("yes", "no")) == "yes"
        elif key == "ave":
            opts["ave"] = choose(value(), ("one", "running", "window"))
            if opts["ave"] == "window":
                m_word = value(2)
                opts["nwindow"] = _int(m_word, "ave window M")
                if opts["nwindow"] <= 0:
                    raise DeckError.at(m_word.span, f"{ILLEGAL}: window M must be > 0")
                k += 1
        elif key == "overwrite":
            opts["overwrite"] = True
            k += 1
            continue
        elif key in ("title1", "title2", "title3"):
            opts["titles"][key] = value().text
        elif key == "std":
            raise DeckError.at(rest[k].span, "not supported yet: fix ave/spatial std (the per-bin statistics file)")
        else:
            raise DeckError.at(rest[k].span, f"{ILLEGAL}: unknown keyword or value '{key}' "
                                             f"(values: vx vy vz fx fy fz density/number density/mass c_ID f_ID "
                                             f"v_name; keywords: {', '.join(KEYWORDS)})")
        k += 2
    return opts


FIX_STYLES["ave/spatial"] = make_fix
