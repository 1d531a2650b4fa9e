"""`fix ID group ave/spatial Nevery Nrepeat Nfreq dim origin delta [dim origin delta ...] value ...
[norm all|sample] [units box|lattice|reduced] [region R] [ave one|running|window M] [overwrite]
[write_ts yes|no] [file F] [title1|title2|title3 T] [std N1 N2 F]`: parsing, 3.8's checks and the per-atom
values; the fix is sampling.average.FixAveSpatial, output/spatial_average.py holds the bins,
the arithmetic and the file.

Values: vx vy vz fx fy fz density/number density/mass, c_ID[/i], f_ID[/i], v_name (atom-style).
Sampled at the end of the step on the ave/time sampling steps, and at a run's setup (which
first lays the bins over the box) when it is one. `units reduced` bins the atoms' fractional
coordinates: 3.8 converts every position to them and back, which can change the last bit of a
position, and pyliggghts does the same round trip; its periodic wrap there adds 0 and its
densities are 0 (3.8 divides by the fractional box length, which it leaves at 0).
"""

from __future__ import annotations

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.atom_values import ATTRIBUTE, check_reference, is_reference, need_words, parse_reference
from pyliggghts.interp.atom_values import AtomReader
from pyliggghts.interp.fixes import FIX_STYLES
from pyliggghts.interp.words import _float, _int
from pyliggghts.output.spatial_average import DENSITY_MASS, DENSITY_NUMBER, Axis, SpatialAverage, header_text
from pyliggghts.output.spatial_average import std_header_text
from pyliggghts.sampling.average import SPATIAL_ATTRIBUTES, FixAveSpatial
from pyliggghts.sampling.options import create_fix_file, spatial_options

ILLEGAL = "Illegal fix ave/spatial command"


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
        if w.text in SPATIAL_ATTRIBUTES or w.text in (DENSITY_NUMBER, DENSITY_MASS):
            values.append((ATTRIBUTE, w.text, 0))
        elif is_reference(w.text):
            values.append(parse_reference(w, ILLEGAL))
        else:
            break
        words.append(w)
        k += 1
    opts = spatial_options(a[k:], sim.regions)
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
                        AtomReader(sim, group),
                        reduced=opts["units"] == "reduced", region=opts["region"], path=path,
                        overwrite=opts["overwrite"], write_step=opts["write_ts"])
    if opts["std"] is not None:
        lower, upper, std_word = opts["std"]
        fix.std = (lower, upper, sim._path(std_word.text))
        create_fix_file(sim.dry is not None, fix.std[2], std_word,
                        std_header_text(fid, a[1].text, lower, upper, [w.text for w in words]), "ave/spatial")
    if path is not None:
        header = header_text(fid, a[1].text, len(axes), [w.text for w in words], opts["titles"])
        create_fix_file(sim.dry is not None, path, opts["file"], header, "ave/spatial")
        fix.filepos = len(header.encode())
    return fix


def _scale(sim, cmd, units: str) -> tuple[float, float, float]:
    if units != "lattice":
        return (1.0, 1.0, 1.0)
    lattice = sim.lattice
    return lattice.spacing if lattice is not None else (1.0, 1.0, 1.0)


FIX_STYLES["ave/spatial"] = make_fix
