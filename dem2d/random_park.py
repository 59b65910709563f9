"""Park–Miller minimal-standard generator, as LAMMPS's ``RanPark``.

LAMMPS seeds its geometric commands (``create_atoms random``, ``set
type/fraction``, ``displace_atoms random`` ...) with this generator, so dem2d
reproduces its positions only by drawing the very same numbers.  ``reset``
with a coordinate hashes (seed, x, y, z) as LAMMPS does (Jenkins
one-at-a-time over the bytes, each byte read as a signed char), which makes a
per-atom draw independent of which rank owns the atom.
"""

import struct

from .errors import DemError

IA = 16807
IM = 2147483647
AM = 1.0 / IM
IQ = 127773
IR = 2836
MASK32 = 0xFFFFFFFF


class RanPark:
    def __init__(self, seed):
        if seed <= 0:
            raise DemError("Invalid seed for Park random # generator")
        self.seed = int(seed)

    def uniform(self):
        k = self.seed // IQ
        seed = IA * (self.seed - k * IQ) - IR * k
        if seed < 0:
            seed += IM
        self.seed = seed
        return AM * seed

    def reset(self, ibase, coord):
        """Seed from the caller's seed and a point (x, y, z), then warm up 5 draws."""
        data = struct.pack("<i", int(ibase)) + struct.pack("<3d", *coord)
        h = 0
        for byte in data:
            signed = byte - 256 if byte > 127 else byte
            h = (h + signed) & MASK32
            h = (h + (h << 10)) & MASK32
            h ^= h >> 6
        h = (h + (h << 3)) & MASK32
        h ^= h >> 11
        h = (h + (h << 15)) & MASK32
        self.seed = (h & 0x7FFFFFF) or 1
        for _ in range(5):
            self.uniform()
