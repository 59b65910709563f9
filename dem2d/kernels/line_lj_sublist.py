"""pair line/lj on a list of sub-particle pairs (the per-step path).

At each neighbor build, every listed rod pair contributes the sub-particle
pairs that are closer than the sub-cutoff plus the segment skin; between
builds no sub-particle moves more than half that skin (a point of a rigid rod
moves no farther than its farther end, and the build is redone when an end
moved half the segment skin), so the list holds every term within the
sub-cutoff until the next build.  A step then evaluates one flat loop of
listed terms without branches, which costs about half of what the rod-pair
kernel (kernels/line_lj.py) spends on testing every sub-particle pair of every
rod pair.

LAMMPS sums the terms of rod pairs whose centres are within the pair
cutoff.  A term within the sub-cutoff implies that when span_i + span_j +
cutsub < cut (span: the distance of a rod's outermost sub-particle from its
centre); the rod pairs for which that does not hold (LAMMPS's in.line, with
cut = cutsub, has only such pairs) go to a second list whose terms also test
their rods' centres each step.
"""

import math

import numpy as np
from numba import njit

from .geometry import axes
from .line_lj import index_range, place, sub_offset, PRUNE_MIN
from .neighbor import turn

FASTMATH = {"reassoc", "contract", "nsz"}
TIERS = 16     # rows split by distance at the build: a step reads only the tiers it needs


@njit(cache=True, error_model="numpy")
def scaled_offsets(line, blen, nall, dnum, dfirst):
    """Each sub-particle's signed distance from its rod's centre along the
    axis (0 for a point), so that a step places it with two products and no
    division: ``delta * length`` of place(), the same rounding."""
    dl = np.zeros(dfirst[nall - 1] + dnum[nall - 1] if nall else 0)
    for i in range(nall):
        if line[i] >= 0:
            n = dnum[i]
            for m in range(n):
                dl[dfirst[i] + m] = sub_offset(m, n) * blen[line[i]]
    return dl


@njit(cache=True, error_model="numpy", inline="always")
def place_scaled(x, line, btheta, nall, dnum, dfirst, dl, sx, sy):
    """place()'s positions from scaled_offsets(), bit for bit (both take
    the axes from one kernel, geometry.axes: inlined here, its polynomial
    under this kernel's fast-math contraction differed from place()'s by an
    ulp, and a restart, whose first step tallies energy with the rod-pair
    kernel, no longer continued a run exactly); returns the axes."""
    ca, sa = axes(line, btheta, nall)
    for i in range(nall):
        c = ca[i]
        s = sa[i]
        xi = x[i, 0]
        yi = x[i, 1]
        for m in range(np.uint64(dfirst[i]), np.uint64(dfirst[i] + dnum[i])):  # no wrap test
            sx[m] = xi + dl[m] * c
            sy[m] = yi + dl[m] * s
    return ca, sa


@njit(cache=True, error_model="numpy")
def geometry(x, line, blen, btheta, nall, dnum, dfirst, ox, oy, sx, sy):
    """Place the sub-particles; return each rod's span (the distance of its
    outermost sub-particle from its centre) and axis (any unit vector for a
    point): what both lists' builds read."""
    place(x, line, blen, btheta, nall, dnum, dfirst, ox, oy, sx, sy, 0)
    sp = np.zeros(nall)
    for i in range(nall):
        if line[i] >= 0:
            sp[i] = 0.5 * blen[line[i]] * (1.0 - 1.0 / dnum[i])
    ux, uy = axes(line, btheta, nall)
    return sp, ux, uy


@njit(cache=True, error_model="numpy", inline="always")
def _sort_rod(i, c, cand, cand_row, cslot, count, start, tier_end, row, partner, kind, nent):
    """Append rod i's ``c`` candidates (tier << 32 | partner, and their own
    sub-particles ``cand_row``) to one list in tier order (a stable counting
    sort: within a tier, in the order found); return the list's new number
    of entries (entries past its length are counted, not written)."""
    start[i] = nent
    for t in range(TIERS):
        count[t] = 0
    for e in range(np.uint64(c)):
        count[np.uint64(cand[e]) >> np.uint64(32)] += 1
    for t in range(TIERS):
        nent += count[t]
        tier_end[i, t] = nent
        count[t] = nent - count[t]        # where tier t's entries start
    if nent <= len(partner):
        for e in range(np.uint64(c)):          # unsigned: no wrap-around test
            t = np.uint64(cand[e]) >> np.uint64(32)
            k = np.uint64(count[t])
            row[k] = cand_row[e]
            partner[k] = cand[e] & 0xFFFFFFFF
            if len(kind) > 1:
                kind[k] = cslot[e]
            count[t] = k + 1
    return nent


@njit(cache=True, error_model="numpy", inline="always")
def _grown(a, cap):
    """``a`` (rows of candidates) with room for ``cap`` per row, its
    contents kept."""
    b = np.empty((a.shape[0], cap), a.dtype)
    b[:, :a.shape[1]] = a
    return b


@njit(cache=True, error_model="numpy")
def build(x, line, blen, atype, nlocal, neigh, firstneigh, numneigh, cut, cutsub,
          skin_seg, dnum, dfirst, sx, sy, sp, ux, uy, start, tier_end, row, partner, kind,
          cstart, ctier_end, crow, cpartner, ckind):
    """Fill both sub-particle pair lists in one pass over the listed rod
    pairs; return their numbers of entries.

    The ``c`` list holds the rod pairs that can have a term within the
    sub-cutoff while their centres are beyond the pair cutoff (span_i +
    span_j + cutsub >= cut; two points never: their one term is the centre
    distance), whose terms compute() must test; the other list all the
    others.  ``start[i]:start[i+1]`` are the entries of owned rod i (one
    row per rod: a row per sub-particle, a few terms long, cost a
    mispredicted loop end each), in TIERS tiers by their distance at the
    build: entries closer than the sub-cutoff plus t + 1 TIERS-th of the
    segment skin end at ``tier_end[i, t]`` (a step on which rod i and any
    other came at most that much closer to each other needs no more:
    rod_tiers()).  ``row`` is the owned sub-particle of each entry,
    ``partner`` the other one, ``kind`` (unless it has length 1: one
    coefficient set) its coefficient slot (type pair; point-point pairs,
    which interact within the pair cutoff, in the second half of the
    slots).  A list that does not fit is counted, not written: the caller
    grows it and builds again.  Positions, spans and axes: from geometry().
    """
    nt1 = cut.shape[0]
    nmax = 0
    for i in range(nlocal):
        nmax = max(nmax, numneigh[i])
    rods = np.empty(nmax, np.uint64)     # rod i's listed partners, their slots,
    slots = np.empty(nmax, np.int64)     # lists (1: tested), sub-cutoffs (two
    tested = np.empty(nmax, np.int64)    # points: the cutoff) and squared reach
    inner = np.empty(nmax)
    reachsq = np.empty(nmax)
    per_w = TIERS / skin_seg
    typed = len(kind) > 1
    cap = 16                             # one rod's candidates per list: tier <<
    cand = np.empty((2, cap), np.int64)  # 32 | partner, own sub-particle, slot
    cand_row = np.empty((2, cap), np.int64)
    cslot = np.empty((2, cap if typed else 0), np.int64)
    count = np.zeros(TIERS, np.int64)
    nc = np.zeros(2, np.int64)
    nent = 0
    ncent = 0
    for i in range(nlocal):
        ti = atype[i]
        m = 0
        for jj in range(firstneigh[i], firstneigh[i] + numneigh[i]):
            j = neigh[jj]
            tj = atype[j]
            points = line[i] < 0 and line[j] < 0
            tested[m] = not points and sp[i] + sp[j] + cutsub[ti, tj] >= cut[ti, tj]
            if points:
                inner[m] = cut[ti, tj]
                slots[m] = nt1 * nt1 + ti * nt1 + tj
            else:
                inner[m] = cutsub[ti, tj]
                slots[m] = ti * nt1 + tj
            rods[m] = j
            reachsq[m] = (inner[m] + skin_seg) ** 2
            m += 1
        nc[:] = 0
        a0 = dfirst[i]
        na = dnum[i]
        for q in range(m):
            j = rods[q]
            # the sub-particles of i within the reach of rod j's span: an
            # interval (the distance to a segment is convex along i's axis),
            # found without a branch per sub-particle
            xj = x[j, 0]
            yj = x[j, 1]
            uxj = ux[j]
            uyj = uy[j]
            spj = sp[j]
            lim = reachsq[q] * (1.0 + 1e-12)
            alo = na
            ahi = 0
            for e in range(na):
                px = sx[a0 + e] - xj
                py = sy[a0 + e] - yj
                along = px * uxj + py * uyj
                h = py * uxj - px * uyj
                off = along - min(max(along, -spj), spj)
                ok = h * h + off * off < lim
                alo = min(alo, e if ok else na)
                ahi = max(ahi, e + 1 if ok else 0)
            # room for what they can add: each at most the b range of
            # index_range() (its width, plus its roundings) or all of rod j
            nb = dnum[j]
            if nb >= PRUNE_MIN:
                nb = min(nb, int(2.0 * math.sqrt(reachsq[q]) * nb / blen[line[j]]) + 8)
            need = max(nc[0], nc[1]) + (ahi - alo) * nb + 1
            if cap < need:
                cap = 2 * need
                cand = _grown(cand, cap)
                cand_row = _grown(cand_row, cap)
                if typed:
                    cslot = _grown(cslot, cap)
            lst = tested[q]
            c = np.uint64(nc[lst])         # unsigned indices: no wrap-around test
            rq = reachsq[q]
            iq = inner[q]
            b0 = dfirst[j]
            for a in range(a0 + alo, a0 + ahi):
                xa = sx[a]
                ya = sy[a]
                blo, bhi = b0, b0 + dnum[j]
                if dnum[j] >= PRUNE_MIN:
                    mlo, mhi = index_range(xa - xj, ya - yj, uxj, uyj, blen[line[j]],
                                           dnum[j], rq, math.sqrt(rq))
                    blo, bhi = b0 + mlo, b0 + mhi
                for b in range(np.uint64(blo), np.uint64(bhi)):
                    dx = xa - sx[b]
                    dy = ya - sy[b]
                    rsq = dx * dx + dy * dy
                    # tier: whole TIERS-ths of the skin beyond the sub-cutoff
                    t = int((math.sqrt(rsq) - iq) * per_w)
                    cand[lst, c] = (np.uint64(min(max(t, 0), TIERS - 1)) << np.uint64(32)) | b
                    cand_row[lst, c] = a
                    if typed:
                        cslot[lst, c] = slots[q]
                    c += np.uint64(rsq < rq)
            nc[lst] = c
        nent = _sort_rod(i, nc[0], cand[0], cand_row[0], cslot[0],
                         count, start, tier_end, row, partner, kind, nent)
        if nc[1]:
            ncent = _sort_rod(i, nc[1], cand[1], cand_row[1], cslot[1],
                              count, cstart, ctier_end, crow, cpartner, ckind, ncent)
        else:                     # the common empty row of the c list: no sort
            cstart[i] = ncent
            ctier_end[i, :] = ncent
    start[nlocal] = nent
    cstart[nlocal] = ncent
    return nent, ncent


@njit(cache=True, error_model="numpy")
def rod_tiers(x, xhold, line, btheta, thetahold, halflen, nlocal, far, width, tier):
    """The last tier each owned rod's row needs on this step: its own
    farthest point moved |dr| + (l/2)|d theta| since the build, any other
    rod's at most ``far`` (the largest over all rods and ranks, with the box
    motion), so their sub-particles came at most the sum closer.  Most rods
    move far less than the fastest one, so a row reads fewer tiers than one
    bound for all would let it (``far`` infinite, or NaN from a non-finite
    position: every tier)."""
    top = TIERS - 1
    for i in range(nlocal):
        dx = x[i, 0] - xhold[i, 0]
        dy = x[i, 1] - xhold[i, 1]
        d = math.sqrt(dx * dx + dy * dy)
        if line[i] >= 0:
            d += halflen[i] * turn(btheta[line[i]], thetahold[i])
        reach = (d + far) * (1.0 + 1e-9) + 1e-12        # a margin far above round-off
        tier[i] = int(reach / width) if reach < top * width else top


@njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")
def terms(x, sx, sy, sfx, sfy, start, tier_end, tier, row, partner, kind, rod, csq, term1,
          term2, centsq, uniform, centre, energy):
    """The loop over one list's entries (each rod's tiers 0..``tier`` of
    it): one coefficient set (``uniform``: slot 0's) or the entry's own
    slot; with ``centre`` a term counts only while its rods' centres are
    within the pair cutoff; returns the terms' energy if ``energy`` (else
    0).  The flags are constants where compute() inlines it."""
    c0 = csq[0]
    t10 = term1[0]
    t20 = term2[0]
    cc0 = centsq[0]
    eng = 0.0
    for i in range(len(start) - 1):
        for k in range(start[i], tier_end[i, tier[i]]):
            a = row[k]
            b = partner[k]
            if uniform:
                cs, t1, t2, cc = c0, t10, t20, cc0
            else:
                s = kind[k]
                cs, t1, t2, cc = csq[s], term1[s], term2[s], centsq[s]
            dx = sx[a] - sx[b]
            dy = sy[a] - sy[b]
            rsq = dx * dx + dy * dy
            r2inv = 1.0 / rsq
            r6inv = r2inv * r2inv * r2inv
            fpair = r6inv * (t1 * r6inv - t2) * r2inv
            within = rsq < cs
            if centre:
                j = rod[b]
                dxc = x[i, 0] - x[j, 0]
                dyc = x[i, 1] - x[j, 1]
                within = within & (dxc * dxc + dyc * dyc < cc)
            fpair = fpair if within else 0.0
            if energy:
                eng += r6inv * (t1 / 12.0 * r6inv - t2 / 6.0) if within else 0.0
            fx = dx * fpair
            fy = dy * fpair
            sfx[a] += fx
            sfy[a] += fy
            sfx[b] -= fx
            sfy[b] -= fy
    return eng


def _make(uniform, energy):
    """compute() with one coefficient set for every entry (``uniform``) or
    the entry's own slot; tallying energy and virial (``energy``) or not."""

    @njit(cache=True, error_model="numpy", fastmath=FASTMATH)
    def compute(x, f, torque, line, dl, btheta, nall, nrod, dnum, dfirst,
                sx, sy, sfx, sfy, xhold, thetahold, halflen, nlocal, far,
                width, tier, start, tier_end, row, partner, kind, cstart, ctier_end,
                crow, cpartner, ckind, rod, csq, term1, term2, centsq, out):
        """Add the forces and torques of this step's terms to the first
        ``nrod`` rods (all of them with newton on: ghost rods' shares go back
        to their owners; the owned ones with newton off): the list of rod
        pairs that need no centre test, then the ``c`` list of those that do,
        each row to the tier its rod needs (rod_tiers(), into ``tier``);
        ``dl``: scaled_offsets().  With ``energy`` (newton on only), out[0]
        = the terms' energy and out[1:4] = the virial xx, yy, xy as the sum
        of centre x pair force over every rod, ghosts included (LAMMPS's
        virial_fdotr_compute: the same as the sum over rod pairs of centre
        separation x pair force, to round-off).

        The force of each term goes to its two sub-particles (indices
        are unsigned: no wrap-around test per term), then each rod sums its
        sub-particles' forces and their moments about its centre (offsets
        dl along its axis).  Division follows IEEE, as in the rod-pair
        kernel: two sub-particles at zero distance give a NaN force for the
        run's finite-force check.
        """
        ca, sa = place_scaled(x, line, btheta, nall, dnum, dfirst, dl, sx, sy)
        rod_tiers(x, xhold, line, btheta, thetahold, halflen, nlocal, far, width, tier)
        # sfx, sfy are zero here: zeros at the build, then cleared as read
        eng = terms(x, sx, sy, sfx, sfy, start, tier_end, tier, row, partner, kind, rod,
                    csq, term1, term2, centsq, uniform, False, energy)
        if cstart[-1]:
            eng += terms(x, sx, sy, sfx, sfy, cstart, ctier_end, tier, crow, cpartner,
                         ckind, rod, csq, term1, term2, centsq, uniform, True, energy)
        wxx = 0.0
        wyy = 0.0
        wxy = 0.0
        for i in range(nrod):
            fx = 0.0
            fy = 0.0
            mx = 0.0          # the torque about the centre: the sub-particles'
            my = 0.0          # offsets are dl times the axis
            for a in range(np.uint64(dfirst[i]), np.uint64(dfirst[i] + dnum[i])):
                fx += sfx[a]
                fy += sfy[a]
                mx += dl[a] * sfx[a]
                my += dl[a] * sfy[a]
                sfx[a] = 0.0          # cleared as read: no separate pass over
                sfy[a] = 0.0          # arrays that outgrow the cache (40,000 rods)
            f[i, 0] += fx
            f[i, 1] += fy
            torque[i] += ca[i] * my - sa[i] * mx
            if energy:
                wxx += x[i, 0] * fx
                wyy += x[i, 1] * fy
                wxy += x[i, 0] * fy
        if nrod < nall:                   # newton off: the ghosts' shares unread
            sfx[dfirst[nrod]:] = 0.0
            sfy[dfirst[nrod]:] = 0.0
        if energy:
            out[0] = eng
            out[1] = wxx
            out[2] = wyy
            out[3] = wxy

    return compute


compute_uniform = _make(True, False)
compute_typed = _make(False, False)
compute_uniform_energy = _make(True, True)
compute_typed_energy = _make(False, True)


def coefficient_slots(cutsq, cutsubsq, epsilon, sigma):
    """(csq, term1, term2, centsq) per slot: type pair ti * nt1 + tj for
    terms between sub-particles (sub-cutoff), nt1^2 + the same for two point
    particles (pair cutoff); centsq: the squared pair cutoff of the centres."""
    sig3 = sigma * sigma * sigma
    sig6 = sig3 * sig3
    term2 = (24.0 * epsilon * sig6).ravel()
    term1 = (2.0 * term2.reshape(sig6.shape) * sig6).ravel()
    return (np.concatenate([cutsubsq.ravel(), cutsq.ravel()]),
            np.concatenate([term1, term1]), np.concatenate([term2, term2]),
            np.concatenate([cutsq.ravel(), cutsq.ravel()]))

