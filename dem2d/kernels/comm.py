"""Packing loops for the per-step ghost traffic (forward x/theta, reverse f/torque)."""

from numba import njit


@njit(cache=True, error_model="numpy")
def pack_comm(x, v, omega, line, btheta, sendlist, sx, sy, vel, buf):
    """Rows x0 x1 theta [v0 v1 omega] of the listed atoms, x shifted by (sx, sy)."""
    for k in range(sendlist.shape[0]):
        j = sendlist[k]
        buf[k, 0] = x[j, 0] + sx
        buf[k, 1] = x[j, 1] + sy
        buf[k, 2] = btheta[line[j]] if line[j] >= 0 else 0.0
        if vel:
            buf[k, 3] = v[j, 0]
            buf[k, 4] = v[j, 1]
            buf[k, 5] = omega[j]


@njit(cache=True, error_model="numpy")
def unpack_comm(x, v, omega, line, btheta, first, buf, vel):
    for k in range(buf.shape[0]):
        i = first + k
        x[i, 0] = buf[k, 0]
        x[i, 1] = buf[k, 1]
        if line[i] >= 0:
            btheta[line[i]] = buf[k, 2]
        if vel:
            v[i, 0] = buf[k, 3]
            v[i, 1] = buf[k, 4]
            omega[i] = buf[k, 5]


@njit(cache=True, error_model="numpy")
def unpack_reverse(f, torque, sendlist, buf):
    """Add ghost force rows back onto the atoms they were sent from."""
    for k in range(sendlist.shape[0]):
        j = sendlist[k]
        f[j, 0] += buf[k, 0]
        f[j, 1] += buf[k, 1]
        torque[j] += buf[k, 2]
