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
    which moves continuously.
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

from .gran_contact import dissipative, elastic

HALFPLANE, CIRCLE_IN, CIRCLE_OUT = 0, 1, 2


@njit(cache=True, error_model="numpy")
def compute(x, v, omega, f, torque, line, blen, btheta, atype, rmass, mask,
            groupbit, nlocal, rad, terms, ref, model, coef, history, update, dt,
            hist, fw):
    """Add region-wall forces to the group's rods.

    fw = [fx, fy, tz]: force and torque (about ref) of the rods on the wall.
    Returns (elastic energy, index of the first rod with an end disc centre
    (or side point) past the surface, or -1).
    """
    kn = coef[0]
    fw[0] = 0.0
    fw[1] = 0.0
    fw[2] = 0.0
    energy = 0.0
    deep = -1
    nt = terms.shape[0]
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
                                                      rmass[i], coef, history, sx, sy,
                                                      update, dt)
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
    return energy, deep
