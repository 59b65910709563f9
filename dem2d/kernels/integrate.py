"""Velocity-Verlet for rods (LAMMPS fix nve/line), in LAMMPS's operation order."""

import math

from numba import njit

INERTIA = 1.0 / 12.0   # I = m l^2 / 12 for a thin rod


@njit(cache=True, error_model="numpy")
def nve_line_initial(x, v, omega, f, torque, rmass, line, blen, btheta, mask,
                     groupbit, nlocal, dtv, dtf):
    """Half-kick v and omega, drift x and theta; theta wrapped to (-pi, pi]."""
    dtfrotate = dtf / INERTIA
    for i in range(nlocal):
        if mask[i] & groupbit:
            dtfm = dtf / rmass[i]
            v[i, 0] += dtfm * f[i, 0]
            v[i, 1] += dtfm * f[i, 1]
            x[i, 0] += dtv * v[i, 0]
            x[i, 1] += dtv * v[i, 1]
            b = line[i]
            length = blen[b]
            dtirotate = dtfrotate / (length * length * rmass[i])
            omega[i] += dtirotate * torque[i]
            theta = btheta[b] + dtv * omega[i]
            while theta <= -math.pi:
                theta += 2.0 * math.pi
            while theta > math.pi:
                theta -= 2.0 * math.pi
            btheta[b] = theta


@njit(cache=True, error_model="numpy")
def nve_line_final(v, omega, f, torque, rmass, line, blen, mask, groupbit,
                   nlocal, dtf):
    """Second half-kick of v and omega."""
    dtfrotate = dtf / INERTIA
    for i in range(nlocal):
        if mask[i] & groupbit:
            dtfm = dtf / rmass[i]
            v[i, 0] += dtfm * f[i, 0]
            v[i, 1] += dtfm * f[i, 1]
            length = blen[line[i]]
            dtirotate = dtfrotate / (length * length * rmass[i])
            omega[i] += dtirotate * torque[i]
