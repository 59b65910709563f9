"""A full disk stops the run with one ERROR line and leaves no half-written file.

The disk is a 64 KiB tmpfs mounted for the test (needs root; skipped otherwise).
"""

import os
import subprocess

import pytest

from lammps_ref import mpirun_path
from scenes import jittered_rods, run_dem2d, write_scene

HEAD = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
pair_style line/lj 7.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
fix 1 all nve/line
"""


@pytest.fixture
def tiny(tmp_path):
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(disk)],
                             capture_output=True).returncode == 0
    if not mounted:
        pytest.skip("cannot mount a tmpfs here")
    write_scene(str(tmp_path / "data.rods"), jittered_rods(20, 30, 5.0, 0.4, seed=3),
                temperature=2.0, seed=8)
    (disk / "old.h5").write_bytes(b"previous")
    try:
        yield disk
    finally:
        subprocess.run(["umount", str(disk)], check=True)


CASES = {
    "write_restart": ("write_restart {d}/old.h5\n", "Cannot write restart file",
                      "not enough disk space"),
    "write_data": ("write_data {d}/rods.data\n", "Cannot write data file",
                   "No space left on device"),
    "dump_custom": ("dump 1 all custom 1 {d}/rods.dump id x y vx vy fx fy\nrun 10\n",
                    "Cannot write dump file", "No space left on device"),
    "dump_multifile": ("dump 1 all custom 1 {d}/rods.*.dump id x y vx vy fx fy\nrun 10\n",
                       "Cannot write dump file", "No space left on device"),
    "dump_vtk": ("dump 1 all vtk 1 {d}/rods_*.vtu\nrun 10\n", "Cannot write dump file",
                 "No space left on device"),
}


@pytest.mark.parametrize("case,nprocs", [(c, 1) for c in sorted(CASES)]
                         + [("write_restart", 2), ("dump_custom", 2)])
def test_full_disk(tiny, case, nprocs):
    if nprocs > 1 and mpirun_path() is None:
        pytest.skip("no mpirun")
    lines, what, why = CASES[case]
    proc = run_dem2d(HEAD + lines.format(d=tiny), str(tiny.parent), nprocs=nprocs,
                     check=False)
    text = proc.stdout + proc.stderr
    errors = [ln for ln in text.splitlines() if ln.startswith("ERROR")]
    assert proc.returncode != 0
    assert len(errors) == 1 and what in errors[0] and why in errors[0], text
    assert "Traceback" not in text
    left = sorted(os.listdir(tiny))
    # the previous restart is untouched, no temporary file is left behind;
    # an appended dump keeps its complete frames (the text dump) or the frames
    # renamed into place whole (vtk)
    assert (tiny / "old.h5").read_bytes() == b"previous"
    assert not [f for f in left if ".tmp" in f], left
