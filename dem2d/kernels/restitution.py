"""Restitution input per collision: the damping mass of each contact of a pair.

With ``damping coeff_restitution`` a collision of stiffness K and effective
mass M needs the damping coefficient zeta sqrt(M K) to rebound with the
requested e.  A rod pair (or a rod and a wall) touching at several contacts
at once (side on, flat on a floor) is one collision: K is the sum of its
contacts' stiffnesses k_c = F_el/delta (weighted as their damping), M the
kinematic effective mass of the pair at the stiffness-weighted contact
centre along the stiffness-weighted normal,
  1/M = 1/m_i + (r_ci x n)^2/I_i + 1/m_j + (r_cj x n)^2/I_j,
and contact c gets the share k_c/K of the damping: coefficient zeta
sqrt(m_c k_c) with m_c = M k_c / K (so a single contact has zeta sqrt(M k)).
A centred impact (end to end, a T, side on, flat) then has M = the
translational m_eff and e is exact at every speed; each contact's damping
force still opposes its own normal velocity, so any motion stays passive.
"""

from numba import njit


@njit(cache=True, error_model="numpy", inline="always")
def approach_mass(inv_mi, inv_ii, inv_mj, inv_ij, ksum, cxs, cys, nxs, nys,
                  xi, yi, xj, yj):
    """M from the stiffness-weighted sums (ksum, ksum c, ksum n); inverse
    masses and moments of inertia (0 for a wall)."""
    cx = cxs / ksum
    cy = cys / ksum
    nn = (nxs * nxs + nys * nys) ** 0.5
    if nn == 0.0:
        return 1.0 / (inv_mi + inv_mj)
    nx = nxs / nn
    ny = nys / nn
    li = (cx - xi) * ny - (cy - yi) * nx
    lj = (cx - xj) * ny - (cy - yj) * nx
    return 1.0 / (inv_mi + inv_mj + li * li * inv_ii + lj * lj * inv_ij)


@njit(cache=True, error_model="numpy", inline="always")
def inv_inertia(m, h):
    """1/I of a rod of mass m and half length h (I = m (2h)^2 / 12)."""
    return 3.0 / (m * h * h) if h > 0.0 else 0.0
