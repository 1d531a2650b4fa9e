"""`delete_atoms` (group, region, overlap, porosity) and `displace_atoms` (move, ramp, rotate,
random), as LIGGGHTS 3.8 edits the atoms between runs.

delete_atoms removes atom i by copying the last atom into its slot (so the order changes as in
3.8) and, with `compress yes` (the default), numbers the remaining atoms 1..N in that order.
"""

from __future__ import annotations

import math

import numpy as np

from pyliggghts.deck.errors import DeckError, did_you_mean
from pyliggghts.geometry.atom_edits import overlap_deletions, remap_periodic, removal_order, rotate_about_axis
from pyliggghts.insert.keywords import is_prime
from pyliggghts.insert.marsaglia import Marsaglia, coordinate_seed
from pyliggghts.insert.random import ParkMiller
from pyliggghts.interp.words import _need, _yes_no, handler
from pyliggghts.output import log as logout


def _number(word, command: str) -> float:
    try:
        return float(word.text)
    except ValueError:
        raise DeckError.at(word.span, f"Illegal {command} command: expected a number, not '{word.text}'") from None


def _seed(word, command: str) -> int:
    try:
        seed = int(word.text)
    except ValueError:
        raise DeckError.at(word.span, f"Illegal {command} command: the seed must be an integer") from None
    if seed <= 10000 or not is_prime(seed):
        raise DeckError.at(word.span, f"Random number generation: It is required that the random seed value is "
                                      f"> 10000 and a prime number (got {seed})")
    return seed


def _group_of(sim, word, command: str) -> str:
    if word.text not in sim.system.groups:
        raise DeckError.at(word.span, f"Could not find {command} group ID '{word.text}'"
                                      f"{did_you_mean(word.text, sim.system.groups)}")
    return word.text


def _region_of(sim, word, command: str):
    region = sim.regions.get(word.text)
    if region is None:
        raise DeckError.at(word.span, f"Could not find {command} region ID '{word.text}'"
                                      f"{did_you_mean(word.text, sim.regions)}")
    return region


def _options(words, keys, command: str) -> dict:
    opts = {}
    k = 0
    while k < len(words):
        key = words[k].text
        if key not in keys or k + 1 >= len(words):
            raise DeckError.at(words[k].span, f"Illegal {command} command: unknown option '{key}' "
                                              f"({', '.join(keys)})")
        opts[key] = words[k + 1]
        k += 2
    return opts


# ---- delete_atoms --------------------------------------------------------------------------


def _marked(sim, cmd) -> tuple[np.ndarray, list]:
    s = sim.system
    st = s.state
    words = cmd.args
    style = words[0].text
    if style == "group":
        _need(cmd, 2, "delete_atoms group ID")
        return s.group_mask(_group_of(sim, words[1], "delete_atoms")).copy(), words[2:]
    if style == "region":
        _need(cmd, 2, "delete_atoms region ID")
        region = _region_of(sim, words[1], "delete_atoms")
        return (region.contains(st.x) if st.n else np.zeros(0, bool)), words[2:]
    if style == "overlap":
        _need(cmd, 4, "delete_atoms overlap cutoff group1 group2")
        cut = _number(words[1], "delete_atoms")
        g1, g2 = (_group_of(sim, words[k], "delete_atoms") for k in (2, 3))
        if s.pair is None:
            raise DeckError.at(cmd.span, "Delete_atoms requires a pair style be defined")
        cutneigh = 2.0 * float(st.radius.max(initial=0.0)) + s.neighbor.skin
        if cut > cutneigh:
            raise DeckError.at(words[1].span, f"Delete_atoms cutoff > neighbor cutoff ({cut:g} > {cutneigh:g})")
        sim.out.screen_only("System init for delete_atoms ...\n")
        dom = s.domain
        dead = overlap_deletions(st.x.copy(), st.tag, s.group_mask(g1), s.group_mask(g2), cut,
                                 np.asarray(dom.lo, float), np.asarray(dom.hi, float), dom.periodic)
        return dead, words[4:]
    if style == "porosity":
        _need(cmd, 4, "delete_atoms porosity region fraction seed")
        region = _region_of(sim, words[1], "delete_atoms")
        fraction = _number(words[2], "delete_atoms")
        rng = Marsaglia(_seed(words[3], "delete_atoms"))
        inside = region.contains(st.x) if st.n else np.zeros(0, bool)
        dead = np.zeros(st.n, bool)
        for i in np.flatnonzero(inside).tolist():
            dead[i] = rng.uniform() <= fraction
        return dead, words[4:]
    raise DeckError.at(words[0].span, f"Illegal delete_atoms command: unknown style '{style}'"
                                      f"{did_you_mean(style, ('group', 'region', 'overlap', 'porosity'))} "
                                      "(group, region, overlap, porosity)")


@handler("delete_atoms")
def do_delete_atoms(sim, cmd):
    if sim.system.domain is None:
        raise DeckError.at(cmd.span, "Delete_atoms command before simulation box is defined")
    _need(cmd, 1, "delete_atoms style args")
    dead, rest = _marked(sim, cmd)
    opts = _options(rest, ("compress", "mol"), "delete_atoms")
    compress = _yes_no(opts["compress"], "compress") if "compress" in opts else True
    if "mol" in opts and _yes_no(opts["mol"], "mol"):
        raise DeckError.at(opts["mol"].span, "delete_atoms mol yes needs molecule IDs (atom_style granular has none)")
    s = sim.system
    st = s.state
    before = st.n
    order = removal_order(np.asarray(dead, bool))
    old_tags = st.tag[order].copy()
    origin_fixes = [f for f in s.fixes if hasattr(f, "origins")]
    for fix in origin_fixes:  # reference positions move with their atoms
        fix.origins.align(st, np.zeros((st.n, 3)))
    st.take(order)
    if compress:
        st.tag[:] = np.arange(1, st.n + 1)
    for fix in origin_fixes:
        fix.origins.follow(order)
        fix.origins.tags = st.tag.copy()
    if compress and st.n != before or compress and not np.array_equal(old_tags, st.tag):
        s.run_state.renumber_atoms(old_tags, st.tag.copy())
    sim.out.both(f"Deleted {before - st.n} atoms, new total = {st.n}\n")


# ---- displace_atoms -------------------------------------------------------------------------


def _axis(word, command: str) -> int:
    if word.text not in ("x", "y", "z"):
        raise DeckError.at(word.span, f"Illegal {command} command: expected x, y or z, not '{word.text}'")
    return "xyz".index(word.text)


@handler("displace_atoms")
def do_displace_atoms(sim, cmd):
    if sim.system.domain is None:
        raise DeckError.at(cmd.span, "Displace_atoms command before simulation box is defined")
    _need(cmd, 2, "displace_atoms group style args")
    words = cmd.args
    s = sim.system
    st = s.state
    group = _group_of(sim, words[0], "displace_atoms")
    style = words[1].text
    nargs = {"move": 5, "ramp": 8, "random": 6, "rotate": 9}
    if style not in nargs:
        raise DeckError.at(words[1].span, f"Illegal displace_atoms command: unknown style '{style}'"
                                          f"{did_you_mean(style, nargs)} (move, ramp, random, rotate)")
    _need(cmd, nargs[style], f"displace_atoms group {style} args")
    opts = _options(words[nargs[style]:], ("units",), "displace_atoms")
    if "units" in opts and opts["units"].text not in ("box", "lattice"):
        raise DeckError.at(opts["units"].span, "Illegal displace_atoms command: units box or lattice")
    scale = np.ones(3)
    if "units" in opts and opts["units"].text == "lattice":
        if sim.lattice is None:
            raise DeckError.at(opts["units"].span, "Use of displace_atoms with undefined lattice")
        scale = np.array(sim.lattice.spacing, float)
    sim.out.screen_only("Displacing atoms ...\n")
    x = st.x
    members = np.flatnonzero(s.group_mask(group)).tolist()
    if style == "move":
        delta = [scale[k] * _number(words[2 + k], "displace_atoms") for k in range(3)]
        for i in members:
            for k in range(3):
                x[i, k] += delta[k]
    elif style == "ramp":
        d_dim = _axis(words[2], "displace_atoms ramp")
        d_lo, d_hi = (scale[d_dim] * _number(words[k], "displace_atoms") for k in (3, 4))
        c_dim = _axis(words[5], "displace_atoms ramp")
        c_lo, c_hi = (scale[c_dim] * _number(words[k], "displace_atoms") for k in (6, 7))
        for i in members:
            fraction = (x[i, c_dim] - c_lo) / (c_hi - c_lo)
            fraction = min(max(fraction, 0.0), 1.0)
            x[i, d_dim] += d_lo + fraction * (d_hi - d_lo)
    elif style == "random":
        amp = [scale[k] * _number(words[2 + k], "displace_atoms") for k in range(3)]
        seed = _seed(words[5], "displace_atoms")
        rng = ParkMiller(seed)
        for i in members:
            rng.reset(coordinate_seed(seed, x[i]))
            for _ in range(5):
                rng.uniform()
            for k in range(3):
                x[i, k] += amp[k] * 2.0 * (rng.uniform() - 0.5)
    else:
        point = [scale[k] * _number(words[2 + k], "displace_atoms") for k in range(3)]
        axis = [_number(words[5 + k], "displace_atoms") for k in range(3)]
        theta = _number(words[8], "displace_atoms")
        if s.dimension == 2 and (axis[0] != 0.0 or axis[1] != 0.0):
            raise DeckError.at(words[5].span, "Invalid displace_atoms rotate axis for 2d")
        length = math.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
        if length == 0.0:
            raise DeckError.at(words[5].span, "Zero length rotation vector with displace_atoms")
        r = [axis[k] / length for k in range(3)]
        rotate_about_axis(x, members, point, r, math.pi * theta / 180.0, s.dimension == 3)
    dom = s.domain
    remap_periodic(x, st.image, np.asarray(dom.lo, float), np.asarray(dom.hi, float), dom.periodic)


# ---- replicate ------------------------------------------------------------------------------


def _box_line(label: str, lo, hi) -> str:
    return "%sorthogonal box = (%g %g %g) to (%g %g %g)\n" % (label, *lo, *hi)


@handler("replicate")
def do_replicate(sim, cmd):
    """LIGGGHTS 3.8's replicate: `nx ny nz offset dx dy dz [shift sx sy sz]`. The box grows to
    n·L from its shifted low corner; block (i, j, k) (k fastest) holds copies of the shifted
    atoms moved by (i·dx, j·dy, k·dz), each ID raised by the atom count before the block."""
    s = sim.system
    if s.domain is None:
        raise DeckError.at(cmd.span, "Replicate command before simulation box is defined")
    words = cmd.args
    if len(words) <= 7 and not (len(words) == 7 and words[3].text == "offset"):
        raise DeckError.at(cmd.span, "Illegal replicate command: expected nx ny nz offset dx dy dz "
                                     "[shift sx sy sz]")
    counts = []
    for w in words[:3]:
        try:
            counts.append(int(w.text))
        except ValueError:
            raise DeckError.at(w.span, f"Illegal replicate command: '{w.text}' is not an integer") from None
    if words[3].text != "offset":
        raise DeckError.at(words[3].span, "Could not find offset keyword in replicate command")
    size = [_number(w, "replicate") for w in words[4:7]]
    shift = [0.0, 0.0, 0.0]
    if len(words) > 7:
        if words[7].text != "shift" or len(words) != 11:
            raise DeckError.at(words[7].span, "Invalid replicate command: the only option is 'shift sx sy sz'")
        shift = [_number(w, "replicate") for w in words[8:11]]
    if min(counts) <= 0:
        raise DeckError.at(words[0].span, "Illegal replicate command: counts must be > 0")
    if s.dimension == 2 and counts[2] != 1:
        raise DeckError.at(words[2].span, "Cannot replicate 2d simulation in z dimension")
    dom = s.domain
    if any(counts[k] > 1 and not dom.periodic[k] for k in range(3)):
        sim.out.both(logout.warning_line("Replicating in a non-periodic dimension", "./src/replicate.cpp:112"))
    sim.out.screen_only("Replicating atoms ...\n")
    lo, hi = np.array(dom.lo, float), np.array(dom.hi, float)
    prd = hi - lo
    sim.out.both(_box_line("  old: ", lo, hi))
    new_lo = np.array([lo[k] + shift[k] for k in range(3)])
    new_hi = np.array([new_lo[k] + counts[k] * prd[k] for k in range(3)])
    sim.out.both(_box_line("  new: ", new_lo, new_hi))
    sim.out.both(_box_line("  fin: ", new_lo, new_hi))
    dom.lo, dom.hi = new_lo, new_hi
    st = s.state
    n0 = st.n
    for k in range(3):
        st.x[:, k] += shift[k]
    for i in range(counts[0]):
        for j in range(counts[1]):
            for k in range(counts[2]):
                if i + j + k == 0:
                    continue
                offset = st.n
                rows = st.append(n0)
                for name, array in st.arrays.items():
                    array[rows] = array[:n0]
                x = st.arrays["x"]
                x[rows, 0] += i * size[0]
                x[rows, 1] += j * size[1]
                x[rows, 2] += k * size[2]
                st.arrays["tag"][rows] += offset


# ---- change_box -----------------------------------------------------------------------------


def _boundary_pair(word) -> tuple[str, str]:
    text = word.text
    pair = (text[0], text[0]) if len(text) == 1 else (text[0], text[1]) if len(text) == 2 else (None, None)
    if pair[0] is None or pair[0] not in "pfsm" or pair[1] not in "pfsm" or ((pair[0] == "p") != (pair[1] == "p")):
        raise DeckError.at(word.span, f"Illegal change_box command: invalid boundary style '{text}'")
    return pair


def _change_box_ops(words, dimension: int):
    """The operations in order and the index of the first option word."""
    ops, k = [], 1
    while k < len(words):
        key = words[k].text
        if key in ("x", "y", "z"):
            dim = "xyz".index(key)
            if dimension == 2 and dim == 2:
                raise DeckError.at(words[k].span, "Cannot change_box in z dimension for 2d simulation")
            flavor = words[k + 1].text if k + 1 < len(words) else ""
            need = {"final": 4, "delta": 4, "scale": 3}.get(flavor)
            if flavor == "volume":
                raise DeckError.at(words[k + 1].span, "change_box ... volume is not supported yet")
            if need is None or k + need > len(words):
                raise DeckError.at(words[k].span, f"Illegal change_box command: {key} final lo hi | delta dlo dhi "
                                                  f"| scale factor")
            ops.append((key, dim, flavor, [_number(w, "change_box") for w in words[k + 2:k + need]]))
            k += need
        elif key in ("xy", "xz", "yz", "triclinic"):
            raise DeckError.at(words[k].span, "Cannot change box tilt factors for orthogonal box")
        elif key == "ortho":
            ops.append(("ortho",))
            k += 1
        elif key == "boundary":
            if k + 4 > len(words):
                raise DeckError.at(words[k].span, "Illegal change_box command: boundary needs three styles")
            ops.append(("boundary", tuple(_boundary_pair(w) for w in words[k + 1:k + 4])))
            k += 4
        elif key in ("set", "remap"):
            ops.append((key,))
            k += 1
        elif key == "force":
            k += 1
        else:
            break
    if not ops:
        raise DeckError.at(words[0].span, "Illegal change_box command: no operation")
    return ops, k


@handler("change_box")
def do_change_box(sim, cmd):
    """change_box group x|y|z final|delta|scale ..., boundary, remap, set, units box|lattice
    (orthogonal boxes): the box changes op by op; `remap` maps the group's atoms from the box
    saved last (start, `set`, previous `remap`) into the current one; at the end periodic
    coordinates are wrapped into the new box."""
    s = sim.system
    if s.domain is None:
        raise DeckError.at(cmd.span, "Change_box command before simulation box is defined")
    _need(cmd, 2, "change_box group-ID parameter args ...")
    words = cmd.args
    group = _group_of(sim, words[0], "change_box")
    ops, k = _change_box_ops(words, s.dimension)
    opts = _options(words[k:], ("units",), "change_box")
    scale = np.ones(3)
    if "units" in opts:
        if opts["units"].text not in ("box", "lattice"):
            raise DeckError.at(opts["units"].span, "Illegal change_box command: units box or lattice")
        if opts["units"].text == "lattice":
            if sim.lattice is None:
                raise DeckError.at(opts["units"].span, "Use of change_box with undefined lattice")
            scale = np.array(sim.lattice.spacing, float)
    sim.out.screen_only("Changing box ...\n")
    dom = s.domain
    st = s.state
    lo, hi = np.array(dom.lo, float), np.array(dom.hi, float)
    remap_periodic(st.x, st.image, lo, hi, dom.periodic)  # Domain::pbc in the old box
    saved = (lo.copy(), 1.0 / (hi - lo))
    members = s.group_mask(group)
    for op in ops:
        if op[0] in ("x", "y", "z"):
            _, d, flavor, values = op
            if flavor == "final":
                lo[d], hi[d] = scale[d] * values[0], scale[d] * values[1]
            elif flavor == "delta":
                lo[d] += scale[d] * values[0]
                hi[d] += scale[d] * values[1]
            else:
                mid = 0.5 * (lo[d] + hi[d])
                lo_delta, hi_delta = lo[d] - mid, hi[d] - mid
                lo[d], hi[d] = mid + values[0] * lo_delta, mid + values[0] * hi_delta
            sim.out.both(_box_line("  ", lo, hi))
        elif op[0] == "ortho":
            sim.out.both(_box_line("  ", lo, hi))
        elif op[0] == "boundary":
            old = dom.periodic
            dom.boundary = op[1]
            if s.dimension == 2 and not dom.periodic[2]:
                raise DeckError.at(cmd.span, "Cannot change box z boundary to nonperiodic for a 2d simulation")
            for d in range(3):
                if old[d] and not dom.periodic[d]:  # image flags of a dimension no longer periodic
                    st.image[:, d] = 0
            sim.boundary = op[1]
        elif op[0] == "set":
            saved = (lo.copy(), 1.0 / (hi - lo))
        else:  # remap: fractional coordinates of the saved box, placed in the current one
            prd = hi - lo
            for i in np.flatnonzero(members).tolist():
                for d in range(3):
                    lam = saved[1][d] * (st.x[i, d] - saved[0][d])
                    st.x[i, d] = prd[d] * lam + lo[d]
            saved = (lo.copy(), 1.0 / (hi - lo))
    dom.lo, dom.hi = lo, hi
    remap_periodic(st.x, st.image, lo, hi, dom.periodic)
