"""fix wall/gran/region against closed forms.

* A rod lying on an inclined ``plane`` region under gravity: at rest for a
  slope below atan(xmu), sliding at g (sin a - xmu cos a) above it.
* A rod moving along its axis into a ``cylinder`` wall (from inside, and
  against a ``side out`` obstacle) end first: one end contact along the
  axis, so it bounces with the damped oscillator's restitution
  e = exp(-pi beta / sqrt(1 - beta^2)), beta = gamma_n / (2 sqrt(Kn/m)), or
  the e asked for with ``damping coeff_restitution``.
* A rod at the bottom of a ``rotate``-d circle (a drum): it is carried round
  at the drum's angular velocity, then slides where the sliding-friction
  statics of a chord in a circle put it.
"""

import math

import numpy as np
import pytest
from gran_scenes import Scene, rods_data

from dem2d.errors import DemError

BOX = (-30.0, 30.0, -30.0, 30.0)


def body(model, region, g=1.0, dt=5e-4):
    return f"""pair_style line/gran/hooke 1e4 NULL 0.0 NULL 0.0 0
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
{region}
fix 1 all nve/line
fix 2 all gravity {g} vector 0 -1 0
fix 3 all wall/gran/region {model} region wall
timestep {dt}
thermo 0
"""


@pytest.mark.parametrize("slope,xmu", [(20.0, 0.5), (35.0, 0.5)])
def test_rod_on_inclined_plane_sticks_below_atan_mu_and_slides_above(tmp_path, slope,
                                                                    xmu):
    a = math.radians(slope)
    kn, mass, g = 1e4, 5.0, 1.0
    n = np.array([-math.sin(a), math.cos(a)])
    tang = np.array([math.cos(a), math.sin(a)])
    delta = mass * g * math.cos(a) / (2 * kn)          # two ends share m g cos a
    x0 = 5.0 * tang + (0.5 - delta) * n
    path = rods_data(tmp_path / "data", BOX, [x0], [a], 5.0)
    region = f"region wall plane 0 0 0 {n[0]:.17g} {n[1]:.17g} 0 units box"
    scene = Scene(path, body(f"hooke/history {kn} NULL 30.0 NULL {xmu} 1", region))
    times, s = [], []
    every, dt = 100, 5e-4
    for k in range(40):
        scene.run(every)
        times.append((k + 1) * every * dt)
        s.append((x0 - scene.by_tag("x")[0]) @ tang)      # distance down the slope
    times, s = np.array(times), np.array(s)
    if math.tan(a) < xmu:
        # static friction holds: the tangential springs stretch by m g sin a / Kt
        assert np.abs(s).max() < 1e-3
    else:
        acc = g * (math.sin(a) - xmu * math.cos(a))
        fit = np.polyfit(times[5:], s[5:], 2)
        assert abs(2 * fit[0] / acc - 1) < 0.01, (2 * fit[0], acc)


def bounce(tmp_path, model, side, v0=-1.0):
    """A rod along x moving into the circle's wall end first: vx after / before."""
    if side == "in":      # inside a circle of radius 10, the right end reaches it
        x0, v = [7.0, 0.0], [[-v0, 0.0]]
        region = "region wall cylinder z 0 0 10 INF INF units box"
    else:                 # outside an obstacle of radius 3, the left end reaches it
        x0, v = [6.0, 0.0], [[v0, 0.0]]
        region = "region wall cylinder z 0 0 3 INF INF side out units box"
    path = rods_data(tmp_path / f"data.{side}", BOX, [x0], [0.0], 5.0, v=v)
    scene = Scene(path, body(model, region, g=0.0, dt=2e-4))
    scene.run(10000)
    return scene.by_tag("v")[0] / abs(v0), scene.by_tag("omega")[0]


@pytest.mark.parametrize("side", ["in", "out"])
def test_restitution_against_a_cylinder_wall(tmp_path, side):
    kn, gn, mass = 1e4, 8.0, 5.0
    beta = gn / (2 * math.sqrt(kn / mass))
    e = math.exp(-math.pi * beta / math.sqrt(1 - beta * beta))
    vel, omega = bounce(tmp_path, f"hooke {kn} NULL {gn} NULL 0.0 1", side)
    sign = -1.0 if side == "in" else 1.0
    assert abs(sign * vel[0] / e - 1) < 2e-3, (vel, e)
    assert abs(vel[1]) < 1e-12 and abs(omega) < 1e-12
    vel, _ = bounce(tmp_path, f"hooke {kn} NULL 0.4 NULL 0.0 1 damping coeff_restitution",
                    side)
    assert abs(sign * vel[0] / 0.4 - 1) < 2e-3, vel


def chord_slip_angle(R, r, half, xmu):
    """Angle of a chord's centre (from straight down) where both ends slide
    against a wall turning counter-clockwise under it: force and torque balance."""
    rp = R - r                       # end-disc centres
    alpha = math.asin(half / rp)

    def residual(phi):
        rows = []
        for psi in (phi - alpha, phi + alpha):
            normal = np.array([-math.sin(psi), math.cos(psi)])
            tang = np.array([math.cos(psi), math.sin(psi)])
            rows.append(normal + xmu * tang)
        normals = np.linalg.solve(np.array(rows).T, [0.0, 1.0])   # per unit m g
        return xmu * R * normals.sum() - rp * math.cos(alpha) * math.sin(phi)

    lo, hi = 1e-6, math.pi / 2 - alpha
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if residual(lo) * residual(mid) <= 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def drum(tmp_path, spin, xmu, dt, extra=""):
    R, r, half = 5.0, 0.5, 2.0
    yc = -math.sqrt((R - r) ** 2 - half * half)
    path = rods_data(tmp_path / f"data.{spin}", BOX, [[0.0, yc + 2e-3]], [0.0], 2 * half)
    region = (f"variable th equal {spin}*time\n"
              "region wall cylinder z 0 0 5 INF INF rotate v_th 0 0 0 0 0 1 units box")
    scene = Scene(path, body(f"hooke/history 1e4 NULL 20.0 NULL {xmu} 1", region,
                             dt=dt) + extra)
    return scene, chord_slip_angle(R, r, half, xmu)


def angle(scene):
    x = scene.by_tag("x")[0]
    return math.atan2(x[0], -x[1])


def test_slow_drum_carries_a_rod_round_at_its_angular_velocity(tmp_path):
    spin, dt = 0.008, 3e-3
    scene, phi_star = drum(tmp_path, spin, 0.3, dt)
    phis, omegas = [], []
    for _ in range(int(0.8 * phi_star / spin / (100 * dt))):
        scene.run(100)
        phis.append(angle(scene))
        omegas.append(scene.by_tag("omega")[0])
    phis, omegas = np.array(phis), np.array(omegas)
    carried = phis > 0.2 * phi_star          # both ends stick: rigid co-rotation
    assert carried.sum() > 10
    assert np.abs(omegas[carried] / spin - 1).max() < 0.01
    assert abs(phis[-1] / (0.8 * phi_star) - 1) < 0.02


def test_fast_drum_holds_a_sliding_rod_where_friction_balances_gravity(tmp_path):
    """The wall slides under the rod at all times (constant Coulomb forces);
    a drag on the rod (zero at rest) damps its swing about the equilibrium."""
    scene, phi_star = drum(tmp_path, 1.0, 0.3, 2e-3, extra="fix 4 all viscous 3.6\n")
    scene.run(20000)
    phis = []
    for _ in range(40):
        scene.run(50)
        phis.append(angle(scene))
    assert np.ptp(phis) < 1e-4                        # at rest
    assert abs(np.mean(phis) / phi_star - 1) < 2e-3, (np.mean(phis), phi_star)
    # the wall carries the rod's weight; the torque of the rods on the drum is
    # the sliding friction's, R xmu (N1 + N2) = m g x_centre
    fx, fy, tz = scene.sim.modify.fixes["3"].vector()
    assert abs(fy + 4.0) < 1e-3 and abs(fx) < 1e-3
    x = scene.by_tag("x")[0]
    assert abs(tz / (-4.0 * x[0]) - 1) < 2e-3, (tz, x)


@pytest.mark.parametrize("side", ["in", "out"])
def test_hertz_restitution_input_against_a_cylinder_wall(tmp_path, side):
    vel, _ = bounce(tmp_path, "hertz/history 4e4 NULL 0.6 NULL 0.0 1 damping "
                    "coeff_restitution", side)
    sign = -1.0 if side == "in" else 1.0
    assert abs(sign * vel[0] / 0.6 - 1) < 2e-3, vel


@pytest.mark.parametrize("region,fix,message", [
    ("region wall cylinder z 0 0 10 INF INF units box", "region wall contacts",
     "keyword contacts is not supported"),
    ("region wall block -5 5 -5 5 INF INF side out units box", "region wall",
     "a block with the rods outside is not supported"),
    (("region a cylinder z 0 0 10 INF INF units box\n"
     "region b cylinder z 5 0 10 INF INF units box\nregion wall union 2 a b"),
     "region wall", "re-entrant corners"),
    ("region wall sphere 0 0 0 10 units box", "region nowall", "does not exist"),
])
def test_refused_walls_name_themselves(tmp_path, region, fix, message):
    path = rods_data(tmp_path / "data", BOX, [[0.0, 0.0]], [0.0], 1.0)
    scene = Scene(path, body("hooke 1e4 NULL 1 NULL 0 1", region).split("fix 3")[0])
    with pytest.raises(DemError, match=message):
        scene.lines(f"fix 3 all wall/gran/region hooke 1e4 NULL 1 NULL 0 1 {fix}")
