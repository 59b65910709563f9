"""Granular region walls against rods (stadiums): fix wall/gran/region.

A region wall is a list of primitive surfaces (dem2d/region_shapes.py), one
row each of ``terms``: [kind, ax, ay, bx, by, R, vx, vy, w, px, py]:
  kind 0, half-plane through a with unit normal b toward the rods: the signed
    distance along a rod is linear, so its minimum is at an end: each end
    disc is a contact (both for a rod lying flat, as fix wall/gran);
  kind 1, the inside of the circle of centre a, radius R: the distance
    R - |p - a| is concave along the rod, its minima are the ends: each end
    disc is a contact (a rod lying flat along the wall touches at both);
  kind 2, the outside of that circle: |p - a| - R is convex along the rod,
    one contact at the rod's point closest to a (an end or a side point),
    which moves continuously;
  kinds 3 and 4, a convex polygon obstacle (rods outside): edges a-b
    (kind 3) and corners a (kind 4, R = the number of edges meeting there).
    As pair line/gran for two rods, the energy is
      U = sum_ends sum_edges phi(end-edge) + sum_corners phi(corner-rod)
          - sum_ends sum_corners R phi(end-corner),
    so an end beyond a corner counts once (against the corner), a rod
    lying across a corner touches it with its side, and U is continuous as
    a contact passes from an edge to a corner.  Damping and friction act on
    the positive terms, an end-edge term weighted by 1 - (its end's
    end-corner energy) / (its end's end-edge energy), clipped to [0, 1].
Each contact's overlap is exact for the stadium and continuous in the
configuration.  The surface moves with velocity (vx, vy) + w z x (c - p)
at the contact point c (middle of the overlap): it enters the relative
velocity, so damping and friction see a moving or turning wall.  Force law:
gran_contact, as kernels/wall_gran.py (m_eff = rod mass, Hertz R_eff = the
rod's half-thickness).

hist[i, 4 t + 2 end + c]: tangential displacement c of end (0, 1) on term t
(kind 2 uses end 0), zero when not touching.
"""

import math

from numba import njit

from .gran_contact import KN, dissipative, elastic

HALFPLANE, CIRCLE_IN, CIRCLE_OUT, EDGE, CORNER = 0, 1, 2, 3, 4


@njit(cache=True, error_model="numpy", inline="always")
def _closest(px, py, ax, ay, bx, by):
    """Closest point to P on the segment a-b."""
    ex = bx - ax
    ey = by - ay
    ll = ex * ex + ey * ey
    u = 0.0
    if ll > 0.0:
        u = min(max(((px - ax) * ex + (py - ay) * ey) / ll, 0.0), 1.0)
    return ax + u * ex, ay + u * ey


@njit(cache=True, error_model="numpy", inline="always")
def _end(x, i, c, s, end):
    if end == 0:
        return x[i, 0] - c, x[i, 1] - s
    return x[i, 0] + c, x[i, 1] + s


@njit(cache=True, error_model="numpy", inline="always")
def _phi(px, py, qx, qy, r, model, kn, sqrt_reff):
    """Elastic energy of the central term between rod point p and wall point q."""
    d = math.sqrt((px - qx) ** 2 + (py - qy) ** 2)
    if d >= r:
        return 0.0
    return elastic(r - d, model, kn, sqrt_reff)[0]


@njit(cache=True, error_model="numpy", inline="always")
def _far(x, i, terms, t, h, r):
    """The rod's centre is farther than h + r from term t: no contact."""
    kind = int(terms[t, 0])
    if kind == HALFPLANE:
        gap = (x[i, 0] - terms[t, 1]) * terms[t, 3] + (x[i, 1] - terms[t, 2]) * terms[t, 4]
    elif kind == EDGE:
        qx, qy = _closest(x[i, 0], x[i, 1], terms[t, 1], terms[t, 2], terms[t, 3], terms[t, 4])
        gap = math.sqrt((x[i, 0] - qx) ** 2 + (x[i, 1] - qy) ** 2)
    else:
        gap = math.sqrt((x[i, 0] - terms[t, 1]) ** 2 + (x[i, 1] - terms[t, 2]) ** 2)
        if kind == CIRCLE_IN:
            gap = terms[t, 5] - gap
        elif kind == CIRCLE_OUT:
            gap -= terms[t, 5]
    return gap > h + r


@njit(cache=True, error_model="numpy", inline="always")
def _touch(i, ex, ey, nx, ny, delta, wel, wdis, terms, t, x, v, omega, f, torque, rmass,
           r, model, coef, history, update, dt, hist, k, ref, fw, sqrt_reff):
    """One contact of rod i at its point e (normal n from the wall to the rod,
    overlap delta > 0), elastic force times wel, damping and friction times
    wdis; returns the elastic energy times wel."""
    phi, fel, poly = elastic(delta, model, coef[KN], sqrt_reff)
    cx = ex - nx * (r - 0.5 * delta)
    cy = ey - ny * (r - 0.5 * delta)
    fx = wel * fel * nx
    fy = wel * fel * ny
    if wdis > 0.0:
        wv = terms[t, 8]
        vrx = v[i, 0] - omega[i] * (cy - x[i, 1]) - (terms[t, 6] - wv * (cy - terms[t, 10]))
        vry = v[i, 1] + omega[i] * (cx - x[i, 0]) - (terms[t, 7] + wv * (cx - terms[t, 9]))
        sx = 0.0
        sy = 0.0
        if history:
            sx = hist[i, k]
            sy = hist[i, k + 1]
        fdamp, ftx, fty, sx, sy = dissipative(fel, poly, nx, ny, vrx, vry, vrx, vry,
                                              rmass[i], rmass[i], coef, history, sx, sy,
                                              update, dt)
        if history:
            hist[i, k] = sx
            hist[i, k + 1] = sy
        fx += wdis * (fdamp * nx + ftx)
        fy += wdis * (fdamp * ny + fty)
    elif history and wel > 0.0:
        hist[i, k] = 0.0
        hist[i, k + 1] = 0.0
    f[i, 0] += fx
    f[i, 1] += fy
    torque[i] += (cx - x[i, 0]) * fy - (cy - x[i, 1]) * fx
    fw[0] -= fx
    fw[1] -= fy
    fw[2] -= (cx - ref[0]) * fy - (cy - ref[1]) * fx
    return wel * phi


@njit(cache=True, error_model="numpy")
def compute(x, v, omega, f, torque, line, blen, btheta, atype, rmass, mask,
            groupbit, nlocal, rad, terms, ref, model, coef, history, update, dt,
            hist, fw):
    """Add region-wall forces to the group's rods.

    fw = [fx, fy, tz]: force and torque (about ref) of the rods on the wall.
    Returns (elastic energy, index of the first rod with an end disc centre
    (or side point) past the surface, or -1).
    """
    kn = coef[KN]
    fw[0] = 0.0
    fw[1] = 0.0
    fw[2] = 0.0
    energy = 0.0
    deep = -1
    nt = terms.shape[0]
    polygon = False
    for t in range(nt):
        if terms[t, 0] >= EDGE:
            polygon = True
    for i in range(nlocal):
        if not (mask[i] & groupbit) or line[i] < 0:
            continue
        bl = line[i]
        h = 0.5 * blen[bl]
        r = rad[atype[i]]
        c = math.cos(btheta[bl]) * h
        s = math.sin(btheta[bl]) * h
        sqrt_reff = math.sqrt(r)
        for t in range(nt):
            kind = int(terms[t, 0])
            ax = terms[t, 1]
            ay = terms[t, 2]
            rw = terms[t, 5]
            if kind >= EDGE:
                continue
            # bound on the centre: rods farther than h + r cannot touch
            if kind == HALFPLANE:
                gap = (x[i, 0] - ax) * terms[t, 3] + (x[i, 1] - ay) * terms[t, 4]
            else:
                dc = math.sqrt((x[i, 0] - ax) ** 2 + (x[i, 1] - ay) ** 2)
                gap = rw - dc if kind == CIRCLE_IN else dc - rw
            if gap > h + r:
                if history:
                    for k in range(4):
                        hist[i, 4 * t + k] = 0.0
                continue
            nend = 1 if kind == CIRCLE_OUT else 2
            for end in range(nend):
                k = 4 * t + 2 * end
                if kind == CIRCLE_OUT:
                    # closest point of the segment to the centre
                    ex0 = x[i, 0] - c
                    ey0 = x[i, 1] - s
                    ll = 4.0 * h * h
                    u = 0.0
                    if ll > 0.0:
                        u = ((ax - ex0) * 2.0 * c + (ay - ey0) * 2.0 * s) / ll
                        u = min(max(u, 0.0), 1.0)
                    ex = ex0 + 2.0 * c * u
                    ey = ey0 + 2.0 * s * u
                else:
                    ex = x[i, 0] - c if end == 0 else x[i, 0] + c
                    ey = x[i, 1] - s if end == 0 else x[i, 1] + s
                if kind == HALFPLANE:
                    nx = terms[t, 3]
                    ny = terms[t, 4]
                    dist = (ex - ax) * nx + (ey - ay) * ny
                else:
                    dx = ex - ax
                    dy = ey - ay
                    de = math.sqrt(dx * dx + dy * dy)
                    if de == 0.0:
                        if deep < 0:
                            deep = i
                        continue
                    if kind == CIRCLE_IN:
                        nx = -dx / de
                        ny = -dy / de
                        dist = rw - de
                    else:
                        nx = dx / de
                        ny = dy / de
                        dist = de - rw
                delta = r - dist
                if delta <= 0.0:
                    if history:
                        hist[i, k] = 0.0
                        hist[i, k + 1] = 0.0
                    continue
                if delta > r and deep < 0:
                    deep = i
                phi, fel, poly = elastic(delta, model, kn, sqrt_reff)
                energy += phi
                cx = ex - nx * (r - 0.5 * delta)
                cy = ey - ny * (r - 0.5 * delta)
                wv = terms[t, 8]
                vwx = terms[t, 6] - wv * (cy - terms[t, 10])
                vwy = terms[t, 7] + wv * (cx - terms[t, 9])
                vrx = v[i, 0] - omega[i] * (cy - x[i, 1]) - vwx
                vry = v[i, 1] + omega[i] * (cx - x[i, 0]) - vwy
                sx = 0.0
                sy = 0.0
                if history:
                    sx = hist[i, k]
                    sy = hist[i, k + 1]
                fdamp, ftx, fty, sx, sy = dissipative(fel, poly, nx, ny, vrx, vry,
                                                      vrx, vry, rmass[i], rmass[i], coef,
                                                      history, sx, sy, update, dt)
                if history:
                    hist[i, k] = sx
                    hist[i, k + 1] = sy
                fn = fel + fdamp
                fx = fn * nx + ftx
                fy = fn * ny + fty
                f[i, 0] += fx
                f[i, 1] += fy
                torque[i] += (cx - x[i, 0]) * fy - (cy - x[i, 1]) * fx
                fw[0] -= fx
                fw[1] -= fy
                fw[2] -= (cx - ref[0]) * fy - (cy - ref[1]) * fx
        if not polygon:
            continue
        # polygon obstacles: each end's end-edge and end-corner energies
        pe0 = pe1 = ne0 = ne1 = 0.0
        for t in range(nt):
            kind = int(terms[t, 0])
            if kind < EDGE or _far(x, i, terms, t, h, r):
                continue
            for end in range(2):
                ex, ey = _end(x, i, c, s, end)
                if kind == EDGE:
                    qx, qy = _closest(ex, ey, terms[t, 1], terms[t, 2], terms[t, 3],
                                      terms[t, 4])
                    p = _phi(ex, ey, qx, qy, r, model, kn, sqrt_reff)
                    if end == 0:
                        pe0 += p
                    else:
                        pe1 += p
                else:
                    p = terms[t, 5] * _phi(ex, ey, terms[t, 1], terms[t, 2], r, model,
                                           kn, sqrt_reff)
                    if end == 0:
                        ne0 += p
                    else:
                        ne1 += p
        for t in range(nt):
            kind = int(terms[t, 0])
            if kind < EDGE:
                continue
            ax = terms[t, 1]
            ay = terms[t, 2]
            rw = terms[t, 5]
            if _far(x, i, terms, t, h, r):
                if history:
                    for k in range(4):
                        hist[i, 4 * t + k] = 0.0
                continue
            nm = 2
            if kind == CIRCLE_OUT:
                nm = 1
            elif kind == CORNER:
                nm = 3
            for m in range(nm):
                k = 4 * t + 2 * min(m, 1)
                wel = 1.0
                wdis = 1.0
                if kind == CIRCLE_OUT or (kind == CORNER and m == 0):
                    # the rod's point closest to the centre or corner
                    ex0, ey0 = _end(x, i, c, s, 0)
                    ex1, ey1 = _end(x, i, c, s, 1)
                    ex, ey = _closest(ax, ay, ex0, ey0, ex1, ey1)
                elif kind == CORNER:
                    # the corner against each end: subtracted, elastic only
                    ex, ey = _end(x, i, c, s, m - 1)
                    wel = -rw
                    wdis = 0.0
                else:
                    ex, ey = _end(x, i, c, s, m)
                if kind == HALFPLANE:
                    nx = terms[t, 3]
                    ny = terms[t, 4]
                    dist = (ex - ax) * nx + (ey - ay) * ny
                else:
                    if kind == EDGE:
                        qx, qy = _closest(ex, ey, ax, ay, terms[t, 3], terms[t, 4])
                        # an end on the inner side (left of a counter-clockwise
                        # edge) within the edge's span is inside the obstacle
                        ux = terms[t, 3] - ax
                        uy = terms[t, 4] - ay
                        along = (ex - ax) * ux + (ey - ay) * uy
                        if ux * (ey - ay) - uy * (ex - ax) > 0.0 and \
                                0.0 < along < ux * ux + uy * uy and deep < 0:
                            deep = i
                        pe = pe0 if m == 0 else pe1
                        ne = ne0 if m == 0 else ne1
                        wdis = min(max(1.0 - ne / pe, 0.0), 1.0) if pe > 0.0 else 0.0
                    else:
                        qx, qy = ax, ay
                    dx = ex - qx
                    dy = ey - qy
                    de = math.sqrt(dx * dx + dy * dy)
                    if de == 0.0:
                        if deep < 0:
                            deep = i
                        continue
                    if kind == CIRCLE_IN:
                        nx = -dx / de
                        ny = -dy / de
                        dist = rw - de
                    else:
                        nx = dx / de
                        ny = dy / de
                        dist = de - rw if kind == CIRCLE_OUT else de
                delta = r - dist
                if delta <= 0.0:
                    if history and wdis > 0.0:
                        hist[i, k] = 0.0
                        hist[i, k + 1] = 0.0
                    continue
                if delta > r and deep < 0:
                    deep = i
                energy += _touch(i, ex, ey, nx, ny, delta, wel, wdis, terms, t, x, v, omega,
                                 f, torque, rmass, r, model, coef, history, update, dt,
                                 hist, k, ref, fw, sqrt_reff)
    return energy, deep
