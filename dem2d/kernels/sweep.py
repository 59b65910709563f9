"""Swept contact test over one step: did two rods pass through each other?

At force time of velocity Verlet a rod's position is x_n+1 = x_n + dt v and
its angle theta_n+1 = theta_n + dt omega, with v, omega the half-step
velocities it moved with, so the configuration at t_n+1 - tau dt follows
from the current one alone.  The end-of-step checks (crossing segments, an
overlap deeper than DEEP R) see any passage whose relative step motion is
below DEEP R (the segment distance changes at most by that much over the
step); a faster pair is sampled at instants so close together that a
passage through distance 0 shows up as a distance below DEEP R at one of them.
Pairs are those of the neighbor list, plus, for a rod that moved more than
half of R + skin in the step (its partners may be missing from a list built
at the end of the step), every rod within its reach (``sweep_fast``).
"""

import math

import numpy as np
from numba import njit

from .geometry import segment_dist2

DEEP = 0.25   # as kernels/line_gran.DEEP: closer than DEEP R is a passage


@njit(cache=True, error_model="numpy", inline="always")
def step_motion(v, omega, i, j, hi, hj, dt):
    """Bound on how far any point of rod i moved relative to rod j in the step."""
    dvx = v[i, 0] - v[j, 0]
    dvy = v[i, 1] - v[j, 1]
    return dt * (math.sqrt(dvx * dvx + dvy * dvy) + hi * abs(omega[i])
                 + hj * abs(omega[j]))


@njit(cache=True, error_model="numpy", inline="always")
def _at(x, v, omega, k, a, back):
    """Ends of rod k ``back`` (a time) before now, from its current ends a."""
    ux = 0.5 * (a[1, 0] - a[0, 0])
    uy = 0.5 * (a[1, 1] - a[0, 1])
    c = math.cos(back * omega[k])
    s = math.sin(-back * omega[k])
    rx = c * ux - s * uy
    ry = s * ux + c * uy
    cx = x[k, 0] - back * v[k, 0]
    cy = x[k, 1] - back * v[k, 1]
    return cx - rx, cy - ry, cx + rx, cy + ry


@njit(cache=True, error_model="numpy")
def passed_through(x, v, omega, i, j, a, b, motion, limit, dt):
    """Rods i, j (current ends a, b) came closer than ``limit`` at some instant
    of the step (relative motion bound ``motion`` >= limit)."""
    nsub = int(math.ceil(2.0 * motion / limit)) + 1
    lim2 = limit * limit
    for s in range(1, nsub):
        back = dt * s / nsub
        a1x, a1y, a2x, a2y = _at(x, v, omega, i, a, back)
        b1x, b1y, b2x, b2y = _at(x, v, omega, j, b, back)
        if segment_dist2(a1x, a1y, a2x, a2y, b1x, b1y, b2x, b2y) < lim2:
            return True
    return False


@njit(cache=True, error_model="numpy")
def fast_rods(v, omega, ends, nall, dt, limit):
    """Indices of rods (owned and ghost) that moved ``limit`` or more in the step."""
    count = 0
    idx = np.empty(nall, np.int64)
    for i in range(nall):
        if dt * (math.sqrt(v[i, 0] ** 2 + v[i, 1] ** 2) + ends[i, 4] * abs(omega[i])) \
                >= limit:
            idx[count] = i
            count += 1
    return idx[:count]


@njit(cache=True, error_model="numpy")
def sweep_fast(x, v, omega, ends, atype, rad, tag, nlocal, nall, fast, dt, flags):
    """Swept test of every fast rod against every rod (a rod that moved more
    than half the contact distance plus the skin in one step may have passed
    through rods the list, built from the end-of-step positions, leaves out).
    Adds to flags like the pair kernel (each pair once); a pair of two ghosts
    is another rank's."""
    a = np.empty((2, 2))
    b = np.empty((2, 2))
    isfast = np.zeros(nall, np.bool_)
    isfast[fast] = True
    for f in fast:
        for j in range(nall):
            if tag[j] == tag[f] or (f >= nlocal and j >= nlocal):
                continue
            if isfast[j] and tag[j] < tag[f]:
                continue             # two fast rods: counted from the smaller tag
            rsum = rad[atype[f]] + rad[atype[j]]
            motion = step_motion(v, omega, f, j, ends[f, 4], ends[j, 4], dt)
            if motion < DEEP * rsum:
                continue
            reach = rsum + ends[f, 4] + ends[j, 4] + motion
            if (x[f, 0] - x[j, 0]) ** 2 + (x[f, 1] - x[j, 1]) ** 2 >= reach * reach:
                continue
            for k in range(2):
                a[k, 0] = ends[f, 2 * k]
                a[k, 1] = ends[f, 2 * k + 1]
                b[k, 0] = ends[j, 2 * k]
                b[k, 1] = ends[j, 2 * k + 1]
            if passed_through(x, v, omega, f, j, a, b, motion, DEEP * rsum, dt):
                if flags[0] == 0:
                    flags[1] = min(tag[f], tag[j])
                    flags[2] = max(tag[f], tag[j])
                flags[0] += 1
