"""One granular contact: elastic law, normal damping, tangential force (pure functions).

Shared by the rod-rod pair kernel and the wall kernel.  ``coef`` is
[Kn, Kt, gamma_n, gamma_t, xmu, limit_damping, zeta, tangential ratio,
mid-step Hertz spring] (see
dem2d/granular.py); the elastic law is Hertz for model 2 (hertz/history),
Hooke otherwise.  zeta > 0 (``damping coeff_restitution``) replaces the
gamma_n law by the damping coefficient zeta sqrt(m_c F_el/delta), m_c the
contact's share of the collision's mass (kernels/restitution.py).
"""

import math

from numba import njit

HERTZ = 2
# slots of a model's coef array (GranModel.coef in dem2d/granular.py)
KN, KT, GAMMAN, GAMMAT, XMU, LIMIT_DAMPING, ZETA, RATIO, MIDSTEP_GROWTH = range(9)
NCOEF = 9


@njit(cache=True, error_model="numpy", inline="always")
def elastic(delta, model, kn, sqrt_reff):
    """(energy phi, force phi', Hertz factor sqrt(delta R_eff) or 1) for delta > 0."""
    if model == HERTZ:
        poly = sqrt_reff * math.sqrt(delta)
        return 0.4 * kn * delta * delta * poly, kn * delta * poly, poly
    return 0.5 * kn * delta * delta, kn * delta, 1.0


@njit(cache=True, error_model="numpy", inline="always")
def dissipative(fel, poly, nx, ny, vrx, vry, vhx, vhy, meff, mrest, coef, history,
                sx, sy, update, dt):
    """Normal damping and tangential force of one contact.

    n = (nx, ny) points from the other body to this one; vr is this body's
    velocity minus the other's at the contact point, the one damping sees,
    and vh the half-step one the spring integrates (the same unless
    ``dissipation predicted``, dem2d/granular.py); fel >= 0 is the elastic
    normal force of this contact; meff the pair's m_eff (gamma laws) and
    mrest this contact's damping mass for restitution input
    (kernels/restitution.py).  (sx, sy) is the tangential spring
    displacement (``history``: Cundall-Strack spring; otherwise the
    tangential force is pure damping capped by Coulomb).  The spring slips by
    itself at the Coulomb limit and the spring-plus-damping force is capped
    again: in 2D the tangent is one line, so while the spring resists the
    slip the capped force does at least the work the spring stores (passive),
    and friction opposes a sliding contact's slip.  Returns (fdamp, ftx, fty, sx, sy): the
    normal damping force (along n), the tangential force, and the updated
    displacement (unchanged unless ``update``).
    """
    kt = coef[KT]
    gamman = coef[GAMMAN]
    gammat = coef[GAMMAT]
    xmu = coef[XMU]
    zeta = coef[ZETA]
    vn = vrx * nx + vry * ny
    # gt: tangential damping per unit Hertz factor (force = poly gt v_t)
    if zeta != 0.0:
        # restitution input: F_el/delta = Kn poly for both laws
        etan = zeta * math.sqrt(coef[KN] * mrest * poly)
        fdamp = -etan * vn
        gt = gammat * meff + coef[RATIO] * etan / poly
    else:
        fdamp = -gamman * meff * vn * poly
        gt = gammat * meff
    fn = fel + fdamp
    if coef[LIMIT_DAMPING] != 0.0 and fn < 0.0:      # limit_damping: never attractive
        fdamp = -fel
        fn = 0.0
    fmax = xmu * abs(fn)
    vtx = vrx - vn * nx
    vty = vry - vn * ny
    if not history:
        # no history: tangential damping capped by Coulomb
        vt = math.sqrt(vtx * vtx + vty * vty)
        ft = gt * vt
        if ft > fmax:
            ft = fmax
        if vt > 0.0:
            return fdamp, -ft * vtx / vt, -ft * vty / vt, sx, sy
        return fdamp, 0.0, 0.0, sx, sy
    # Cundall-Strack spring: rotate into the current tangent plane (keep |s|)
    s0 = math.sqrt(sx * sx + sy * sy)
    sn = sx * nx + sy * ny
    rx = sx - sn * nx
    ry = sy - sn * ny
    r = math.sqrt(rx * rx + ry * ry)
    if r > 0.0:
        rx *= s0 / r
        ry *= s0 / r
    # stored: w = sqrt(poly) xi, so the spring energy is kt |w|^2 / 2 at any
    # overlap and the force -kt poly xi = -kt sqrt(poly) w (a Hertz contact
    # growing or shrinking rescales xi by sqrt(poly_old / poly_new): it
    # neither creates nor destroys spring energy); hooke: poly = 1, w = xi
    root = math.sqrt(poly)
    if update:
        vhn = vhx * nx + vhy * ny
        # the increment is sqrt(poly) v_t dt at mid-step: coef[MIDSTEP_GROWTH] (Hertz
        # with dissipation predicted) takes the overlap there, delta + vn dt/2
        # (fel = Kn delta poly), not the end-of-step one (first order)
        grow = root
        if coef[MIDSTEP_GROWTH] != 0.0:
            mid = 1.0 + 0.5 * dt * vhn * coef[KN] * poly / fel
            grow = root * math.sqrt(math.sqrt(mid)) if mid > 0.0 else 0.0
        rx += grow * (vhx - vhn * nx) * dt
        ry += grow * (vhy - vhn * ny) * dt
    # the spring alone slips at the Coulomb limit (return mapping onto
    # |kt sqrt(poly) w| = fmax): it never holds more than the limit, whatever the
    # damping coefficient does from one step to the next
    fsx = -root * kt * rx
    fsy = -root * kt * ry
    fs = math.sqrt(fsx * fsx + fsy * fsy)
    if fs > fmax:
        scale = fmax / fs
        fsx *= scale
        fsy *= scale
        if update:
            rx *= scale
            ry *= scale
    # spring plus damping, capped as a whole
    ftx = fsx - poly * gt * vtx
    fty = fsy - poly * gt * vty
    ft = math.sqrt(ftx * ftx + fty * fty)
    if ft > fmax:
        ftx *= fmax / ft
        fty *= fmax / ft
    if update:
        return fdamp, ftx, fty, rx, ry
    return fdamp, ftx, fty, sx, sy
