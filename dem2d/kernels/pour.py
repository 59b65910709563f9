"""Overlap-free placement of poured rods (fix pour) on a cell grid."""

import math

from numba import njit

from .create_lines import free, insert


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
            if free(xc, yc, c, s, h, rad, x, theta, length, radius, head, nxt, glo,
                    csize, nc, wrap, prd, True):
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
