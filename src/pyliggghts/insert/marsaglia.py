"""Marsaglia's subtract-with-borrow generator with Zaman's lagged correction (LAMMPS's
RanMars), as `delete_atoms porosity` draws from it, and the coordinate-hashed Park–Miller
seed of `displace_atoms random` (RanPark::reset(seed, x)).

The generator: a 97-entry lag table filled from the seed by two small congruential
sequences (24 bits each), u = u[i97] − u[j97] (mod 1), then minus the running carry c
(mod 1). The constructor draws one value that is thrown away.
"""

from __future__ import annotations

import struct


class Marsaglia:
    __slots__ = ("u", "i97", "j97", "c", "cd", "cm")

    def __init__(self, seed: int) -> None:
        if seed <= 0 or seed > 900000000:
            raise ValueError(f"Invalid seed for Marsaglia random # generator ({seed})")
        ij = (seed - 1) // 30082
        kl = (seed - 1) - 30082 * ij
        i = (ij // 177) % 177 + 2
        j = ij % 177 + 2
        k = (kl // 169) % 178 + 1
        l = kl % 169
        self.u = [0.0] * 98
        for ii in range(1, 98):
            s, t = 0.0, 0.5
            for _ in range(24):
                m = ((i * j) % 179) * k % 179
                i, j, k = j, k, m
                l = (53 * l + 1) % 169
                if (l * m) % 64 >= 32:
                    s = s + t
                t = 0.5 * t
            self.u[ii] = s
        self.c = 362436.0 / 16777216.0
        self.cd = 7654321.0 / 16777216.0
        self.cm = 16777213.0 / 16777216.0
        self.i97, self.j97 = 97, 33
        self.uniform()

    def uniform(self) -> float:
        u = self.u
        uni = u[self.i97] - u[self.j97]
        if uni < 0.0:
            uni += 1.0
        u[self.i97] = uni
        self.i97 = 97 if self.i97 == 1 else self.i97 - 1
        self.j97 = 97 if self.j97 == 1 else self.j97 - 1
        self.c -= self.cd
        if self.c < 0.0:
            self.c += self.cm
        uni -= self.c
        if uni < 0.0:
            uni += 1.0
        return uni


def _mix(h: int, byte: int) -> int:
    """One step of the one-at-a-time hash over a signed char (as x86 C sees `char`)."""
    h = (h + (byte - 256 if byte > 127 else byte)) & 0xFFFFFFFF
    h = (h + (h << 10)) & 0xFFFFFFFF
    return h ^ (h >> 6)


def coordinate_seed(base: int, coord) -> int:
    """The Park–Miller state after RanPark::reset(base, coord): a one-at-a-time hash of the
    int's and the three doubles' bytes, 27 bits kept (0 becomes 1); the caller then draws the
    five warm-up values."""
    h = 0
    for byte in struct.pack("<i", base) + struct.pack("<3d", *(float(c) for c in coord)):
        h = _mix(h, byte)
    h = (h + (h << 3)) & 0xFFFFFFFF
    h ^= h >> 11
    h = (h + (h << 15)) & 0xFFFFFFFF
    seed = h & 0x7FFFFFF
    return seed or 1
