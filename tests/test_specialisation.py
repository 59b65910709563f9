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
