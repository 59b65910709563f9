"""Langevin thermostat forces with counter-based random numbers.

Each random number is a hash of (seed, rod tag, step, component), so the
stream does not depend on how rods are spread over ranks or ordered.
Components: 0, 1 = force x, y; 2 = torque.
"""

import math

import numpy as np
from numba import njit

GOLDEN = np.uint64(0x9E3779B97F4A7C15)
SPREAD = np.uint64(0xD1B54A32D192ED03)
M1 = np.uint64(0xBF58476D1CE4E5B9)
M2 = np.uint64(0x94D049BB133111EB)
S30 = np.uint64(30)
S27 = np.uint64(27)
S31 = np.uint64(31)
S11 = np.uint64(11)


@njit(cache=True, error_model="numpy", inline="always")
def _mix(z):
    """splitmix64 finaliser."""
    z = (z ^ (z >> S30)) * M1
    z = (z ^ (z >> S27)) * M2
    return z ^ (z >> S31)


@njit(cache=True, error_model="numpy", inline="always")
def uniform(seed, tag, step, comp):
    """Uniform in [0, 1) from (seed, tag, step, comp)."""
    z = _mix(np.uint64(seed) * GOLDEN + np.uint64(tag))
    z = _mix(z ^ (np.uint64(step) * SPREAD + np.uint64(comp)))
    return float(z >> S11) * (1.0 / 9007199254740992.0)


@njit(cache=True, error_model="numpy")
def apply(v, omega, f, torque, rmass, line, blen, tag, atype, mask, groupbit,
          nlocal, ratio, tsqrt, t_period, dt, boltz, mvv2e, ftm2v, seed, step,
          angmom, ascale, fran):
    """Drag + random force (and torque with ``angmom``), LAMMPS's coefficients:
    F = -m/damp v + sqrt(24 kB T m / (damp dt)) (u - 1/2), per component;
    tau = -a/damp I w + sqrt(24 a kB T I / (damp dt)) (u - 1/2), a = ascale.
    The random forces are also written to ``fran`` (rows of the group rods,
    zero elsewhere); returns their sum (for ``zero yes``)."""
    g2 = math.sqrt(24.0 * boltz / t_period / dt / mvv2e) / ftm2v
    g2r = math.sqrt(ascale * 24.0 * boltz / t_period / dt / mvv2e) / ftm2v
    sumx = 0.0
    sumy = 0.0
    for i in range(nlocal):
        fran[i, 0] = 0.0
        fran[i, 1] = 0.0
        if not (mask[i] & groupbit):
            continue
        m = rmass[i]
        r = ratio[atype[i]]
        gamma1 = -m / t_period / ftm2v / r
        gamma2 = math.sqrt(m) * g2 / math.sqrt(r) * tsqrt
        fx = gamma2 * (uniform(seed, tag[i], step, 0) - 0.5)
        fy = gamma2 * (uniform(seed, tag[i], step, 1) - 0.5)
        fran[i, 0] = fx
        fran[i, 1] = fy
        sumx += fx
        sumy += fy
        f[i, 0] += gamma1 * v[i, 0] + fx
        f[i, 1] += gamma1 * v[i, 1] + fy
        if angmom and line[i] >= 0:
            length = blen[line[i]]
            inertia = m * length * length / 12.0
            t1 = -ascale / t_period / ftm2v / r
            t2 = math.sqrt(inertia) * g2r / math.sqrt(r) * tsqrt
            torque[i] += t1 * inertia * omega[i] + \
                t2 * (uniform(seed, tag[i], step, 2) - 0.5)
    return sumx, sumy
