"""Rod end points, and distances between points and segments in the plane."""

import math

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def rod_ends(x, line, blen, btheta, nall):
    """(end1x, end1y, end2x, end2y, half length) of every atom, owned and
    ghost; a point particle (line < 0) has both ends at its centre."""
    ends = np.empty((nall, 5))
    for i in range(nall):
        b = line[i]
        h = 0.5 * blen[b] if b >= 0 else 0.0
        c = math.cos(btheta[b]) * h if b >= 0 else 0.0
        s = math.sin(btheta[b]) * h if b >= 0 else 0.0
        ends[i, 0] = x[i, 0] - c
        ends[i, 1] = x[i, 1] - s
        ends[i, 2] = x[i, 0] + c
        ends[i, 3] = x[i, 1] + s
        ends[i, 4] = h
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
