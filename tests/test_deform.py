"""fix deform, triclinic boxes and the Lees-Edwards velocity remap; compute
nematic and stress/atom."""

import os
import subprocess
import sys

import numpy as np
import pytest

from gran_scenes import Scene, rods_data
from lammps_ref import mpirun_path, read_dump
from scenes import ROOT, jittered_rods, run_dem2d, write_scene

GAS = """pair_style line/gran/hooke 2000 NULL {gn} NULL {mu} 1
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
timestep 0.002
"""


def test_orthogonal_deform_remap_x(tmp_path):
    """Box follows final/scale targets linearly; remap x keeps fractional
    coordinates of the centres; theta untouched; pressure uses the new area."""
    x = [(5.0, 5.0), (15.0, 12.0), (25.0, 30.0), (35.0, 18.0)]
    data = rods_data(tmp_path / "d", (0.0, 40.0, 0.0, 40.0), x,
                     [0.1, -0.4, 1.2, 2.0], 2.0)
    s = Scene(data, GAS.format(gn=0.0, mu=0.0) +
              "fix 2 all deform 1 x final -5 55 y scale 0.8 remap x\n"
              "compute p all pressure NULL\n", boundary="p p p")
    th0 = s.by_tag("theta")
    s.run(100)
    dom = s.sim.domain
    np.testing.assert_allclose(dom.boxlo, [-5.0, 4.0], atol=1e-12)
    np.testing.assert_allclose(dom.boxhi, [55.0, 36.0], atol=1e-12)
    lam = (np.array(x) - [0.0, 0.0]) / 40.0
    np.testing.assert_allclose(s.by_tag("x"), [-5.0, 4.0] + lam * [60.0, 32.0],
                               atol=1e-10)
    np.testing.assert_array_equal(s.by_tag("theta"), th0)
    assert dom.volume == pytest.approx(60.0 * 32.0)
    np.testing.assert_allclose(dom.h_rate[:2], [20.0 / 0.2, -8.0 / 0.2])
    # sub-domain follows the box
    np.testing.assert_allclose(s.sim.comm.sublo, dom.boxlo)
    np.testing.assert_allclose(s.sim.comm.subhi, dom.boxhi)


def test_erate_trate_and_remap_v_wraps_velocity(tmp_path):
    """erate/trate lengths; with remap v a rod wrapped across a shrinking
    periodic boundary gets its velocity shifted by -dL/dt (its velocity
    relative to the streaming velocity is kept)."""
    data = rods_data(tmp_path / "d", (0.0, 20.0, 0.0, 20.0), [(19.9, 10.0)], 0.0, 1.0,
                     v=[(2.0, 0.0)])
    s = Scene(data, GAS.format(gn=0.0, mu=0.0) +
              "fix 2 all deform 1 x erate -0.5 y trate 0.1 remap v\n", boundary="p p p")
    s.run(50)                       # t = 0.1
    dom = s.sim.domain
    assert dom.prd[0] == pytest.approx(20.0 * (1 - 0.5 * 0.1))
    assert dom.prd[1] == pytest.approx(20.0 * np.exp(0.1 * 0.1))
    assert dom.h_rate[0] == pytest.approx(-10.0)
    # crossed the right boundary once: v = 2 - dLx/dt
    assert s.by_tag("v")[0, 0] == pytest.approx(2.0 + 10.0)
    assert s.by_tag("x")[0, 0] < 3.0 and s.by_tag("image")[0, 0] == 1
