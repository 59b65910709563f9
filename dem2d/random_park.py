"""LAMMPS's Park–Miller generator (RanPark), whole streams at once in NumPy.

RanPark is the minimal standard generator s -> 16807 s mod (2^31 - 1) (LAMMPS
computes it with Schrage's trick, which gives exactly that product modulo
2^31 - 1); ``uniform()`` returns s / (2^31 - 1) after each step.  So the k-th
draw from seed s0 is s0 * 16807^k mod (2^31 - 1), and a whole stream, or one
stream per atom, is a vector of modular products: no per-draw loop.  The
Gaussian is LAMMPS's polar Box–Muller: pairs of draws (v1, v2) = 2u - 1 are
kept when 0 < v1^2 + v2^2 < 1 and give v2 f, then v1 f, with
f = sqrt(-2 ln r^2 / r^2).  ``geom_seeds`` is RanPark::reset(seed, coord): the
Jenkins one-at-a-time hash of the seed's and the coordinates' bytes (as signed
chars), 27 bits kept, then 5 warm-up draws.
"""

import numpy as np

from .errors import DemError

IA = 16807
IM = 2147483647
AM = 1.0 / IM
MASK32 = 0xFFFFFFFF
GEOM_WARMUP = 5


def check_seed(seed):
    if not 0 < seed < IM:
        raise DemError("Invalid seed for Park random # generator")


def _powers(k0, count):
    """IA^k mod IM for k = k0 .. k0 + count - 1 (products stay below 2^62)."""
    p = np.empty(count, np.int64)
    if count == 0:
        return p
    p[0] = pow(IA, k0, IM)
    n = 1
    while n < count:
        m = min(n, count - n)
        p[n:n + m] = p[:m] * pow(IA, n, IM) % IM
        n += m
    return p


def uniforms(seeds, k0, count):
    """Draws k0 .. k0 + count - 1 (the first draw is k = 1) from each seed:
    shape (len(seeds), count), or (count,) for one integer seed."""
    s = np.asarray(seeds, np.int64)
    state = s[..., None] * _powers(k0, count) % IM
    return state.astype(np.float64) * AM


def gaussians(seed, k0, count):
    """``count`` successive RanPark::gaussian() values, the first pair of
    uniforms being draws k0, k0 + 1."""
    npairs = count // 2 + 16
    while True:
        u = uniforms(seed, k0, 2 * npairs)
        v1 = 2.0 * u[0::2] - 1.0
        v2 = 2.0 * u[1::2] - 1.0
        rsq = v1 * v1 + v2 * v2
        ok = (rsq < 1.0) & (rsq != 0.0)
        if 2 * int(ok.sum()) >= count:
            break
        npairs *= 2
    rsq = rsq[ok]
    fac = np.sqrt(-2.0 * np.log(rsq) / rsq)
    return np.stack([v2[ok] * fac, v1[ok] * fac], axis=1).ravel()[:count]


def gaussians_per_seed(seeds, k0, count):
    """``count`` gaussian() values for each seed (shape (n, count))."""
    seeds = np.asarray(seeds, np.int64)
    out = np.empty((len(seeds), count))
    need = (count + 1) // 2                 # accepted pairs per seed
    todo = np.arange(len(seeds))
    npairs = need + 8
    while len(todo):
        u = uniforms(seeds[todo], k0, 2 * npairs)
        v1 = 2.0 * u[:, 0::2] - 1.0
        v2 = 2.0 * u[:, 1::2] - 1.0
        rsq = v1 * v1 + v2 * v2
        ok = (rsq < 1.0) & (rsq != 0.0)
        q = np.where(ok, rsq, 0.5)
        fac = np.sqrt(-2.0 * np.log(q) / q)
        vals = np.stack([v2 * fac, v1 * fac], axis=2)     # (n, npairs, 2)
        done = ok.sum(axis=1) >= need
        first = np.argsort(~ok, axis=1, kind="stable")[:, :need]  # accepted, in order
        rows = np.flatnonzero(done)
        picked = vals[rows[:, None], first[rows]].reshape(len(rows), 2 * need)
        out[todo[rows]] = picked[:, :count]
        todo = todo[~done]
        npairs *= 2
    return out


def geom_seeds(seed, coords):
    """RanPark::reset(seed, coord) state for each row of ``coords`` (n, 3)
    float64, before its warm-up draws."""
    coords = np.ascontiguousarray(coords, np.float64)
    n = len(coords)
    head = np.frombuffer(np.array([seed], "<i4").tobytes(), np.int8)
    body = coords.astype("<f8").view(np.int8).reshape(n, 24)
    data = np.concatenate([np.broadcast_to(head, (n, 4)), body], axis=1).astype(np.int64)
    h = np.zeros(n, np.int64)
    for k in range(data.shape[1]):          # 28 bytes, vectorised over atoms
        h = (h + data[:, k]) & MASK32
        h = (h + (h << 10)) & MASK32
        h ^= h >> 6
    h = (h + (h << 3)) & MASK32
    h ^= h >> 11
    h = (h + (h << 15)) & MASK32
    h &= 0x7FFFFFF
    h[h == 0] = 1
    return h


class RanPark:
    """One scalar stream, as LAMMPS's ``RanPark`` object (for the commands that
    draw number by number: ``create_atoms random``, ``set type/fraction``,
    ``displace_atoms random``)."""

    def __init__(self, seed):
        check_seed(seed)
        self.seed = int(seed)

    def uniform(self):
        self.seed = self.seed * IA % IM       # Schrage's product, exactly
        return AM * self.seed

    def reset(self, ibase, coord):
        """Seed from the caller's seed and a point (x, y, z), then 5 warm-up draws."""
        self.seed = int(geom_seeds(ibase, [coord])[0])
        for _ in range(GEOM_WARMUP):
            self.uniform()
