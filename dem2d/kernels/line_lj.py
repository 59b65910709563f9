"""pair line/lj: rods as rows of LJ sub-particles (LAMMPS semantics).

A rod of length l and type t is cut into n = int(l / subsize[t]) + 1
sub-particles at offsets (-1/2 + (2m+1)/(2n)) l t_hat.  Two rods whose centres
are closer than ``cut`` interact through every sub-particle pair closer than
``cutsub`` (plain 12-6 LJ, no shift).  A point particle is one sub-particle;
two point particles interact within the pair cutoff ``cut`` instead (LAMMPS's
point-point branch), and a point feels no torque.

LAMMPS loops over all n_i x n_j sub-particle pairs of every rod pair within
the centre cutoff.  Here terms that cannot contribute are skipped, so the sum
has exactly the same terms as LAMMPS's:
- the neighbor list holds only rod pairs whose segments come within the
  sub-cutoff plus the skin (sub-particles lie on the segments; the skin check
  counts rotation), so most far pairs never reach this kernel;
- of the listed pairs, those whose segments were beyond the sub-cutoff at the
  build by more than the rods can have moved since are skipped;
- for long rods, the sub-particles of rod j that can lie within the sub-cutoff
  of one sub-particle of rod i form one index range along j, found from the
  projection onto j's axis (widened by one index each side for round-off).
The exact ``rsq < cutsubsq`` test then decides each remaining term.
"""

import math

import numpy as np
from numba import njit

from .geometry import axes
from .tally import tally_energy_virial, tally_vatom

PRUNE_MIN = 12   # sub-particles on rod j before the index-range search pays off


@njit(cache=True, error_model="numpy")
def subcounts(line, blen, atype, subsize, nall):
    """Sub-particles per rod and the index of each rod's first one.

    Lengths and types change only between neighbor builds, so the pair style
    recounts only then."""
    dnum = np.ones(nall, np.int64)
    dfirst = np.zeros(nall, np.int64)
    total = 0
    for i in range(nall):
        if line[i] >= 0:
            dnum[i] = int(blen[line[i]] / subsize[atype[i]]) + 1
        dfirst[i] = total
        total += dnum[i]
    return dnum, dfirst


def subparticles(line, blen, atype, subsize, nall):
    """(dnum, dfirst, ox, oy, sx, sy): counts and empty buffers for compute()."""
    dnum, dfirst = subcounts(line, blen, atype, subsize, nall)
    total = int(dnum.sum())
    return (dnum, dfirst) + tuple(np.empty(total) for _ in range(4))


@njit(cache=True, error_model="numpy", inline="always")
def sub_offset(m, n):
    """Where sub-particle m of a rod's n sits, in rod lengths from its centre."""
    return -0.5 + (2 * m + 1) / (2.0 * n)


@njit(cache=True, error_model="numpy", inline="always")
def place(x, line, blen, btheta, nall, dnum, dfirst, ox, oy, sx, sy, nsub):
    """Offsets (ox, oy) from the rod centre and positions (sx, sy) of every
    sub-particle, written into the pair style's buffers (``nsub``: the one
    count of every rod, a compile-time constant, or 0); the axes from
    geometry.axes, as the list path's place_scaled()."""
    ca, sa = axes(line, btheta, nall)
    for i in range(nall):
        k0 = dfirst[i]
        n = nsub if nsub else dnum[i]
        if line[i] >= 0:
            length = blen[line[i]]
            c = ca[i]
            s = sa[i]
            for m in range(n):
                delta = sub_offset(m, n)
                ox[k0 + m] = delta * length * c
                oy[k0 + m] = delta * length * s
        else:
            ox[k0] = 0.0
            oy[k0] = 0.0
        for m in range(n):
            sx[k0 + m] = x[i, 0] + ox[k0 + m]
            sy[k0 + m] = x[i, 1] + oy[k0 + m]


@njit(cache=True, error_model="numpy", inline="always")
def index_range(px, py, cj, sj, lj, nj, csq, csub):
    """(lo, hi): the sub-particles lo..hi-1 of rod j (axis (cj, sj), length
    lj, nj of them) that can lie within sqrt(csq) = csub of the point p
    (relative to j's centre), from p's projection onto j's axis, widened by
    one index each side for round-off; lo >= hi when none can."""
    h = -px * sj + py * cj
    if h * h >= csq * (1.0 + 1e-12) + 1e-300:
        return 0, 0
    along = px * cj + py * sj
    w = math.sqrt(max(csq - h * h, 0.0)) + 1e-9 * (csub + lj)
    mlo = int(math.floor(((along - w) / lj + 0.5) * nj - 0.5)) - 1
    mhi = int(math.ceil(((along + w) / lj + 0.5) * nj - 0.5)) + 1
    return max(mlo, 0), min(mhi + 1, nj)


def _make(nsub):
    """compute() for rods of ``nsub`` sub-particles each (0: any number)."""

    @njit(cache=True, error_model="numpy", fastmath={"reassoc", "contract", "nsz"})
    def compute(x, f, torque, line, blen, btheta, atype, nlocal, nall,
                neigh, firstneigh, numneigh, newton, cutsq, cutsubsq, epsilon, sigma,
                eflag, out, dnum, dfirst, ox, oy, sx, sy, segd2, skipsq, vatom):
        """Add forces/torques; out[0] = energy, out[1:4] = virial xx, yy, xy.

        Reassociation lets the compiler vectorise the sub-particle sums; results
        differ from LAMMPS's summation order only at round-off.  Division
        follows IEEE: anything but the term itself in the loop body (a zero
        check, a counter) costs 1.2-1.4x; two sub-particles at zero distance
        give a NaN force, which the run's finite-force check catches and
        ``zero_distance_terms`` explains.  The sub-particle forces of one row
        (one sub-particle of rod i) are summed before they enter the torque,
        and rod j's torque follows from rod i's: every term is central, so
        sum (o_b - o_a) x f = (x_i - x_j) x F.

        With newton off, a pair with a ghost adds force only to the owned rod and
        half its energy and virial (the other rank adds the other half).
        A list entry whose segments were farther apart at the build than
        ``skipsq`` (the sub-cutoff plus how far the rods may have moved since,
        squared) is skipped: it has no term within the sub-cutoff.
        """
        place(x, line, blen, btheta, nall, dnum, dfirst, ox, oy, sx, sy, nsub)
        out[:4] = 0.0
        for i in range(nlocal):
            ti = atype[i]
            i0 = dfirst[i]
            ni = nsub if nsub else dnum[i]
            for jj in range(firstneigh[i], firstneigh[i] + numneigh[i]):
                j = neigh[jj]
                tj = atype[j]
                if segd2[jj] > skipsq[ti, tj]:
                    continue
                dxc = x[i, 0] - x[j, 0]
                dyc = x[i, 1] - x[j, 1]
                if dxc * dxc + dyc * dyc >= cutsq[ti, tj]:
                    continue
                # two point particles: plain LJ within the pair cutoff (LAMMPS)
                point_j = line[j] < 0
                csq = cutsq[ti, tj] if line[i] < 0 and point_j else cutsubsq[ti, tj]
                j0 = dfirst[j]
                nj = nsub if nsub else dnum[j]
                sg = sigma[ti, tj]
                sig3 = sg * sg * sg
                term2 = 24.0 * epsilon[ti, tj] * sig3 * sig3
                term1 = 2.0 * term2 * sig3 * sig3
                e_pair = 0.0
                fxp = 0.0
                fyp = 0.0
                tqi = 0.0
                prune = not nsub and nj >= PRUNE_MIN
                if prune:
                    lj = blen[line[j]]
                    cj = math.cos(btheta[line[j]])
                    sj = math.sin(btheta[line[j]])
                    csub = math.sqrt(csq)
                for a in range(i0, i0 + ni):
                    xa = sx[a]
                    ya = sy[a]
                    blo = j0
                    bhi = j0 + nj
                    if prune:
                        mlo, mhi = index_range(xa - x[j, 0], ya - x[j, 1], cj, sj, lj,
                                               nj, csq, csub)
                        blo = j0 + mlo
                        bhi = j0 + mhi
                    fxa = 0.0
                    fya = 0.0
                    for b in range(blo, bhi):
                        delx = xa - sx[b]
                        dely = ya - sy[b]
                        rsq = delx * delx + dely * dely
                        if rsq < csq:
                            r2inv = 1.0 / rsq
                            r6inv = r2inv * r2inv * r2inv
                            fpair = r6inv * (term1 * r6inv - term2) * r2inv
                            if eflag:
                                e_pair += r6inv * (term1 / 12.0 * r6inv - term2 / 6.0)
                            fxa += delx * fpair
                            fya += dely * fpair
                    fxp += fxa
                    fyp += fya
                    tqi += ox[a] * fya - oy[a] * fxa
                tqj = 0.0 if point_j else tqi + dxc * fyp - dyc * fxp
                # tally.apply_pair written out, as in kernels/line_gran.py:
                # inlined here it kept a reference-count pair on f and torque
                # around every rod pair (15-18% of this kernel's time)
                f[i, 0] += fxp
                f[i, 1] += fyp
                torque[i] += tqi
                scale = 0.5
                if newton or j < nlocal:
                    f[j, 0] -= fxp
                    f[j, 1] -= fyp
                    torque[j] -= tqj
                    scale = 1.0
                if eflag:
                    tally_energy_virial(out, scale, e_pair, dxc, dyc, fxp, fyp)
                tally_vatom(vatom, i, j, dxc, dyc, fxp, fyp, newton, nlocal)

    return compute


compute = _make(0)
_SPECIAL = {}


def specialised(nsub):
    """The kernel for scenes whose rods all have ``nsub`` sub-particles: fixed
    trip counts let the compiler unroll the sub-particle loops (about 20%
    faster at 6 sub-particles).  Compiled on first use, cached per count."""
    if not 2 <= nsub < PRUNE_MIN:
        return compute
    if nsub not in _SPECIAL:
        _SPECIAL[nsub] = _make(nsub)
    return _SPECIAL[nsub]


@njit(cache=True, error_model="numpy")
def zero_distance_terms(x, atype, nlocal, neigh, firstneigh, numneigh, cutsq, dnum,
                        dfirst, sx, sy):
    """Number of sub-particle pairs at zero distance in listed rod pairs within
    the centre cutoff (positions as the last compute() placed them)."""
    n = 0
    for i in range(nlocal):
        for jj in range(firstneigh[i], firstneigh[i] + numneigh[i]):
            j = neigh[jj]
            dxc = x[i, 0] - x[j, 0]
            dyc = x[i, 1] - x[j, 1]
            if dxc * dxc + dyc * dyc >= cutsq[atype[i], atype[j]]:
                continue
            for a in range(dfirst[i], dfirst[i] + dnum[i]):
                for b in range(dfirst[j], dfirst[j] + dnum[j]):
                    if sx[a] == sx[b] and sy[a] == sy[b]:
                        n += 1
    return n
