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


def _messages(work, nprocs, steps):
    """Messages per rank of a run (point-to-point, collective), counted by
    benchmarks/_msgcount.py; the rods move less than half the skin, so there is
    no neighbor rebuild after the set-up."""
    text = LJ_SCRIPT.format(data="data.rods", dt=0.001, thermo=steps, dump_every=steps,
                            dump=f"msg{steps}.dump", steps=steps)
    (work / "in.msg").write_text(text)
    prefix = str(work / f"count{nprocs}_{steps}")
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    subprocess.run([mpirun_path(), "-np", str(nprocs), sys.executable,
                    os.path.join(ROOT, "benchmarks", "_msgcount.py"), prefix, "-in", "in.msg",
                    "-log", "none", "-screen", "none"], cwd=work, env=env, check=True,
                   capture_output=True, timeout=600)
    counts = []
    for r in range(nprocs):
        vals = dict(line.split() for line in open(f"{prefix}.{r}"))
        counts.append((int(vals["point-to-point"]), int(vals["collective"])))
    return counts


@pytest.mark.parametrize("nprocs, p2p", [(2, 2), (3, 4)])
def test_messages_per_step(scene, nprocs, p2p):
    """Per step and rank: the forward and the reverse ghost exchange and one
    reduction (the rebuild test, carrying the finite-force check of the step
    before: LAMMPS makes one too).  On 2 ranks both
    neighbours along x are the same rank, so each exchange is one message,
    not one per direction (LAMMPS sends two)."""
    short, long = _messages(scene, nprocs, 10), _messages(scene, nprocs, 30)
    for (p0, c0), (p1, c1) in zip(short, long):
        assert (p1 - p0) / 20 == p2p
        assert (c1 - c0) / 20 == 1
