"""Two-rod collisions against the linear spring-dashpot (Hooke) in closed form.

A normal collision of effective mass m_eff = m_i m_j/(m_i + m_j) with
stiffness k and damping force -c m_eff v_n obeys
    delta'' + c delta' + (k/m_eff) delta = 0,
so with w0^2 = k/m_eff and beta = c/(2 w0) the contact lasts
t_c = pi/(w0 sqrt(1 - beta^2)) and ends (delta = 0) with restitution
    e = exp(-pi beta / sqrt(1 - beta^2)).
End to end (collinear) the rods touch at one point: k = Kn, c = gamma_n.
Side on and centred, each end is one contact: k = 2 Kn, c = 2 gamma_n (the
model must not count the ends' vertex-vertex overlaps twice).
"""

import math

import numpy as np
import pytest

from gran_scenes import Scene, rods_data

KN = 1.0e4
MASS = 5.0          # length 5 x density 1
DIV = 1000       # the damping force jumps to 0 at separation: O(gamma dt) error
MEFF = MASS * MASS / (2 * MASS)
BOX = (-50.0, 50.0, -50.0, 50.0)

BODY = """pair_style line/gran/hooke {kn} NULL {gn} NULL 0.0 1
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
timestep {dt}
thermo 0
"""


def analytic(k, c, meff=MEFF):
    w0 = math.sqrt(k / meff)
    beta = c / (2 * w0)
    return math.exp(-math.pi * beta / math.sqrt(1 - beta * beta)), \
        math.pi / (w0 * math.sqrt(1 - beta * beta))


def collide(tmp_path, x, theta, length, v, gamma_n, k_eff, c_eff, normal):
    path = rods_data(tmp_path / "data.pair", BOX, x, theta, length, v=v)
    m = np.broadcast_to(np.asarray(length, float), (2,))      # density 1
    e_th, tc = analytic(k_eff, c_eff, m[0] * m[1] / (m[0] + m[1]))
    dt = tc / DIV
    scene = Scene(path, BODY.format(kn=KN, gn=gamma_n, dt=dt))
    scene.run(int(4 * tc / dt))
    vel = scene.by_tag("v")
    omega = scene.by_tag("omega")
    v_before = (np.asarray(v[0]) - np.asarray(v[1])) @ normal
    v_after = (vel[0] - vel[1]) @ normal
    return -v_after / v_before, e_th, omega


@pytest.mark.parametrize("gamma_n", [4.0, 20.0, 45.0])
def test_end_to_end_restitution(tmp_path, gamma_n):
    gap = 2.5 + 2.5 + 1.0 + 1e-3
    e, e_th, omega = collide(tmp_path, [[-gap / 2, 0.0], [gap / 2, 0.0]], [0.0, 0.0],
                             5.0, [[0.5, 0.0], [-0.5, 0.0]], gamma_n, KN, gamma_n,
                             np.array([1.0, 0.0]))
    assert abs(e / e_th - 1) < 0.01, (e, e_th)
    assert np.abs(omega).max() < 1e-12


@pytest.mark.parametrize("gamma_n", [4.0, 20.0, 45.0])
@pytest.mark.parametrize("short", [5.0, 3.0])
def test_side_on_restitution(tmp_path, gamma_n, short):
    """Centred, parallel: equal lengths (both ends of both rods on each other's
    ends) and a shorter rod on a longer one give the same two contacts."""
    gap = 1.0 + 1e-3
    e, e_th, omega = collide(tmp_path, [[0.0, -gap / 2], [0.0, gap / 2]], [0.0, 0.0],
                             [5.0, short], [[0.0, 0.5], [0.0, -0.5]], gamma_n,
                             2 * KN, 2 * gamma_n, np.array([0.0, 1.0]))
    assert abs(e / e_th - 1) < 0.01, (e, e_th)
    assert np.abs(omega).max() < 1e-9


def test_oblique_frictional_collision_conserves_momenta(tmp_path):
    """Spinning rods meeting at an angle with friction (history): total linear
    and angular momentum (orbital + spin, I = m l^2/12) are kept to round-off."""
    x = np.array([[-2.4, 0.3], [1.9, -0.4]])
    theta = np.array([0.4, -1.1])
    v = np.array([[0.8, -0.1], [-0.6, 0.05]])
    omega = np.array([0.7, -1.3])
    path = rods_data(tmp_path / "data.obl", BOX, x, theta, [5.0, 4.0], v=v, omega=omega)
    scene = Scene(path, """pair_style line/gran/hooke/history 1e4 NULL 20.0 NULL 0.6 1
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
fix 1 all nve/line
timestep 2e-4
thermo 0
""")

    def momenta():
        m = scene.by_tag("rmass")
        xs, vs = scene.by_tag("x"), scene.by_tag("v")
        length = np.array([5.0, 4.0])
        p = (m[:, None] * vs).sum(axis=0)
        lz = np.sum(m * (xs[:, 0] * vs[:, 1] - xs[:, 1] * vs[:, 0])) + \
            np.sum(m * length ** 2 / 12 * scene.by_tag("omega"))
        return p, lz

    p0, l0 = momenta()
    scene.run(10000)
    p1, l1 = momenta()
    v1, w1 = scene.by_tag("v"), scene.by_tag("omega")
    assert np.abs(v1 - v).max() > 0.1 and np.abs(w1 - omega).max() > 0.1   # they met
    scale = np.sum(scene.by_tag("rmass") * np.hypot(*v.T))        # ~8
    assert np.abs(p1 - p0).max() < 1e-14 * scale, p1 - p0          # measured 2e-15
    assert abs(l1 - l0) < 1e-12 * abs(l0) + 1e-12 * scale, l1 - l0  # measured 5e-13
