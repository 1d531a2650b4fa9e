"""`fix ID group particletemplate/multisphere SEED [atom_type T] [density constant RHO]
[volume_limit V] nspheres N ntry NTRY spheres (file F scale S | x y z r ...) [bonded yes|no]
type K [mass M inertia_tensor Ixx Ixy Ixz Iyy Iyz Izz use_volume|use_density]
[fflag on|off ×3] [tflag on|off ×3]`

A clump template: N overlapping spheres forming one rigid body. LIGGGHTS 3.8 derives its
properties when the fix is defined, from the template's own Park–Miller generator (seeded
with SEED, the same value as the insertion generator) in this order:

1. bounding sphere: 200 randomised passes (multisphere_kernels.bounding_sphere);
2. volume and centre of mass: ntry points drawn uniformly in the spheres' bounding box, a point
   counts once if inside any sphere; V = (((hits/ntry)·Δx)·Δy)·Δz, m = V·ρ,
   r_equiv = (6m/((8ρ)π))^(1/3); spheres, box and bounding centre are shifted so that the
   centre of mass is the origin;
3. inertia tensor: ntry new points in the shifted box, I_ab = Σ(...)·((((ρ/ntry)·Δx)·Δy)·Δz);
   then made symmetric as 3.8 does it, including its use of the already averaged I_xz for
   I_yz: I_yz = (I_zy + ½(I_xz + I_zx))/2;
4. principal moments and axes by the Jacobi solver (physics.rigid_body.jacobi), moments below
   1e-7 of the largest set to 0, ez flipped if (ex × ey)·ez < 0; each sphere's body-frame
   position displace_j = (x_j·ex, x_j·ey, x_j·ez), and the bounding centre likewise;
5. volume weights (ntry more points), each sphere's share of the clump volume.

With `mass` and `inertia_tensor` given: `use_volume` keeps steps 1–2 (the density becomes
m/V, r_equiv = (3V/(4π))^(1/3)) and skips 3; `use_density` skips 2–3 (coordinates are taken
as given about the centre of mass), V = m/ρ, r_equiv = (6m/((8ρ)π))^(1/3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pyliggghts.deck.commands import Command, Word
from pyliggghts.insert.keywords import ArgReader
from pyliggghts.insert.random import ParkMiller
from pyliggghts.insert.templates import Pdf, sphere_volume
from pyliggghts.physics import rigid_body

STYLE = "particletemplate/multisphere"
LEADING_KEYWORDS = ("atom_type", "density", "volume_limit", "relative")
KEYWORDS = ("bonded", "type", "mass", "use_volume", "use_density", "fflag", "tflag", "inertia_tensor")
SMALL_MOMENT = 1.0e-7  # principal moments below this fraction of the largest are zero
SYMMETRY_TOLERANCE = 1.0e-6


@dataclass
class ClumpShape:
    """What the Monte-Carlo set-up gives a template (body frame = principal axes, origin = centre
    of mass). Arrays: x_sphere float64[n,3] (space frame of the template, about the centre of
    mass), radius float64[n], displace float64[n,3] (body frame), volume_weight float64[n];
    moi float64[3,3] (as 3.8 keeps it after the solver: lower triangle and diagonal intact);
    inertia float64[3]; ex, ey, ez float64[3]; x_bound, xcm_to_xbound float64[3]."""

    x_sphere: np.ndarray
    radius: np.ndarray
    r_bound: float
    x_bound: np.ndarray
    volume: float
    mass: float
    density: float
    r_equiv: float
    moi: np.ndarray
    inertia: np.ndarray
    ex: np.ndarray
    ey: np.ndarray
    ez: np.ndarray
    displace: np.ndarray
    xcm_to_xbound: np.ndarray
    volume_weight: np.ndarray
    box_lo: np.ndarray
    box_hi: np.ndarray


def read_clump_file(path: str, nspheres: int) -> tuple[np.ndarray, np.ndarray]:
    """`x y z r` per line (further words ignored; blank and `#` lines skipped); exactly
    nspheres lines. Raises ValueError with the line number on bad content."""
    xs, rs = [], []
    with open(path, encoding="utf-8", errors="replace") as fh:
        for lineno, raw in enumerate(fh, 1):
            words = raw.split("#", 1)[0].split()
            if not words:
                continue
            if len(words) < 4:
                raise ValueError(f"{path}:{lineno}: need 'x y z radius' on each line")
            try:
                values = [float(w) for w in words[:4]]
            except ValueError:
                raise ValueError(f"{path}:{lineno}: not a number in '{raw.strip()}'") from None
            if len(rs) >= nspheres:
                raise ValueError(f"{path}: more spheres than nspheres = {nspheres}")
            xs.append(values[:3])
            rs.append(values[3])
    if len(rs) != nspheres:
        raise ValueError(f"{path}: {len(rs)} spheres, but nspheres = {nspheres}")
    return np.array(xs, dtype=np.float64), np.array(rs, dtype=np.float64)


def bounding_box(x: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lo = np.full(3, 1e8)
    hi = np.full(3, -1e8)
    for i in range(r.shape[0]):
        for j in range(3):
            if x[i, j] - r[i] < lo[j]:
                lo[j] = x[i, j] - r[i]
            if x[i, j] + r[i] > hi[j]:
                hi[j] = x[i, j] + r[i]
    return lo, hi


def box_measure(factor: float, lo, hi) -> float:
    """(((factor·Δx)·Δy)·Δz), 3.8's left-to-right product."""
    return factor * (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])


def symmetrise(moi: np.ndarray) -> None:
    """3.8's averaging of the off-diagonal pairs, in its order (I_yz from the averaged I_xz)."""
    moi[0, 1] = (moi[0, 1] + moi[1, 0]) / 2.0
    moi[1, 0] = moi[0, 1]
    moi[0, 2] = (moi[0, 2] + moi[2, 0]) / 2.0
    moi[2, 0] = moi[0, 2]
    moi[2, 1] = (moi[2, 1] + moi[2, 0]) / 2.0
    moi[1, 2] = moi[2, 1]


def principal_frame(moi: np.ndarray):
    """(moments float64[3], ex, ey, ez, converged). The solver works on `moi` itself, as 3.8's
    does: its upper triangle is consumed, the diagonal and the lower triangle stay."""
    moments = np.zeros(3)
    vectors = np.zeros((3, 3))
    failed = rigid_body.jacobi(moi, moments, vectors)
    ex = vectors[:, 0].copy()
    ey = vectors[:, 1].copy()
    ez = vectors[:, 2].copy()
    top = max(max(moments[0], moments[1]), moments[2])
    for k in range(3):
        if moments[k] < SMALL_MOMENT * top:
            moments[k] = 0.0
    cross = np.array([ex[1] * ey[2] - ex[2] * ey[1], ex[2] * ey[0] - ex[0] * ey[2], ex[0] * ey[1] - ex[1] * ey[0]])
    if cross[0] * ez[0] + cross[1] * ez[1] + cross[2] * ez[2] < 0.0:
        ez *= -1.0
    return moments, ex, ey, ez, failed == 0


def to_body_frame(v, ex, ey, ez) -> np.ndarray:
    """(v·ex, v·ey, v·ez), each dot summed x, y, z."""
    return np.array([v[0] * ex[0] + v[1] * ex[1] + v[2] * ex[2],
                     v[0] * ey[0] + v[1] * ey[1] + v[2] * ey[2],
                     v[0] * ez[0] + v[1] * ez[1] + v[2] * ez[2]])


def compute_shape(x: np.ndarray, r: np.ndarray, density: float, ntry: int, rng: ParkMiller,
                  mass: float | None = None, moi_given: np.ndarray | None = None,
                  use_density: bool = False) -> ClumpShape:
    """The template's properties, drawing from `rng` in 3.8's order (see the module text)."""
    from pyliggghts.insert import multisphere_kernels as mk  # numba: only when a deck has clumps

    x = np.array(x, dtype=np.float64)
    r = np.array(r, dtype=np.float64)
    lo, hi = bounding_box(x, r)
    seed = np.int64(rng.seed)
    x_bound, r_bound, seed = mk.bounding_sphere(seed, x, r)
    if mass is not None and use_density:
        volume = mass / density
        r_equiv = math.pow(6.0 * mass / (8.0 * density * math.pi), 1.0 / 3.0)
        moi = np.array(moi_given, dtype=np.float64)
    else:
        hits, xcm, seed = mk.volume_and_centre(seed, x, r, lo, hi, ntry)
        volume = float(hits) / float(ntry) * (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
        if mass is None:
            mass = volume * density
            r_equiv = math.pow(6.0 * mass / (8.0 * density * math.pi), 1.0 / 3.0)
        else:
            r_equiv = math.pow(3.0 * volume / (4.0 * math.pi), 1.0 / 3.0)
            density = mass / volume
        x = x - xcm
        lo = lo - xcm
        hi = hi - xcm
        x_bound = x_bound - xcm
        if moi_given is None:
            sums, seed = mk.inertia_sums(seed, x, r, lo, hi, ntry)
            moi = sums * box_measure(density / float(ntry), lo, hi)
            for a, b in ((0, 1), (0, 2), (2, 1)):
                if abs(moi[a, b] / moi[b, a] - 1.0) > SYMMETRY_TOLERANCE:
                    raise ValueError("error when calculating the inertia tensor: not enough accuracy, boost ntry")
            symmetrise(moi)
        else:
            moi = np.array(moi_given, dtype=np.float64)
    inertia, ex, ey, ez, converged = principal_frame(moi)
    if not converged:
        raise ValueError("insufficient Jacobi rotations for the inertia tensor")
    displace = np.array([to_body_frame(x[i], ex, ey, ez) for i in range(r.shape[0])]).reshape(-1, 3)
    xcm_to_xbound = to_body_frame(x_bound, ex, ey, ez)
    weights, seed = mk.volume_weights(seed, x, r, lo, hi, ntry)
    rng.seed = int(seed)
    return ClumpShape(x, r, float(r_bound), np.asarray(x_bound, dtype=np.float64), float(volume), float(mass),
                      float(density), float(r_equiv), moi, inertia, ex, ey, ez, displace, xcm_to_xbound,
                      weights, lo, hi)


class MultisphereTemplate:
    """One clump species. The distribution treats it like a sphere template: `max_radius` is
    the bounding radius, `expected_volume`/`expected_mass` the Monte-Carlo values."""

    style = STYLE

    def __init__(self, id: str, group: str, seed: int, *, atom_type: int, density: Pdf, volume_limit: float,
                 ntry: int, x_sphere: np.ndarray, radius: np.ndarray, clump_type: int,
                 mass: float | None = None, moi: np.ndarray | None = None, use_density: bool = False,
                 fflag=(True, True, True), tflag=(True, True, True), bonded: bool = False) -> None:
        self.id = id
        self.group = group
        self.seed = seed
        self.atom_type = atom_type
        self.density = density
        self.volume_limit = volume_limit
        self.ntry = ntry
        self.clump_type = clump_type
        self.fflag = tuple(fflag)
        self.tflag = tuple(tflag)
        self.bonded = bonded
        self.relative = False
        # two generators from the one seed: the Monte-Carlo set-up and the insertion draws
        self.rng_mc = ParkMiller(seed)
        self.rng = ParkMiller(seed)
        self.shape = compute_shape(x_sphere, radius, density.a, ntry, self.rng_mc, mass=mass, moi_given=moi,
                                   use_density=use_density)

    @classmethod
    def from_command(cls, command: Command, path=lambda name: name) -> "MultisphereTemplate":
        """From the fix command; `path` resolves a clump file name against the deck's folder."""
        words = command.args
        fid = words[0].text if words else "?"
        reader = ArgReader(command, 3, f"Fix {STYLE} (id {fid})")
        if len(words) < 4:
            raise reader.error("not enough arguments")
        seed = reader.seed(STYLE)
        opts: dict = {"atom_type": 1, "density": None, "volume_limit": 1e-12}
        while reader.more() and reader.peek() in LEADING_KEYWORDS:
            key = reader.next(STYLE).text
            if key == "atom_type":
                opts["atom_type"] = reader.int_(key, minimum=1)
            elif key == "density":
                style = reader.next(key)
                if style.text != "constant":
                    raise reader.error("invalid density random style", style, "LIGGGHTS 3.8 accepts only 'constant'")
                opts["density"] = Pdf("constant", reader.positive(key))
            elif key == "volume_limit":
                opts["volume_limit"] = reader.positive(key)
            else:
                reader.yes_no(key)
        if opts["density"] is None:
            raise reader.error("have to define 'density'")
        nspheres = _expect_count(reader, "nspheres", 2, "illegal number of spheres")
        ntry = _expect_count(reader, "ntry", 1, "ntry is too low")
        if ntry < 1000:
            raise reader.error("ntry is too low", reader.args[reader.pos - 1])
        x = r = None
        bonded = False
        while reader.more() and reader.peek() in ("spheres", "bonded"):
            key = reader.next(STYLE)
            if key.text == "bonded":
                bonded = reader.yes_no("bonded")
                continue
            if reader.peek() == "file":
                reader.next("spheres")
                file_word = reader.next("file")
                if reader.peek() != "scale":
                    raise reader.error("you have to specify a scale factor", file_word)
                reader.next("file")
                scale = reader.positive("scale")
                try:
                    x, r = read_clump_file(path(file_word.text), nspheres)
                except (OSError, ValueError) as exc:
                    raise reader.error(f"cannot read clump file: {exc}", file_word) from None
                r = r * scale
                x = x * scale
            else:
                values = [reader.float_("spheres") for _ in range(4 * nspheres)]
                block = np.array(values, dtype=np.float64).reshape(nspheres, 4)
                x, r = block[:, :3].copy(), block[:, 3].copy()
            if np.any(r <= 0.0):
                raise reader.error("radius must be > 0", key)
        if x is None:
            raise reader.error("need to define spheres for the template")
        clump_type = 0
        mass = moi = None
        use = None
        fflag = [True, True, True]
        tflag = [True, True, True]
        while reader.more():
            word = reader.next(STYLE)
            key = word.text
            if key == "type":
                clump_type = reader.int_(key)
            elif key == "mass":
                mass = reader.float_(key)
            elif key in ("use_volume", "use_density"):
                use = key
            elif key in ("fflag", "tflag"):
                flags = [reader.choice(key, ("on", "off")) == "on" for _ in range(3)]
                (fflag if key == "fflag" else tflag)[:] = flags
            elif key == "inertia_tensor":
                xx, xy, xz, yy, yz, zz = (reader.float_(key) for _ in range(6))
                moi = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
            else:
                raise reader.unknown(word, KEYWORDS)
        if clump_type < 1:
            raise reader.error("have to provide a type >=1")
        if (mass is None) != (moi is None):
            raise reader.error("have to define either both 'mass' and 'inertia_tensor' or none of the two")
        if mass is not None and use is None:
            raise reader.error("have to use either 'use_volume' or 'use_density' in case 'mass' and 'moi' are "
                               "specified")
        try:
            return cls(fid, words[1].text, seed, atom_type=opts["atom_type"], density=opts["density"],
                       volume_limit=opts["volume_limit"], ntry=ntry, x_sphere=x, radius=r, clump_type=clump_type,
                       mass=mass, moi=moi, use_density=use == "use_density", fflag=fflag, tflag=tflag,
                       bonded=bonded)
        except ValueError as exc:
            raise reader.error(str(exc), words[0]) from None

    # ---- what the distribution needs --------------------------------------------------
    @property
    def type(self) -> int:
        return self.atom_type - 1

    @property
    def nspheres(self) -> int:
        return int(self.shape.radius.shape[0])

    @property
    def max_radius(self) -> float:
        """The bounding-sphere radius (what insertion and the distribution's d use)."""
        return self.shape.r_bound

    @property
    def min_radius(self) -> float:
        return float(self.shape.radius.min())

    @property
    def max_sphere_radius(self) -> float:
        return float(self.shape.radius.max())

    def expected_volume(self) -> float:
        return self.shape.volume

    def expected_mass(self) -> float:
        return self.shape.mass

    def generate(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Bounding radius and density of n clumps (3.8 draws nothing for a clump)."""
        return np.full(n, self.shape.r_bound), np.full(n, self.shape.density)

    def get_state(self):
        return self.rng.get_state()

    def set_state(self, saved) -> None:
        self.rng.set_state(saved)

    def log_lines(self) -> list[str]:
        """The summary 3.8 writes to its log file once the template is set up."""
        s = self.shape
        rows = [s.moi[0, 0], s.moi[1, 0], s.moi[2, 0]], [s.moi[1, 0], s.moi[1, 1], s.moi[2, 1]], \
            [s.moi[2, 0], s.moi[2, 1], s.moi[2, 2]]
        three = "{:e}, {:e}, {:e}".format
        return [
            "Finished calculating properties of template",
            f"   mass = {s.mass:e}, radius of bounding sphere = {s.r_bound:e}, radius of equivalent sphere = "
            f"{s.r_equiv:e}",
            f"   center of mass = {0.0:e}, {0.0:e}, {0.0:e}",
            "   center of bounding sphere in body coords = " + three(*s.xcm_to_xbound),
            "   Principal moments of inertia_: " + three(*s.inertia),
            "     Eigenvector: " + three(*s.ex),
            "     Eigenvector: " + three(*s.ey),
            "     Eigenvector: " + three(*s.ez),
            *("     Inertia tensor: " + three(*row) for row in rows),
        ]


def _expect_count(reader: ArgReader, keyword: str, minimum: int, message: str) -> int:
    word: Word | None = reader.args[reader.pos] if reader.more() else None
    if word is None or word.text != keyword:
        raise reader.error(f"expecting argument '{keyword}'", word)
    reader.next(keyword)
    value_word = reader.args[reader.pos] if reader.more() else None
    value = reader.int_(keyword)
    if value < minimum:
        raise reader.error(message, value_word)
    return value


__all__ = ["ClumpShape", "MultisphereTemplate", "compute_shape", "read_clump_file", "sphere_volume"]
