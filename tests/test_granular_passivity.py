"""The tangential spring is passive: elastic frictional impacts create no energy.

1000 random oblique, spinning impacts at once (rod pairs far apart from each
other, or rods above one floor), elastic normal law (gamma_n = 0), friction
xmu = 1 with the history spring and no tangential damping (dampflag 0), so
the contacts can only store energy in their springs and lose it by slipping.
After every pair has separated, each pair's kinetic energy (translation and
rotation) must not exceed its value before the impact by more than the
integration error.  Without friction velocity Verlet's error of these
elastic impacts at dt = 1e-4 is at most 1.7e-5 (hooke, whose force has a
kink at touch) and 4.5e-7 (hertz) of the energy; with the Hertz spring the
largest gain is 1.1e-4 (rod-rod) and 3.9e-4 (rod-wall), halving with dt
(1.7e-4 at dt/2, 7.2e-5 at dt/4: the stick-slip switches and the step-wise
change of sqrt(delta R) make the spring's update first order), so the model
is passive and the test allows 1e-3.  A spring that holds its displacement
while a Hertz contact grows (before issue 17) gained up to 3.1% (rod-rod)
and 20% (rod-wall) here.
"""

import math

import numpy as np
import pytest

from gran_scenes import Scene, rods_data

N = 1000
LENGTH = 5.0
MASS = 5.0
INERTIA = MASS * LENGTH ** 2 / 12.0
R = 1.0                         # contact distance (thickness 1)
KN = {"hooke": 1.0e4, "hooke/history": 1.0e4, "hertz/history": 4.0e4}
TOL = {"hooke": 1e-4, "hooke/history": 1e-4, "hertz/history": 1e-3}


def segment_distance(p1, p2, q1, q2):
    """Distance between segments p1-p2 and q1-q2 (rows), by end-to-segment
    distances (exact unless they cross)."""
    def point_seg(p, a, b):
        e = b - a
        t = np.clip(np.einsum("ij,ij->i", p - a, e) / np.einsum("ij,ij->i", e, e), 0, 1)
        return np.linalg.norm(p - (a + t[:, None] * e), axis=1)
    return np.min([point_seg(p1, q1, q2), point_seg(p2, q1, q2),
                   point_seg(q1, p1, p2), point_seg(q2, p1, p2)], axis=0)


def ends(x, theta):
    t = 0.5 * LENGTH * np.stack([np.cos(theta), np.sin(theta)], axis=1)
    return x - t, x + t


def energy(v, omega):
    return 0.5 * MASS * np.sum(v * v, axis=1) + 0.5 * INERTIA * omega * omega


def pair_scene(rng):
    """Pairs on a 32 x 32 grid of cells 20 apart: rod 2k at rest at the cell
    centre, rod 2k+1 coming at it from a random direction, just clear of it
    (or passing it by: those pairs do not count)."""
    side = 32
    cells = np.array([(i, j) for i in range(side) for j in range(side)][:N], float)
    centre = 20.0 * cells + 10.0
    th = rng.uniform(-math.pi, math.pi, (N, 2))
    u = rng.normal(size=(N, 2))
    u /= np.linalg.norm(u, axis=1)[:, None]
    perp = np.stack([-u[:, 1], u[:, 0]], axis=1)
    offset = rng.uniform(-2.0, 2.0, N)[:, None] * perp
    # bring rod 2k+1 in along u from well clear until the next move would
    # take it within R + 0.02 (a move of 0.05 cannot jump to a crossing)
    s = np.full(N, 6.0)
    moving = np.ones(N, bool)
    while moving.any():
        trial = s - 0.05 * moving
        xa = centre + offset - trial[:, None] * u
        d = segment_distance(*ends(xa, th[:, 1]), *ends(centre, th[:, 0]))
        moving &= (d >= R + 0.02) & (trial > -6.0)
        s = np.where(moving, trial, s)
    xa = centre + offset - s[:, None] * u
    x = np.empty((2 * N, 2))
    x[0::2] = centre
    x[1::2] = xa
    theta = th.reshape(-1)
    v = np.zeros((2 * N, 2))
    v[1::2] = rng.uniform(0.5, 1.5, N)[:, None] * u
    omega = rng.uniform(-0.5, 0.5, 2 * N)
    return (0.0, 20.0 * side, 0.0, 20.0 * side), x, theta, v, omega


def wall_scene(rng):
    """Rods 12 apart above a floor at y = 0, falling obliquely and spinning."""
    theta = rng.uniform(-math.pi, math.pi, N)
    x = np.stack([12.0 * np.arange(N) + 6.0,
                  0.5 + 0.5 * LENGTH * np.abs(np.sin(theta)) + 0.02], axis=1)
    v = np.stack([rng.uniform(-1.0, 1.0, N), rng.uniform(-1.5, -0.5, N)], axis=1)
    omega = rng.uniform(-1.0, 1.0, N)
    return (0.0, 12.0 * N, -1.0, 40.0), x, theta, v, omega


def law(model, xmu):
    """Elastic normal law; the history styles without tangential damping,
    plain hooke with its (capped, dissipative) tangential damping."""
    if model == "hooke":
        return f"hooke {KN[model]:g} NULL 0.0 50.0 {xmu} 1"
    return f"{model} {KN[model]:g} NULL 0.0 NULL {xmu} 0"


def impacts(tmp_path, model, wall, xmu, seed=17):
    rng = np.random.default_rng(seed)
    box, x, theta, v, omega = (wall_scene if wall else pair_scene)(rng)
    path = rods_data(tmp_path / "data.p", box, x, theta, LENGTH, v=v, omega=omega)
    fix = f"fix 2 all wall/gran {law(model, xmu)} yplane 0.0 NULL" if wall else ""
    pair = law(model, 0.0 if wall else xmu)
    scene = Scene(path, f"""pair_style line/gran/{pair}
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
{fix}
timestep 1e-4
thermo 0
""")
    e0 = energy(v, omega)
    scene.run(4000)
    xs, th = scene.by_tag("x"), scene.by_tag("theta")
    e1 = energy(scene.by_tag("v"), scene.by_tag("omega"))
    if wall:
        p1, p2 = ends(xs, th)
        free = np.minimum(p1[:, 1], p2[:, 1]) > 0.5
        touched = np.abs(e1 - e0) > 0.0
        return e0, e1, free, touched
    p1, p2 = ends(xs, th)
    free = segment_distance(p1[0::2], p2[0::2], p1[1::2], p2[1::2]) > R
    e0 = e0[0::2] + e0[1::2]
    e1 = e1[0::2] + e1[1::2]
    touched = np.abs(scene.by_tag("v")[0::2]).max(axis=1) > 0.0
    return e0, e1, free, touched


@pytest.mark.parametrize("wall", [False, True], ids=["rod-rod", "rod-wall"])
@pytest.mark.parametrize("model", ["hooke", "hooke/history", "hertz/history"])
def test_elastic_frictional_impacts_create_no_energy(tmp_path, model, wall):
    e0, e1, free, touched = impacts(tmp_path, model, wall, 1.0)
    done = free & touched
    assert done.sum() > 0.75 * N, (free.sum(), touched.sum())
    gain = (e1 - e0)[done] / e0[done]
    assert gain.max() < TOL[model], (gain.max(), np.argmax(gain))
    # friction did act: some impacts lost a good part of their energy
    assert gain.min() < -0.05
