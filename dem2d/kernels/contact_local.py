"""Per-contact rows of the granular rod pair styles (compute contact/local).

One row per touching rod pair, from the same terms and force law as the pair
kernel (kernels/line_gran.py: vertex-segment terms minus vertex-vertex terms,
gran_contact.elastic and gran_contact.dissipative), evaluated from the current
state without advancing the friction history.  Columns are the ``COLUMNS``
names; the Python side picks the keywords a compute asked for.  The laws are
inlined from gran_contact.py: a change there needs a change here to renew the
Numba cache.
"""

import math

import numpy as np
from numba import njit

from .gran_contact import KN, XMU, ZETA, dissipative, elastic
from .line_gran import (DEEP, _crossing, _ends, collision_stiffness, contact_motion,
                        pair_constants, term_weight, vertex_segment, vertex_segments,
                        vertex_vertex)

COLUMNS = ("id1", "id2", "type1", "type2", "x", "y", "nx", "ny", "fn", "ft", "fx",
           "fy", "overlap", "slide", "power", "energy", "x1", "y1", "x2", "y2")
NCOL = len(COLUMNS)
SLIDE_TOL = 1e-10     # |f_t| this close to the Coulomb limit counts as sliding


@njit(cache=True, error_model="numpy")
def contacts(x, v, omega, ends, atype, rmass, tag, mask, groupbit, nlocal, neigh,
             firstneigh, numneigh, newton, rad, model, coef, history, hdisp, hact,
             out):
    """Fill ``out`` (>= one row per list entry, NCOL columns); return the row count.

    A pair is listed once here when it belongs to this rank (the owner of its
    smaller-tag rod; with newton off the copy kept by the other rank of an
    owned-ghost pair is skipped), both rods are in the group, and at least one
    vertex-segment term touches.  Rod 1 is the owned rod i, rod 2 the listed
    image j (the one nearest rod 1); n points from rod 2 to rod 1 and every
    force is the force on rod 1.
    """
    kn = coef[KN]
    xmu = coef[XMU]
    dashpot = coef.copy()
    dashpot[4] = np.inf          # no Coulomb cap
    a = np.empty((2, 2))
    b = np.empty((2, 2))
    phivv = np.empty((2, 2))
    geo = np.empty((4, 6))
    m = 0
    for i in range(nlocal):
        if not (mask[i] & groupbit):
            continue
        _ends(ends, i, a)
        xi = x[i, 0]
        yi = x[i, 1]
        ri = rad[atype[i]]
        mi = rmass[i]
        for jj in range(firstneigh[i], firstneigh[i] + numneigh[i]):
            j = neigh[jj]
            if not (mask[j] & groupbit):
                continue
            if j >= nlocal and not newton:
                # newton off lists owned-ghost pairs on both ranks
                if tag[j] < tag[i] or (tag[j] == tag[i] and (
                        x[j, 1] < yi or (x[j, 1] == yi and x[j, 0] < xi))):
                    continue
            rj = rad[atype[j]]
            rsum = ri + rj
            xj = x[j, 0]
            yj = x[j, 1]
            reach = rsum + ends[i, 4] + ends[j, 4]
            if (xi - xj) ** 2 + (yi - yj) ** 2 >= reach * reach:
                continue
            _ends(ends, j, b)
            crossed = _crossing(a, b)
            rsq, meff, sqrt_reff = pair_constants(ri, rj, mi, rmass[j])
            fxp = 0.0
            fyp = 0.0
            energy = 0.0
            for p in range(2):
                for q in range(2):
                    phivv[p, q] = 0.0
                    if crossed:
                        continue
                    touch, crossed, phi, fx, fy = vertex_vertex(a, b, p, q, rsum, rsq,
                                                                model, kn, sqrt_reff)
                    if not touch:
                        continue
                    phivv[p, q] = phi
                    energy -= phi
                    fxp += fx
                    fyp += fy
            vertex_segments(a, b, phivv, geo)
            ksum = 0.0
            mcol = meff
            if coef[ZETA] != 0.0 and not crossed:
                ksum, mcol = collision_stiffness(geo, rsum, rsq, model, kn, sqrt_reff,
                                                 ri, mi, rmass[j], ends[i, 4], ends[j, 4],
                                                 xi, yi, xj, yj)
            nterm = 0
            wsum = 0.0
            cxs = 0.0
            cys = 0.0
            nxs = 0.0
            nys = 0.0
            overlap = 0.0
            slide = 0.0
            power = 0.0
            for k in range(4):
                if crossed:
                    break
                pix, piy, dx, dy, d2, vvsum = vertex_segment(geo, k)
                if d2 >= rsq:
                    continue
                if d2 < DEEP * DEEP * rsq:
                    crossed = True
                    break
                d = math.sqrt(d2)
                delta = rsum - d
                nx = dx / d
                ny = dy / d
                phi, fel, poly = elastic(delta, model, kn, sqrt_reff)
                energy += phi
                w = term_weight(vvsum, phi)
                cx, cy, vrx, vry = contact_motion(pix, piy, nx, ny, ri, delta, v, omega,
                                                  i, j, xi, yi, xj, yj)
                h = 4 * jj + k
                sx = 0.0
                sy = 0.0
                if history and hact[h]:
                    sx = hdisp[h, 0]
                    sy = hdisp[h, 1]
                mrest = mcol * fel / (delta * ksum) if ksum > 0.0 else meff
                fdamp, ftx, fty, _, _ = dissipative(fel, poly, nx, ny, vrx, vry, vrx,
                                                    vry, meff, mrest, coef, history, sx,
                                                    sy, False, 0.0)
                fn = fel + w * fdamp
                fxp += fn * nx + w * ftx
                fyp += fn * ny + w * fty
                # dissipation: normal damping, then the tangential force
                vn = vrx * nx + vry * ny
                vtx = vrx - vn * nx
                vty = vry - vn * ny
                vt2 = vtx * vtx + vty * vty
                fs = math.sqrt(ftx * ftx + fty * fty)
                fmax = xmu * abs(fel + fdamp)
                loaded = vt2 > 0.0 or sx != 0.0 or sy != 0.0
                sliding = loaded and fs >= (1.0 - SLIDE_TOL) * fmax
                pt = -(ftx * vtx + fty * vty)
                if history and not sliding:
                    # a sticking spring stores its share: only the dashpot
                    # (the force with the spring relaxed, uncapped) dissipates
                    _, fvx, fvy, _, _ = dissipative(fel, poly, nx, ny, vrx, vry, vrx,
                                                    vry, meff, mrest, dashpot, history,
                                                    0.0, 0.0, False, 0.0)
                    pt = -(fvx * vtx + fvy * vty)
                power += w * (max(pt, 0.0) - fdamp * vn)
                if sliding:
                    slide = 1.0
                nterm += 1
                wsum += fel
                cxs += fel * cx
                cys += fel * cy
                nxs += fel * nx
                nys += fel * ny
                if delta > overlap:
                    overlap = delta
            if crossed or nterm == 0:
                continue
            nlen = math.sqrt(nxs * nxs + nys * nys)
            nx = nxs / nlen
            ny = nys / nlen
            row = out[m]
            row[0] = tag[i]
            row[1] = tag[j]
            row[2] = atype[i]
            row[3] = atype[j]
            row[4] = cxs / wsum
            row[5] = cys / wsum
            row[6] = nx
            row[7] = ny
            row[8] = fxp * nx + fyp * ny
            row[9] = fyp * nx - fxp * ny
            row[10] = fxp
            row[11] = fyp
            row[12] = overlap
            row[13] = slide
            row[14] = power
            row[15] = energy
            row[16] = xi
            row[17] = yi
            row[18] = xj
            row[19] = yj
            m += 1
    return m
