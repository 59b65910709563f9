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


@njit(cache=True, error_model="numpy")
def forward_self(x, v, omega, line, btheta, sendlist, start, first, pbc, lx, ly, xy,
                 vel):
    """A run of swaps a rank sends to itself, without buffers: swap s copies
    atoms sendlist[start[s]:start[s+1]] into first[s].. with its image shift
    (pbc[s, 0] Lx + pbc[s, 1] xy, pbc[s, 1] Ly) — the same values as
    pack_comm then unpack_comm."""
    for s in range(first.shape[0]):
        sx = pbc[s, 0] * lx + pbc[s, 1] * xy
        sy = pbc[s, 1] * ly
        for k in range(start[s], start[s + 1]):
            j = sendlist[k]
            i = first[s] + k - start[s]
            x[i, 0] = x[j, 0] + sx
            x[i, 1] = x[j, 1] + sy
            if line[i] >= 0:
                btheta[line[i]] = btheta[line[j]]
            if vel:
                v[i, 0] = v[j, 0]
                v[i, 1] = v[j, 1]
                omega[i] = omega[j]


@njit(cache=True, error_model="numpy")
def reverse_self(f, torque, sendlist, start, first):
    """The same run backwards: ghost forces and torques onto their sources."""
    for s in range(first.shape[0] - 1, -1, -1):
        for k in range(start[s], start[s + 1]):
            j = sendlist[k]
            i = first[s] + k - start[s]
            f[j, 0] += f[i, 0]
            f[j, 1] += f[i, 1]
            torque[j] += torque[i]
