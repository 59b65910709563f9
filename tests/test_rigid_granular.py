"""Granular rigid polygons: pair line/gran/* and fix wall/gran on rods of
bodies act on the bodies (the rods' forces and torques are summed by fix
rigid).  Closed-form checks: an elastic frictionless gas of rigid triangles
and squares conserves ke + erotate + pe; damped and frictional gases never
gain energy; a square landing flat on a wall rebounds with the restitution of
its normal damping; a pile at rest carries its weight on the floor.
"""

import math

import numpy as np
import pytest
from gran_scenes import Scene
from rigid_scenes import polygon_gas, polygon_pile

SIDE, THICK = 3.0, 0.5

BODY = """pair_coeff * * {d} {d}
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes exclude molecule/intra all
comm_modify vel yes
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
fix 1 all rigid molecule
timestep {dt}
""", boundary="p f p")
    scene.run(int(4 * tc / dt))
    fix = scene.sim.modify.get_fix("1")
    e = fix.vcm[0, 1] / 0.5
    assert abs(e / e_th - 1) < 0.01, (e, e_th)
    assert abs(fix.omega[0]) < 1e-12
