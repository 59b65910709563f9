"""One granular contact: elastic law, normal damping, tangential force (pure functions).

Shared by the rod-rod pair kernel and the wall kernel.  ``coef`` is
[Kn, Kt, gamma_n, gamma_t, xmu, limit_damping, zeta, tangential ratio,
Hertz spring (0 hooke, 1 hertz, 2 hertz grown at mid-step)] (see
dem2d/granular.py); the elastic law is Hertz for model 2 (hertz/history),
Hooke otherwise.  zeta > 0 (``damping coeff_restitution``) replaces the
gamma_n law by the damping coefficient zeta sqrt(m_c F_el/delta), m_c the
contact's share of the collision's mass (kernels/restitution.py).
"""

import math

from numba import njit

HERTZ = 2
# slots of a model's coef array (GranModel.coef in dem2d/granular.py)
KN, KT, GAMMAN, GAMMAT, XMU, LIMIT_DAMPING, ZETA, RATIO, HERTZ_SPRING = range(9)
NCOEF = 9


@njit(cache=True, error_model="numpy", inline="always")
def elastic(delta, model, kn, sqrt_reff):
    """(energy phi, force phi', Hertz factor sqrt(delta R_eff) or 1) for delta > 0."""
    if model == HERTZ:
        poly = sqrt_reff * math.sqrt(delta)
        return 0.4 * kn * delta * delta * poly, kn * delta * poly, poly
    return 0.5 * kn * delta * delta, kn * delta, 1.0


@njit(cache=True, error_model="numpy", inline="always")
def hertz_spring(w, nx, ny, vhx, vhy, q, fel, stiff, midstep, dt):
    """One step of the Hertz spring w (force -kt q w, energy kt w^2/2,
    q = (delta R_eff)^(1/4)), discretely passive.

    w is the spring rotated into the current tangent t = (-ny, nx) (one line
    in 2D, so w is a signed scalar along t); the step's tangential displacement
    is a = v_t dt with the half-step velocity vh.  Velocity Verlet applies the
    force F_n over the half steps around t_n, so over a whole contact the
    bodies lose exactly the sum of the trapezoid works -(F_(n-1) + F_n) a_n / 2
    (up to the tangent turning between steps).  The update keeps every step
    passive in that sense:
        kt (w_n^2 - w_(n-1)^2) / 2 <= kt (q_n w_n + q_(n-1) w_(n-1)) a_n / 2,
    with q_(n-1) from the overlap at the start of the step, delta + v_n dt
    (exact for a contact translating along a fixed normal).  The states that
    satisfy it are the interval |w_n - q a/2| <= sqrt(disc)/2.  Sticking adds
    q a, with q at the end of the step or, if ``midstep`` (dissipation
    predicted), at the mid-step overlap (second order), moved into the
    interval if outside (by O(a dq) and O(a^2 dq) respectively); the
    Coulomb return mapping (dissipative) then moves w_n towards 0 inside the
    interval, so a switch from stick to slip or back within the step stays
    passive.  A spring crossing zero while the contact shrinks may have no
    passive state for the factor q_n: that step's force factor is then raised
    towards q_(n-1) just enough (|w_n| <= q_(n-1) |a|, the force is tiny).  A
    spring that must slip from one Coulomb limit through zero to the other
    within one step (a contact about to open) has none at all.  fel / stiff
    is delta.  Returns (w_n, the force factor).
    """
    a = (vhy * nx - vhx * ny) * dt
    start = 1.0                                  # delta_(n-1) / delta_n
    if fel > 0.0:
        start += dt * (vhx * nx + vhy * ny) * stiff / fel
    q0 = q * math.sqrt(math.sqrt(start)) if start > 0.0 else 0.0
    # w_n = w + y, passive iff y^2 + b y - c <= 0
    b = 2.0 * w - q * a
    c = (q + q0) * w * a
    disc = b * b + 4.0 * c
    if disc < 0.0:
        # crossing zero while the stiffness drops: no passive state for the
        # factor q; the smallest factor above it that has one (a double root)
        u = 2.0 * w / a + q0
        fac = math.sqrt(q0 * q0 - u * u)
        return 0.5 * fac * a, fac
    # the increment, clamped into the interval
    y = q * a
    if midstep:
        mid = 0.5 * (1.0 + start)
        y = q * math.sqrt(math.sqrt(mid)) * a if mid > 0.0 else 0.0
    big = -0.5 * (b + math.copysign(math.sqrt(disc), b))
    small = -c / big if big != 0.0 else 0.0
    return w + min(max(y, min(big, small)), max(big, small)), q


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
    if not history:
        # no history: tangential damping capped by Coulomb
        vtx = vrx - vn * nx
        vty = vry - vn * ny
        vt = math.sqrt(vtx * vtx + vty * vty)
        ft = gt * vt
        if ft > fmax:
            ft = fmax
        if vt > 0.0:
            return fdamp, -ft * vtx / vt, -ft * vty / vt, sx, sy
        return fdamp, 0.0, 0.0, sx, sy
    # Cundall-Strack spring.  In 2D the tangent plane is the line
    # t = (-ny, nx): the rotated spring (|s| t signed as s.t, zero if s is
    # normal), the slip velocity and the tangential force are signed scalars
    # along t, so a force's size is abs() (no square root) and a Coulomb cap
    # is min() (no division, no branch: whether a contact slips is
    # unpredictable, and the test would wait for the end of the law's chain)
    tx = -ny
    ty = nx
    s0 = math.sqrt(sx * sx + sy * sy)
    st = sy * nx - sx * ny
    w = math.copysign(s0, st) if st != 0.0 else 0.0
    vt = vrx * tx + vry * ty
    # stored: w = sqrt(poly) xi, so the spring energy is kt w^2 / 2 at any
    # overlap and the force -kt sqrt(poly) w; hooke: poly = 1, w = xi
    root = math.sqrt(poly)
    if update and coef[HERTZ_SPRING] != 0.0:
        w, root = hertz_spring(w, nx, ny, vhx, vhy, root, fel, coef[KN] * poly,
                               coef[HERTZ_SPRING] > 1.0, dt)
    elif update:
        w += (vhx * tx + vhy * ty) * dt
    # the spring alone slips at the Coulomb limit (return mapping onto
    # |kt sqrt(poly) w| = fmax): it never holds more than the limit, whatever the
    # damping coefficient does from one step to the next
    fs = -root * kt * w
    if update:
        w *= min(1.0, fmax / abs(fs))      # 1 unless slipping (min(1, nan) is 1)
    fs = math.copysign(min(abs(fs), fmax), fs)
    # spring plus damping, capped as a whole
    ft = fs - poly * gt * vt
    ft = math.copysign(min(abs(ft), fmax), ft)
    if update:
        return fdamp, ft * tx, ft * ty, w * tx, w * ty
    return fdamp, ft * tx, ft * ty, sx, sy
