"""Binned half neighbor lists over rod centres, and the rebuild test."""

import numpy as np
from numba import njit

from .geometry import segment_dist2


@njit(cache=True, error_model="numpy")
def bounds(x, nall):
    """Lower-left and upper-right corners of the centres x[:nall] (NumPy's
    min/max along axis 0 of an (n, 2) array is about 20x slower)."""
    lo = np.empty(2)
    hi = np.empty(2)
    lo[0] = hi[0] = x[0, 0]
    lo[1] = hi[1] = x[0, 1]
    for i in range(1, nall):
        lo[0] = min(lo[0], x[i, 0])
        hi[0] = max(hi[0], x[i, 0])
        lo[1] = min(lo[1], x[i, 1])
        hi[1] = max(hi[1], x[i, 1])
    return lo, hi


@njit(cache=True, error_model="numpy")
def bin_atoms(x, tag, nall, lo, binsize, nbx, nby, atombin, binstart, order, xb,
              tagb):
    """Counting sort of the atoms into bins: bin b holds order[binstart[b]:
    binstart[b + 1]] in increasing index, with their centres, tags and types
    copied alongside (xb, tagb) so the list build reads them in one
    stream instead of chasing a linked list through x.  Returns the
    number of atoms in the fullest bin."""
    nbin = nbx * nby
    binstart[:nbin + 1] = 0
    for i in range(nall):
        bx = min(max(int((x[i, 0] - lo[0]) / binsize), 0), nbx - 1)
        by = min(max(int((x[i, 1] - lo[1]) / binsize), 0), nby - 1)
        b = by * nbx + bx
        atombin[i] = b
        binstart[b + 1] += 1
    for b in range(nbin):
        binstart[b + 1] += binstart[b]
    fill = binstart[:nbin].copy()
    for i in range(nall):
        k = fill[atombin[i]]
        fill[atombin[i]] = k + 1
        order[k] = i
        xb[k, 0] = x[i, 0]
        xb[k, 1] = x[i, 1]
        tagb[k] = tag[i]
    full = 0
    for b in range(nbin):
        full = max(full, binstart[b + 1] - binstart[b])
    return full


@njit(cache=True, error_model="numpy")
def build_half(x, tag, atype, molecule, mask, nlocal, cutneighsq, cutmaxsq, atombin,
               binstart, order, xb, tagb, nbx, nby, newton, exclude_mol_bits,
               exclude_type, ends, cutsegsq, cand, pend, pj, pcut, pd2, neigh,
               numneigh, firstneigh, segd2):
    """Half list: every interacting pair appears once on exactly one rank.

    A pair is kept by the rod with the smaller tag (for a rod and its own
    periodic image: when the image lies above, in y then x).  So a pair is
    always computed on the rank that owns its smaller-tag rod, whatever the
    decomposition, which is where per-contact history lives.  With newton off
    every owned-ghost pair is kept (the ghost receives no force).
    When ``cutsegsq`` is non-zero for a type pair, the pair is also dropped if
    the two segments (``ends``: x1 y1 x2 y2 per rod) are at least that far apart
    (never for two point particles, half length 0: they are kept by the centre
    cutoff alone), and, if ``segd2`` is not empty, their squared distance is kept per entry
    (0 where not computed).
    Each row is built in passes.  The first scans the 3 x 3 bins around the
    rod (three runs of consecutive sorted slots, one per row of bins) with
    two tests and no branch per candidate: centres within the largest cutoff
    (``cutmaxsq``), tag not smaller; ``cand`` (at least 9 x the fullest bin
    long) holds the slots that pass.  The second applies the exact rules to
    those few (the tag tie, the type pair's cutoff, exclusions, segments'
    bounding boxes closer than the segment cutoff) and queues the pairs left,
    with their segments' ends, in ``pj``, ``pcut`` (segment cutoff, -1: none)
    and ``pend`` (8 x room).  When the queue might overflow, the segment
    distances of all queued pairs are computed in one vectorised loop and the
    rows are written out (``emit_rows``).  The entries and their order are
    those of a plain loop over the bins.
    Returns the number of entries needed; if it exceeds len(neigh) the caller
    grows ``neigh`` and calls again.
    """
    room = pj.shape[0]
    n = 0
    q = 0                 # queued pairs of rows row0 .. i - 1
    row0 = 0
    for i in range(nlocal):
        if q + cand.shape[0] > room:
            n = emit_rows(row0, i, q, pend, pj, pcut, pd2, n, neigh, numneigh,
                          firstneigh, segd2)
            q = 0
            row0 = i
        xi = x[i, 0]
        yi = x[i, 1]
        ti = atype[i]
        tgi = tag[i]
        # newton off keeps every owned-ghost pair: no tag filter in pass 1
        tlo = tgi if newton else -1
        b = atombin[i]
        bx = b % nbx
        by = b // nbx
        x0 = max(bx - 1, 0)
        x1 = min(bx + 2, nbx)
        m = np.uint64(0)              # unsigned slots: no wrap-around test
        for sy in range(max(by - 1, 0), min(by + 2, nby)):
            for k in range(np.uint64(binstart[sy * nbx + x0]),
                           np.uint64(binstart[sy * nbx + x1])):
                dx = xi - xb[k, 0]
                dy = yi - xb[k, 1]
                cand[m] = k
                m += np.uint64((dx * dx + dy * dy < cutmaxsq) & (tagb[k] >= tlo))
        hxi0 = min(ends[i, 0], ends[i, 2])
        hxi1 = max(ends[i, 0], ends[i, 2])
        hyi0 = min(ends[i, 1], ends[i, 3])
        hyi1 = max(ends[i, 1], ends[i, 3])
        for c in range(m):
            k = cand[c]
            j = order[k]
            if j >= nlocal and not newton:
                pass
            elif tag[j] == tgi:
                # j == i has the same position: never kept
                yj = xb[k, 1]
                if not (yj > yi or (yj == yi and xb[k, 0] > xi)):
                    continue
            elif tag[j] < tgi:
                continue
            tj = atype[j]
            dx = xi - xb[k, 0]
            dy = yi - xb[k, 1]
            if not dx * dx + dy * dy < cutneighsq[ti, tj] or exclude_type[ti, tj]:
                continue
            if exclude_mol_bits != 0 and molecule[i] == molecule[j] \
                    and (mask[i] & exclude_mol_bits) and (mask[j] & exclude_mol_bits):
                continue
            cs = cutsegsq[ti, tj]
            keep = True
            # two points (half length 0) are kept by the centre cutoff
            if cs > 0.0 and (ends[i, 4] > 0.0 or ends[j, 4] > 0.0):
                # the gap between bounding boxes bounds the segment distance
                # from below (the margin keeps round-off from deciding)
                gx = max(min(ends[j, 0], ends[j, 2]) - hxi1,
                         hxi0 - max(ends[j, 0], ends[j, 2]), 0.0)
                gy = max(min(ends[j, 1], ends[j, 3]) - hyi1,
                         hyi0 - max(ends[j, 1], ends[j, 3]), 0.0)
                keep = not gx * gx + gy * gy >= cs * (1.0 + 1e-12)
            else:
                cs = -1.0
            # queued whether kept or not, the slot reused when not: no
            # branch on the box test, which goes either way at random
            for e in range(4):
                pend[e, q] = ends[i, e]
                pend[4 + e, q] = ends[j, e]
            pj[q] = j
            pcut[q] = cs
            q += keep
        numneigh[i] = q           # end of row i in the queue until emitted
    return emit_rows(row0, nlocal, q, pend, pj, pcut, pd2, n, neigh, numneigh,
                     firstneigh, segd2)


@njit(cache=True, error_model="numpy")
def emit_rows(row0, row1, q, pend, pj, pcut, pd2, n, neigh, numneigh, firstneigh,
              segd2):
    """Segment distances of the q queued pairs (one branch-free loop over
    contiguous columns, which the compiler vectorises), then rows row0 ..
    row1 - 1 appended to the list from entry n: the queued pairs with no
    segment cutoff or within it.  ``numneigh`` holds each row's end in the
    queue on entry, its length on return.  Returns the new entry count."""
    for k in range(q):
        pd2[k] = segment_dist2(pend[0, k], pend[1, k], pend[2, k], pend[3, k],
                               pend[4, k], pend[5, k], pend[6, k], pend[7, k])
    cap = neigh.shape[0]
    track = segd2.shape[0] > 0
    start = 0
    for r in range(row0, row1):
        end = numneigh[r]
        firstneigh[r] = n
        for k in range(start, end):
            cs = pcut[k]
            if cs < 0.0 or pd2[k] < cs:
                if n < cap:
                    neigh[n] = pj[k]
                    if track:
                        segd2[n] = pd2[k] if cs >= 0.0 else 0.0
                n += 1
        numneigh[r] = n - firstneigh[r]
        start = end
    return n


@njit(cache=True, error_model="numpy")
def rod_angles(line, btheta, n):
    """theta per atom (0 for point particles)."""
    out = np.zeros(n)
    for i in range(n):
        if line[i] >= 0:
            out[i] = btheta[line[i]]
    return out


@njit(cache=True, error_model="numpy", inline="always")
def turn(theta, thetahold):
    """|theta - thetahold| folded into [0, pi] by one fmod, not a loop (an
    infinite angle gives NaN here instead of spinning forever)."""
    dth = abs(theta - thetahold)
    if dth > np.pi:
        dth = dth % (2.0 * np.pi)
        if dth > np.pi:
            dth = 2.0 * np.pi - dth
    return dth


@njit(cache=True, error_model="numpy")
def max_displacements(x, xhold, line, btheta, thetahold, halflen, nlocal, rotation):
    """Largest squared displacement since the last build of any rod centre,
    and of any rod point: with ``rotation`` an end moves at most
    |dr| + (l/2)|d theta| (the pruned lists of segment styles need it).
    Both infinite if any rod's position or angle is not finite.  No exit and
    no remainder inside the loop (a turn beyond pi is folded by one fmod,
    rarely taken; a non-finite value is caught by one sum after the loop), so
    it is a few cycles per rod: it runs every step.
    """
    dcen = 0.0
    dend = 0.0
    poison = 0.0          # 0 * (inf or NaN) = NaN: some value was not finite
    for i in range(nlocal):
        dx = x[i, 0] - xhold[i, 0]
        dy = x[i, 1] - xhold[i, 1]
        d2 = dx * dx + dy * dy
        dcen = max(dcen, d2)
        if rotation and line[i] >= 0:
            d = np.sqrt(d2) + halflen[i] * turn(btheta[line[i]], thetahold[i])
            d2 = d * d
        poison += 0.0 * d2
        dend = max(dend, d2)
    if not np.isfinite(poison):
        return np.inf, np.inf          # a non-finite position or angle
    return dcen, dend
