"""Granular rigid polygons: pair line/gran/* and fix wall/gran on rods of
bodies act on the bodies (the rods' forces and torques are summed by fix
rigid).  Closed-form checks: an elastic frictionless gas of rigid triangles
and squares conserves ke + erotate + pe; damped and frictional gases never
gain energy; a square landing flat on a wall rebounds with the restitution of
its normal damping, and two squares meeting face to face with the closed-form
restitution (off centre: momentum and angular momentum kept); a square slides
down an incline at g (sin a - mu cos a) or stops below the friction angle; a
pile at rest carries its weight on the floor.
"""

import math

import numpy as np
import pytest
from gran_scenes import Scene
from rigid_scenes import polygon_gas, polygon_pile

# scenes of bodies only: compute temp of all rods would have dof < 0 (2 per rod,
# 3M - 3 removed per body), which stops the run as in LAMMPS; thermo shows pe

SIDE, THICK = 3.0, 0.5

BODY = """pair_coeff * * {d} {d}
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes exclude molecule/intra all
comm_modify vel yes
thermo_style custom step pe
fix 1 all rigid/small molecule
timestep {dt}
compute ke all ke
compute rot all erotate/asphere
compute pe all pe
variable e equal c_ke+c_rot+c_pe
"""


def gas(tmp_path, pair, dt, nbody=50):
    path = str(tmp_path / "data.gas")
    polygon_gas(path, nbody=nbody, side=SIDE, box=45.0, speed=2.0, gap=0.6, seed=7)
    return Scene(path, pair + "\n" + BODY.format(d=THICK, dt=dt), boundary="p p p")


def energies(scene, chunks, steps):
    """(ke + erotate + pe, pe) after each of ``chunks`` runs of ``steps``."""
    out = []
    for _ in range(chunks):
        scene.run(steps)
        out.append((scene.sim.variable.compute_equal("e"),
                    scene.sim.modify.get_compute("pe").scalar()))
    return np.array(out)


def test_elastic_gas_of_polygons_conserves_energy(tmp_path):
    kn = 2500.0
    # t_c of the lightest contact: a rod tip of a triangle (mass 9) on another
    dt = math.pi / math.sqrt(kn / 1.0) / 50
    scene = gas(tmp_path, f"pair_style line/gran/hooke {kn} NULL 0.0 NULL 0.0 0", dt)
    scene.run(0)
    e0 = scene.sim.variable.compute_equal("e")
    rows = energies(scene, 20, 250)
    assert rows[:, 1].max() > 0                       # contacts happened
    drift = np.abs(rows[:, 0] - e0).max() / e0
    print(f"elastic polygon gas: relative drift {drift:.2e}, "
          f"contacts in {np.mean(rows[:, 1] > 0):.0%} of samples")
    assert drift < 1e-4, drift


@pytest.mark.parametrize("pair", [
    "pair_style line/gran/hooke 2500 NULL 20.0 NULL 0.0 0",
    "pair_style line/gran/hooke/history 2500 NULL 20.0 NULL 0.5 1",
])
def test_damped_and_frictional_polygons_never_gain_energy(tmp_path, pair):
    dt = math.pi / math.sqrt(2500.0) / 50
    scene = gas(tmp_path, pair, dt)
    scene.run(0)
    e = [scene.sim.variable.compute_equal("e")]
    for _ in range(20):
        scene.run(250)
        e.append(scene.sim.variable.compute_equal("e"))
    e = np.array(e)
    assert np.all(np.diff(e) <= 1e-12 * e[0])
    assert e[-1] < 0.9 * e[0]                        # it really dissipated


def test_pile_of_polygons_carries_its_weight(tmp_path):
    """20 rigid triangles and squares dropped on a frictional floor settle; the
    floor then pushes up with their total weight M g (1e-5).  As in LAMMPS, a
    run's setup gives fix rigid the forces of the fixes defined before it, so
    gravity and the wall come first."""
    path = str(tmp_path / "data.pile")
    rods = polygon_pile(path)
    weight = 1.0 * rods["length"].sum()            # density 1, g = 1
    dt = math.pi / math.sqrt(2000.0) / 50
    scene = Scene(path, f"""pair_style line/gran/hooke/history 2000 NULL 50.0 NULL 0.5 1
pair_coeff * * {THICK} {THICK}
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes exclude molecule/intra all
comm_modify vel yes
fix 2 all gravity 1.0 vector 0 -1 0
fix 3 all wall/gran hooke/history 2000 NULL 50.0 NULL 0.5 1 yplane 0.0 NULL
thermo_style custom step pe
fix 1 all rigid molecule
timestep {dt}
compute ke all ke
""", boundary="p f p")
    scene.run(20000)
    wall = scene.sim.modify.get_fix("3")
    ke = scene.sim.modify.get_compute("ke")
    forces = []
    for _ in range(40):
        scene.run(50)
        forces.append(wall.vector()[1])
    print(f"pile: floor force {np.mean(forces):.6g}, weight {weight:.6g}, "
          f"ke {ke.scalar():.3g}")
    assert ke.scalar() < 1e-4 * weight               # at rest
    tops = scene.sim.atom.x[:scene.sim.atom.nlocal, 1].max()
    assert tops > 2 * SIDE                           # a pile, not a single layer
    assert np.mean(forces) == pytest.approx(weight, rel=1e-5)


@pytest.mark.parametrize("gamma_n", [4.0, 20.0])
def test_square_landing_flat_restitution(tmp_path, gamma_n):
    """A rigid square of four rods (mass m each) lands flat on a wall/gran
    floor: two contacts at each bottom corner (the bottom rod's end and the
    side rod's end), each of stiffness Kn and damping -gamma_n m v (the wall's
    m_eff is the rod mass), so M d'' = -4 Kn d - 4 m gamma_n d' with M = 4 m:
    w0^2 = Kn/m, restitution exp(-pi beta/sqrt(1 - beta^2)), beta = gamma_n/(2 w0).
    The square must not turn."""
    from dem2d import polygons
    from tools import rodgen
    kn, side = 2000.0, 2.0
    sq = polygons.regular_vertices(4, side)
    rods = polygons.polygon_rods(sq, [[8.0, 1.0 + 0.5 * THICK + 1e-3]], [0.0])
    path = str(tmp_path / "data.sq")
    n = len(rods["x"])
    rodgen.write_data(path, dict(box=(0.0, 16.0, 0.0, 10.0), x=rods["x"],
                                 theta=rods["theta"], length=rods["length"]),
                      velocities=np.tile([0.0, -0.5], (n, 1)), molecules=rods["molecule"],
                      exact_length=False)
    w0 = math.sqrt(kn / side)
    beta = gamma_n / (2 * w0)
    e_th = math.exp(-math.pi * beta / math.sqrt(1 - beta * beta))
    tc = math.pi / (w0 * math.sqrt(1 - beta * beta))
    dt = tc / 1000
    scene = Scene(path, f"""pair_style line/gran/hooke {kn} NULL 0.0 NULL 0.0 1
pair_coeff * * {THICK} {THICK}
neigh_modify exclude molecule/intra all
fix 3 all wall/gran hooke {kn} NULL {gamma_n} NULL 0.0 1 yplane 0.0 NULL
thermo_style custom step pe
fix 1 all rigid molecule
timestep {dt}
""", boundary="p f p")
    scene.run(int(4 * tc / dt))
    fix = scene.sim.modify.get_fix("1")
    e = fix.vcm[0, 1] / 0.5
    assert abs(e / e_th - 1) < 0.01, (e, e_th)
    assert abs(fix.omega[0]) < 1e-12


def _two_squares(tmp_path, offset, vel, gamma_n, kn, spin=(0.0, 0.0)):
    """Two rigid squares of side 2 (four rods of mass 2 each), B to the right of
    A with its face parallel to A's, 1e-3 clear, shifted up by ``offset``;
    rod velocities from each body's (vx, vy) and spin."""
    from dem2d import polygons
    from tools import rodgen
    side = 2.0
    sq = polygons.regular_vertices(4, side)
    centres = np.array([[10.0, 10.0], [10.0 + side + THICK + 1e-3, 10.0 + offset]])
    rods = polygons.polygon_rods(sq, centres, [0.0, 0.0])
    body = rods["molecule"] - 1
    d = rods["x"] - centres[body]
    w = np.asarray(spin, float)[body]
    v = np.asarray(vel, float)[body] + w[:, None] * np.column_stack([-d[:, 1], d[:, 0]])
    path = str(tmp_path / "data.squares")
    rodgen.write_data(path, dict(box=(0.0, 30.0, 0.0, 20.0), x=rods["x"],
                                 theta=rods["theta"], length=rods["length"]),
                      velocities=v, omega=w, molecules=rods["molecule"],
                      exact_length=False)
    return Scene(path, f"""pair_style line/gran/hooke {kn} NULL {gamma_n} NULL 0.0 1
pair_coeff * * {THICK} {THICK}
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes exclude molecule/intra all
comm_modify vel yes
thermo_style custom step pe
fix 1 all rigid molecule
""")


@pytest.mark.parametrize("gamma_n", [4.0, 20.0])
def test_squares_edge_on_restitution(tmp_path, gamma_n):
    """Two rigid squares (M = 4m, m = 2 the rod mass) meet face to face, centred.
    Each corner pair is four terms of the contact energy (the face rods' ends
    and the two corner rods' ends, each vertex-segment term minus the shared
    vertex-vertex one): 8 Kn in all, damped by 8 gamma_n m_eff, m_eff = m/2,
    on the reduced mass M/2 = 2m.  So w0^2 = 4 Kn/m, beta = gamma_n/(2 sqrt(Kn/m))
    and the normal relative velocity comes back with e = exp(-pi beta/sqrt(1 -
    beta^2)); no spin."""
    kn, m = 2000.0, 2.0
    beta = gamma_n / (2 * math.sqrt(kn / m))
    e_th = math.exp(-math.pi * beta / math.sqrt(1 - beta * beta))
    tc = math.pi / (2 * math.sqrt(kn / m) * math.sqrt(1 - beta * beta))
    scene = _two_squares(tmp_path, 0.0, [(0.5, 0.0), (-0.5, 0.0)], gamma_n, kn)
    scene.lines(f"timestep {tc / 1000}")
    scene.run(int(4 * tc / (tc / 1000)))
    fix = scene.sim.modify.get_fix("1")
    e = (fix.vcm[1, 0] - fix.vcm[0, 0]) / 1.0
    print(f"squares edge on, gamma_n {gamma_n}: e {e:.6f}, closed form {e_th:.6f}")
    assert abs(e / e_th - 1) < 0.01, (e, e_th)
    np.testing.assert_allclose(fix.vcm[:, 1], 0.0, atol=1e-12)
    assert np.abs(fix.omega).max() < 1e-12


def test_squares_off_centre_conserve_momentum(tmp_path):
    """The same squares meeting off centre (B 1.2 higher, a glancing approach,
    B spinning): the frictionless damped contacts set both bodies turning and
    keep the linear momentum sum M v and the angular momentum about the origin
    sum M (x cross v) + Izz w to round-off at every step of the collision."""
    kn = 2000.0
    scene = _two_squares(tmp_path, 1.2, [(0.6, 0.1), (-0.4, -0.2)], 20.0, kn,
                         spin=(0.0, 0.3))
    dt = math.pi / (2 * math.sqrt(kn / 2.0)) / 200
    scene.lines(f"timestep {dt}")
    fix = scene.sim.modify.get_fix("1")

    def momenta():
        xu = fix.xcm + scene.sim.domain.image_shift(fix.imagebody)
        p = (fix.masstotal[:, None] * fix.vcm).sum(0)
        lz = np.sum(fix.masstotal * (xu[:, 0] * fix.vcm[:, 1] - xu[:, 1] * fix.vcm[:, 0])
                    + fix.izz * fix.omega)
        scale = np.sum(fix.masstotal * np.abs(xu[:, 0] * fix.vcm[:, 1])
                       + np.abs(xu[:, 1] * fix.vcm[:, 0]) + fix.izz * np.abs(fix.omega))
        return p, lz, scale

    scene.run(0)
    p0, l0, scale = momenta()
    w0 = fix.omega.copy()
    for _ in range(40):
        scene.run(50)
        p, lz, _ = momenta()
        np.testing.assert_allclose(p, p0, rtol=0, atol=1e-14 * np.abs(p0).sum())
        assert abs(lz - l0) < 1e-13 * scale, (lz, l0)
    assert scene.sim.modify.get_fix("1").vcm[0, 0] < 0.6 - 0.1      # they collided
    assert np.all(np.abs(fix.omega - w0) > 1e-2)                     # both turned


def _square_on_incline(tmp_path, angle, mu, v0):
    """A rigid square of side 2 resting flat on a frictional wall/gran floor,
    gravity 1 tilted by ``angle`` (the floor is an incline), moving at v0 down
    the slope."""
    from dem2d import polygons
    from tools import rodgen
    sq = polygons.regular_vertices(4, 2.0)
    rods = polygons.polygon_rods(sq, [[10.0, 1.0 + 0.5 * THICK]], [0.0])
    n = len(rods["x"])
    path = str(tmp_path / "data.incline")
    rodgen.write_data(path, dict(box=(0.0, 100.0, 0.0, 10.0), x=rods["x"],
                                 theta=rods["theta"], length=rods["length"]),
                      velocities=np.tile([v0, 0.0], (n, 1)), molecules=rods["molecule"],
                      exact_length=False)
    kn = 2000.0
    gran = f"hooke/history {kn} NULL 50.0 NULL {mu} 1"
    dt = math.pi / math.sqrt(kn / 2.0) / 50
    return Scene(path, f"""pair_style line/gran/{gran}
pair_coeff * * {THICK} {THICK}
neigh_modify exclude molecule/intra all
comm_modify vel yes
fix 2 all gravity 1.0 vector {math.sin(angle)} {-math.cos(angle)} 0
fix 3 all wall/gran {gran} yplane 0.0 NULL
thermo_style custom step pe
fix 1 all rigid molecule
timestep {dt}
""", boundary="p f p"), dt


def test_square_slides_down_incline(tmp_path):
    """Above the friction angle (35 deg > atan 0.5) the square slides with
    acceleration g (sin a - mu cos a) without turning."""
    a, mu = math.radians(35.0), 0.5
    scene, dt = _square_on_incline(tmp_path, a, mu, 0.0)
    fix = scene.sim.modify.get_fix("1")
    scene.run(int(2.0 / dt))
    v1, t1 = fix.vcm[0, 0], scene.sim.update.ntimestep * dt
    scene.run(int(10.0 / dt))
    v2, t2 = fix.vcm[0, 0], scene.sim.update.ntimestep * dt
    acc = (v2 - v1) / (t2 - t1)
    acc_th = math.sin(a) - mu * math.cos(a)
    print(f"incline 35 deg: acceleration {acc:.6f}, closed form {acc_th:.6f}")
    assert acc == pytest.approx(acc_th, rel=1e-3)
    assert abs(fix.vcm[0, 1]) < 1e-6 and abs(fix.omega[0]) < 1e-6


def test_square_stops_on_incline_below_friction_angle(tmp_path):
    """Below the friction angle (15 deg < atan 0.5) a square sent down the slope
    at v0 = 1 decelerates at g (mu cos a - sin a), stops after v0^2/(2 a)
    and stays at rest."""
    a, mu, v0 = math.radians(15.0), 0.5, 1.0
    dec = mu * math.cos(a) - math.sin(a)
    scene, dt = _square_on_incline(tmp_path, a, mu, v0)
    fix = scene.sim.modify.get_fix("1")
    scene.run(0)
    x0 = fix.xcm[0, 0]
    scene.run(int(0.5 / dt))
    v1, t1 = fix.vcm[0, 0], scene.sim.update.ntimestep * dt
    scene.run(int(2.5 / dt))
    v2, t2 = fix.vcm[0, 0], scene.sim.update.ntimestep * dt
    acc = (v2 - v1) / (t2 - t1)
    scene.run(int(4.0 / dt))                     # stopped at t = v0/dec = 4.47
    x1 = fix.xcm[0, 0]
    scene.run(int(5.0 / dt))
    x2 = fix.xcm[0, 0]
    print(f"incline 15 deg: deceleration {-acc:.6f}, closed form {dec:.6f}, stop at "
          f"{x1 - x0:.6f} (closed form {v0 * v0 / (2 * dec):.6f}), then moves {x2 - x1:.2e}")
    assert -acc == pytest.approx(dec, rel=1e-3)
    assert x1 - x0 == pytest.approx(v0 * v0 / (2 * dec), rel=2e-3)
    assert abs(x2 - x1) < 1e-6 and abs(fix.vcm[0, 0]) < 1e-6
