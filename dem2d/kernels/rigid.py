"""Rigid bodies of rods in 2D (fix rigid, rigid/small): per-step kernels.

A body is a centre ``xcm``, a unit quaternion restricted to rotations about z,
stored as its two non-zero components ``q = (q0, q3)`` (LAMMPS keeps the full
quaternion; in 2D the x and y parts stay exactly 0), velocities ``vcm``, the
angular momentum ``angmom`` (z) and the moment ``izz`` about the centre.  The
rotation matrix of q has columns ex = (q0^2 - q3^2, 2 q0 q3), ey = (-2 q0 q3,
q0^2 - q3^2): exactly LAMMPS's q_to_exyz with q1 = q2 = 0, so positions follow
LAMMPS's arithmetic.  The body angle is 2 acos(q0) with the sign of q3.

Rod i of body b sits at ``xcm + R(q) displace[i]`` minus its periodic image
offset ``xcmimage[i]`` (image flags relative to the body's), its angle is
``orient[i] + body angle``, its velocity ``vcm + w x (R displace)``.
"""

import math

from numba import njit

from .langevin import uniform


@njit(cache=True, error_model="numpy", inline="always")
def _shift(img, h0, h1, hxy):
    return img[0] * h0 + img[1] * hxy, img[1] * h1


@njit(cache=True, error_model="numpy")
def body_sums(x, f, torque, body, xcmimage, xcm, nloc, h0, h1, hxy, out):
    """Force (fx, fy) and torque about the centre of each body from the owned
    rods (rows of ``out``, zeroed first): rod forces at their unwrapped centres
    plus the rods' own torques."""
    out[:, :] = 0.0
    for i in range(nloc):
        b = body[i]
        if b < 0:
            continue
        sx, sy = _shift(xcmimage[i], h0, h1, hxy)
        dx = x[i, 0] + sx - xcm[b, 0]
        dy = x[i, 1] + sy - xcm[b, 1]
        out[b, 0] += f[i, 0]
        out[b, 1] += f[i, 1]
        out[b, 2] += dx * f[i, 1] - dy * f[i, 0] + torque[i]


@njit(cache=True, error_model="numpy", inline="always")
def _omega(lz, izz, q0, q3):
    """LAMMPS's angmom_to_omega in 2D: (L . ez) / Izz times ez, ez = (0, 0, |q|^2)."""
    if izz == 0.0:
        return 0.0
    s = q0 * q0 + q3 * q3
    return lz * s / izz * s


@njit(cache=True, error_model="numpy", inline="always")
def _normalize(a, b):
    norm = 1.0 / math.sqrt(a * a + b * b)
    return a * norm, b * norm


@njit(cache=True, error_model="numpy")
def initial_integrate(masstotal, xcm, vcm, fcm, angmom, torque, omega, izz, quat,
                      fflag, tflag, dtf, dtv, dtq):
    """Half kick of vcm and angmom, full drift of xcm, and LAMMPS's Richardson
    quaternion update (full step against two half steps), which for a rotation
    about z is exact arithmetic on (q0, q3)."""
    for b in range(len(masstotal)):
        dtfm = dtf / masstotal[b]
        vcm[b, 0] += dtfm * fcm[b, 0] * fflag[b, 0]
        vcm[b, 1] += dtfm * fcm[b, 1] * fflag[b, 1]
        xcm[b, 0] += dtv * vcm[b, 0]
        xcm[b, 1] += dtv * vcm[b, 1]
        angmom[b] += dtf * torque[b] * tflag[b]
        q0, q3 = quat[b, 0], quat[b, 1]
        w = _omega(angmom[b], izz[b], q0, q3)
        f0, f3 = _normalize(q0 - dtq * w * q3, q3 + dtq * w * q0)
        h0, h3 = _normalize(q0 - 0.5 * dtq * w * q3, q3 + 0.5 * dtq * w * q0)
        w = _omega(angmom[b], izz[b], h0, h3)
        h0, h3 = _normalize(h0 - 0.5 * dtq * w * h3, h3 + 0.5 * dtq * w * h0)
        quat[b, 0], quat[b, 1] = _normalize(2.0 * h0 - f0, 2.0 * h3 - f3)
        omega[b] = w


@njit(cache=True, error_model="numpy")
def final_integrate(masstotal, vcm, fcm, angmom, torque, omega, izz, quat,
                    fflag, tflag, dtf):
    for b in range(len(masstotal)):
        dtfm = dtf / masstotal[b]
        vcm[b, 0] += dtfm * fcm[b, 0] * fflag[b, 0]
        vcm[b, 1] += dtfm * fcm[b, 1] * fflag[b, 1]
        angmom[b] += dtf * torque[b] * tflag[b]
        omega[b] = _omega(angmom[b], izz[b], quat[b, 0], quat[b, 1])


@njit(cache=True, error_model="numpy", inline="always")
def body_angle(q0, q3):
    a = 2.0 * math.acos(min(1.0, max(-1.0, q0)))
    return a if q3 >= 0.0 else -a


@njit(cache=True, error_model="numpy", inline="always")
def wrap_angle(t):
    while t <= -math.pi:
        t += 2.0 * math.pi
    while t > math.pi:
        t -= 2.0 * math.pi
    return t


@njit(cache=True, error_model="numpy")
def set_xv(x, v, omega_atom, line, btheta, body, displace, orient, xcmimage, xcm,
           vcm, omega, quat, nloc, h0, h1, hxy, positions):
    """Rods from their bodies: velocity and spin always; with ``positions``
    also centre and angle (LAMMPS's set_xv; without, its set_v)."""
    for i in range(nloc):
        b = body[i]
        if b < 0:
            continue
        q0, q3 = quat[b, 0], quat[b, 1]
        c = q0 * q0 - q3 * q3
        s = 2.0 * q0 * q3
        dx = c * displace[i, 0] - s * displace[i, 1]
        dy = s * displace[i, 0] + c * displace[i, 1]
        w = omega[b]
        v[i, 0] = -w * dy + vcm[b, 0]
        v[i, 1] = w * dx + vcm[b, 1]
        omega_atom[i] = w
        if positions:
            x[i, 0] = dx + ((xcm[b, 0] - xcmimage[i, 0] * h0) - xcmimage[i, 1] * hxy)
            x[i, 1] = dy + (xcm[b, 1] - xcmimage[i, 1] * h1)
            if line[i] >= 0:
                btheta[line[i]] = wrap_angle(orient[i] + body_angle(q0, q3))


@njit(cache=True, error_model="numpy")
def uniforms(seed, step, out):
    """Uniform numbers in [0, 1) for body b, component c, from (seed, b+1, step, c)."""
    for b in range(out.shape[0]):
        for c in range(out.shape[1]):
            out[b, c] = uniform(seed, b + 1, step, c)


@njit(cache=True, error_model="numpy")
def set_omega(angmom, izz, quat, omega):
    """Angular velocities from angular momenta, as final_integrate computes them."""
    for b in range(len(angmom)):
        omega[b] = _omega(angmom[b], izz[b], quat[b, 0], quat[b, 1])
