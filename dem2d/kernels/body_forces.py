"""Per-rod body forces of the simple fixes (gravity, viscous drag)."""

from numba import njit


@njit(cache=True, error_model="numpy")
def gravity(f, rmass, mask, groupbit, nlocal, ax, ay):
    """f += m a for rods in the group."""
    for i in range(nlocal):
        if mask[i] & groupbit:
            f[i, 0] += rmass[i] * ax
            f[i, 1] += rmass[i] * ay


@njit(cache=True, error_model="numpy")
def viscous(f, torque, v, omega, atype, mask, groupbit, nlocal, gamma, gamma_r,
            ratio):
    """f -= gamma ratio[type] v, torque -= gamma_r ratio[type] omega."""
    for i in range(nlocal):
        if mask[i] & groupbit:
            g = ratio[atype[i]]
            f[i, 0] -= gamma * g * v[i, 0]
            f[i, 1] -= gamma * g * v[i, 1]
            torque[i] -= gamma_r * g * omega[i]
