"""pair line/lj + fix nve/line against LAMMPS itself, same data file and script."""

import numpy as np
import pytest

from lammps_ref import have_lmp, read_dump, read_thermo, run_lmp
from scenes import LJ_SCRIPT, jittered_rods, run_dem2d, write_scene

pytestmark = pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")


@pytest.fixture(scope="module")
def dense_scene(tmp_path_factory):
    """1200 rods of length 5 at area fraction 0.5 (rows of 30 x 40)."""
    work = tmp_path_factory.mktemp("parity")
    rods = jittered_rods(30, 40, 5.0, 0.5, seed=11)
    write_scene(str(work / "data.rods"), rods, temperature=0.3, seed=5)
    return work


def _both(work, steps, dt=0.001, thermo=100, dump_every=None):
    dump_every = dump_every or max(steps, 1)
    out = {}
    for name, runner in (("lmp", run_lmp), ("dem2d", run_dem2d)):
        text = LJ_SCRIPT.format(data="data.rods", dt=dt, thermo=thermo,
                                dump_every=dump_every, dump=f"{name}.dump", steps=steps)
        if name == "lmp":
            runner(text, str(work), input_name="in.lmp", log_name="log.lmp")
            log = work / "log.lmp"
        else:
            runner(text, str(work))
            log = work / "log.dem2d"
        out[name] = (read_dump(str(work / f"{name}.dump")), read_thermo(str(log))[-1])
    return out


def test_forces_and_torques_match_lammps(dense_scene):
    out = _both(dense_scene, steps=0)
    ref = out["lmp"][0][0]["data"]
    got = out["dem2d"][0][0]["data"]
    assert ref.shape == got.shape and len(ref) == 1200
    np.testing.assert_array_equal(ref[:, 0], got[:, 0])
    scale = np.abs(ref[:, 3:6]).max()
    assert scale > 1.0                      # the scene really interacts
    assert np.abs(got[:, 3:6] - ref[:, 3:6]).max() <= 1e-10 * scale
    for key in ("PotEng", "Press"):
        a, b = out["lmp"][1][key][0], out["dem2d"][1][key][0]
        assert abs(a - b) <= 1e-10 * abs(a), key


def test_nve_run_matches_lammps(dense_scene):
    out = _both(dense_scene, steps=1000, dt=0.001, thermo=100)
    tl, td = out["lmp"][1], out["dem2d"][1]
    np.testing.assert_array_equal(tl["Step"], td["Step"])
    etot = np.abs(tl["TotEng"]).max()
    assert np.abs(tl["TotEng"] - td["TotEng"]).max() <= 1e-8 * etot
    ref = out["lmp"][0][1000]["data"]
    got = out["dem2d"][0][1000]["data"]
    assert np.abs(got[:, 1:3] - ref[:, 1:3]).max() <= 1e-6
    # the run moved the rods and exchanged energy between kinetic and potential
    assert np.ptp(tl["KinEng"]) > 1e-3
