"""Thermo keywords LAMMPS users rely on for long runs: cpu, cpuremain, part."""

import numpy as np

from lammps_ref import read_thermo
from scenes import jittered_rods, run_dem2d, write_scene


def test_cpuremain_counts_down_to_zero(tmp_path):
    write_scene(str(tmp_path / "data.rods"), jittered_rods(8, 10, 5.0, 0.3, seed=1),
                temperature=0.5)
    run_dem2d("""units lj
dimension 2
atom_style line
read_data data.rods
pair_style line/lj 7.5
pair_coeff * * 1 1 1 1 2.5
fix 1 all nve/line
timer normal
thermo_style custom step cpu cpuremain part
thermo 100
run 400
""", str(tmp_path))
    t = read_thermo(str(tmp_path / "log.dem2d"))[-1]
    assert list(t) == ["Step", "CPU", "CPULeft", "Part"]
    assert np.all(np.diff(t["CPU"]) > 0)
    assert t["CPULeft"][-1] == 0 and t["CPULeft"][1] > 0
    # estimate = elapsed * steps left / steps done
    assert abs(t["CPULeft"][1] - t["CPU"][1] * 3) < 0.05 * t["CPU"][1] * 3 + 1e-3
    assert np.all(t["Part"] == 0)
