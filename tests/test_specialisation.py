"""A scene pays only for what it uses: the specialised paths (energy and virial
only on output steps, no ghost velocities unless needed, neighbor lists pruned
by segment distance) give the same numbers as the general ones."""

import numpy as np

from lammps_ref import read_dump
from scenes import jittered_rods, run_dem2d, write_scene

SCRIPT = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
pair_style line/lj 7.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
neighbor 0.5 bin
{extra}
fix 1 all nve/line
timestep 0.002
thermo {thermo}
dump 1 all custom 300 {dump} id xu yu vx vy tqz
dump_modify 1 sort id format float %.17g
run 300
"""


def test_energy_every_step_or_only_at_output_gives_same_trajectory(tmp_path):
    write_scene(str(tmp_path / "data.rods"), jittered_rods(15, 20, 5.0, 0.45, seed=8),
                temperature=0.6, seed=2)
    runs = {}
    for name, thermo, extra in (("general", 1, "comm_modify vel yes\natom_modify sort 7 2.0"),
                                ("lean", 300, "")):
        run_dem2d(SCRIPT.format(thermo=thermo, extra=extra, dump=f"{name}.dump"),
                  str(tmp_path))
        runs[name] = read_dump(str(tmp_path / f"{name}.dump"))[300]["data"]
    a, b = runs["general"], runs["lean"]
    np.testing.assert_array_equal(a[:, 0], b[:, 0])
    assert np.abs(a[:, 1:] - b[:, 1:]).max() <= 1e-10 * max(np.abs(a[:, 1:]).max(), 1)
    # and the rods did move
    assert np.abs(a[:, 3:5]).max() > 0.1


def test_free_rods_without_pair_style_move_ballistically(tmp_path):
    """No pair style: no neighbor work, rods fly straight and spin freely."""
    write_scene(str(tmp_path / "data.rods"), jittered_rods(6, 6, 5.0, 0.3, seed=2),
                temperature=0.8, seed=3)
    text = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
neighbor 0.3 bin
fix 1 all nve/line
timestep 0.01
dump 1 all custom 100 free.dump id xu yu vx vy omegaz
dump_modify 1 sort id format float %.17g
run 100
"""
    run_dem2d(text, str(tmp_path))
    d = read_dump(str(tmp_path / "free.dump"))
    a, b = d[0]["data"], d[100]["data"]
    np.testing.assert_allclose(b[:, 1:3], a[:, 1:3] + 1.0 * a[:, 3:5], atol=1e-12)
    np.testing.assert_array_equal(b[:, 3:6], a[:, 3:6])


def _lj_state(tmp_path, lengths):
    """A Simulation after ``run 0`` on rods of the given lengths (in-process)."""
    from mpi4py import MPI
    from dem2d import styles  # noqa: F401
    from dem2d.simulation import Simulation
    rods = jittered_rods(12, 16, 5.0, 0.45, seed=4)
    rods["length"] = np.resize(np.asarray(lengths, float), len(rods["length"]))
    write_scene(str(tmp_path / "data.rods"), rods, temperature=0.6, seed=5)
    sim = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
    for line in SCRIPT.format(thermo=1, extra="", dump=tmp_path / "d.dump").splitlines():
        if line.startswith("read_data"):
            line = f"read_data {tmp_path / 'data.rods'}"
        if line.startswith("run"):
            line = "run 0"
        sim.input.one(line)
    return sim


def _forces(sim, fn):
    pair, atom = sim.force.pair, sim.atom
    atom.f[:] = 0.0
    atom.torque[:] = 0.0
    pair._call(fn, atom.nlocal, atom.nall, True)
    return atom.f[:atom.nall].copy(), atom.torque[:atom.nall].copy(), pair.out.copy()


def test_line_lj_kernel_for_one_sub_particle_count_matches_the_general_one(tmp_path):
    from dem2d.kernels import line_lj
    sim = _lj_state(tmp_path, [5.0])          # 6 sub-particles on every rod
    assert sim.force.pair.kernel is not line_lj.compute
    f0, t0, e0 = _forces(sim, line_lj.compute)
    f1, t1, e1 = _forces(sim, sim.force.pair.kernel)
    assert np.abs(f0).max() > 0.1
    assert np.abs(f1 - f0).max() <= 1e-12 * np.abs(f0).max()
    assert np.abs(t1 - t0).max() <= 1e-12 * np.abs(t0).max()
    assert np.abs(e1 - e0).max() <= 1e-12 * np.abs(e0).max()
    sim.close()


def test_mixed_rod_lengths_use_the_general_line_lj_kernel(tmp_path):
    from dem2d.kernels import line_lj
    sim = _lj_state(tmp_path, [5.0, 3.0])
    assert sim.force.pair.kernel is line_lj.compute
    sim.close()


def test_line_lj_pairs_skipped_since_the_build_change_nothing(tmp_path):
    """Listed pairs whose segments were beyond the sub-cutoff at the build, by
    more than the rods have moved since, are skipped: the forces are the same
    bit for bit as with nothing skipped, and the scene does skip some."""
    sim = _lj_state(tmp_path, [5.0])
    sim.input.one("run 400")                   # off the start lattice
    pair, atom, nb = sim.force.pair, sim.atom, sim.neighbor
    assert 0.0 < nb.drift < nb.skin
    threshold = pair.skip_threshold(nb.drift)[1, 1]
    skipped = int((nb.segd2[:nb.nneigh] > threshold).sum())
    assert skipped > 0.02 * nb.nneigh
    out = {}
    for name, drift in (("skip", nb.drift), ("all", float("inf"))):
        atom.f[:] = 0.0
        atom.torque[:] = 0.0
        pair._call(pair.kernel, atom.nlocal, atom.nall, True, drift=drift)
        out[name] = (atom.f[:atom.nall].copy(), atom.torque[:atom.nall].copy(),
                     pair.out.copy())
    for a, b in zip(out["skip"], out["all"]):
        np.testing.assert_array_equal(a, b)
    assert np.abs(out["all"][0]).max() > 0.1
    sim.close()
