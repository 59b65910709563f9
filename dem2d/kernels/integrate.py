"""Velocity-Verlet for rods (LAMMPS fix nve/line), in LAMMPS's operation order."""

import math

from numba import njit

INERTIA = 1.0 / 12.0   # I = m l^2 / 12 for a thin rod


@njit(cache=True, error_model="numpy", inline="always")
def wrap_angle(theta):
    """Map theta into (-pi, pi].  One turn is one subtraction, exactly as
    LAMMPS's loop; a huge angle (a blown-up run) costs one step, not a loop
    of 1e10 iterations."""
    if theta > math.pi:
        theta -= 2.0 * math.pi
        if theta > math.pi:
            theta -= 2.0 * math.pi * math.ceil((theta - math.pi) / (2.0 * math.pi))
    elif theta <= -math.pi:
        theta += 2.0 * math.pi
        if theta <= -math.pi:
            theta -= 2.0 * math.pi * math.ceil((theta - math.pi) / (2.0 * math.pi))
    return theta


@njit(cache=True, error_model="numpy", inline="always")
def kick(v, f, rmass, i, dtf):
    """Half-kick of particle i's velocity (fix nve and nve/line)."""
    dtfm = dtf / rmass[i]
    v[i, 0] += dtfm * f[i, 0]
    v[i, 1] += dtfm * f[i, 1]


@njit(cache=True, error_model="numpy", inline="always")
def kick_drift(x, v, f, rmass, i, dtv, dtf):
    """Half-kick then drift of particle i's centre (fix nve and nve/line)."""
    kick(v, f, rmass, i, dtf)
    x[i, 0] += dtv * v[i, 0]
    x[i, 1] += dtv * v[i, 1]


@njit(cache=True, error_model="numpy")
def nve_line_initial(x, v, omega, f, torque, rmass, line, blen, btheta, mask,
                     groupbit, nlocal, dtv, dtf):
    """Half-kick v and omega, drift x and theta; theta wrapped to (-pi, pi]."""
    dtfrotate = dtf / INERTIA
    for i in range(nlocal):
        if mask[i] & groupbit:
            kick_drift(x, v, f, rmass, i, dtv, dtf)
            b = line[i]
            length = blen[b]
            dtirotate = dtfrotate / (length * length * rmass[i])
            omega[i] += dtirotate * torque[i]
            btheta[b] = wrap_angle(btheta[b] + dtv * omega[i])


@njit(cache=True, error_model="numpy")
def nve_line_final(v, omega, f, torque, rmass, line, blen, mask, groupbit,
                   nlocal, dtf):
    """Second half-kick of v and omega."""
    dtfrotate = dtf / INERTIA
    for i in range(nlocal):
        if mask[i] & groupbit:
            kick(v, f, rmass, i, dtf)
            length = blen[line[i]]
            dtirotate = dtfrotate / (length * length * rmass[i])
            omega[i] += dtirotate * torque[i]


@njit(cache=True, error_model="numpy")
def nonfinite_tag(f, torque, tag, n, none):
    """Smallest tag of an owned rod with a NaN or infinite force or torque
    (``none`` if there is none)."""
    best = none
    for i in range(n):
        if not (math.isfinite(f[i, 0]) and math.isfinite(f[i, 1])
                and math.isfinite(torque[i])) and tag[i] < best:
            best = tag[i]
    return best


@njit(cache=True, error_model="numpy")
def nve_initial(x, v, f, rmass, mask, groupbit, nlocal, dtv, dtf):
    """LAMMPS fix nve, first half: half-kick v, drift x (no rotation)."""
    for i in range(nlocal):
        if mask[i] & groupbit:
            kick_drift(x, v, f, rmass, i, dtv, dtf)


@njit(cache=True, error_model="numpy")
def nve_final(v, f, rmass, mask, groupbit, nlocal, dtf):
    """LAMMPS fix nve, second half-kick of v."""
    for i in range(nlocal):
        if mask[i] & groupbit:
            kick(v, f, rmass, i, dtf)
