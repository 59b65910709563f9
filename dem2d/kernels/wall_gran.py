"""Granular flat walls against rods (stadiums): one contact per rod end.

A stadium meets a half-plane at its end discs, so each end e (disc of radius
r = d/2) has overlap delta = r - (signed distance from e to the wall) and the
elastic energy is sum over ends of phi(delta): exact for a stadium against a
plane, continuous when a rod lies down flat.  Wall w moves at wvel[w]
(x, y), which enters the contact's relative velocity; m_eff = rod mass, Hertz R_eff = r (LAMMPS fix wall/gran); restitution input damps
the ends touching one wall as one collision (kernels/restitution.py).  The
force law of each contact is kernels/wall_contact.py (forces at the middle of
the overlap, e - n (r - delta/2)).

hist[i, 4 w + 2 end + c]: tangential displacement c of end (0, 1) on wall w
(0 = lo, 1 = hi), zero when not touching.
"""

import math

import numpy as np
from numba import njit

from .gran_contact import KN, ZETA, elastic
from .restitution import approach_mass, inv_inertia
from .wall_contact import wall_contact


@njit(cache=True, error_model="numpy", inline="always")
def wall_collision(x, i, c, s, r, dim, sign, wall, model, kn, sqrt_reff, m, h, nx,
                   ny):
    """(K, M) of rod i on one wall for restitution input: the stiffness sum of
    its touching ends and its effective mass at their stiffness-weighted
    centre (kernels/restitution.py; the wall does not move in response)."""
    ksum = 0.0
    cxs = 0.0
    cys = 0.0
    for end in range(2):
        ex = x[i, 0] - c if end == 0 else x[i, 0] + c
        ey = x[i, 1] - s if end == 0 else x[i, 1] + s
        pos = ex if dim == 0 else ey
        delta = r - sign * (pos - wall)
        if delta <= 0.0:
            continue
        _, fel, _ = elastic(delta, model, kn, sqrt_reff)
        k = fel / delta
        ksum += k
        cxs += k * (ex - nx * (r - 0.5 * delta))
        cys += k * (ey - ny * (r - 0.5 * delta))
    if ksum == 0.0:
        return 0.0, m
    return ksum, approach_mass(1.0 / m, inv_inertia(m, h), 0.0, 0.0, ksum, cxs, cys,
                               ksum * nx, ksum * ny, x[i, 0], x[i, 1], 0.0, 0.0)


@njit(cache=True, error_model="numpy", inline="always")
def _within(x, i, dim, walls, has, reach):
    """Rod i's centre is closer than ``reach`` to a wall."""
    near = False
    for w in range(2):
        sign = 1.0 if w == 0 else -1.0
        if has[w] and sign * (x[i, dim] - walls[w]) < reach:
            near = True
    return near


@njit(cache=True, error_model="numpy")
def near_rods(x, line, blen, atype, rad, mask, groupbit, nlocal, dim, walls, has,
              margin, history, hist):
    """Indices of the group's rods whose centre is closer than h + r + margin
    to a wall (all of them for an infinite margin); the history rows of the
    others are cleared (they touch no wall)."""
    rods = np.empty(nlocal, np.int64)
    n = 0
    for i in range(nlocal):
        if not (mask[i] & groupbit) or line[i] < 0:
            continue
        if _within(x, i, dim, walls, has, 0.5 * blen[line[i]] + rad[atype[i]] + margin):
            rods[n] = i
            n += 1
        elif history:
            for k in range(8):
                hist[i, k] = 0.0
    return rods[:n]


@njit(cache=True, error_model="numpy")
def compute(x, v, omega, vd, wd, f, torque, line, blen, btheta, atype, rmass, rods,
            rad, dim, walls, has, wvel, model, coef, history, update, dt, hist, fw):
    """Add wall forces to the rods ``rods`` (the group's, or those near_rods
    keeps; ascending); fw[2 w + c] = their sum, component c, for wall w (0 =
    lo, 1 = hi).  Damping sees the velocities vd, wd (v, omega or the
    predicted ones), the friction spring v, omega.

    Returns (elastic energy, index of the first rod whose end disc centre is
    past the wall plane, or -1): such a rod is going through the wall.
    """
    kn = coef[KN]
    for k in range(4):
        fw[k] = 0.0
    surf = np.zeros((2, 5))            # wall w slides at wvel[w], does not turn
    surf[:, :2] = wvel
    energy = 0.0
    deep = -1
    for i in rods:
        bl = line[i]
        h = 0.5 * blen[bl]
        r = rad[atype[i]]
        # rods whose centre is farther than h + r from both walls cannot touch
        if not _within(x, i, dim, walls, has, h + r):
            if history:
                for k in range(8):
                    hist[i, k] = 0.0
            continue
        c = math.cos(btheta[bl]) * h
        s = math.sin(btheta[bl]) * h
        sqrt_reff = math.sqrt(r)
        for w in range(2):
            if not has[w]:
                continue
            sign = 1.0 if w == 0 else -1.0     # wall normal, pointing into the box
            nx = sign if dim == 0 else 0.0
            ny = sign if dim == 1 else 0.0
            # restitution input: the rod's collision stiffness and mass on this wall
            mk = 0.0
            if coef[ZETA] != 0.0:
                ksum, mcol = wall_collision(x, i, c, s, r, dim, sign, walls[w], model,
                                            kn, sqrt_reff, rmass[i], h, nx, ny)
                if ksum > 0.0:
                    mk = mcol / ksum
            for end in range(2):
                ex = x[i, 0] - c if end == 0 else x[i, 0] + c
                ey = x[i, 1] - s if end == 0 else x[i, 1] + s
                pos = ex if dim == 0 else ey
                delta = r - sign * (pos - walls[w])
                k = 4 * w + 2 * end
                if delta <= 0.0:
                    if history:
                        hist[i, k] = 0.0
                        hist[i, k + 1] = 0.0
                    continue
                if delta > r and deep < 0:
                    deep = i
                # spring and force stored here, not in a helper: an inlined
                # function writing hist, f, torque costs an atomic reference
                # count pair per contact (kernels/wall_contact.py)
                sx = hist[i, k] if history else 0.0
                sy = hist[i, k + 1] if history else 0.0
                phi, fx, fy, tq, _, _, sx, sy = wall_contact(
                    ex, ey, nx, ny, delta, r, 1.0, 1.0, surf, w, 0, x[i, 0], x[i, 1],
                    v[i, 0], v[i, 1], omega[i], vd[i, 0], vd[i, 1], wd[i], rmass[i], mk,
                    model, coef, history, update, dt, sx, sy, sqrt_reff)
                if history:
                    hist[i, k] = sx
                    hist[i, k + 1] = sy
                f[i, 0] += fx
                f[i, 1] += fy
                torque[i] += tq
                energy += phi
                fw[2 * w] += fx
                fw[2 * w + 1] += fy
    return energy, deep
