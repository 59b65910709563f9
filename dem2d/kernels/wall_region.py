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
    (kind 3) and corners a (kind 4, R = the number of edges meeting there);
  kind 5, a two-sided segment a-b (a face of a region with ``open`` faces:
    rods on either side), with kind 4 corners where the faces end or meet;
  kind 6, a circle with two sides (a cylinder with open end caps): inside
    or outside by the rod's centre.
    As pair line/gran for two rods, the energy is
      U = sum_ends sum_edges phi(end-edge) + sum_corners phi(corner-rod)
          - sum_ends sum_corners R phi(end-corner),
    so an end beyond a corner counts once (against the corner), a rod
    lying across a corner touches it with its side, and U is continuous as
    a contact passes from an edge to a corner (exact on the convex side of a
    corner; on the concave side of two segments, exact while the end disc
    centre is farther than r from the corner).  Damping and friction act on
    the positive terms, an end-edge term weighted by 1 - (its end's
    end-corner energy) / (its end's end-edge energy), clipped to [0, 1].
Each contact's overlap is exact for the stadium and continuous in the
configuration.  The surface moves with velocity (vx, vy) + w z x (c - p)
at the contact point c (middle of the overlap): it enters the relative
velocity, so damping and friction see a moving or turning wall.  Force law:
kernels/wall_contact.py, as fix wall/gran (m_eff = rod mass, Hertz R_eff =
the rod's half-thickness).  Restitution input damps per collision
(kernels/restitution.py): the contacts of a rod with one smooth term (both
ends on a plane or inside a circle) are one collision, and so are all its
contacts with the polygon terms (weighted by their damping weight); its
stiffness is the one along the collision normal, so a rod landing flat
inside a circle (two contacts pushing partly sideways) rebounds with e.

hist[i, 4 t + 2 end + c]: tangential displacement c of end (0, 1) on term t
(kind 2 uses end 0), zero when not touching.
"""

import math

from numba import njit

from .geometry import segments_cross
from .gran_contact import KN, ZETA, elastic
from .restitution import approach_mass, inv_inertia
from .wall_contact import wall_contact

HALFPLANE, CIRCLE_IN, CIRCLE_OUT, EDGE, CORNER, SEGMENT, CIRCLE_BOTH = range(7)


@njit(cache=True, error_model="numpy", inline="always")
def _polygonal(kind):
    """Terms of the polygon pass: edges, corners and two-sided segments."""
    return EDGE <= kind <= SEGMENT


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
    elif kind == EDGE or kind == SEGMENT:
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
def _smooth(kind, terms, t, x, i, c, s, end):
    """Contact `end` of rod i with a smooth term (an end disc centre; for
    CIRCLE_OUT the rod point closest to the centre): (ex, ey, nx, ny,
    distance from the surface, ok); not ok where the normal is undefined (the
    point at the circle's centre)."""
    ax = terms[t, 1]
    ay = terms[t, 2]
    if kind == CIRCLE_OUT:
        ex0, ey0 = _end(x, i, c, s, 0)
        ex1, ey1 = _end(x, i, c, s, 1)
        ex, ey = _closest(ax, ay, ex0, ey0, ex1, ey1)
    else:
        ex, ey = _end(x, i, c, s, end)
    if kind == HALFPLANE:
        nx = terms[t, 3]
        ny = terms[t, 4]
        return ex, ey, nx, ny, (ex - ax) * nx + (ey - ay) * ny, True
    dx = ex - ax
    dy = ey - ay
    de = math.sqrt(dx * dx + dy * dy)
    if de == 0.0:
        return ex, ey, 0.0, 0.0, 0.0, False
    if kind == CIRCLE_IN:
        return ex, ey, -dx / de, -dy / de, terms[t, 5] - de, True
    return ex, ey, dx / de, dy / de, de - terms[t, 5], True


@njit(cache=True, error_model="numpy", inline="always")
def _polygon(kind, terms, t, x, i, c, s, m, pe0, pe1, ne0, ne1):
    """Contact m of rod i with a polygon term: an edge (or a two-sided
    segment) against end m, or a corner against the rod's closest point (m = 0, positive) and against end
    m - 1 (subtracted, elastic only).  Returns (ex, ey, nx, ny, distance,
    wel, wdis, inside, ok): the weights of its elastic and dissipative
    parts, inside = the end is within the obstacle (past an edge) or the rod
    crosses a segment."""
    ax = terms[t, 1]
    ay = terms[t, 2]
    wel = 1.0
    wdis = 1.0
    inside = False
    if kind == CORNER and m == 0:
        ex0, ey0 = _end(x, i, c, s, 0)
        ex1, ey1 = _end(x, i, c, s, 1)
        ex, ey = _closest(ax, ay, ex0, ey0, ex1, ey1)
        qx, qy = ax, ay
    elif kind == CORNER:
        ex, ey = _end(x, i, c, s, m - 1)
        qx, qy = ax, ay
        wel = -terms[t, 5]
        wdis = 0.0
    else:
        ex, ey = _end(x, i, c, s, m)
        qx, qy = _closest(ex, ey, ax, ay, terms[t, 3], terms[t, 4])
        # an end on the inner side (left of a counter-clockwise edge) within
        # the edge's span is inside the obstacle
        ux = terms[t, 3] - ax
        uy = terms[t, 4] - ay
        if kind == EDGE:
            along = (ex - ax) * ux + (ey - ay) * uy
            inside = ux * (ey - ay) - uy * (ex - ax) > 0.0 and 0.0 < along < ux * ux + uy * uy
        else:
            # a two-sided segment: the rod must not cross it
            ox, oy = _end(x, i, c, s, 1 - m)
            inside = segments_cross(ex, ey, ox, oy, ax, ay, terms[t, 3], terms[t, 4])
        pe = pe0 if m == 0 else pe1
        ne = ne0 if m == 0 else ne1
        wdis = min(max(1.0 - ne / pe, 0.0), 1.0) if pe > 0.0 else 0.0
    dx = ex - qx
    dy = ey - qy
    de = math.sqrt(dx * dx + dy * dy)
    if de == 0.0:
        return ex, ey, 0.0, 0.0, 0.0, wel, wdis, inside, False
    return ex, ey, dx / de, dy / de, de, wel, wdis, inside, True


@njit(cache=True, error_model="numpy", inline="always")
def _stiffness(acc, ex, ey, nx, ny, delta, r, weight, model, kn, sqrt_reff):
    """Add a contact's stiffness k = weight F_el/delta, k c, k n and k n n to
    acc (the sums of kernels/restitution.py)."""
    k = weight * elastic(delta, model, kn, sqrt_reff)[1] / delta
    acc[0] += k
    acc[1] += k * (ex - nx * (r - 0.5 * delta))
    acc[2] += k * (ey - ny * (r - 0.5 * delta))
    acc[3] += k * nx
    acc[4] += k * ny
    acc[5] += k * nx * nx
    acc[6] += k * nx * ny
    acc[7] += k * ny * ny


@njit(cache=True, error_model="numpy", inline="always")
def _mass_per_stiffness(acc, m, inv_i, xi, yi):
    """M/K of the collision summed in acc (0 if nothing touches), K the
    stiffness along the collision normal u = sum k n / |sum k n|,
    K = sum k (n.u)^2: contacts on a curved wall push partly sideways, so
    their damping (share k_c of sqrt(M/K)) then gives the collision along u
    exactly zeta sqrt(M K)."""
    if acc[0] == 0.0:
        return 0.0
    mass = approach_mass(1.0 / m, inv_i, 0.0, 0.0, acc[0], acc[1], acc[2], acc[3],
                         acc[4], xi, yi, 0.0, 0.0)
    nn = math.sqrt(acc[3] * acc[3] + acc[4] * acc[4])
    if nn == 0.0:
        return mass / acc[0]
    ux = acc[3] / nn
    uy = acc[4] / nn
    return mass / (acc[5] * ux * ux + 2.0 * acc[6] * ux * uy + acc[7] * uy * uy)


@njit(cache=True, error_model="numpy", inline="always")
def _tally(fw, ref, fx, fy, cx, cy):
    """The reaction on the wall: force and torque about ref."""
    fw[0] -= fx
    fw[1] -= fy
    fw[2] -= (cx - ref[0]) * fy - (cy - ref[1]) * fx


@njit(cache=True, error_model="numpy")
def compute(x, v, omega, vd, wd, f, torque, line, blen, btheta, atype, rmass, mask,
            groupbit, nlocal, rad, terms, ref, model, coef, history, update, dt,
            hist, fw, acc):
    """Add region-wall forces to the group's rods.

    Damping sees the velocities vd, wd (v, omega or the predicted ones), the
    friction spring v, omega.  fw = [fx, fy, tz]: force and torque (about
    ref) of the rods on the wall; acc: scratch of 8 floats.  Returns
    (elastic energy, index of the first rod with an end disc centre (or side
    point) past the surface, or -1).
    """
    kn = coef[KN]
    restitution = coef[ZETA] != 0.0
    fw[0] = 0.0
    fw[1] = 0.0
    fw[2] = 0.0
    energy = 0.0
    deep = -1
    nt = terms.shape[0]
    polygon = False
    for t in range(nt):
        if _polygonal(int(terms[t, 0])):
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
        m = rmass[i]
        inv_i = inv_inertia(m, h) if restitution else 0.0
        for t in range(nt):
            kind = int(terms[t, 0])
            if _polygonal(kind):
                continue
            # bound on the centre: rods farther than h + r cannot touch (written
            # out here: through _far this loop ran three times slower)
            if kind == HALFPLANE:
                gap = (x[i, 0] - terms[t, 1]) * terms[t, 3] + \
                    (x[i, 1] - terms[t, 2]) * terms[t, 4]
            else:
                dc = math.sqrt((x[i, 0] - terms[t, 1]) ** 2 + (x[i, 1] - terms[t, 2]) ** 2)
                if kind == CIRCLE_BOTH:     # the side of the rod's centre
                    kind = CIRCLE_IN if dc < terms[t, 5] else CIRCLE_OUT
                gap = terms[t, 5] - dc if kind == CIRCLE_IN else dc - terms[t, 5]
            if gap > h + r:
                if history:
                    for k in range(4):
                        hist[i, 4 * t + k] = 0.0
                continue
            nend = 1 if kind == CIRCLE_OUT else 2
            mk = 0.0
            if restitution:
                acc[:] = 0.0
                for end in range(nend):
                    ex, ey, nx, ny, dist, ok = _smooth(kind, terms, t, x, i, c, s, end)
                    if ok and dist < r:
                        _stiffness(acc, ex, ey, nx, ny, r - dist, r, 1.0, model, kn,
                                   sqrt_reff)
                mk = _mass_per_stiffness(acc, m, inv_i, x[i, 0], x[i, 1])
            for end in range(nend):
                k = 4 * t + 2 * end
                ex, ey, nx, ny, dist, ok = _smooth(kind, terms, t, x, i, c, s, end)
                if not ok:
                    if deep < 0:
                        deep = i
                    continue
                delta = r - dist
                if delta <= 0.0:
                    if history:
                        hist[i, k] = 0.0
                        hist[i, k + 1] = 0.0
                    continue
                if delta > r and deep < 0:
                    deep = i
                # stored here, not in a helper (see kernels/wall_gran.py)
                sx = hist[i, k] if history else 0.0
                sy = hist[i, k + 1] if history else 0.0
                phi, fx, fy, tq, cx, cy, sx, sy = wall_contact(
                    ex, ey, nx, ny, delta, r, 1.0, 1.0, terms, t, 6, x[i, 0], x[i, 1],
                    v[i, 0], v[i, 1], omega[i], vd[i, 0], vd[i, 1], wd[i], m, mk, model,
                    coef, history, update, dt, sx, sy, sqrt_reff)
                if history:
                    hist[i, k] = sx
                    hist[i, k + 1] = sy
                f[i, 0] += fx
                f[i, 1] += fy
                torque[i] += tq
                energy += phi
                _tally(fw, ref, fx, fy, cx, cy)
        if not polygon:
            continue
        # polygon obstacles: each end's end-edge and end-corner energies
        pe0 = pe1 = ne0 = ne1 = 0.0
        for t in range(nt):
            kind = int(terms[t, 0])
            if not _polygonal(kind) or _far(x, i, terms, t, h, r):
                continue
            for end in range(2):
                ex, ey = _end(x, i, c, s, end)
                if kind != CORNER:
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
        # restitution input: the rod's damped polygon contacts are one collision
        mk = 0.0
        if restitution:
            acc[:] = 0.0
            for t in range(nt):
                kind = int(terms[t, 0])
                if not _polygonal(kind) or _far(x, i, terms, t, h, r):
                    continue
                for mm in range(2):
                    ex, ey, nx, ny, dist, wel, wdis, _, ok = _polygon(
                        kind, terms, t, x, i, c, s, mm, pe0, pe1, ne0, ne1)
                    if ok and dist < r and wdis > 0.0:
                        _stiffness(acc, ex, ey, nx, ny, r - dist, r, wdis, model, kn,
                                   sqrt_reff)
            mk = _mass_per_stiffness(acc, m, inv_i, x[i, 0], x[i, 1])
        for t in range(nt):
            kind = int(terms[t, 0])
            if not _polygonal(kind):
                continue
            if _far(x, i, terms, t, h, r):
                if history:
                    for k in range(4):
                        hist[i, 4 * t + k] = 0.0
                continue
            for mm in range(3 if kind == CORNER else 2):
                k = 4 * t + 2 * min(mm, 1)
                ex, ey, nx, ny, dist, wel, wdis, inside, ok = _polygon(
                    kind, terms, t, x, i, c, s, mm, pe0, pe1, ne0, ne1)
                if (inside or not ok) and deep < 0:
                    deep = i
                if not ok:
                    continue
                delta = r - dist
                if delta <= 0.0:
                    if history and wdis > 0.0:
                        hist[i, k] = 0.0
                        hist[i, k + 1] = 0.0
                    continue
                if delta > r and deep < 0:
                    deep = i
                # stored here, not in a helper (see kernels/wall_gran.py)
                sx = hist[i, k] if history else 0.0
                sy = hist[i, k + 1] if history else 0.0
                phi, fx, fy, tq, cx, cy, sx, sy = wall_contact(
                    ex, ey, nx, ny, delta, r, wel, wdis, terms, t, 6, x[i, 0], x[i, 1],
                    v[i, 0], v[i, 1], omega[i], vd[i, 0], vd[i, 1], wd[i], m, mk, model,
                    coef, history, update, dt, sx, sy, sqrt_reff)
                if history:
                    hist[i, k] = sx
                    hist[i, k + 1] = sy
                f[i, 0] += fx
                f[i, 1] += fy
                torque[i] += tq
                energy += phi
                _tally(fw, ref, fx, fy, cx, cy)
    return energy, deep
