"""balance / fix balance: cuts move towards even rod counts, rods migrate to
their new owners, and trajectories do not depend on the decomposition."""

import os
import subprocess
import sys

import numpy as np
import pytest

from lammps_ref import mpirun_path, read_dump
from scenes import ROOT, run_dem2d

pytestmark = pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")

# a hot rod gas that starts in the bottom third of a periodic box, so the
# balanced cuts sit low at first and move up as the gas spreads (seed 7: with
# LAMMPS's loop geom velocities the gas spreads far enough in the checked 200
# steps for the cuts to move in at least 5 of the 10 blocks)
SCENE = """units lj
dimension 2
atom_style line
boundary p p p
processors {procs}
region box block 0 60 0 60 -0.5 0.5
create_box 1 box
region low block 0 60 0 20 -0.5 0.5
create_lines 150 type 1 length 3.0 thickness 1.0 density 1.0 region low seed 7
pair_style line/lj 4.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
velocity all create 10.0 7 loop geom
neighbor 0.5 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
fix 2 all enforce2d
timestep 0.002
balance 1.0 {style}
fix 3 all balance 20 1.0 {fixstyle}
thermo_style custom step pe ke f_3 f_3[1] f_3[3]
thermo 50
dump 1 all custom 200 run.dump id x y fx fy tqz
dump_modify 1 sort id format float %.17g
run {steps}
"""


def scene(procs="* *", style="shift y 20 1.02", fixstyle="shift y 10 1.0", steps=200):
    return SCENE.format(procs=procs, style=style, fixstyle=fixstyle, steps=steps)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    work = tmp_path_factory.mktemp("bal1")
    run_dem2d(scene(), str(work), nprocs=1)
    return read_dump(str(work / "run.dump"))[200]["data"]


@pytest.mark.parametrize("nprocs,procs,style,fixstyle", [
    (2, "1 2", "shift y 20 1.02", "shift y 10 1.0"),
    (3, "1 3", "shift y 20 1.02", "shift y 10 1.0"),
    (3, "3 1", "x 0.1 0.3", "shift x 10 1.0"),
])
def test_balanced_run_matches_one_rank(tmp_path, reference, nprocs, procs, style,
                                       fixstyle):
    proc = run_dem2d(scene(procs, style, fixstyle), str(tmp_path), nprocs=nprocs)
    out = proc.stdout
    assert "Balancing ..." in out
    imb = [float(w) for w in out.split("initial/final imbalance factor  =")[1].split()[:2]]
    if style.startswith("shift"):
        assert imb[0] > 1.5 and imb[1] < 1.1
    b = read_dump(str(tmp_path / "run.dump"))[200]["data"]
    a = reference
    np.testing.assert_array_equal(a[:, 0], b[:, 0])
    assert np.abs(a[:, 1:3] - b[:, 1:3]).max() <= 1e-10
    scale = np.abs(a[:, 3:6]).max()
    assert np.abs(a[:, 3:6] - b[:, 3:6]).max() <= 1e-9 * scale


@pytest.mark.parametrize("nprocs,procs", [(2, "1 2"), (3, "1 3")])
def test_bonus_invariant_and_ownership_after_balance(tmp_path, nprocs, procs):
    (tmp_path / "in.bal").write_text(scene(procs, steps=0))
    cmd = [mpirun_path(), "-np", str(nprocs), sys.executable,
           os.path.join(ROOT, "tests", "mpi_balance_check.py"), ROOT, "in.bal"]
    proc = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"ranks={nprocs}" in proc.stdout
    assert int(proc.stdout.split("cutmoves=")[1].split()[0]) >= 5
    assert int(proc.stdout.split("migrated=")[1].split()[0]) >= 5


def test_thresh_skips_and_restart_keeps_cuts(tmp_path):
    text = scene("1 2", steps=0).replace("fix 3 all balance 20 1.0 shift y 10 1.0\n", "")
    text = text.replace("thermo_style custom step pe ke f_3 f_3[1] f_3[3]\n", "")
    text += "balance 1.2 shift y 20 1.0\nwrite_restart bal.h5\n"
    proc = run_dem2d(text, str(tmp_path), nprocs=2)
    blocks = proc.stdout.split("Balancing ...")[1:]
    assert "sub-domains unchanged" in blocks[1]
    cuts = blocks[0].split("y cuts:")[1].split("\n")[0].split()
    assert float(cuts[1]) < 0.3
    # same grid: the cuts come back; another rank count: uniform cuts
    for n in (2, 3):
        rest = ("processors 1 *\nread_restart bal.h5\npair_style line/lj 4.5\n"
                "pair_coeff * * 1.0 1.0 1.0 1.0 2.5\nfix 1 all nve/line\n"
                "balance 1e9 y uniform\nrun 0\n")
        p2 = run_dem2d(rest, str(tmp_path), nprocs=n, input_name="in.rest")
        got = p2.stdout.split("y cuts:")[1].split("\n")[0].split()
        if n == 2:
            assert got == cuts
        else:
            assert got == ["0", "0.333333", "0.666667", "1"]
        assert "150 atoms" in p2.stdout


def test_balance_errors(tmp_path):
    for style, msg in [("shift z 5 1.1", "z dimension"), ("shift y 0 1.1", "Niter"),
                       ("x 0.5", "Illegal balance keyword 0.5"),
                       ("rcb", "not supported")]:
        text = scene("* *", style=style, steps=0)
        proc = run_dem2d(text, str(tmp_path), nprocs=1, check=False)
        assert proc.returncode != 0
        assert msg in proc.stdout + proc.stderr, proc.stdout
