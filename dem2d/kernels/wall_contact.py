"""One contact of a rod with a wall surface: the force law and its application.

Shared by fix wall/gran (kernels/wall_gran.py) and fix wall/gran/region
(kernels/wall_region.py).  The rod's point e (an end disc centre or a side
point, radius r) is at distance r - delta from the surface along the unit
normal n (from the wall to the rod); the force acts at the middle of the
overlap, c = e - n (r - delta/2).  The surface there moves at
(vx, vy) + w z x (c - p), surf[row, col:col + 5] = [vx, vy, w, px, py] (a
sliding, moving or turning wall), which enters the relative velocity.  Damping sees the velocities vd, wd (v, omega
or the predicted ones of ``dissipation predicted``), the friction spring the
half-step v, omega.  Elastic force times wel, damping and friction times wdis
(the weights of a polygon obstacle's terms; 1 for a smooth surface).
"""

from numba import njit

from .gran_contact import KN, dissipative, elastic


@njit(cache=True, error_model="numpy", inline="always")
def wall_contact(ex, ey, nx, ny, delta, r, wel, wdis, surf, row, col, xi, yi, vix,
                 viy, wi, vdx, vdy, wdi, meff, mk, model, coef, history, update, dt,
                 sx, sy, sqrt_reff):
    """One contact of a rod with centre (xi, yi), half-step velocity (vix, viy,
    wi) and damping velocity (vdx, vdy, wdi); (sx, sy) is its tangential
    spring.  m_eff = meff; mk = M/K of the contact's collision for
    restitution input (kernels/restitution.py: damping mass M k_c/K with
    k_c = F_el/delta), 0 for the damping mass meff.  Returns (elastic energy
    times wel, fx, fy, torque, cx, cy, sx, sy): the force on the rod, its
    torque, where it acts and the new spring.

    Scalars in and out: the callers add the force and store the spring, so
    no array the kernel writes passes through this inlined function (such an
    argument kept an atomic reference count pair around every contact: 30%
    of fix wall/gran's kernel on a 3000-rod pile)."""
    phi, fel, poly = elastic(delta, model, coef[KN], sqrt_reff)
    cx = ex - nx * (r - 0.5 * delta)
    cy = ey - ny * (r - 0.5 * delta)
    fn = wel * fel
    ftx = 0.0
    fty = 0.0
    if wdis > 0.0:
        sw = surf[row, col + 2]
        svx = surf[row, col] - sw * (cy - surf[row, col + 4])
        svy = surf[row, col + 1] + sw * (cx - surf[row, col + 3])
        vhx = vix - wi * (cy - yi) - svx
        vhy = viy + wi * (cx - xi) - svy
        vrx = vdx - wdi * (cy - yi) - svx
        vry = vdy + wdi * (cx - xi) - svy
        mrest = mk * fel / delta if mk > 0.0 else meff
        fdamp, ftx, fty, sx, sy = dissipative(fel, poly, nx, ny, vrx, vry, vhx, vhy,
                                              meff, mrest, coef, history, sx, sy,
                                              update, dt)
        fn += wdis * fdamp
        ftx *= wdis
        fty *= wdis
    elif wel > 0.0:
        sx = 0.0
        sy = 0.0
    fx = fn * nx + ftx
    fy = fn * ny + fty
    tq = (cx - xi) * fy - (cy - yi) * fx
    return wel * phi, fx, fy, tq, cx, cy, sx, sy
