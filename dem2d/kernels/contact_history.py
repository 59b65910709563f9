"""Moving pair contact history between neighbor-list entries and per-rod rows.

Per entry (one neighbor pair jj, four terms k): hdisp[4 jj + k] (2 floats),
hact[4 jj + k] (touching).  Per owned rod i, up to maxc rows:
partner[i, s] (tag, -1 = empty), term[i, s], disp[i, s] (2 floats); a rod's
rows are filled from slot 0 on, so its first empty slot ends them.
"""

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def count_active(hact, owner, mirror, nent, nrod):
    """Number of touching terms per rod: its own, and (newton off) the mirror
    copies it keeps of pairs computed by an owned partner (mirror[m] >= 0)."""
    count = np.zeros(nrod, np.int64)
    for m in range(nent):
        # summed, not tested term by term: whether a term touches is unpredictable
        c = np.int64(hact[4 * m]) + hact[4 * m + 1] + hact[4 * m + 2] + hact[4 * m + 3]
        count[owner[m]] += c
        if mirror[m] >= 0:
            count[mirror[m]] += c
    return count


@njit(cache=True, error_model="numpy")
def entries(tag, neigh, firstneigh, numneigh, nlocal, nent, newton):
    """Per list entry: owner rod, partner tag, owner tag, and (newton off, an
    owned partner) the partner's index for the mirror copy, else -1."""
    owner = np.empty(nent, np.int64)
    ptag = np.empty(nent, np.int64)
    otag = np.empty(nent, np.int64)
    mirror = np.empty(nent, np.int64)
    for i in range(nlocal):
        for jj in range(firstneigh[i], firstneigh[i] + numneigh[i]):
            j = neigh[jj]
            owner[jj] = i
            ptag[jj] = tag[j]
            otag[jj] = tag[i]
            mirror[jj] = j if not newton and j < nlocal else -1
    return owner, ptag, otag, mirror


@njit(cache=True, error_model="numpy")
def to_rows(hdisp, hact, owner, ptag, mirror, otag, nent, partner, term, disp):
    """Write every touching term into its owner's rows (rows must be empty).

    With ``mirror[m] >= 0`` (newton off, owned partner) the partner also keeps
    the term as seen from its side (term k <-> k+2 mod 4, displacement
    negated), so the history is there if the pair later becomes a pair with a
    ghost, which newton off computes on both sides."""
    fill = np.zeros(partner.shape[0], np.int64)
    for m in range(nent):
        i = owner[m]
        for k in range(4):
            h = 4 * m + k
            if hact[h]:
                s = fill[i]
                partner[i, s] = ptag[m]
                term[i, s] = k
                disp[i, s, 0] = hdisp[h, 0]
                disp[i, s, 1] = hdisp[h, 1]
                fill[i] = s + 1
                j = mirror[m]
                if j >= 0:
                    s = fill[j]
                    partner[j, s] = otag[m]
                    term[j, s] = (k + 2) % 4
                    disp[j, s, 0] = -hdisp[h, 0]
                    disp[j, s, 1] = -hdisp[h, 1]
                    fill[j] = s + 1


@njit(cache=True, error_model="numpy")
def from_rows(partner, term, disp, nlocal, tag, neigh, firstneigh, numneigh,
              hdisp, hact):
    """Give each stored term to the new list entry of the same partner tag.

    Terms whose partner is not in the list any more are dropped (a touching
    pair is always listed).  Returns the number of terms placed.
    """
    placed = 0
    maxc = partner.shape[1]
    for i in range(nlocal):
        for s in range(maxc):
            p = partner[i, s]
            if p < 0:
                break                       # rows are a prefix (module docstring)
            for jj in range(firstneigh[i], firstneigh[i] + numneigh[i]):
                if tag[neigh[jj]] == p:
                    h = 4 * jj + term[i, s]
                    hdisp[h, 0] = disp[i, s, 0]
                    hdisp[h, 1] = disp[i, s, 1]
                    hact[h] = 1
                    placed += 1
                    break
    return placed
