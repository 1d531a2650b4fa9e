"""The bins, the arithmetic and the file of `fix ave/spatial` (LIGGGHTS 3.8 = LAMMPS 2013).

Bins along 1-3 axes: the origin (lower, center, upper edge of the box or a coordinate) and the
width δ give layers from the first origin + kδ at or below the box's lower edge to the first
at or above its upper edge; bin k's coordinate is offset + (k + 0.5)·δ. An atom's layer is
trunc((x − offset)/δ) (x·(1/δ) as 3.8 multiplies), clamped into the layers; 2-d and 3-d bins
are numbered with the last axis fastest. The bin volume is the box volume (area in 2-d) times
δ/L per binned axis.

Each sample adds, per bin in atom order, 1 to the count and the atom's value to each column.
`norm all`: on the Nfreq step, counts and sums over the Nrepeat samples; a column is the sum
divided by the count (density/number: by Nrepeat, density/mass: times mv2d/Nrepeat), then
count /= Nrepeat. `norm sample`: each sample is divided by its own count as it is added
(densities are not), and sums and counts are divided by Nrepeat. Densities are then divided by
the bin volume. `ave one|running|window M` combine the Nfreq results as fix ave/time does.

File: "# Spatial-averaged data for fix ID and group G", "# Timestep Number-of-bins",
"# Bin Coord[1 2 3] Ncount value words"; per Nfreq step "step nbins" (unless write_ts no), then
per bin "  k c1 [c2 c3] count v..." with %g. `std N1 N2 F` writes F: per Nfreq step the
statistics over the bins (std_text).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

DENSITY_NUMBER, DENSITY_MASS = "density/number", "density/mass"


@dataclass
class Axis:
    """One binned direction: `dim` 0..2, `origin` "lower"|"center"|"upper" or a coordinate
    (already in box units), `delta` the bin width (box units)."""

    dim: int
    origin: str | float
    delta: float


def layers(axis: Axis, lo: float, hi: float) -> tuple[float, int]:
    """(offset, number of layers) covering [lo, hi] (3.8's setup_bins)."""
    delta = axis.delta
    inv = 1.0 / delta
    origin = {"lower": lo, "upper": hi, "center": 0.5 * (lo + hi)}.get(axis.origin, axis.origin)
    if origin < lo:
        n = int((lo - origin) * inv)
        first = origin + n * delta
    else:
        n = int((origin - lo) * inv)
        first = origin - n * delta
        if first > lo:
            first -= delta
    if origin < hi:
        n = int((hi - origin) * inv)
        last = origin + n * delta
        if last < hi:
            last += delta
    else:
        n = int((origin - hi) * inv)
        last = origin - n * delta
    return first, int((last - first) * inv + 0.5)


@dataclass(eq=False)
class SpatialAverage:
    """State of one ave/spatial. `kinds` the value words' kinds (density columns are treated
    apart), `norm_all` the norm keyword, `ave`/`nwindow` as ave/time."""

    axes: list[Axis]
    kinds: list[str]
    norm_all: bool = True
    ave: str = "one"
    nwindow: int = 0
    nbins: int = 0
    maxbin: int = 0
    offset: list[float] = field(default_factory=list)
    nlayers: list[int] = field(default_factory=list)
    coord: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    bin_volume: float = 0.0
    count_many: np.ndarray = field(default_factory=lambda: np.zeros(0))
    count_sum: np.ndarray = field(default_factory=lambda: np.zeros(0))
    count_total: np.ndarray = field(default_factory=lambda: np.zeros(0))
    values_many: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    values_total: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    count_list: np.ndarray | None = None
    values_list: np.ndarray | None = None
    iwindow: int = 0
    window_full: bool = False
    norm: int = 0

    @property
    def nvalues(self) -> int:
        return len(self.kinds)

    def setup_bins(self, lo, hi, spans, volume: float) -> None:
        """Lay the bins over the box [lo, hi] (per axis, in the units binned); `volume` the box
        volume (area in 2-d), `spans` the box lengths the bin volume divides by (3.8 divides
        by 0 in reduced units, so that densities are 0 there)."""
        self.bin_volume = np.float64(volume)
        self.offset, self.nlayers = [], []
        nbins = 1
        for axis in self.axes:
            first, count = layers(axis, lo[axis.dim], hi[axis.dim])
            self.offset.append(first)
            self.nlayers.append(count)
            nbins *= count
            with np.errstate(divide="ignore"):
                self.bin_volume *= np.float64(axis.delta) / np.float64(spans[axis.dim])
        self.nbins = nbins
        if nbins > self.maxbin:
            self.maxbin = nbins
            self.count_many, self.count_sum = np.zeros(nbins), np.zeros(nbins)
            self.values_many = np.zeros((nbins, self.nvalues))
            self.count_total, self.values_total = np.zeros(nbins), np.zeros((nbins, self.nvalues))
            if self.ave == "window":
                self.count_list = np.zeros((self.nwindow, nbins))
                self.values_list = np.zeros((self.nwindow, nbins, self.nvalues))
        centres = [self.offset[k] + (np.arange(self.nlayers[k]) + 0.5) * self.axes[k].delta
                   for k in range(len(self.axes))]
        grids = np.meshgrid(*centres, indexing="ij")
        self.coord = np.stack([g.ravel() for g in grids], axis=1)

    def start_period(self) -> None:
        self.count_many[: self.nbins] = 0.0
        self.count_sum[: self.nbins] = 0.0
        self.values_many[: self.nbins] = 0.0

    def assign(self, coords: list[np.ndarray], clamp_below: list[int]) -> np.ndarray:
        """int[m]: the bin of each selected atom; `coords[k]` its coordinate along axis k
        (wrapped into the box where periodic), `clamp_below[k]` how far below the last layer
        an index is clamped (1 for 3.8's 2-d region binning, else 0)."""
        index = np.zeros(len(coords[0]), dtype=np.int64) if coords else np.zeros(0, dtype=np.int64)
        for k, c in enumerate(coords):
            layer = np.trunc((c - self.offset[k]) * (1.0 / self.axes[k].delta)).astype(np.int64)
            layer = np.minimum(np.maximum(layer, 0), self.nlayers[k] - 1 - clamp_below[k])
            index = index * self.nlayers[k] + layer
        return index

    def add_sample(self, bins: np.ndarray, columns: list[np.ndarray]) -> None:
        """One sample: `bins` of the selected atoms, `columns[j]` their values of column j (in
        atom order; densities are 1 or the mass)."""
        nb = self.nbins
        count_one = np.zeros(nb)
        np.add.at(count_one, bins, 1.0)
        values_one = np.zeros((nb, self.nvalues))
        for j, col in enumerate(columns):
            np.add.at(values_one[:, j], bins, col)
        if self.norm_all:
            self.count_many[:nb] += count_one
            self.values_many[:nb] += values_one
            return
        self.count_many[:nb] = count_one
        filled = count_one > 0.0
        for j, kind in enumerate(self.kinds):
            if kind in (DENSITY_NUMBER, DENSITY_MASS):
                self.values_many[:nb, j] = np.where(filled, self.values_many[:nb, j] + values_one[:, j],
                                                    self.values_many[:nb, j])
            else:
                with np.errstate(divide="ignore", invalid="ignore"):
                    share = values_one[:, j] / count_one
                self.values_many[:nb, j] = np.where(filled, self.values_many[:nb, j] + share,
                                                    self.values_many[:nb, j])
        self.count_sum[:nb] += count_one

    def finish_period(self, nrepeat: int, mv2d: float) -> None:
        """The Nfreq step: this period's averages, combined into the totals."""
        nb = self.nbins
        repeat = float(nrepeat)
        values = self.values_many[:nb].copy()
        if self.norm_all:
            count = self.count_many[:nb].copy()
            filled = count > 0.0
            for j, kind in enumerate(self.kinds):
                if kind == DENSITY_NUMBER:
                    scaled = values[:, j] / repeat
                elif kind == DENSITY_MASS:
                    scaled = values[:, j] * (mv2d / repeat)
                else:
                    with np.errstate(divide="ignore", invalid="ignore"):
                        scaled = values[:, j] / count
                values[:, j] = np.where(filled, scaled, values[:, j])
            count = count / repeat
        else:
            values = values / repeat
            count = self.count_sum[:nb] / repeat
        for j, kind in enumerate(self.kinds):
            if kind in (DENSITY_NUMBER, DENSITY_MASS):
                values[:, j] = values[:, j] / self.bin_volume
        if self.ave == "one":
            self.values_total[:nb] = values
            self.count_total[:nb] = count
            self.norm = 1
        elif self.ave == "running":
            self.values_total[:nb] += values
            self.count_total[:nb] += count
            self.norm += 1
        else:
            self.values_total[:nb] += values
            self.count_total[:nb] += count
            if self.window_full:
                self.values_total[:nb] -= self.values_list[self.iwindow, :nb]
                self.count_total[:nb] -= self.count_list[self.iwindow, :nb]
            self.values_list[self.iwindow, :nb] = values
            self.count_list[self.iwindow, :nb] = count
            self.iwindow += 1
            if self.iwindow == self.nwindow:
                self.iwindow, self.window_full = 0, True
            self.norm = self.nwindow if self.window_full else self.iwindow

    def file_text(self, step: int, write_step: bool) -> str:
        nb = self.nbins
        lines = ["%d %d\n" % (step, nb)] if write_step else []
        coord = self.coord.tolist()
        count = (self.count_total[:nb] / self.norm).tolist()
        values = (self.values_total[:nb] / self.norm).tolist()
        for m in range(nb):
            lines.append("  %d" % (m + 1) + "".join(" %g" % c for c in coord[m]) + " %g" % count[m]
                         + "".join(" %g" % v for v in values[m]) + "\n")
        return "".join(lines)

    def std_text(self, step: int, lower: int, upper: int) -> str:
        """The `std N1 N2 file` line: over the bins' totals (not divided by the number of
        periods), the count-weighted mean of each value, then over the bins holding N1..N2
        atoms their plain mean and standard deviation (divided by the number of periods)."""
        nb, nv = self.nbins, self.nvalues
        counts = self.count_total[:nb].tolist()
        values = self.values_total[:nb].tolist()
        true_mean, samples_mean, std = [0.0] * nv, [0.0] * nv, [0.0] * nv
        count_sum = 0.0
        for i in range(nv):
            for m in range(nb):
                true_mean[i] += values[m][i] * counts[m]
                if i == 0:
                    count_sum += counts[m]
            if count_sum != 0:
                true_mean[i] /= count_sum
        count_max, n_empty, n_lower, n_higher, n_samples, count_samples = 0.0, 0, 0, 0, 0, 0.0
        for m in range(nb):
            c = counts[m]
            count_max = c if c > count_max else count_max
            if c == 0:
                n_empty += 1
            elif c < lower:
                n_lower += 1
            elif c > upper:
                n_higher += 1
            else:
                n_samples += 1
                count_samples += c
                for i in range(nv):
                    samples_mean[i] += values[m][i]
                    diff = values[m][i] - true_mean[i]
                    std[i] += diff * diff
        samples_average = 0.0
        if n_samples:
            for i in range(nv):
                samples_average = count_samples / n_samples
                samples_mean[i] = samples_mean[i] / n_samples / self.norm
                std[i] = math.sqrt(std[i] / n_samples) / self.norm
        return ("%d %g %d %g %d %d %d %d %g" % (step, count_sum, nb, count_max, n_empty, n_lower, n_higher,
                                                n_samples, samples_average)
                + "".join(" %g %g %g" % (true_mean[i], samples_mean[i], std[i]) for i in range(nv)) + "\n")

    def element(self, i: int, j: int) -> float:
        """f_ID[i][j] (0-based here): coordinates, then the count, then the values."""
        ndim = len(self.axes)
        if self.nbins == 0 or i >= self.nbins:
            return 0.0
        if j < ndim:
            return float(self.coord[i, j])
        j -= ndim + 1
        if not self.norm:
            return 0.0
        if j < 0:
            return float(self.count_total[i] / self.norm)
        return float(self.values_total[i, j] / self.norm)


def header_text(fid: str, group: str, ndim: int, words: list[str], titles: dict) -> str:
    """The comment lines; a title of one character or none at all is left out (3.8)."""
    defaults = {"title1": f"# Spatial-averaged data for fix {fid} and group {group}",
                "title2": "# Timestep Number-of-bins",
                "title3": "# Bin " + " ".join(["Coord"] if ndim == 1 else [f"Coord{k + 1}" for k in range(ndim)])
                          + " Ncount" + "".join(" " + w for w in words)}
    lines = []
    for key in ("title1", "title2", "title3"):
        if key not in titles:
            lines.append(defaults[key])
        elif len(titles[key]) > 1:
            lines.append(titles[key])
    return "".join(line + "\n" for line in lines)


def std_header_text(fid: str, group: str, lower: int, upper: int, words: list[str]) -> str:
    return (f"# Spatial-averaged data for fix {fid} and group {group}\n"
            f"# Mean and standard deviation for all bins including between N1={lower} and N2={upper} particles\n"
            "# Timestep  Natoms  Nbins  MaxAtomsPerBin  NbinsEmpty  Nbins<N1  Nbins>N2  Nsamples  NatomsPerSample  "
            + "".join(f"{{{w}: trueMean samplesMean Std}}   " for w in words) + "\n")
