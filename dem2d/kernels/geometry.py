"""Rod end points, and distances between points and segments in the plane."""

import math

import numpy as np
from numba import njit


# sin and cos as polynomials on [-pi/4, pi/4] after a quadrant reduction
# (fdlibm's kernel coefficients; pi/2 split in two parts), branch-free: libm's
# sin and cos are calls the compiler cannot vectorise, 85% of rod_ends' time
PIO2_HI = 1.57079632673412561417e+00     # pi/2 to 33 bits (q PIO2_HI exact)
PIO2_LO = 6.07710050650619224932e-11     # pi/2 - PIO2_HI
S1, S2, S3, S4, S5, S6 = (-1.66666666666666324348e-01, 8.33333333332248946124e-03,
                          -1.98412698298579493134e-04, 2.75573137070700676789e-06,
                          -2.50507602534068634195e-08, 1.58969099521155010221e-10)
C1, C2, C3, C4, C5, C6 = (4.16666666666666019037e-02, -1.38888888888741095749e-03,
                          2.48015872894767294178e-05, -2.75573143513906633035e-07,
                          2.08757232129817482790e-09, -1.13596475577881948265e-11)


@njit(cache=True, error_model="numpy", inline="always")
def sincos(t):
    """(sin t, cos t) within 2.3e-16 of libm's for |t| <= pi (angles are
    kept in (-pi, pi]); accuracy degrades slowly beyond."""
    q = math.floor(t * (2.0 / math.pi) + 0.5)
    r = (t - q * PIO2_HI) - q * PIO2_LO
    z = r * r
    s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))))
    c = 1.0 - 0.5 * z + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))))
    m = q - 4.0 * math.floor(0.25 * q)          # quadrant 0..3
    odd = (m == 1.0) | (m == 3.0)
    sn = c if odd else s
    cs = s if odd else c
    return (-sn if m >= 2.0 else sn), (-cs if (m == 1.0) | (m == 2.0) else cs)


@njit(cache=True, error_model="numpy")
def axes(line, btheta, nall):
    """(cos theta, sin theta) of every atom's axis, (1, 0) for a point, in a
    loop the compiler vectorises.  Its own kernel, without fast-math
    contraction, so that every caller gets the same bits whether the loop
    runs vectorised or not (line/lj's two paths place alike)."""
    th = np.zeros(nall)
    for i in range(nall):
        if line[i] >= 0:
            th[i] = btheta[line[i]]
    c = np.empty(nall)
    s = np.empty(nall)
    for i in range(nall):
        s[i], c[i] = sincos(th[i])
    return c, s


@njit(cache=True, error_model="numpy")
def rod_ends(x, line, blen, btheta, nall):
    """(end1x, end1y, end2x, end2y, half length) of every atom, owned and
    ghost; a point particle (line < 0) has both ends at its centre.

    The half lengths gathered, the axes from axes() (vectorised), the ends."""
    h = np.empty(nall)
    for i in range(nall):
        h[i] = 0.5 * blen[line[i]] if line[i] >= 0 else 0.0
    c, s = axes(line, btheta, nall)
    ends = np.empty((nall, 5))
    for i in range(nall):
        hc = c[i] * h[i]
        hs = s[i] * h[i]
        ends[i, 0] = x[i, 0] - hc
        ends[i, 1] = x[i, 1] - hs
        ends[i, 2] = x[i, 0] + hc
        ends[i, 3] = x[i, 1] + hs
        ends[i, 4] = h[i]
    return ends


@njit(cache=True, error_model="numpy", inline="always")
def point_segment_dist2(px, py, ax, ay, bx, by):
    ex = bx - ax
    ey = by - ay
    wx = px - ax
    wy = py - ay
    ee = ex * ex + ey * ey
    t = 0.0
    if ee > 0.0:
        t = min(max((wx * ex + wy * ey) / ee, 0.0), 1.0)
    dx = wx - t * ex
    dy = wy - t * ey
    return dx * dx + dy * dy


@njit(cache=True, error_model="numpy", inline="always")
def segments_cross(ax, ay, bx, by, cx, cy, dx, dy):
    """Segments AB and CD cross properly (each separates the other's ends).
    Bitwise, not short-circuit, logic: no branch, so loops over many pairs
    vectorise."""
    d1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    d3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    return (((d1 > 0.0) & (d2 < 0.0)) | ((d1 < 0.0) & (d2 > 0.0))) & \
        (((d3 > 0.0) & (d4 < 0.0)) | ((d3 < 0.0) & (d4 > 0.0)))


@njit(cache=True, error_model="numpy", inline="always")
def segment_dist2(ax, ay, bx, by, cx, cy, dx, dy):
    """Squared distance between segments AB and CD in the plane (no branch:
    the nearest end distance is computed even for crossing segments, so a
    loop over many pairs vectorises, 5x faster than with an early return)."""
    r = point_segment_dist2(ax, ay, cx, cy, dx, dy)
    r = min(r, point_segment_dist2(bx, by, cx, cy, dx, dy))
    r = min(r, point_segment_dist2(cx, cy, ax, ay, bx, by))
    r = min(r, point_segment_dist2(dx, dy, ax, ay, bx, by))
    return 0.0 if segments_cross(ax, ay, bx, by, cx, cy, dx, dy) else r
