"""A run killed while it writes dumps loses nothing: restarted from its last
checkpoint with ``dump_modify append yes`` it leaves the same dump files as a run
that never stopped (a partial last frame is cut, frames are not written twice).
"""

import os
import shutil
import signal
import subprocess
import time

import pytest

from lammps_ref import mpirun_path, read_dump
from scenes import ROOT, dem2d_cmd, jittered_rods, run_dem2d, write_scene

pytestmark = pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")

NPROCS = 2
SETTINGS = """neighbor 0.5 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
fix 2 all enforce2d
thermo 50
dump d all custom 10 rods.dump id x y vx vy theta omegaz
dump_modify d sort id format float %.17g append yes
dump v all vtk 50 movie/rods_*.vtu
dump_modify v append yes
"""
HEAD = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
pair_style line/lj 7.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
timestep 0.002
"""


def _scene(work):
    os.makedirs(work / "movie")
    rods = jittered_rods(20, 30, 5.0, 0.4, seed=3)
    write_scene(str(work / "data.rods"), rods, temperature=2.0, seed=8)


def _wait_for_step(path, step, proc, timeout=300):
    marker = f"ITEM: TIMESTEP\n{step}\n".encode()
    deadline = time.time() + timeout
    while True:
        assert proc.poll() is None, "the run ended before it could be killed"
        assert time.time() < deadline
        if path.exists() and marker in path.read_bytes():
            return
        time.sleep(0.02)


def test_killed_run_restarted_with_append_gives_the_uninterrupted_dumps(tmp_path):
    full, crash = tmp_path / "full", tmp_path / "crash"
    _scene(full)
    shutil.copytree(full, crash)
    script = HEAD + SETTINGS + "restart 100 rst.*.h5\nrun 300\n"
    run_dem2d(script, str(full), nprocs=NPROCS)

    (crash / "in.run").write_text(script)
    proc = subprocess.Popen(dem2d_cmd(NPROCS) + ["in.run", "-log", "none"], cwd=crash,
                            env=dict(os.environ, PYTHONPATH=ROOT),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        _wait_for_step(crash / "rods.dump", 250, proc)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    # the kill may have landed between frames: make sure the file also ends in
    # half a frame, as a kill inside a write leaves it
    dump = crash / "rods.dump"
    text = dump.read_bytes()
    last = text.rfind(b"ITEM: TIMESTEP\n")
    dump.write_bytes(text[: last + (len(text) - last) // 2])
    assert int(text[last:].split(b"\n")[1]) >= 250

    proc = run_dem2d("read_restart rst.200.h5\n" + SETTINGS + "run 300 upto\n",
                     str(crash), nprocs=NPROCS)
    assert "rods.dump cut after its last complete frame before step 200" in proc.stdout
    frames = read_dump(str(dump))
    assert sorted(frames) == list(range(0, 301, 10))
    assert dump.read_bytes() == (full / "rods.dump").read_bytes()
    assert (crash / "movie/rods.pvd").read_text() == (full / "movie/rods.pvd").read_text()
    for step in range(0, 301, 50):
        name = f"movie/rods_{step}.vtu"
        assert (crash / name).read_bytes() == (full / name).read_bytes(), name


def test_append_to_a_missing_or_foreign_file(tmp_path):
    """append yes on a file that does not exist creates it; a file that is not a
    dump is cut to nothing rather than appended to."""
    _scene(tmp_path)
    (tmp_path / "rods.dump").write_text("not a dump\n")
    run_dem2d(HEAD + SETTINGS + "run 20\n", str(tmp_path))
    assert sorted(read_dump(str(tmp_path / "rods.dump"))) == [0, 10, 20]
    assert (tmp_path / "rods.dump").read_text().startswith("ITEM: TIMESTEP\n0\n")
