"""``damping coeff_restitution``: the gamma_n slot is the restitution e.

Each collision is set up so that its kinematic effective mass is the force
law's m_eff (collinear rods end to end; a rod tip on the middle of a rod
across it; a rod falling end-on onto a floor), so the measured restitution
(normal relative speed after / before) must be the requested e, for the
Hooke law (zeta = 2 beta) and for Hertz with damping ~ delta^(1/4)
(zeta = sqrt(5) beta), independently of the impact speed.
"""

import math

import numpy as np
import pytest

from gran_scenes import Scene, rods_data

BOX = (-50.0, 50.0, -50.0, 50.0)
LENGTH = 5.0                    # density 1: mass 5
KN = {"hooke": 1.0e4, "hertz/history": 4.0e4}
STEPS_PER_TC = 2000

PAIR = """pair_style line/gran/{model} {kn} NULL {e} NULL 0.0 1 damping coeff_restitution
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
timestep {dt}
thermo 0
"""


def beta(e):
    return -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)


def contact_time(model, e, meff, vrel, reff):
    """Duration of the collision: the damped oscillator for hooke; for hertz
    the reduced collision time (at most 5.2 for e >= 0.1) times the Hertz
    time scale (m v^2 / K)^(2/5) / v, K = Kn sqrt(R_eff)."""
    if model == "hooke":
        b = beta(e)
        return math.pi / (math.sqrt(KN[model] / meff) * math.sqrt(1 - b * b))
    k = KN[model] * math.sqrt(reff)
    return 5.2 * (meff * vrel * vrel / k) ** 0.4 / vrel


def measure(tmp_path, model, e, x, theta, v, normal, wall=""):
    path = rods_data(tmp_path / "data.e", BOX, x, theta, LENGTH, v=v)
    v = np.asarray(v, float)
    if wall:
        meff, vrel, reff = 5.0, abs(v[0] @ normal), 0.5
    else:
        meff, vrel, reff = 2.5, abs((v[0] - v[1]) @ normal), 0.25
    tc = contact_time(model, e, meff, vrel, reff)
    dt = tc / STEPS_PER_TC
    scene = Scene(path, PAIR.format(model=model, kn=KN[model], e=e, dt=dt) + wall)
    gap = 1e-3 / vrel
    scene.run(int((gap + 1.5 * tc) / dt))
    vel = scene.by_tag("v")
    assert np.abs(scene.by_tag("omega")).max() < 1e-9
    if wall:
        return -(vel[0] @ normal) / (v[0] @ normal)
    return -((vel[0] - vel[1]) @ normal) / ((v[0] - v[1]) @ normal)


MODELS = ["hooke", "hertz/history"]
ES = [0.1, 0.5, 0.9]


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("e", ES)
def test_end_to_end(tmp_path, model, e):
    gap = LENGTH + 1.0 + 1e-3
    got = measure(tmp_path, model, e, [[-gap / 2, 0.0], [gap / 2, 0.0]], [0.0, 0.0],
                  [[0.5, 0.0], [-0.5, 0.0]], np.array([1.0, 0.0]))
    assert abs(got / e - 1) < 0.01, (got, e)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("e", ES)
def test_tip_on_side(tmp_path, model, e):
    """Rod 1 along x, its tip moving onto the middle of rod 2 (along y); a
    faster impact than end to end: e must not depend on the speed."""
    xa = -(LENGTH / 2 + 1.0 + 1e-3)
    got = measure(tmp_path, model, e, [[xa, 0.0], [0.0, 0.0]], [0.0, math.pi / 2],
                  [[1.2, 0.0], [-0.3, 0.0]], np.array([1.0, 0.0]))
    assert abs(got / e - 1) < 0.01, (got, e)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("e", ES)
def test_rod_bouncing_on_floor(tmp_path, model, e):
    wall = (f"fix 2 all wall/gran {model} {KN[model]} NULL {e} NULL 0.0 1 "
            "damping coeff_restitution yplane 0.0 NULL\n")
    y0 = LENGTH / 2 + 0.5 + 1e-3
    got = measure(tmp_path, model, e, [[0.0, y0]], [math.pi / 2], [[0.0, -0.8]],
                  np.array([0.0, 1.0]), wall=wall)
    assert abs(got / e - 1) < 0.01, (got, e)


def reduced_hertz_restitution(zeta, h=2.5e-4):
    """u'' + zeta u^(1/4) u' + u^(3/2) = 0 from u = 0, u' = 1 (RK4) until u = 0."""
    def acc(u, w):
        return -zeta * u ** 0.25 * w - u ** 1.5 if u > 0.0 else 0.0
    u, w = 0.0, 1.0
    while True:
        k1u, k1w = w, acc(u, w)
        k2u, k2w = w + 0.5 * h * k1w, acc(u + 0.5 * h * k1u, w + 0.5 * h * k1w)
        k3u, k3w = w + 0.5 * h * k2w, acc(u + 0.5 * h * k2u, w + 0.5 * h * k2w)
        k4u, k4w = w + h * k3w, acc(u + h * k3u, w + h * k3w)
        un = u + h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u)
        wn = w + h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w)
        if un <= 0.0:
            return -(w + u / (u - un) * (wn - w))
        u, w = un, wn


@pytest.mark.parametrize("e", ES)
def test_hertz_factor_solves_the_reduced_collision(e):
    from dem2d.granular import restitution_damping
    zeta = restitution_damping(e, hertz=True)
    assert abs(reduced_hertz_restitution(zeta) / e - 1) < 1e-5


def test_gamma_t_null_is_half_the_normal_damping():
    from dem2d.granular import GranModel
    model = GranModel("hooke/history", "1e4 NULL 0.5 NULL 0.3 1 damping "
                      "coeff_restitution".split(), "pair_style")
    assert model.coef[2] == 0.0 and model.coef[3] == 0.0 and model.coef[7] == 0.5
    assert model.coef[6] == pytest.approx(2 * beta(0.5))
    given = GranModel("hooke/history", "1e4 NULL 0.5 7.0 0.3 1 damping "
                      "coeff_restitution".split(), "pair_style")
    assert given.coef[3] == 7.0 and given.coef[7] == 0.0


SPEEDS = [0.3, 3.0]


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("e", ES)
@pytest.mark.parametrize("speed", SPEEDS)
def test_side_on(tmp_path, model, e, speed):
    """Parallel rods side on: two contacts, one collision (issue 17: each
    contact damped as a whole collision gave e(sqrt 2 beta), 27% low at 0.5)."""
    y = 0.5 + 5e-4
    got = measure(tmp_path, model, e, [[0.0, -y], [0.0, y]], [0.0, 0.0],
                  [[0.0, speed / 2], [0.0, -speed / 2]], np.array([0.0, 1.0]))
    assert abs(got / e - 1) < 0.01, (got, e)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("e", ES)
@pytest.mark.parametrize("speed", SPEEDS)
def test_rod_landing_flat_on_floor(tmp_path, model, e, speed):
    wall = (f"fix 2 all wall/gran {model} {KN[model]} NULL {e} NULL 0.0 1 "
            "damping coeff_restitution yplane 0.0 NULL\n")
    got = measure(tmp_path, model, e, [[0.0, 0.5 + 1e-3]], [0.0], [[0.0, -speed]],
                  np.array([0.0, 1.0]), wall=wall)
    assert abs(got / e - 1) < 0.01, (got, e)


@pytest.mark.parametrize("model", MODELS)
def test_tilted_landing_uses_the_end_mass(tmp_path, model):
    """A rod falling at 30 degrees onto its lower end: the end responds with
    the kinematic mass m / (1 + 3 cos^2 30) (rotation), and the normal
    velocity of that end just after the impact is -e times the one before.
    Kn is 100 times stiffer so the rod turns by only ~4e-3 rad during the
    impact (the 1-degree-of-freedom collision is then exact to ~0.3%)."""
    e, th = 0.5, math.radians(30.0)
    kn = 100 * KN[model]
    wall = (f"fix 2 all wall/gran {model} {kn} NULL {e} NULL 0.0 1 "
            "damping coeff_restitution yplane 0.0 NULL\n")
    y0 = 0.5 + 2.5 * math.sin(th) + 1e-5
    path = rods_data(tmp_path / "data.tilt", BOX, [[0.0, y0]], [th], LENGTH,
                     v=[[0.0, -1.0]])
    scene = Scene(path, PAIR.format(model=model, kn=kn, e=e, dt=2e-6) + wall)
    fix = scene.sim.modify.fixes["2"]
    touched = False
    for _ in range(200):                 # until the end has left the floor
        scene.run(100)
        if fix.scalar() > 0.0:
            touched = True
        elif touched:
            break
    assert touched and fix.scalar() == 0.0
    v = scene.by_tag("v")[0]
    omega = scene.by_tag("omega")[0]
    # the lower end is end1, at -l/2 (cos, sin) from the centre
    v_end = v[1] - omega * 2.5 * math.cos(scene.by_tag("theta")[0])
    assert abs(v_end / e - 1) < 0.01, v_end
