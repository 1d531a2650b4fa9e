"""The averaging fixes under the engine's fix protocol: `fix ave/atom` (per-atom averages),
`fix ave/spatial` (bin averages, output/spatial_average.py) and `fix ave/histo` (histograms,
output/histogram.py). They sample at the end of the step on the sampling steps of fix ave/time
(output.time_average.next_valid) and, through `sample_at_setup`, at a run's setup when it is
one; `init_run` is 3.8's init (a passed sampling step starts the period over).

The deck words and 3.8's checks are interp/ave_atom.py, ave_spatial.py and ave_histo.py, which
give each fix its `read(value)`: the numbers of one c_/f_/v_ (or attribute) input now.
"""

from __future__ import annotations

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.fix import Fix
from pyliggghts.output.histogram import Histogram
from pyliggghts.output.spatial_average import DENSITY_MASS, DENSITY_NUMBER, SpatialAverage
from pyliggghts.output.time_average import append_text, next_valid
from pyliggghts.variables import VariableError

ATTRIBUTE = "a"  # a value that is an atom attribute (x, vx, density/mass, ...), not c_/f_/v_
SPATIAL_ATTRIBUTES = {"vx": ("v", 0), "vy": ("v", 1), "vz": ("v", 2), "fx": ("f", 0), "fy": ("f", 1),
                      "fz": ("f", 2)}
# force->mv2d: mass·volume⁻¹ to density
MV2D = {"si": 1.0, "cgs": 1.0, "lj": 1.0, "micro": 1.0, "nano": 1.0, "metal": 1.0 / 0.602214129,
        "real": 1.0 / 0.602214129, "electron": 1.0 / 0.602214129}
GLOBAL, PERATOM = "global", "peratom"


def refuse_missed_step(fix, step: int) -> None:
    """reset_timestep past the fix's next sampling step: 3.8 stops ("missed timestep")."""
    if step > fix.nvalid:
        raise DeckError.at(fix.sim.current_span, f"Fix {fix.style} missed timestep (reset to {step}, the next "
                                                 f"sample was due at step {fix.nvalid})")


class FixAveAtom(Fix):
    """Per-atom averages of `values` (read(value) -> float64[n] for the owned atoms) over
    Nrepeat samples Nevery apart ending on each multiple of Nfreq."""

    def __init__(self, sim, fid: str, group: str, nevery: int, nrepeat: int, nfreq: int, values: list, read):
        self.sim, self.id, self.group, self.style = sim, fid, group, "ave/atom"
        self.read = read
        self.nevery, self.nrepeat, self.nfreq, self.values = nevery, nrepeat, nfreq, values
        self.key = f"fix_ave_atom_{fid}"
        self.irepeat = 0
        self.nvalid = next_valid(sim.system.step, nevery, nrepeat, nfreq, 0)

    @property
    def peratom_freq(self) -> int:
        return self.nfreq

    @property
    def per_atom_columns(self) -> int:
        return 0 if len(self.values) == 1 else len(self.values)

    def attach(self, state) -> None:
        state.add_property(self.key, np.zeros(len(self.values)))

    def detach(self, state) -> None:
        state.drop_property(self.key)

    def reset_timestep(self, system, step: int, old: int) -> None:
        refuse_missed_step(self, step)

    def init_run(self, step: int) -> None:
        if self.nvalid < step:
            self.irepeat = 0
            self.nvalid = next_valid(step, self.nevery, self.nrepeat, self.nfreq, 0)

    def sample_at_setup(self, system) -> None:
        self.end_of_step(system, None)

    def end_of_step(self, system, run) -> None:
        step = system.step
        if step != self.nvalid:
            return
        state = system.state
        n = state.n
        sums = state.arrays[self.key]
        if self.irepeat == 0:
            sums[:n] = 0.0
        chosen = system.group_mask(self.group)[:n]
        for m, value in enumerate(self.values):
            sample = self.read(value)
            sums[:n, m] = np.where(chosen, sums[:n, m] + sample, sums[:n, m])
        self.irepeat += 1
        if self.irepeat < self.nrepeat:
            self.nvalid += self.nevery
            return
        self.irepeat = 0
        self.nvalid = step + self.nfreq - (self.nrepeat - 1) * self.nevery
        sums[:n] /= float(self.nrepeat)

    def per_atom(self, state, index: int | None) -> np.ndarray:
        sums = state.arrays[self.key][: state.n]
        if len(self.values) == 1:
            if index not in (None, 0):
                raise ValueError(f"fix {self.id} computes one value per atom: use f_{self.id} (no index)")
            return sums[:, 0]
        if index is None or not 1 <= index <= len(self.values):
            raise ValueError(f"fix {self.id} computes {len(self.values)} values per atom: "
                             f"use f_{self.id}[1..{len(self.values)}]")
        return sums[:, index - 1]

    def global_vector(self):
        return None


class FixAveSpatial(Fix):
    """Bin averages (output.spatial_average) of `values`: the attributes vx ... density/mass,
    or read(value) -> float64[n] for a c_/f_/v_ input."""

    def __init__(self, sim, fid: str, group: str, nevery: int, nrepeat: int, nfreq: int, values: list,
                 average: SpatialAverage, read, *, reduced: bool, region: str | None, path: str | None,
                 overwrite: bool, write_step: bool, std: tuple[int, int, str] | None = None):
        self.sim, self.id, self.group, self.style = sim, fid, group, "ave/spatial"
        self.std = std  # (N1, N2, path) of `std N1 N2 file`
        self.read = read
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

    def reset_timestep(self, system, step: int, old: int) -> None:
        refuse_missed_step(self, step)

    def init_run(self, step: int) -> None:
        if self.region is not None and self.region not in self.sim.regions:
            raise DeckError.at(self.sim.current_span, "Region ID for fix ave/spatial does not exist")
        if self.average.ave != "one" and not self.reduced and \
                any(getattr(f, "style", "") == "deform" for f in self.sim.system.fixes):
            raise DeckError.at(self.sim.current_span, "Fix ave/spatial settings invalid with changing box size "
                                                      "(ave running or window over a fix deform needs units reduced)")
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
            if any(getattr(f, "style", "") == "deform" for f in system.fixes):  # 3.8's domain->box_change
                self._setup_bins(system)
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
        if self.std is not None:
            lower, upper, std_path = self.std
            append_text(std_path, av.std_text(step, lower, upper))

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
            array, column = SPATIAL_ATTRIBUTES[name]
            return state.arrays[array][:n, column][chosen]
        sample = self.read(value)
        if kind == "v":  # 3.8's compute_atom: 0 outside the group, then the selected atoms
            sample = np.where(system.group_mask(self.group)[:n], sample, 0.0)
        return np.asarray(sample)[chosen]

    def global_array_size(self) -> tuple[int, int]:
        """(rows, columns) of f_ID[i][j]: 3.8 declares 10⁹ rows (a row past the bins reads 0)."""
        return 1000000000, len(self.average.axes) + 1 + self.average.nvalues

    def global_array(self, i: int, j: int) -> float:
        """f_ID[i][j] (1-based): bin i's coordinates, count, then its values."""
        return self.average.element(i - 1, j - 1)


class FixAveHisto(Fix):
    """A histogram (output.histogram) of `values`, all per-atom (kind "peratom": read(value) ->
    float64[n], the group's atoms binned) or all global (read(value) -> the numbers to bin)."""

    def __init__(self, sim, fid: str, group: str, nevery: int, nrepeat: int, nfreq: int, values: list,
                 histogram: Histogram, read, *, kind: str, vector_mode: bool, start: int, path: str | None,
                 overwrite: bool):
        self.sim, self.id, self.group, self.style = sim, fid, group, "ave/histo"
        self.read = read
        self.nevery, self.nrepeat, self.nfreq, self.values = nevery, nrepeat, nfreq, values
        self.histogram, self.kind, self.vector_mode, self.start = histogram, kind, vector_mode, start
        self.path, self.overwrite = path, overwrite
        self.filepos = 0
        self.irepeat = 0
        self.nvalid = next_valid(sim.system.step, nevery, nrepeat, nfreq, start)

    @property
    def global_freq(self) -> int:
        return self.nfreq

    def global_vector(self):
        return np.array(self.histogram.stats_total, dtype=np.float64)

    def is_extensive(self, index: int | None) -> bool:
        return False

    def global_array_size(self) -> tuple[int, int]:
        return self.histogram.nbins, 3

    def global_array(self, i: int, j: int) -> float:
        """f_ID[i][j] (1-based): bin i's coordinate, count, count/total (0 before any count)."""
        h = self.histogram
        if j == 1:
            return float(h.coord[i - 1])
        if j == 2:
            return float(h.counts_total[i - 1])
        return float(h.counts_total[i - 1] / h.stats_total[0]) if h.stats_total[0] != 0.0 else 0.0

    def reset_timestep(self, system, step: int, old: int) -> None:
        refuse_missed_step(self, step)

    def init_run(self, step: int) -> None:
        if self.nvalid < step:
            self.irepeat = 0
            self.nvalid = next_valid(step, self.nevery, self.nrepeat, self.nfreq, self.start)

    def sample_at_setup(self, system) -> None:
        self.end_of_step(system, None)

    def end_of_step(self, system, run) -> None:
        step = system.step
        if step != self.nvalid:
            return
        h = self.histogram
        if self.irepeat == 0:
            h.start_period()
        try:
            i = 0
            while i < len(self.values):
                i = self._bin_value(system, i)
                i += 1
        except VariableError as exc:
            raise DeckError.at(self.sim.current_span, f"fix {self.id} ave/histo: {exc}") from None
        self.irepeat += 1
        if self.irepeat < self.nrepeat:
            self.nvalid += self.nevery
            return
        self.irepeat = 0
        self.nvalid = step + self.nfreq - (self.nrepeat - 1) * self.nevery
        h.finish_period()
        if self.path is not None:
            try:
                append_text(self.path, h.file_text(step), overwrite_at=self.filepos if self.overwrite else None,
                            truncate=True)
            except OSError as exc:
                raise DeckError.at(self.sim.current_span, f"fix {self.id} ave/histo: cannot write {self.path}: "
                                                          f"{exc.strerror}") from None

    def _bin_value(self, system, i: int) -> int:
        """Bin value i; returns the value counter as 3.8 leaves it."""
        value, h = self.values[i], self.histogram
        if self.kind == PERATOM:
            n = system.state.n
            h.add(np.asarray(self.read(value))[system.group_mask(self.group)[:n]])
            return i
        numbers = np.asarray(self.read(value), dtype=np.float64).ravel()
        if value[0] == "f" and self.vector_mode:
            for number in numbers:  # 3.8 counts these with the value counter
                h.add(np.array([number]))
            return len(numbers)
        h.add(numbers)
        return i
