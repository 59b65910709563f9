"""Overlap-free placement of poured rods (fix pour) on a cell grid."""

import math

from numba import njit

from .create_lines import _cell, insert
from .geometry import segment_dist2


@njit(cache=True)
def _free(xc, yc, c, s, h, rad, x, theta, length, radius, head, nxt, glo, csize,
          nc, wrap, prd):
    """True when the stadium (centre, direction (c, s), half length h, radius
    rad) keeps at least the contact distance from every rod in the grid
    (minimum image in the ``wrap`` dimensions)."""
    ax = xc - h * c
    ay = yc - h * s
    bx = xc + h * c
    by = yc + h * s
    ix, iy = _cell(xc, yc, glo, csize, nc)
    for oy in range(-1, 2):
        jy = iy + oy
        if wrap[1]:
            jy %= nc[1]
        elif jy < 0 or jy >= nc[1]:
            continue
        for ox in range(-1, 2):
            jx = ix + ox
            if wrap[0]:
                jx %= nc[0]
            elif jx < 0 or jx >= nc[0]:
                continue
            j = head[jy * nc[0] + jx]
            while j >= 0:
                ddx = x[j, 0] - xc
                ddy = x[j, 1] - yc
                if wrap[0]:
                    ddx -= prd[0] * math.floor(ddx / prd[0] + 0.5)
                if wrap[1]:
                    ddy -= prd[1] * math.floor(ddy / prd[1] + 0.5)
                hj = 0.5 * length[j]
                rsum = rad + radius[j]
                reach = h + hj + rsum
                if ddx * ddx + ddy * ddy < reach * reach:
                    cj = math.cos(theta[j])
                    sj = math.sin(theta[j])
                    px = xc + ddx
                    py = yc + ddy
                    if segment_dist2(ax, ay, bx, by, px - hj * cj, py - hj * sj,
                                     px + hj * cj, py + hj * sj) <= rsum * rsum:
                        return False
                j = nxt[j]
    return True


@njit(cache=True)
def place(height, lens, k, pool, theta_fixed, use_fixed, rad, xlo, xhi, clip,
          x, theta, length, radius, nnear, head, nxt, glo, csize, nc, wrap, prd):
    """Place rods k, k+1, ... (centre height ``height[k]``, length ``lens[k]``),
    each tried at pool rows (u_x, u_theta) in order until one is free, as
    LAMMPS's fix pour retries a particle at the same height.  Accepted rods
    are appended to x/theta/length/radius at ``nnear`` and to the grid.

    The centre's x is uniform in [xlo, xhi); with ``clip`` it is uniform over
    the positions where the whole stadium lies in [xlo, xhi].  Returns
    (next rod to place, pool rows used, nnear): it stops when every rod is
    placed or the pool is used up.
    """
    a = 0
    while k < height.shape[0]:
        h = 0.5 * lens[k]
        yc = height[k]
        placed = False
        while a < pool.shape[0]:
            u = pool[a, 0]
            th = theta_fixed if use_fixed else math.pi - 2.0 * math.pi * pool[a, 1]
            a += 1
            c = math.cos(th)
            s = math.sin(th)
            if clip:
                ext = abs(c) * h + rad
                span = xhi - xlo - 2.0 * ext
                if span < 0.0:
                    continue
                xc = xlo + ext + u * span
            else:
                xc = xlo + u * (xhi - xlo)
            if _free(xc, yc, c, s, h, rad, x, theta, length, radius, head, nxt, glo,
                     csize, nc, wrap, prd):
                x[nnear, 0] = xc
                x[nnear, 1] = yc
                theta[nnear] = th
                length[nnear] = lens[k]
                radius[nnear] = rad
                insert(nnear, x, head, nxt, glo, csize, nc)
                nnear += 1
                placed = True
                break
        if not placed:
            break
        k += 1
    return k, a, nnear
