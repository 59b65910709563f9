"""Packing loops for the per-step ghost traffic (forward x/theta, reverse f/torque):
runs of swaps to the rank itself copied in place, runs to another rank packed
into and unpacked from one buffer each way."""

from numba import njit


@njit(cache=True, error_model="numpy")
def forward_self(x, v, omega, line, btheta, sendlist, start, first, pbc, lx, ly, xy,
                 vel):
    """A run of swaps a rank sends to itself, without buffers: swap s copies
    atoms sendlist[start[s]:start[s+1]] into first[s].. with its image shift
    (pbc[s, 0] Lx + pbc[s, 1] xy, pbc[s, 1] Ly) — the same values as
    pack_forward then unpack_forward."""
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


@njit(cache=True, error_model="numpy")
def pack_forward(x, v, omega, line, btheta, sendlist, start, pbc, lx, ly, xy, vel, buf):
    """The rows of a run of swaps to one other rank into one buffer: swap s
    packs atoms sendlist[start[s]:start[s+1]] at rows start[s].., x shifted
    by its image: x0 x1 theta [v0 v1 omega]."""
    for s in range(start.shape[0] - 1):
        sx = pbc[s, 0] * lx + pbc[s, 1] * xy
        sy = pbc[s, 1] * ly
        for k in range(start[s], start[s + 1]):
            j = sendlist[k]
            buf[k, 0] = x[j, 0] + sx
            buf[k, 1] = x[j, 1] + sy
            buf[k, 2] = btheta[line[j]] if line[j] >= 0 else 0.0
            if vel:
                buf[k, 3] = v[j, 0]
                buf[k, 4] = v[j, 1]
                buf[k, 5] = omega[j]


@njit(cache=True, error_model="numpy")
def unpack_forward(x, v, omega, line, btheta, first, rstart, buf, vel):
    """The received rows of a run of swaps: rows rstart[s].. onto the ghosts
    first[s].. of swap s."""
    for s in range(first.shape[0]):
        for k in range(rstart[s], rstart[s + 1]):
            i = first[s] + k - rstart[s]
            x[i, 0] = buf[k, 0]
            x[i, 1] = buf[k, 1]
            if line[i] >= 0:
                btheta[line[i]] = buf[k, 2]
            if vel:
                v[i, 0] = buf[k, 3]
                v[i, 1] = buf[k, 4]
                omega[i] = buf[k, 5]


@njit(cache=True, error_model="numpy")
def pack_reverse(f, torque, first, rstart, buf):
    """Ghost force rows of a run of swaps, last swap first (the order reverse
    comm replays them in): swap s's ghosts first[s].. at the rows after those
    of the swaps behind it."""
    k = 0
    for s in range(first.shape[0] - 1, -1, -1):
        for i in range(first[s], first[s] + rstart[s + 1] - rstart[s]):
            buf[k, 0] = f[i, 0]
            buf[k, 1] = f[i, 1]
            buf[k, 2] = torque[i]
            k += 1


@njit(cache=True, error_model="numpy")
def unpack_reverse(f, torque, sendlist, start, buf):
    """Sum the rows of pack_reverse (from the other rank) onto the atoms each
    swap sent, last swap first."""
    k = 0
    for s in range(start.shape[0] - 2, -1, -1):
        for m in range(start[s], start[s + 1]):
            j = sendlist[m]
            f[j, 0] += buf[k, 0]
            f[j, 1] += buf[k, 1]
            torque[j] += buf[k, 2]
            k += 1


@njit(cache=True, error_model="numpy")
def copy_border(x, tag, atype, mask, molecule, radius, rmass, v, omega, line, blen, btheta,
                ilocal, idx, first, sx, sy, nb, vel):
    """Ghosts first.. as images of this rank's atoms ``idx`` shifted by (sx,
    sy): the fields of AtomVecLine's FIELDS_BORDER (and v, omega with
    ``vel``) in one loop, each rod's bonus entry appended from entry ``nb``
    on in the order of the ghosts.  Returns the number of entries added."""
    k = nb
    for m in range(len(idx)):
        j = idx[m]
        i = first + m
        x[i, 0] = x[j, 0] + sx
        x[i, 1] = x[j, 1] + sy
        tag[i] = tag[j]
        atype[i] = atype[j]
        mask[i] = mask[j]
        molecule[i] = molecule[j]
        radius[i] = radius[j]
        rmass[i] = rmass[j]
        if vel:
            v[i, 0] = v[j, 0]
            v[i, 1] = v[j, 1]
            omega[i] = omega[j]
        b = line[j]
        if b >= 0:
            blen[k] = blen[b]
            btheta[k] = btheta[b]
            ilocal[k] = i
            line[i] = k
            k += 1
        else:
            line[i] = -1
    return k - nb
