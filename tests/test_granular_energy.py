"""Energy and momentum of granular rods.

- elastic (gamma = 0, xmu = 0) periodic gas: ke + erotate + pe is conserved
  (relative drift < 1e-4 over 10^4 steps at dt = t_c/50);
- two rods sliding past each other side by side through parallel alignment:
  the pair energy is continuous and the forces are exactly minus its gradient
  (no jumps);
- with damping and friction the total energy never increases from one thermo
  output to the next, and linear momentum is conserved to round-off.
"""

import math

import numpy as np
import pytest

from gran_scenes import Scene, rods_data
from tools import rodgen
from scenes import write_scene

THERMO = """compute rot all erotate/asphere
thermo_style custom step ke c_rot pe
thermo_modify norm no format float %.16g
thermo {every}
"""


def gas(tmp_path, pair, dt, n=300, area_fraction=0.3, seed=4, every=100):
    """A periodic gas of rods (length 5, thickness 1, mass 5) at T = 1, placed
    at random without contacts (at least 0.1 apart)."""
    rods = rodgen.random_rods(n, 5.0, area_fraction, thickness=1.0, seed=seed,
                              min_gap=0.1)
    path = str(tmp_path / "data.gas")
    write_scene(path, rods, temperature=1.0, seed=seed + 1)
    return Scene(path, f"""{pair}
pair_coeff * * 1.0 1.0
neighbor 0.5 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
timestep {dt}
""" + THERMO.format(every=every), boundary="p p p")


def totals(scene):
    rows = np.array([r for r in scene.thermo_rows() if len(r) == 4])
    return rows[:, 0], rows[:, 1] + rows[:, 2] + rows[:, 3], rows


# t_c as the run prints it: rods touching end on end respond with m/4 each
MEFF_TIP = 0.25 * 5.0 * 5.0 / 10.0


@pytest.mark.parametrize("model", ["hooke", "hertz/history"])
def test_elastic_gas_conserves_energy(tmp_path, model):
    if model == "hooke":
        kn, steps = 2500.0, 10000
        tc = math.pi / math.sqrt(kn / MEFF_TIP)
    else:
        # Hertz: t_c as printed (stiffness at 1% overlap of R = 1, R_eff = 1/4)
        kn, steps = 2.5e4, 3000
        tc = math.pi / math.sqrt(kn * math.sqrt(0.01 * 0.25) / MEFF_TIP)
    scene = gas(tmp_path, f"pair_style line/gran/{model} {kn} NULL 0.0 NULL 0.0 0",
                tc / 50)
    scene.run(steps)
    printed = scene.screen.getvalue().split("binary contact time t_c = ")[1]
    assert abs(float(printed.split()[0].rstrip(",")) / tc - 1) < 1e-5
    step, etot, rows = totals(scene)
    assert step[-1] == steps
    assert rows[:, 3].max() > 0            # contacts all along
    drift = np.abs(etot - etot[0]).max() / etot[0]
    assert drift < 1e-4, drift


def test_parallel_pass_is_continuous_and_conservative(tmp_path):
    """Rod B slides along rod A (overlapping) while turning through parallel:
    sample U and the generalised force Q = (Fx, Fy, torque) on B along the
    path q(s); U must change by -integral Q.dq and Q must not jump."""
    path = rods_data(tmp_path / "data.pp", (-20, 20, -20, 20),
                     [[0.0, 0.0], [-4.0, 0.85]], [0.0, -0.12], 5.0)
    scene = Scene(path, """pair_style line/gran/hooke 1000 NULL 0.0 NULL 0.0 0
pair_coeff * * 1.0 1.0
neighbor 1.0 bin
fix 1 all nve/line
thermo 0
""")
    scene.run(0)
    sim = scene.sim
    atom, pair = sim.atom, sim.force.pair
    b = int(np.flatnonzero(atom.tag[:atom.nlocal] == 2)[0])

    def sample(npts):
        s = np.linspace(0.0, 1.0, npts)
        xb = -4.0 + 8.0 * s
        q = np.stack([xb, 0.85 + 0.05 * np.sin(math.pi * s), 0.12 * (xb + 1.0) / 3.0],
                     axis=1)
        energy, force = [], []
        for qk in q:
            atom.x[b] = qk[:2]
            atom.avec.theta[atom.line[b]] = qk[2]
            atom.f[:atom.nall] = 0.0
            atom.torque[:atom.nall] = 0.0
            pair.compute(True)
            energy.append(pair.eng_vdwl)
            force.append([atom.f[b, 0], atom.f[b, 1], atom.torque[b]])
        return q, np.array(energy), np.array(force)

    q, energy, force = sample(801)
    assert energy.min() > 0 and np.all(np.abs(force).max(axis=0) > 0)
    # work: U(s_k+1) - U(s_k) = -1/2 (Q_k + Q_k+1) . dq (trapezoid, O(ds^2))
    work = -0.5 * np.sum((force[1:] + force[:-1]) * np.diff(q, axis=0), axis=1)
    assert np.abs(np.diff(energy) - work).max() < 1e-4 * energy.max()   # ~1e-5
    # continuity: the largest step-to-step change halves with the step (a jump
    # would not); measured 1.9% of the range at 801 points, 3.4% at 401
    jump = np.abs(np.diff(force, axis=0)).max(axis=0) / np.ptp(force, axis=0)
    _, _, coarse = sample(401)
    jump_coarse = np.abs(np.diff(coarse, axis=0)).max(axis=0) / np.ptp(coarse, axis=0)
    assert np.all(jump / jump_coarse < 0.6) and jump.max() < 0.03, (jump, jump_coarse)


@pytest.mark.parametrize("model", ["hooke", "hooke/history"])
def test_damped_gas_loses_energy_and_keeps_momentum(tmp_path, model):
    scene = gas(tmp_path, f"pair_style line/gran/{model} 2500 NULL 10.0 NULL 0.5 1",
                0.002, n=200, every=50)
    atom = scene.sim.atom
    n = atom.nlocal
    p0 = (atom.rmass[:n, None] * atom.v[:n]).sum(axis=0)
    scale = float(np.sum(atom.rmass[:n] * np.hypot(*atom.v[:n].T)))
    scene.run(3000)
    _, etot, rows = totals(scene)
    assert etot[-1] < 0.9 * etot[0]
    assert np.all(np.diff(etot) <= 1e-12 * etot[0]), np.diff(etot).max()
    p1 = (atom.rmass[:n, None] * atom.v[:n]).sum(axis=0)
    assert np.abs(p1 - p0).max() < 1e-13 * scale, (p1 - p0) / scale
