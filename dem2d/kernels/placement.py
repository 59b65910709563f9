"""Overlap-free placement of rods on a cell grid: random sequential addition
(create_lines) and poured rods (fix pour) share the grid and the overlap test."""

import math

from numba import njit

from .geometry import segment_dist2


@njit(cache=True)
def _cell(x, y, glo, csize, nc):
    cx = int(math.floor((x - glo[0]) / csize[0]))
    cy = int(math.floor((y - glo[1]) / csize[1]))
    return min(max(cx, 0), nc[0] - 1), min(max(cy, 0), nc[1] - 1)


@njit(cache=True)
def insert(k, x, head, nxt, glo, csize, nc):
    cx, cy = _cell(x[k, 0], x[k, 1], glo, csize, nc)
    c = cy * nc[0] + cx
    nxt[k] = head[c]
    head[c] = k


@njit(cache=True)
def insert_many(x, count, head, nxt, glo, csize, nc):
    """Put rods 0..count-1 into the grid, each cell's list in ascending order."""
    for k in range(count - 1, -1, -1):
        insert(k, x, head, nxt, glo, csize, nc)


@njit(cache=True)
def free(xc, yc, c, s, h, rad, x, theta, length, radius, head, nxt, glo, csize,
         nc, wrap, prd, touching):
    """True when the stadium (centre, direction (c, s), half length h, radius
    rad) keeps the contact distance rad + radius[j] from every rod j in the
    grid (minimum image in the ``wrap`` dimensions); with ``touching``, a
    segment exactly at that distance counts as overlapping (LAMMPS's fix pour)."""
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
                    d2 = segment_dist2(ax, ay, bx, by, px - hj * cj, py - hj * sj,
                                       px + hj * cj, py + hj * sj)
                    if d2 < rsum * rsum or (touching and d2 == rsum * rsum):
                        return False
                j = nxt[j]
    return True


@njit(cache=True)
def place(cand, nwant, x, theta, length, radius, nacc, head, nxt, glo, csize, nc,
          wrap, prd, dmin, inside_lo, inside_hi, check_inside):
    """Try candidates (rows x, y, theta, length) in order; accepted rods are
    appended to x/theta/length from index ``nacc`` and to the grid.

    A candidate is kept when its segment is at least ``dmin`` from every rod
    already kept (periodic minimum image in ``wrap`` dimensions; ``radius``
    holds dmin/2 for every rod) and, in
    dimensions with ``check_inside``, its segment lies within
    [inside_lo + dmin/2, inside_hi - dmin/2].  Returns (nacc, candidates used).
    """
    half_d = 0.5 * dmin
    used = 0
    for k in range(cand.shape[0]):
        if nacc >= nwant:
            break
        used += 1
        xc = cand[k, 0]
        yc = cand[k, 1]
        c = math.cos(cand[k, 2])
        s = math.sin(cand[k, 2])
        h = 0.5 * cand[k, 3]
        ok = True
        for d in range(2):
            if check_inside[d]:
                centre = xc if d == 0 else yc
                ext = abs(c if d == 0 else s) * h + half_d
                if centre - ext < inside_lo[d] or centre + ext > inside_hi[d]:
                    ok = False
        if not ok:
            continue
        if not free(xc, yc, c, s, h, half_d, x, theta, length, radius, head, nxt,
                    glo, csize, nc, wrap, prd, False):
            continue
        x[nacc, 0] = xc
        x[nacc, 1] = yc
        theta[nacc] = cand[k, 2]
        length[nacc] = cand[k, 3]
        insert(nacc, x, head, nxt, glo, csize, nc)
        nacc += 1
    return nacc, used


@njit(cache=True)
def pour_place(height, lens, k, pool, theta_fixed, use_fixed, rad, xlo, xhi, clip,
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
