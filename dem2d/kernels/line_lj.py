"""pair line/lj: rods as rows of LJ sub-particles (LAMMPS semantics).

A rod of length l and type t is cut into n = int(l / subsize[t]) + 1
sub-particles at offsets (-1/2 + (2m+1)/(2n)) l t_hat.  Two rods whose centres
are closer than ``cut`` interact through every sub-particle pair closer than
``cutsub`` (plain 12-6 LJ, no shift).  A point particle is one sub-particle.

LAMMPS loops over all n_i x n_j sub-particle pairs.  Here, for each
sub-particle of rod i, the sub-particles of rod j that can lie within the
sub-cutoff form one contiguous index range along j, found from the projection
onto j's axis (widened by one index each side for round-off); the same
``rsq < cutsubsq`` test then decides, so the sum has exactly the same terms.
"""

import math

import numpy as np
from numba import njit


@njit(cache=True)
def discretize(line, blen, btheta, atype, subsize, nall):
    """Sub-particle offsets of every rod: (dnum, dfirst, dx, dy)."""
    dnum = np.zeros(nall, np.int64)
    dfirst = np.zeros(nall, np.int64)
    total = 0
    for i in range(nall):
        if line[i] >= 0:
            dnum[i] = int(blen[line[i]] / subsize[atype[i]]) + 1
        else:
            dnum[i] = 1
        dfirst[i] = total
        total += dnum[i]
    dx = np.zeros(total)
    dy = np.zeros(total)
    for i in range(nall):
        if line[i] < 0:
            continue
        length = blen[line[i]]
        theta = btheta[line[i]]
        n = dnum[i]
        c = math.cos(theta)
        s = math.sin(theta)
        for m in range(n):
            delta = -0.5 + (2 * m + 1) / (2.0 * n)
            dx[dfirst[i] + m] = delta * length * c
            dy[dfirst[i] + m] = delta * length * s
    return dnum, dfirst, dx, dy


@njit(cache=True)
def compute(x, f, torque, line, blen, btheta, atype, nlocal, nall,
            neigh, firstneigh, numneigh, newton, cutsq, cutsubsq, epsilon, sigma,
            subsize, eflag, out):
    """Add forces/torques; out[0] = energy, out[1:4] = virial xx, yy, xy."""
    dnum, dfirst, ddx, ddy = discretize(line, blen, btheta, atype, subsize, nall)
    evdwl = 0.0
    vxx = 0.0
    vyy = 0.0
    vxy = 0.0
    for i in range(nlocal):
        xi0 = x[i, 0]
        yi0 = x[i, 1]
        ti = atype[i]
        for jj in range(firstneigh[i], firstneigh[i] + numneigh[i]):
            j = neigh[jj]
            tj = atype[j]
            dxc = xi0 - x[j, 0]
            dyc = yi0 - x[j, 1]
            if dxc * dxc + dyc * dyc >= cutsq[ti, tj]:
                continue
            sig3 = sigma[ti, tj] ** 3
            term2 = 24.0 * epsilon[ti, tj] * sig3 * sig3
            term1 = 2.0 * term2 * sig3 * sig3
            csq = cutsubsq[ti, tj]
            csub = math.sqrt(csq)
            nj = dnum[j]
            jfirst = dfirst[j]
            isl_j = line[j] >= 0
            if isl_j:
                lj = blen[line[j]]
                cj = math.cos(btheta[line[j]])
                sj = math.sin(btheta[line[j]])
            else:
                lj = 0.0
                cj = 1.0
                sj = 0.0
            e_pair = 0.0
            fxp = 0.0
            fyp = 0.0
            tqi = 0.0
            tqj = 0.0
            if line[i] < 0 and not isl_j:
                # point/point: one LJ term at the centre distance, centre cutoff
                rsq = dxc * dxc + dyc * dyc
                r2inv = 1.0 / rsq
                r6inv = r2inv * r2inv * r2inv
                fpair = r6inv * (term1 * r6inv - term2) * r2inv
                if eflag:
                    e_pair += r6inv * (term1 / 12.0 * r6inv - term2 / 6.0)
                fxp = dxc * fpair
                fyp = dyc * fpair
            else:
                for ni in range(dnum[i]):
                    if line[i] >= 0:
                        dxi = ddx[dfirst[i] + ni]
                        dyi = ddy[dfirst[i] + ni]
                    else:
                        dxi = 0.0
                        dyi = 0.0
                    xi = xi0 + dxi
                    yi = yi0 + dyi
                    mlo = 0
                    mhi = nj - 1
                    if isl_j and nj > 2:
                        # candidate range on j from the projection onto its axis
                        px = xi - x[j, 0]
                        py = yi - x[j, 1]
                        a = px * cj + py * sj
                        h = -px * sj + py * cj
                        if h * h >= csq * (1.0 + 1e-12) + 1e-300:
                            continue
                        w = math.sqrt(max(csq - h * h, 0.0)) + 1e-9 * (csub + lj)
                        mlo = max(int(math.floor(((a - w) / lj + 0.5) * nj - 0.5)) - 1, 0)
                        mhi = min(int(math.ceil(((a + w) / lj + 0.5) * nj - 0.5)) + 1, nj - 1)
                    for m in range(mlo, mhi + 1):
                        if isl_j:
                            dxj = ddx[jfirst + m]
                            dyj = ddy[jfirst + m]
                        else:
                            dxj = 0.0
                            dyj = 0.0
                        delx = xi - (x[j, 0] + dxj)
                        dely = yi - (x[j, 1] + dyj)
                        rsq = delx * delx + dely * dely
                        if rsq >= csq:
                            continue
                        r2inv = 1.0 / rsq
                        r6inv = r2inv * r2inv * r2inv
                        fpair = r6inv * (term1 * r6inv - term2) * r2inv
                        if eflag:
                            e_pair += r6inv * (term1 / 12.0 * r6inv - term2 / 6.0)
                        fx = delx * fpair
                        fy = dely * fpair
                        fxp += fx
                        fyp += fy
                        tqi += dxi * fy - dyi * fx
                        tqj += dxj * fy - dyj * fx
            f[i, 0] += fxp
            f[i, 1] += fyp
            torque[i] += tqi
            scale = 1.0
            if newton or j < nlocal:
                f[j, 0] -= fxp
                f[j, 1] -= fyp
                torque[j] -= tqj
            else:
                scale = 0.5
            if eflag:
                evdwl += scale * e_pair
                vxx += scale * dxc * fxp
                vyy += scale * dyc * fyp
                vxy += scale * dxc * fyp
    out[0] = evdwl
    out[1] = vxx
    out[2] = vyy
    out[3] = vxy
