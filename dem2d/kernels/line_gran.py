"""Granular rod-rod contacts: rods as stadiums (segment swept by a disc).

Rods i, j with segments A = [a1, a2], B = [b1, b2] and contact radius R (sum
of the two half-thicknesses).  Eight central terms, each between two points:
  vertex-segment k = 0..3: a1->B, a2->B, b1->A, b2->A, distance d_k from the
    vertex to its closest point on the other segment;
  vertex-vertex (p, q): a_p - b_q, distance e_pq.
With overlap delta = R - distance and the elastic potential phi(delta) of the
model (zero for delta <= 0), the pair energy is
  U = sum_k phi(R - d_k) - sum_pq phi(R - e_pq)  (>= 0),
so an end-to-end contact counts once, side-by-side rods have one contact per
end, and the elastic force is exactly -grad U (continuous through parallel
alignment).  Damping and friction act on the vertex-segment terms only, each
weighted by w_k = 1 - 1/2 sum_q phi(R - e_kq) / phi(R - d_k) in [0, 1], at
the contact point (middle of the overlap) on both rods alike, so linear and
angular momentum are conserved exactly and dissipation is never positive.
Their laws (gamma_n or coeff_restitution damping) are gran_contact.dissipative,
inlined here: a change there needs a change here to renew the Numba cache.
With restitution input the pair's terms are damped as one collision
(collision_stiffness, kernels/restitution.py).

History (``history``): one tangential displacement per neighbor-list entry
and term, hdisp[4 jj + k], with hact[4 jj + k] = 1 while the term touches.
"""

import math

import numpy as np
from numba import njit

from .gran_contact import KN, ZETA, dissipative, elastic
from .restitution import approach_mass, inv_inertia
from .sweep import DEEP, passed_through, step_motion
from .tally import tally_energy_virial, tally_vatom

# slots of the pair kernel's out array after energy and virial (out[0:4], tally.py)
OUT_NOVERLAP, OUT_MAXOVER = 4, 5
NOUT = 6


@njit(cache=True, error_model="numpy", inline="always")
def _closest(px, py, qx, qy, ex, ey, ee):
    """Closest point to P on the segment Q + t E, t in [0, 1].

    The clamp is min/max, not branches: which end (if any) is closest is
    unpredictable from pair to pair, and a mispredicted branch costs more
    than the arithmetic."""
    t = ((px - qx) * ex + (py - qy) * ey) / ee
    t = min(max(t, 0.0), 1.0)
    return qx + t * ex, qy + t * ey


@njit(cache=True, error_model="numpy", inline="always")
def _crossing(a, b):
    """Segments a[0]-a[1] and b[0]-b[1] cross properly (interiors intersect)."""
    ex = a[1, 0] - a[0, 0]
    ey = a[1, 1] - a[0, 1]
    gx = b[1, 0] - b[0, 0]
    gy = b[1, 1] - b[0, 1]
    o1 = ex * (b[0, 1] - a[0, 1]) - ey * (b[0, 0] - a[0, 0])
    o2 = ex * (b[1, 1] - a[0, 1]) - ey * (b[1, 0] - a[0, 0])
    o3 = gx * (a[0, 1] - b[0, 1]) - gy * (a[0, 0] - b[0, 0])
    o4 = gx * (a[1, 1] - b[0, 1]) - gy * (a[1, 0] - b[0, 0])
    # & and | (no short-circuit branches): the test is cheap, a mispredict is not
    return (((o1 > 0.0) & (o2 < 0.0)) | ((o1 < 0.0) & (o2 > 0.0))) & \
        (((o3 > 0.0) & (o4 < 0.0)) | ((o3 < 0.0) & (o4 > 0.0)))


@njit(cache=True, error_model="numpy", inline="always")
def vertex_vertex(a, b, p, q, rsum, rsq, model, kn, sqrt_reff):
    """Term (a_p, b_q): (touching, coincident, phi, fx, fy), fx fy the force
    on rod i.  A caller adds the term only if it touches (an end pair rarely
    does: the branch predicts well, and adding its zeros costs a dozen
    flops)."""
    dx = a[p, 0] - b[q, 0]
    dy = a[p, 1] - b[q, 1]
    e2 = dx * dx + dy * dy
    if e2 >= rsq:
        return False, False, 0.0, 0.0, 0.0
    if e2 == 0.0:
        return False, True, 0.0, 0.0, 0.0
    e = math.sqrt(e2)
    phi, fel, _ = elastic(rsum - e, model, kn, sqrt_reff)
    return True, False, phi, -fel * dx / e, -fel * dy / e


@njit(cache=True, error_model="numpy", inline="always")
def _scalars(m):
    """The entries of a 2 x 2 array, row by row."""
    return m[0, 0], m[0, 1], m[1, 0], m[1, 1]


@njit(cache=True, error_model="numpy", inline="always")
def _term_row(geo, k, pix, piy, pjx, pjy, vvsum):
    dx = pix - pjx
    dy = piy - pjy
    geo[k, 0] = pix
    geo[k, 1] = piy
    geo[k, 2] = dx
    geo[k, 3] = dy
    geo[k, 4] = dx * dx + dy * dy
    geo[k, 5] = vvsum


@njit(cache=True, error_model="numpy", inline="always")
def vertex_segment(geo, k):
    """Row k of vertex_segments(): (pix, piy, dx, dy, d2, vvsum)."""
    return geo[k, 0], geo[k, 1], geo[k, 2], geo[k, 3], geo[k, 4], geo[k, 5]


@njit(cache=True, error_model="numpy", inline="always")
def vertex_segments(a, b, phivv, geo):
    """The four vertex-segment terms into the rows k of ``geo`` (k = 0, 1:
    vertex a_k on segment B; 2, 3: vertex b_(k-2) on segment A): the term's
    point on rod i, (dx, dy) from its point on rod j to it, d^2 and the
    energy of the two vertex-vertex terms of its vertex.

    All four before any touch test: whether a term touches is unpredictable,
    and a mispredicted test would throw away the geometry of the terms after
    it.  The ends are read into scalars once (for the compiler a store to
    ``geo`` may change ``a``, ``b`` or ``phivv``, so it reloaded them for each
    term)."""
    a0x, a0y, a1x, a1y = _scalars(a)
    b0x, b0y, b1x, b1y = _scalars(b)
    v00, v01, v10, v11 = _scalars(phivv)
    ex = a1x - a0x
    ey = a1y - a0y
    ea = ex * ex + ey * ey
    gx = b1x - b0x
    gy = b1y - b0y
    eb = gx * gx + gy * gy
    qx, qy = _closest(a0x, a0y, b0x, b0y, gx, gy, eb)
    _term_row(geo, 0, a0x, a0y, qx, qy, v00 + v01)
    qx, qy = _closest(a1x, a1y, b0x, b0y, gx, gy, eb)
    _term_row(geo, 1, a1x, a1y, qx, qy, v10 + v11)
    qx, qy = _closest(b0x, b0y, a0x, a0y, ex, ey, ea)
    _term_row(geo, 2, qx, qy, b0x, b0y, v00 + v10)
    qx, qy = _closest(b1x, b1y, a0x, a0y, ex, ey, ea)
    _term_row(geo, 3, qx, qy, b1x, b1y, v01 + v11)


@njit(cache=True, error_model="numpy", inline="always")
def term_weight(vvsum, phi):
    """Damping and friction weight of a vertex-segment term, in [0, 1]."""
    w = 1.0 - 0.5 * vvsum / phi
    return min(max(w, 0.0), 1.0)


@njit(cache=True, error_model="numpy", inline="always")
def pair_constants(ri, rj, mi, mj):
    """Squared contact distance, effective mass and sqrt of the effective
    radius of a rod pair within reach."""
    rsum = ri + rj
    return rsum * rsum, mi * mj / (mi + mj), math.sqrt(ri * rj / rsum)


@njit(cache=True, error_model="numpy", inline="always")
def contact_motion(pix, piy, nx, ny, ri, delta, v, omega, i, j, xi, yi, xj, yj):
    """Contact point (the middle of the overlap along n, from rod i's vertex or
    segment point (pix, piy)) and the velocity of rod i relative to rod j there."""
    cx = pix - nx * (ri - 0.5 * delta)
    cy = piy - ny * (ri - 0.5 * delta)
    vrx = (v[i, 0] - omega[i] * (cy - yi)) - (v[j, 0] - omega[j] * (cy - yj))
    vry = (v[i, 1] + omega[i] * (cx - xi)) - (v[j, 1] + omega[j] * (cx - xj))
    return cx, cy, vrx, vry


@njit(cache=True, error_model="numpy", inline="always")
def collision_stiffness(geo, rsum, rsq, model, kn, sqrt_reff, ri, mi, mj,
                        hi, hj, xi, yi, xj, yj):
    """(K, M) of a touching pair for restitution input: the weighted stiffness
    sum of its vertex-segment terms (``geo``: vertex_segments()) and its
    effective mass at their stiffness-weighted centre and normal
    (kernels/restitution.py)."""
    ksum = 0.0
    cxs = 0.0
    cys = 0.0
    nxs = 0.0
    nys = 0.0
    for k in range(4):
        pix, piy, dx, dy, d2, vvsum = vertex_segment(geo, k)
        if d2 >= rsq or d2 < DEEP * DEEP * rsq:
            continue
        d = math.sqrt(d2)
        delta = rsum - d
        phi, fel, _ = elastic(delta, model, kn, sqrt_reff)
        kw = term_weight(vvsum, phi) * fel / delta
        ksum += kw
        cxs += kw * (pix - dx / d * (ri - 0.5 * delta))
        cys += kw * (piy - dy / d * (ri - 0.5 * delta))
        nxs += kw * dx / d
        nys += kw * dy / d
    if ksum == 0.0:
        return 0.0, mi * mj / (mi + mj)
    return ksum, approach_mass(1.0 / mi, inv_inertia(mi, hi), 1.0 / mj,
                               inv_inertia(mj, hj), ksum, cxs, cys, nxs, nys,
                               xi, yi, xj, yj)


@njit(cache=True, error_model="numpy", inline="always")
def _ends(ends, i, out):
    out[0, 0] = ends[i, 0]
    out[0, 1] = ends[i, 1]
    out[1, 0] = ends[i, 2]
    out[1, 1] = ends[i, 3]
    return ends[i, 4]


@njit(cache=True, error_model="numpy")
def compute(x, v, omega, vd, wd, f, torque, ends, atype, rmass, tag,
            nlocal, neigh, firstneigh, numneigh, newton, rad, model, coef,
            history, update, dt, hdisp, hact, eflag, out, flags, vatom):
    """Add contact forces and torques for every listed pair (``ends`` from
    geometry.rod_ends); damping sees the velocities vd, wd (v, omega or the
    predicted ones, fix/predicted_velocity.py), the spring and the sweep v,
    omega.

    out[0] = elastic energy U, out[1:4] = virial xx, yy, xy (on eflag),
    the per-rod virial into ``vatom`` when it has rows (tally.tally_vatom),
    out[4] = number of touching vertex-segment terms, out[5] = the largest
    overlap as a fraction of the contact distance;
    flags[0] = number of crossing pairs (touching segments, overlapping by
    more than 3/4 of the contact distance, or, with ``update``, closer than
    that at some instant of the step (kernels/sweep.py): rods passing
    through each other),
    flags[1:3] = the tags of the first one (its forces are skipped; the
    caller stops the run).
    """
    kn = coef[KN]
    a = np.empty((2, 2))
    b = np.empty((2, 2))
    phivv = np.empty((2, 2))
    geo = np.empty((4, 6))
    out[:4] = 0.0
    noverlap = 0
    maxover = 0.0
    ncross = 0
    for i in range(nlocal):
        hi = _ends(ends, i, a)
        xi = x[i, 0]
        yi = x[i, 1]
        ri = rad[atype[i]]
        mi = rmass[i]
        for jj in range(firstneigh[i], firstneigh[i] + numneigh[i]):
            j = neigh[jj]
            rj = rad[atype[j]]
            rsum = ri + rj
            xj = x[j, 0]
            yj = x[j, 1]
            dxc = xi - xj
            dyc = yi - yj
            hj = ends[j, 4]
            reach = rsum + hi + hj
            # a pair moving by DEEP R or more in the step may have passed
            # through the overlap zone unseen (parallel rods side on)
            swept = False
            if update:
                motion = step_motion(v, omega, i, j, hi, hj, dt)
                if motion >= DEEP * rsum:
                    _ends(ends, j, b)
                    swept = passed_through(x, v, omega, i, j, a, b, motion,
                                           DEEP * rsum, dt)
            if not swept and dxc * dxc + dyc * dyc >= reach * reach:
                if history:
                    for k in range(4):
                        hact[4 * jj + k] = 0
                continue
            _ends(ends, j, b)
            crossed = swept or _crossing(a, b)
            rsq, meff, sqrt_reff = pair_constants(ri, rj, mi, rmass[j])
            fxp = 0.0
            fyp = 0.0
            tqi = 0.0
            tqj = 0.0
            epair = 0.0
            # vertex-vertex terms (subtracted)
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
                    epair -= phi
                    fxp += fx
                    fyp += fy
                    tqi += (a[p, 0] - xi) * fy - (a[p, 1] - yi) * fx
                    tqj -= (b[q, 0] - xj) * fy - (b[q, 1] - yj) * fx
            # vertex-segment terms (their geometry also serves restitution input:
            # the pair's collision stiffness and mass)
            vertex_segments(a, b, phivv, geo)
            ksum = 0.0
            mcol = meff
            if coef[ZETA] != 0.0 and not crossed:
                ksum, mcol = collision_stiffness(geo, rsum, rsq, model, kn, sqrt_reff,
                                                 ri, mi, rmass[j], hi, hj, xi, yi, xj, yj)
            for k in range(4):
                if crossed:
                    break
                pix, piy, dx, dy, d2, vvsum = vertex_segment(geo, k)
                h = 4 * jj + k
                if d2 >= rsq:
                    if history:
                        hact[h] = 0
                    continue
                # an overlap beyond 3/4 of the contact distance means the rods
                # are passing through each other (closing too fast for dt):
                # report it like a crossing instead of letting them tunnel
                if d2 < DEEP * DEEP * rsq:
                    crossed = True
                    break
                d = math.sqrt(d2)
                delta = rsum - d
                nx = dx / d
                ny = dy / d
                phi, fel, poly = elastic(delta, model, kn, sqrt_reff)
                epair += phi
                noverlap += 1
                maxover = max(maxover, delta / rsum)
                w = term_weight(vvsum, phi)
                cx, cy, vhx, vhy = contact_motion(pix, piy, nx, ny, ri, delta, v, omega,
                                                  i, j, xi, yi, xj, yj)
                _, _, vrx, vry = contact_motion(pix, piy, nx, ny, ri, delta, vd, wd,
                                                i, j, xi, yi, xj, yj)
                sx = 0.0
                sy = 0.0
                if history and hact[h]:
                    sx = hdisp[h, 0]
                    sy = hdisp[h, 1]
                mrest = mcol * fel / (delta * ksum) if ksum > 0.0 else meff
                fdamp, ftx, fty, sx, sy = dissipative(fel, poly, nx, ny, vrx, vry,
                                                      vhx, vhy, meff, mrest, coef,
                                                      history, sx, sy, update, dt)
                if history:
                    hdisp[h, 0] = sx
                    hdisp[h, 1] = sy
                    hact[h] = 1
                fn = fel + w * fdamp
                fx = fn * nx + w * ftx
                fy = fn * ny + w * fty
                fxp += fx
                fyp += fy
                tqi += (cx - xi) * fy - (cy - yi) * fx
                tqj -= (cx - xj) * fy - (cy - yj) * fx
            if crossed:
                if ncross == 0:
                    flags[1] = tag[i]
                    flags[2] = tag[j]
                ncross += 1
                if history:
                    for k in range(4):
                        hact[4 * jj + k] = 0
                continue
            # tally.apply_pair written out: inlined into this kernel, it kept
            # an atomic reference count pair on f and torque around every
            # pair (Numba's pruning gives up on a function this size), 12% of
            # the kernel's time on a pile
            f[i, 0] += fxp
            f[i, 1] += fyp
            torque[i] += tqi
            scale = 0.5
            if newton or j < nlocal:
                f[j, 0] -= fxp
                f[j, 1] -= fyp
                torque[j] += tqj
                scale = 1.0
            if eflag:
                tally_energy_virial(out, scale, epair, dxc, dyc, fxp, fyp)
            tally_vatom(vatom, i, j, dxc, dyc, fxp, fyp, newton, nlocal)
    out[OUT_NOVERLAP] = noverlap
    out[OUT_MAXOVER] = maxover
    flags[0] = ncross
