"""Results do not depend on the number of ranks; ghosts and bonus data stay
consistent while rods migrate between ranks."""

import os
import subprocess
import sys

import numpy as np
import pytest

from lammps_ref import mpirun_path, read_dump
from scenes import LJ_SCRIPT, ROOT, jittered_rods, run_dem2d, write_scene

pytestmark = pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    work = tmp_path_factory.mktemp("mpi")
    rods = jittered_rods(20, 30, 5.0, 0.4, seed=3)
    write_scene(str(work / "data.rods"), rods, temperature=2.0, seed=8)
    return work


@pytest.mark.parametrize("nprocs", [2, 3])
def test_same_positions_on_1_2_3_ranks(scene, nprocs):
    results = {}
    for n in (1, nprocs):
        text = LJ_SCRIPT.format(data="data.rods", dt=0.002, thermo=50, dump_every=200,
                                dump=f"np{n}.dump", steps=200)
        proc = run_dem2d(text, str(scene), nprocs=n)
        assert f"{n} MPI tasks" in proc.stdout
        results[n] = read_dump(str(scene / f"np{n}.dump"))[200]["data"]
    a, b = results[1], results[nprocs]
    np.testing.assert_array_equal(a[:, 0], b[:, 0])
    assert np.abs(a[:, 1:3] - b[:, 1:3]).max() <= 1e-10
    scale = np.abs(a[:, 3:6]).max()
    assert np.abs(a[:, 3:6] - b[:, 3:6]).max() <= 1e-9 * scale


@pytest.mark.parametrize("nprocs", [1, 2, 3])
def test_bonus_invariant_after_exchange_and_borders(scene, nprocs):
    text = LJ_SCRIPT.format(data="data.rods", dt=0.004, thermo=1000, dump_every=1000,
                            dump="b.dump", steps=0)
    (scene / "in.bonus").write_text(text)
    cmd = [sys.executable, os.path.join(ROOT, "tests", "mpi_bonus_check.py"), ROOT,
           "in.bonus"]
    if nprocs > 1:
        cmd = [mpirun_path(), "-np", str(nprocs)] + cmd
    proc = subprocess.run(cmd, cwd=scene, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"ranks={nprocs}" in proc.stdout
    if nprocs > 1:
        migrated = int(proc.stdout.split("migrated=")[1].split()[0])
        assert migrated > 20     # rods really crossed rank boundaries


@pytest.mark.parametrize("nprocs", [2, 3])
def test_fixed_boundaries_rods_cross_rank_cuts_both_ways(tmp_path, nprocs):
    """With boundary f the edge ranks have no neighbour on one side; rods must
    still migrate in both directions across every cut (none lost)."""
    rods = jittered_rods(20, 12, 5.0, 0.3, seed=4)
    write_scene(str(tmp_path / "data.rods"), rods, temperature=0.0)
    text = LJ_SCRIPT.format(data="data.rods", dt=0.002, thermo=100, dump_every=400,
                            dump=f"f{nprocs}.dump", steps=400)
    text = text.replace("boundary p p p", "boundary f f p").replace(
        "fix 2 all enforce2d",
        "fix 2 all enforce2d\nvariable vx atom 1.5*(1-2*(x>60))\n"
        "velocity all set v_vx 0 0 units box")
    results = {}
    for n in (1, nprocs):
        run_dem2d(text.replace(f"f{nprocs}.dump", f"f{n}.dump"), str(tmp_path), nprocs=n)
        results[n] = read_dump(str(tmp_path / f"f{n}.dump"))[400]["data"]
    assert len(results[1]) == len(results[nprocs]) == 240
    assert np.abs(results[1][:, 1:3] - results[nprocs][:, 1:3]).max() <= 1e-10
