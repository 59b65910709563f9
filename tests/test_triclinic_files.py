"""Triclinic (tilted) boxes in files: a data file with an ``xy xz yz`` line is
read, run, written by write_data and read back by LAMMPS and by dem2d (box,
centres and rod ends to 1e-12); restarts in a box sheared by fix deform
continue bit-for-bit, also across a tilt flip, and a restart written on 2
ranks read on 1 gives the writer's state."""

import numpy as np
import pytest

from lammps_ref import have_lmp, mpirun_path, read_dump, run_lmp
from scenes import data_sections, jittered_rods, run_dem2d, write_scene


def _tilted_data(path, xy, rate=0.0, length=5.3, temperature=0.5):
    """Rods in a box with tilt xy (and a shear flow vx = rate (y - Ly/2))."""
    rods = jittered_rods(8, 10, length, 0.45, seed=3)
    write_scene(str(path), rods, temperature=temperature, seed=2)
    ly = rods["box"][3]
    out, sec = [], None
    for line in path.read_text().splitlines():
        w = line.split()
        if len(w) == 1 and w[0].isalpha():
            sec = w[0]
        elif sec == "Velocities" and len(w) == 7 and rate:
            y = rods["x"][int(w[0]) - 1, 1]
            w[1] = f"{float(w[1]) + rate * (y - 0.5 * ly):.17g}"
            line = " ".join(w)
        out.append(line)
    text = "\n".join(out) + "\n"
    path.write_text(text.replace("zlo zhi\n", f"zlo zhi\n{xy!r} 0 0 xy xz yz\n", 1))
    return rods


def _header(path):
    box = {}
    for line in open(path):
        w = line.split()
        for key in ("xlo xhi", "ylo yhi", "xy xz yz"):
            if line.rstrip().endswith(key):
                box[key] = [float(v) for v in w[:2 if key != "xy xz yz" else 3]]
    return box


def _same_file_state(a_path, b_path, tol=1e-12):
    ha, hb = _header(a_path), _header(b_path)
    assert sorted(ha) == sorted(hb) and "xy xz yz" in ha
    for k in ha:
        assert np.abs(np.subtract(ha[k], hb[k])).max() <= tol, k
    a, b = data_sections(a_path), data_sections(b_path)
    for name, cols in (("Atoms", [5, 6]), ("Lines", [1, 2, 3, 4]),
                       ("Velocities", [1, 2, 6])):
        ra = a[name][np.argsort(a[name][:, 0])]
        rb = b[name][np.argsort(b[name][:, 0])]
        np.testing.assert_array_equal(ra[:, 0], rb[:, 0])
        assert np.abs(ra[:, cols] - rb[:, cols]).max() <= tol, name


RUN = """units lj
dimension 2
atom_style line
boundary p p p
read_data {data}
pair_style line/lj 7.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
neighbor 0.5 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
timestep 0.002
thermo 100
run {steps}
write_data {out}
"""


@pytest.mark.skipif(not have_lmp(), reason="LAMMPS not installed")
def test_tilted_data_file_round_trip(tmp_path):
    """dem2d reads a tilted data file, runs 200 steps and writes it; LAMMPS
    running the same gives the same file; LAMMPS and dem2d each read dem2d's
    file back and write it again unchanged (to 1e-12)."""
    _tilted_data(tmp_path / "data.tilt", 7.25)
    run_dem2d(RUN.format(data="data.tilt", steps=200, out="run.dem"), str(tmp_path))
    run_lmp(RUN.format(data="data.tilt", steps=200, out="run.lmp"), str(tmp_path))
    _same_file_state(str(tmp_path / "run.lmp"), str(tmp_path / "run.dem"), tol=1e-9)
    assert _header(str(tmp_path / "run.dem"))["xy xz yz"] == [7.25, 0.0, 0.0]
    # centres were wrapped into the parallelogram (image flags counted)
    atoms = data_sections(str(tmp_path / "run.dem"))["Atoms"]
    assert np.any(atoms[:, 8:10] != 0)
    run_dem2d(RUN.format(data="run.dem", steps=0, out="back.dem"), str(tmp_path))
    run_lmp(RUN.format(data="run.dem", steps=0, out="back.lmp"), str(tmp_path))
    _same_file_state(str(tmp_path / "run.dem"), str(tmp_path / "back.dem"))
    _same_file_state(str(tmp_path / "run.dem"), str(tmp_path / "back.lmp"))


SHEAR = """units lj
dimension 2
atom_style line
boundary p p p
{procs}
"""
SETTINGS = """neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
fix 2 all deform 1 xy erate 0.5 remap v
timestep 0.002
thermo 50
"""
PAIR = """pair_style line/gran/hooke/history 2000 NULL 5.0 NULL 0.5 1
pair_coeff * * 1.0 1.0
"""
DUMP = ("dump d all custom {every} {name} id x y vx vy theta omegaz ix iy\n"
        "dump_modify d sort id format float %.17g\n")
N = 100


def _shear_scripts(procs, tag):
    """The uninterrupted run, the writer of the restart, and its reader (which
    continues the deformation that started at step 0: ``run ... start 0``)."""
    head = SHEAR.format(procs=procs) + "read_data data.shear\n" + PAIR + SETTINGS
    full = (head + DUMP.format(every=N, name=f"full{tag}.dump")
            + f"run {2 * N}\nwrite_data full{tag}.data\n")
    first = head + f"run {N}\nwrite_restart r{tag}.h5\n"
    second = (SHEAR.format(procs="") + f"read_restart r{tag}.h5\n" + SETTINGS
              + DUMP.format(every=N, name=f"second{tag}.dump")
              + f"run {N} start 0\nwrite_data second{tag}.data\n")
    return full, first, second


@pytest.fixture(scope="module")
def shear(tmp_path_factory):
    """Frictional rods under Lees-Edwards shear; the tilt starts at 17.5 of
    Lx/2 = 20 and grows by 0.5 * 0.2 * Ly = 1.78 per half: it flips in the
    second half."""
    work = tmp_path_factory.mktemp("tri_restart")
    _tilted_data(work / "data.shear", 17.5, rate=0.5, length=4.0, temperature=0.2)
    return work


def _continuation(work, nprocs_write, nprocs_read, tag):
    full, first, second = _shear_scripts("processors 2 1" if nprocs_write == 2 else "",
                                         tag)
    run_dem2d(full, str(work), nprocs=nprocs_write)
    run_dem2d(first, str(work), nprocs=nprocs_write)
    proc = run_dem2d(second, str(work), nprocs=nprocs_read)
    assert "Reading restart file" in proc.stdout
    a = read_dump(str(work / f"full{tag}.dump"))
    b = read_dump(str(work / f"second{tag}.dump"))
    return a, b


def test_sheared_restart_bit_for_bit_across_flip(shear):
    a, b = _continuation(shear, 1, 1, "1")
    ha = _header(str(shear / "full1.data"))
    hb = _header(str(shear / "second1.data"))
    assert ha == hb
    assert ha["xy xz yz"][0] < 0                      # the tilt flipped
    fa, fb = a[2 * N], b[2 * N]
    assert np.array_equal(fa["data"], fb["data"])
    assert fa["box"]["bounds"].tolist() == fb["box"]["bounds"].tolist()
    # the restart was written before the flip
    assert a[N]["box"]["bounds"][0, 2] > 0


@pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")
def test_sheared_restart_two_ranks_read_on_one(shear):
    """Written on 2 ranks (sheared x-slabs), read on 1: the state continues
    as the 2-rank run does, to round-off (the sums run in another order)."""
    a, b = _continuation(shear, 2, 1, "2")
    assert np.array_equal(a[N]["data"], b[N]["data"])       # the state as written
    fa, fb = a[2 * N]["data"], b[2 * N]["data"]
    np.testing.assert_array_equal(fa[:, 0], fb[:, 0])
    np.testing.assert_array_equal(fa[:, 7:], fb[:, 7:])      # image flags
    assert np.abs(fa[:, 1:7] - fb[:, 1:7]).max() <= 1e-9
    _same_file_state(str(shear / "full2.data"), str(shear / "second2.data"), tol=1e-9)
