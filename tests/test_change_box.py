"""change_box against LAMMPS: same data file, same change_box line, write_data
from both; box, centres, image flags and rod endpoints agree to round-off.
Operations are applied in order (set/remap, volume after another dimension)."""

import numpy as np
import pytest

from lammps_ref import have_lmp, mpirun_path, run_lmp
from scenes import data_sections, jittered_rods, run_dem2d, write_scene

SCRIPT = """units lj
dimension 2
atom_style line
boundary {boundary}
{procs}
read_data data.rods
group half id <= 18
change_box {line}
write_data {out}
"""

# name: (initial boundary, change_box arguments); box 25.8 x 15.35, 36 rods
CASES = {
    "final_scale_remap": ("p p p", "all x final 0 30 y scale 1.2 remap"),
    "volume_box_units": ("p p p", "all x final -2 30 y volume remap units box"),
    "no_remap_wraps": ("p p p", "all x final 2 20 y delta 1 -2"),
    "tilt_remap": ("p p p", "all triclinic xy final 5.0 remap"),
    "tilt_no_remap_wraps": ("p p p", "all triclinic xy final -9.5"),
    "set_then_remap": ("p p p", "all triclinic xy delta -4 remap x delta 1 2 set "
                                "y delta -1 1 remap"),
    "group_remap": ("p p p", "half x scale 1.3 y scale 0.9 remap"),
    "boundary_fixed": ("p p p", "all boundary f f p x final -1 27"),
    "boundary_periodic_again": ("f f p", "all x final -1 27 boundary p p p x scale 0.8 "
                                         "remap"),
    "ortho_back": ("p p p", "all triclinic xy final 2 remap xy final 0 remap ortho"),
}


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    work = tmp_path_factory.mktemp("change_box")
    rods = jittered_rods(6, 6, 3.3, 0.3, seed=5)
    write_scene(str(work / "data.rods"), rods, temperature=0.3, seed=1)
    return work


def _header(path):
    box = {}
    for line in open(path):
        w = line.split()
        if line.rstrip().endswith("xlo xhi"):
            box["x"] = [float(w[0]), float(w[1])]
        elif line.rstrip().endswith("ylo yhi"):
            box["y"] = [float(w[0]), float(w[1])]
        elif line.rstrip().endswith("xy xz yz"):
            box["xy"] = float(w[0])
    return box


def _compare(a_path, b_path):
    ha, hb = _header(a_path), _header(b_path)
    assert sorted(ha) == sorted(hb)
    for k in ha:
        np.testing.assert_allclose(ha[k], hb[k], rtol=0, atol=1e-12)
    a, b = data_sections(a_path), data_sections(b_path)
    for name, cols in (("Atoms", slice(5, 7)), ("Lines", slice(1, 5)),
                       ("Velocities", slice(1, 7))):
        ra = a[name][np.argsort(a[name][:, 0])]
        rb = b[name][np.argsort(b[name][:, 0])]
        np.testing.assert_array_equal(ra[:, 0], rb[:, 0])
        assert np.abs(ra[:, cols] - rb[:, cols]).max() <= 1e-12, name
    ia = a["Atoms"][np.argsort(a["Atoms"][:, 0])][:, 8:10]
    ib = b["Atoms"][np.argsort(b["Atoms"][:, 0])][:, 8:10]
    np.testing.assert_array_equal(ia, ib)          # image flags


@pytest.mark.skipif(not have_lmp(), reason="LAMMPS not installed")
@pytest.mark.parametrize("name", sorted(CASES))
def test_same_box_and_rods_as_lammps(data, name):
    boundary, line = CASES[name]
    work = data / name
    work.mkdir()
    (work / "data.rods").write_text((data / "data.rods").read_text())
    run_lmp(SCRIPT.format(boundary=boundary, procs="", line=line, out="out.lmp"),
            str(work))
    run_dem2d(SCRIPT.format(boundary=boundary, procs="", line=line, out="out.dem"),
              str(work))
    _compare(str(work / "out.lmp"), str(work / "out.dem"))
    if name == "final_scale_remap":        # the box did change
        assert _header(str(work / "out.dem"))["x"] == [0.0, 30.0]


@pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")
def test_two_ranks_same_as_one(data):
    """Rods remapped and wrapped into a sheared box land on their new owners."""
    line = "all triclinic xy final 6 x scale 0.8 y scale 1.1 remap"
    work = data / "np2"
    work.mkdir()
    (work / "data.rods").write_text((data / "data.rods").read_text())
    run_dem2d(SCRIPT.format(boundary="p p p", procs="", line=line, out="one.dem"),
              str(work))
    run_dem2d(SCRIPT.format(boundary="p p p", procs="processors 2 1", line=line,
                            out="two.dem") + "run 0\nwrite_data two_run.dem\n",
              str(work), nprocs=2)
    _compare(str(work / "one.dem"), str(work / "two.dem"))
    _compare(str(work / "one.dem"), str(work / "two_run.dem"))
