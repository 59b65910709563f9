"""A rod on a floor (fix wall/gran yplane) under gravity, against closed forms.

Sliding flat with friction xmu: both end contacts carry m g in total, so
Coulomb friction decelerates the rod at xmu g until it stops (and sticks,
with the history spring).  Standing inclined on a frictionless floor, only
vertical forces act: the centre falls straight down, its x never changes.
"""

import math

import numpy as np
import pytest

from gran_scenes import Scene, rods_data

G = 1.0
BOX = (-30.0, 30.0, -1.0, 20.0)

BODY = """pair_style line/gran/hooke 1e4 NULL 0.0 NULL 0.0 0
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
fix 1 all nve/line
fix 2 all gravity {g} vector 0 -1 0
fix 3 all wall/gran {model} {kn} NULL {gn} NULL {xmu} 1 yplane 0.0 NULL
timestep {dt}
thermo 0
"""


@pytest.mark.parametrize("model,kn", [("hooke/history", 1e4), ("hertz/history", 4e4)])
def test_sliding_rod_decelerates_at_xmu_g_and_stops(tmp_path, model, kn):
    xmu, v0, dt = 0.4, 1.5, 5e-4
    mass = 5.0
    # start at the static overlap (two contacts share m g)
    if model.startswith("hooke"):
        delta = mass * G / (2 * kn)
    else:
        delta = (mass * G / (2 * kn * math.sqrt(0.5))) ** (2 / 3)
    path = rods_data(tmp_path / "data.slide", BOX, [[0.0, 0.5 - delta]], [0.0], 5.0,
                     v=[[v0, 0.0]])
    scene = Scene(path, BODY.format(g=G, model=model, kn=kn, gn=30.0, xmu=xmu, dt=dt))
    t_stop = v0 / (xmu * G)
    every = 40
    times, vx, xs = [], [], []
    for k in range(int(1.4 * t_stop / (every * dt))):
        scene.run(every)
        times.append((k + 1) * every * dt)
        vx.append(scene.by_tag("v")[0, 0])
        xs.append(scene.by_tag("x")[0, 0])
    times, vx, xs = map(np.array, (times, vx, xs))
    sliding = (times > 0.1 * t_stop) & (times < 0.9 * t_stop)
    slope = np.polyfit(times[sliding], vx[sliding], 1)[0]
    assert abs(-slope / (xmu * G) - 1) < 0.01, slope
    # stopped v0^2 / (2 xmu g) from the start, and stuck there: what is left
    # is the small oscillation on the tangential springs (slow for Hertz,
    # whose spring and damping scale with sqrt(delta R))
    after = times > 1.1 * t_stop
    assert np.abs(vx[after]).max() < 0.02 * v0
    assert abs(xs[-1] / (v0 * v0 / (2 * xmu * G)) - 1) < 0.01
    assert np.ptp(xs[after]) < 5e-3


def test_inclined_rod_on_frictionless_floor_falls_straight_down(tmp_path):
    theta0 = math.radians(60.0)
    y0 = 0.5 + 2.5 * math.sin(theta0) + 1e-3
    path = rods_data(tmp_path / "data.incl", BOX, [[0.25, y0]], [theta0], 5.0)
    scene = Scene(path, BODY.format(g=G, model="hooke/history", kn=1e4, gn=20.0,
                                    xmu=0.0, dt=5e-4))
    x0 = scene.by_tag("x")[0, 0]
    xs, ys = [], []
    for _ in range(100):
        scene.run(100)
        xs.append(scene.by_tag("x")[0, 0])
        ys.append(scene.by_tag("x")[0, 1])
    assert np.abs(np.array(xs) - x0).max() < 1e-8
    # it fell flat: centre at the half-thickness, rod horizontal
    theta = scene.by_tag("theta")[0]
    assert abs(math.sin(theta)) < 0.02 and abs(ys[-1] - 0.5) < 0.01
    # and the lower end slid (frictionless): it moved by l/2 (1 - cos theta0)
    end1 = scene.sim.atom.avec.property("end1x", 1)[0]
    end2 = scene.sim.atom.avec.property("end2x", 1)[0]
    assert abs(min(end1, end2) - (x0 - 2.5)) < 1e-3


@pytest.mark.parametrize("neigh", ["every 1 delay 0 check yes", "every 1 delay 5 check yes",
                                   "every 100000 check no"])
def test_rod_dropped_from_far_above_lands_in_one_run(tmp_path, neigh):
    """fix wall/gran visits only the rods near a wall at rest while the list is
    checked every step (kernels/wall_gran.near_rods), else all: a rod beyond
    h + r + skin of the floor at the run's start must still land on it."""
    drop, dt = 3.0, 5e-4
    path = rods_data(tmp_path / "data.drop", BOX, [[0.0, 0.5 + drop]], [0.0], 5.0)
    scene = Scene(path, BODY.format(g=G, model="hooke/history", kn=1e4, gn=20.0,
                                    xmu=0.5, dt=dt) + f"neigh_modify {neigh}\n")
    # one run to 0.3 past the hit (free fall would end 0.78 below the floor);
    # a Hooke contact of the two ends stops the rod within v sqrt(m / 2 Kn)
    t_hit = math.sqrt(2.0 * drop / G)
    scene.run(int((t_hit + 0.3) / dt))
    y, vy = scene.by_tag("x")[0, 1], scene.by_tag("v")[0, 1]
    vhit = math.sqrt(2.0 * G * drop)
    assert 0.5 - 1.1 * vhit * math.sqrt(5.0 / 2e4) < y < 0.5 + drop
    assert vy > -vhit
