"""The bins, the arithmetic and the file of `fix ave/histo` (LIGGGHTS 3.8 = LAMMPS 2013).

N bins of width (hi − lo)/N over [lo, hi] (`beyond extra`: two more, at lo and hi, for the
values outside). A value below lo or above hi is a missing count (`beyond ignore`) or goes to
the first / last bin (`end`, `extra`); the others go to bin trunc((v − lo)·(1/width)), at most
the last (3.8 clamps with the bin count after the two extra bins are added). Each sample of a
period adds to the counts and to the statistics [total counts, missing counts, min, max]; on
the Nfreq step `ave one|running|window M` combine them (running: min and max over all periods;
window: over the periods in the window).

File: "# Histogrammed data for fix ID", "# TimeStep Number-of-bins Total-counts Missing-counts
Min-value Max-value", "# Bin Coord Count Count/Total" (title1/2/3 replace them); per Nfreq
step "step nbins total missing min max" and "k coord count count/total" per bin, %g.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

BIG = 1.0e20


@dataclass(eq=False)
class Histogram:
    lo: float
    hi: float
    nbins: int  # with the two extra bins of `beyond extra`
    beyond: str = "ignore"
    ave: str = "one"
    nwindow: int = 0
    coord: np.ndarray = field(init=False)
    binsize: float = field(init=False)
    counts: np.ndarray = field(init=False)
    stats: list = field(init=False)
    counts_total: np.ndarray = field(init=False)
    stats_total: list = field(init=False)
    counts_list: np.ndarray | None = None
    stats_list: np.ndarray | None = None
    iwindow: int = 0
    window_full: bool = False

    def __post_init__(self):
        n = self.nbins
        if self.beyond == "extra":
            self.binsize = (self.hi - self.lo) / (n - 2)
            self.coord = np.array([self.lo] + [self.lo + (i - 1 + 0.5) * self.binsize for i in range(1, n - 1)]
                                  + [self.hi])
        else:
            self.binsize = (self.hi - self.lo) / n
            self.coord = np.array([self.lo + (i + 0.5) * self.binsize for i in range(n)])
        self.counts = np.zeros(n)
        self.stats = [0.0, 0.0, BIG, -BIG]
        self.counts_total = np.zeros(n)
        self.stats_total = [0.0, 0.0, 0.0, 0.0]
        if self.ave == "window":
            self.counts_list = np.zeros((self.nwindow, n))
            self.stats_list = np.zeros((self.nwindow, 4))

    def start_period(self) -> None:
        self.stats = [0.0, 0.0, BIG, -BIG]
        self.counts[:] = 0.0

    def add(self, values: np.ndarray) -> None:
        """Bin the values (float64[m], in 3.8's order)."""
        values = np.asarray(values, dtype=np.float64).ravel()
        if not len(values):
            return
        s = self.stats
        low, high = float(values.min()), float(values.max())
        s[2] = s[2] if s[2] < low else low
        s[3] = s[3] if s[3] > high else high
        below, above = values < self.lo, values > self.hi
        inside = ~(below | above)
        n = self.nbins
        if self.beyond == "ignore":
            s[1] += float(np.count_nonzero(below | above))
        else:
            self.counts[0] += float(np.count_nonzero(below))
            self.counts[n - 1] += float(np.count_nonzero(above))
        index = np.minimum(np.trunc((values[inside] - self.lo) * (1.0 / self.binsize)).astype(np.int64), n - 1)
        if self.beyond == "extra":
            index = index + 1
        self.counts += np.bincount(index, minlength=n)[:n].astype(np.float64)
        s[0] += float(len(values) if self.beyond != "ignore" else np.count_nonzero(inside))

    def finish_period(self) -> None:
        s, t = self.stats, self.stats_total
        if self.ave == "one":
            self.stats_total = list(s)
            self.counts_total[:] = self.counts
        elif self.ave == "running":
            t[0] += s[0]
            t[1] += s[1]
            t[2] = t[2] if t[2] < s[2] else s[2]
            t[3] = t[3] if t[3] > s[3] else s[3]
            self.counts_total += self.counts
        else:
            w, k = self.stats_list, self.iwindow
            for j in (0, 1):
                t[j] += s[j]
                if self.window_full:
                    t[j] -= w[k, j]
                w[k, j] = s[j]
            m = self.nwindow if self.window_full else k + 1
            w[k, 2], w[k, 3] = s[2], s[3]
            t[2], t[3] = w[0, 2], w[0, 3]
            for i in range(1, m):
                t[2] = t[2] if t[2] < w[i, 2] else w[i, 2]
                t[3] = t[3] if t[3] > w[i, 3] else w[i, 3]
            self.counts_total += self.counts
            if self.window_full:
                self.counts_total -= self.counts_list[k]
            self.counts_list[k] = self.counts
            self.iwindow += 1
            if self.iwindow == self.nwindow:
                self.iwindow, self.window_full = 0, True

    def file_text(self, step: int) -> str:
        t = self.stats_total
        lines = ["%d %d %g %g %g %g\n" % (step, self.nbins, t[0], t[1], t[2], t[3])]
        coord = self.coord.tolist()
        if t[0] != 0.0:
            counts = self.counts_total.tolist()
            lines += ["%d %g %g %g\n" % (i + 1, coord[i], c, c / t[0]) for i, c in enumerate(counts)]
        else:
            lines += ["%d %g %g %g\n" % (i + 1, coord[i], 0.0, 0.0) for i in range(self.nbins)]
        return "".join(lines)


def header_text(fid: str, titles: dict) -> str:
    return "".join(line + "\n" for line in (
        titles.get("title1", f"# Histogrammed data for fix {fid}"),
        titles.get("title2", "# TimeStep Number-of-bins Total-counts Missing-counts Min-value Max-value"),
        titles.get("title3", "# Bin Coord Count Count/Total")))
