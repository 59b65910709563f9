"""Moving walls of fix wall/gran (wiggle, shear, move vel, v_ walls, piston)
against closed forms, the f_ID[i] vector, 1 vs 2 ranks and restarts.

An infinitely massive wall moving at V into a rod at rest (end on, so the
rod responds with its whole mass, the law's m_eff) sends it off at (1 + e) V.
"""

import math

import numpy as np
import pytest

from gran_scenes import Scene, rods_data
from lammps_ref import mpirun_path, read_dump
from scenes import run_dem2d

LENGTH = 5.0                      # density 1: mass 5
MASS = 5.0
KN = {"hooke/history": 1.0e4, "hertz/history": 4.0e4}
BOX = (-30.0, 30.0, -10.0, 40.0)

BODY = """pair_style line/gran/hooke 1e4 NULL 0.0 NULL 0.0 0
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
{fixes}
timestep {dt}
thermo 0
"""


def beta(e):
    return -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2) if e < 1 else 0.0


def contact_time(model, e, speed):
    """Collision time of a rod end (mass m) on a wall (see test_restitution_input)."""
    if model.startswith("hooke"):
        b = beta(e)
        return math.pi / (math.sqrt(KN[model] / MASS) * math.sqrt(1 - b * b))
    k = KN[model] * math.sqrt(0.5)
    return 5.2 * (MASS * speed * speed / k) ** 0.4 / speed


def standing_rod(tmp_path, y_end, v=(0.0, 0.0)):
    """A vertical rod whose lower end disc is 1e-3 above y_end."""
    y0 = y_end + LENGTH / 2 + 0.5 + 1e-3
    return rods_data(tmp_path / "data.rod", BOX, [[0.0, y0]], [math.pi / 2], LENGTH,
                     v=[list(v)])


def wall(model, e, rest):
    return (f"fix 2 all wall/gran {model} {KN[model]} NULL {e} NULL 0.0 1 "
            f"damping coeff_restitution yplane {rest}")


@pytest.mark.parametrize("model", ["hooke/history", "hertz/history"])
@pytest.mark.parametrize("e", [1.0, 0.5])
@pytest.mark.parametrize("how", ["move", "variable"])
def test_wall_at_constant_speed_sends_rod_off_at_1_plus_e_times_v(tmp_path, model, e, how):
    speed = 0.8
    tc = contact_time(model, e, speed)
    dt = tc / 2000
    if how == "move":
        fixes = wall(model, e, f"0.0 NULL move vel {speed}")
    else:
        fixes = f"variable floor equal {speed}*time\n" + wall(model, e, "v_floor NULL")
    scene = Scene(standing_rod(tmp_path, 0.0), BODY.format(fixes=fixes, dt=dt))
    scene.run(int((1e-3 / speed + 1.5 * tc) / dt))
    v = scene.by_tag("v")[0]
    assert abs(v[1] / ((1 + e) * speed) - 1) < 0.01, v
    assert abs(v[0]) < 1e-12
    fix = scene.sim.modify.fixes["2"]
    t = scene.sim.update.ntimestep * dt
    assert fix.vector()[4] == pytest.approx(speed * t, rel=1e-12)
    assert fix.vector()[6] == pytest.approx(speed, rel=1e-9)


def test_wiggle_position_is_exact_and_a_touching_rod_sees_its_velocity(tmp_path):
    """Floor wiggling as A sin(2 pi t/T), T = 400 t_c: at t = 0 it moves up at
    A 2 pi/T into a rod resting on it, which leaves at (1 + e) times that."""
    model, e = "hooke/history", 0.5
    tc = contact_time(model, e, 1.0)
    dt = tc / 2000
    amp, period = 0.5, 400 * tc
    umax = amp * 2 * math.pi / period
    fixes = wall(model, e, f"0.0 NULL wiggle y {amp} {period}")
    fixes += "\nvariable wp equal f_2[5]\nthermo_style custom step v_wp f_2[7] f_2[2]"
    # the rod end starts exactly at contact distance: no gap to close
    path = rods_data(tmp_path / "data.rod", BOX, [[0.0, LENGTH / 2 + 0.5]], [math.pi / 2],
                     LENGTH)
    scene = Scene(path, BODY.format(fixes=fixes, dt=dt))
    fix = scene.sim.modify.fixes["2"]
    for _ in range(6):
        scene.run(500)
        t = scene.sim.update.ntimestep * dt
        w = 2 * math.pi / period
        assert abs(fix.vector()[4] - amp * math.sin(w * t)) < 1e-15
        assert abs(fix.vector()[6] - amp * w * math.cos(w * t)) < 1e-15
        assert scene.sim.variable.compute_equal("wp") == fix.vector()[4]
    v = scene.by_tag("v")[0]
    assert abs(v[1] / ((1 + e) * umax) - 1) < 0.01, (v, umax)
    # the rod has left: no more contact force
    assert fix.vector()[1] == 0.0


def test_variable_wall_follows_the_variable_every_step(tmp_path):
    dt = 1e-3
    fixes = ("variable lo equal -2.0+0.5*time*time\n"
             "fix 2 all wall/gran hooke 1e4 NULL 0.0 NULL 0.0 0 yplane v_lo 30.0")
    scene = Scene(standing_rod(tmp_path, 10.0), BODY.format(fixes=fixes, dt=dt))
    fix = scene.sim.modify.fixes["2"]
    scene.run(0)
    assert fix.vector()[4] == -2.0 and fix.vector()[6] == 0.0
    for step in range(1, 40):
        scene.run(1)
        t = step * dt
        assert fix.vector()[4] == pytest.approx(-2.0 + 0.5 * t * t, rel=0, abs=1e-15)
        assert fix.vector()[4] == scene.sim.variable.compute_equal("lo")
        # backward difference of the positions: exact for a quadratic
        assert fix.vector()[6] == pytest.approx(t - 0.5 * dt, rel=1e-9)
        assert fix.vector()[5] == 30.0


@pytest.mark.parametrize("plane,side", [("yplane", "hi"), ("xplane", "lo")])
def test_piston_without_rods_has_constant_acceleration(tmp_path, plane, side):
    mass, pressure, dt = 2.0, 0.75, 0.01
    lo, hi = ("NULL", "30.0") if side == "hi" else ("-25.0", "NULL")
    fixes = (f"fix 2 all wall/gran hooke 1e4 NULL 0.0 NULL 0.0 0 {plane} {lo} {hi} "
             f"piston {side} {mass} {pressure}")
    path = rods_data(tmp_path / "data.rod", BOX, [[0.0, 5.0]], [0.0], LENGTH)
    scene = Scene(path, BODY.format(fixes=fixes, dt=dt))
    fix = scene.sim.modify.fixes["2"]
    extent = (BOX[1] - BOX[0]) if plane == "yplane" else (BOX[3] - BOX[2])
    sign, k, x0 = (-1.0, 1, 30.0) if side == "hi" else (1.0, 0, -25.0)
    acc = sign * pressure * extent / mass
    for _ in range(4):                      # several runs: the state carries over
        scene.run(25)
        t = scene.sim.update.ntimestep * dt
        assert fix.vector()[4 + k] == pytest.approx(x0 + 0.5 * acc * t * t, rel=1e-13)
        assert fix.vector()[6 + k] == pytest.approx(acc * t, rel=1e-13)
    assert scene.by_tag("v").max() == 0.0


BED = """units lj
dimension 2
atom_style line
boundary p f p
read_data data.bed
pair_style line/gran/hooke/history 1e4 NULL 0.3 NULL 0.3 1 damping coeff_restitution
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
fix 2 all wall/gran hooke/history 1e4 NULL 0.3 NULL 0.3 1 damping coeff_restitution &
    yplane 0.0 {top} piston hi 20.0 {pressure}
timestep 0.002
thermo_style custom step f_2[1] f_2[2] f_2[3] f_2[4] f_2[6] f_2[8]
thermo_modify format float %.17g
thermo {every}
"""


def write_bed(path, seed=4):
    """Three rows of slightly jittered horizontal rods, length 3.8, in a 40
    wide periodic box, a little apart."""
    rng = np.random.default_rng(seed)
    ix, iy = np.meshgrid(np.arange(8), np.arange(3))
    x = np.column_stack([(ix.ravel() + 0.25 + 0.5 * (iy.ravel() % 2)) * 5.0,
                         0.55 + 1.1 * iy.ravel()])
    x += rng.uniform(-0.04, 0.04, x.shape)
    theta = rng.uniform(-0.02, 0.02, len(x))
    rods_data(path, (0.0, 40.0, -1.0, 20.0), x, theta, 3.8)
    return float(x[:, 1].max() + 0.6)


def thermo_table(log):
    rows = []
    for line in open(log).read().splitlines():
        words = line.split()
        if len(words) == 7:
            try:
                rows.append([float(w) for w in words])
            except ValueError:
                pass
    return np.array(rows)


def test_piston_on_a_bed_of_rods_feels_p_times_l(tmp_path):
    pressure, width = 2.0, 40.0
    top = write_bed(tmp_path / "data.bed")
    run_dem2d(BED.format(top=top + 0.3, pressure=pressure, every=10) + "run 3000\n",
              str(tmp_path))
    rows = thermo_table(tmp_path / "log.dem2d")
    assert len(rows) == 301
    # once the piston has settled on the bed (it bounces off the rods lying
    # flat, restitution 0.3 per collision, until step ~2000) the mean push is
    # P L to 5e-4 (79.96 over steps 2000-3000)
    late = rows[rows[:, 0] >= 2000]
    # force of the rods on the piston = -(force of the piston on the rods)
    push = -late[:, 4].mean()
    assert abs(push / (pressure * width) - 1) < 0.03, push
    # the floor carries the same load, and the piston has come down onto the bed
    assert abs(late[:, 2].mean() / (pressure * width) - 1) < 0.03
    assert late[:, 5].max() < top


@pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")
def test_wall_forces_are_the_same_on_one_and_two_ranks(tmp_path):
    top = write_bed(tmp_path / "data.bed")
    runs = {}
    for n in (1, 2):
        run_dem2d(BED.format(top=top + 0.3, pressure=2.0, every=20) + "run 600\n",
                  str(tmp_path), nprocs=n)
        runs[n] = thermo_table(tmp_path / "log.dem2d")
    a, b = runs[1], runs[2]
    assert a.shape == b.shape == (31, 7)
    assert np.abs(a[:, 4]).max() > 10.0          # the piston is pushing
    scale = np.abs(a[:, 1:]).max(axis=0)
    assert np.all(np.abs(a[:, 1:] - b[:, 1:]) <= 1e-9 * scale), np.abs(a - b).max()


def test_restart_with_a_piston_continues_bit_for_bit(tmp_path):
    top = write_bed(tmp_path / "data.bed")
    head = BED.format(top=top + 0.3, pressure=2.0, every=100)
    settings = head[head.index("neighbor"):]
    dump = ("dump d all custom 400 {name} id x y vx vy omegaz\n"
            "dump_modify d sort id format float %.17g\n")
    run_dem2d(head + dump.format(name="full.dump") + "run 400\n", str(tmp_path))
    full = thermo_table(tmp_path / "log.dem2d")
    # restarted while the piston presses on the bed (contact from step ~225)
    run_dem2d(head + "run 300\nwrite_restart r.h5\n", str(tmp_path))
    run_dem2d("read_restart r.h5\n" + settings + dump.format(name="second.dump")
              + "run 100\n", str(tmp_path))
    second = thermo_table(tmp_path / "log.dem2d")
    a = read_dump(str(tmp_path / "full.dump"))[400]["data"]
    b = read_dump(str(tmp_path / "second.dump"))[400]["data"]
    assert np.array_equal(a, b)
    # the piston (position, velocity, forces) as well, at step 300 and 400
    np.testing.assert_array_equal(full[-2:], second[-2:])
    assert full[-1, 4] < -10.0                    # pressing on the rods


def test_sheared_floor_drags_a_rod_at_xmu_g_up_to_vshear(tmp_path):
    """Kinetic friction accelerates the rod at xmu g (both end contacts carry
    m g in all) until it moves with the floor, then static friction holds it."""
    xmu, g, vshear, dt = 0.4, 1.0, 1.2, 5e-4
    kn = 1e4
    delta = MASS * g / (2 * kn)
    path = rods_data(tmp_path / "data.rod", BOX, [[0.0, 0.5 - delta]], [0.0], LENGTH)
    fixes = (f"fix 3 all gravity {g} vector 0 -1 0\n"
             f"fix 2 all wall/gran hooke/history {kn} NULL 30.0 NULL {xmu} 1 "
             f"yplane 0.0 NULL shear x {vshear}")
    scene = Scene(path, BODY.format(fixes=fixes, dt=dt))
    t_lock = vshear / (xmu * g)
    every = 40
    times, vx = [], []
    for k in range(int(1.5 * t_lock / (every * dt))):
        scene.run(every)
        times.append((k + 1) * every * dt)
        vx.append(scene.by_tag("v")[0, 0])
    times, vx = np.array(times), np.array(vx)
    sliding = (times > 0.1 * t_lock) & (times < 0.9 * t_lock)
    slope = np.polyfit(times[sliding], vx[sliding], 1)[0]
    assert abs(slope / (xmu * g) - 1) < 0.01, slope
    after = times > 1.15 * t_lock
    assert np.abs(vx[after] / vshear - 1).max() < 0.01
    # the floor itself stays put along its normal
    assert scene.sim.modify.fixes["2"].vector()[4] == 0.0
