"""velocity create does what it promises on any number of ranks, and NVE with
line/lj conserves energy (drift measured for a smooth sub-cutoff choice)."""

import numpy as np
import pytest

from lammps_ref import mpirun_path, read_dump, read_thermo
from scenes import jittered_rods, run_dem2d, write_scene

SCRIPT = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
velocity all create 1.5 4711 dist gaussian mom yes rot yes
pair_style line/lj {cut}
pair_coeff * * 1.0 1.0 1.0 1.0 {cutsub}
fix 1 all nve/line
compute rot all erotate/asphere
variable etot equal etotal+c_rot/atoms
thermo_style custom step temp ke pe etotal c_rot v_etot
thermo_modify format float %.15g
thermo {thermo}
timestep {dt}
dump 1 all custom 100000 {dump} id mass xu yu vx vy
dump_modify 1 sort id format float %.17g
run {steps}
"""


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    work = tmp_path_factory.mktemp("vel")
    write_scene(str(work / "data.rods"), jittered_rods(12, 16, 5.0, 0.3, seed=5))
    return work


def _create(scene, nprocs):
    text = SCRIPT.format(cut=7.5, cutsub=2.5, thermo=1, dt=0.001, steps=0, dump=f"v{nprocs}.dump")
    run_dem2d(text, str(scene), nprocs=nprocs)
    return read_dump(str(scene / f"v{nprocs}.dump"))[0]["data"], \
        read_thermo(str(scene / "log.dem2d"))[-1]


def test_velocity_create_temperature_momentum_rotation(scene):
    d, thermo = _create(scene, 1)
    m, x, v = d[:, 1], d[:, 2:4], d[:, 4:6]
    n = len(m)
    assert abs(thermo["Temp"][0] - 1.5) < 1e-12
    p = (m[:, None] * v).sum(axis=0)
    assert np.abs(p).max() < 1e-12 * np.abs(m[:, None] * v).sum()
    r = x - (m[:, None] * x).sum(axis=0) / m.sum()
    lz = np.sum(m * (r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0]))
    assert abs(lz) < 1e-10 * np.sum(m * np.hypot(*r.T) * np.hypot(*v.T))
    # gaussian: kurtosis of v/sqrt(T/m) close to 3 (uniform would give 1.8)
    z = (v * np.sqrt(m)[:, None]).ravel()
    kurt = np.mean(z ** 4) / np.mean(z ** 2) ** 2
    assert 2.4 < kurt < 3.6 and n == 192


@pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")
def test_velocity_create_independent_of_rank_count(scene):
    a, _ = _create(scene, 1)
    b, _ = _create(scene, 3)
    assert np.abs(a[:, 4:6] - b[:, 4:6]).max() < 1e-13


def test_nve_energy_drift_smooth_subcutoff(scene):
    """pair line/lj is not shifted: every sub-particle pair crossing the
    sub-cutoff changes the energy by phi(cutsub).  With cutsub = 8 sigma
    (phi = -1.5e-5 eps) and a centre cutoff l + cutsub that never truncates a
    sub-particle pair, the total energy (translational + rotational + pair)
    drifts by ~1.5e-4 relative over 5000 steps while the rods aggregate; the
    drift does not change with dt (it is the cutoff, not the integrator).
    With cutsub = 5 it is ~1.7e-3, with 2.5 (the usual choice) ~5e-2."""
    text = SCRIPT.format(cut=13.5, cutsub=8.0, thermo=500, dt=0.001, steps=5000, dump="e.dump")
    run_dem2d(text, str(scene))
    e = read_thermo(str(scene / "log.dem2d"))[-1]["v_etot"]
    drift = np.abs(e - e[0]).max() / abs(e[0])
    print(f"relative energy drift over 5000 steps: {drift:.2e}")
    assert drift < 3e-4
