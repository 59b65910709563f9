"""Runtime faults stop with one clear error (or warn when asked), as LAMMPS does."""

import os
import subprocess
import sys

import pytest

import inprocess
from lammps_ref import mpirun_path
from scenes import ROOT

DATA = """two rods

2 atoms
2 lines
1 atom types

0 20 xlo xhi
0 20 ylo yhi
-0.5 0.5 zlo zhi

Atoms # line

1 1 1 1 1.0 {x1} {y1} 0
2 2 1 1 1.0 {x2} {y2} 0

Lines

1 {a1} {b1} {a2} {b2}
2 {c1} {d1} {c2} {d2}
"""


def two_rods(r1, r2):
    """Data file text for two rods given as (x1, y1, x2, y2) endpoints."""
    (a1, b1, a2, b2), (c1, d1, c2, d2) = r1, r2
    return DATA.format(x1=(a1 + a2) / 2, y1=(b1 + b2) / 2, x2=(c1 + c2) / 2,
                       y2=(d1 + d2) / 2, a1=a1, b1=b1, a2=a2, b2=b2, c1=c1, d1=d1,
                       c2=c2, d2=d2)


def script(boundary="p p p", extra="", run=100):
    return f"""units lj
dimension 2
atom_style line
boundary {boundary}
read_data data.rods
pair_style line/lj 7.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
fix 1 all nve/line
{extra}
thermo 10
run {run}
"""


def run(tmp_path, text, data):
    (tmp_path / "in.run").write_text(text)
    (tmp_path / "data.rods").write_text(data)
    return inprocess.run(["in.run", "-log", "none"], tmp_path, env={"DEM2D_DEBUG": "0"})


FLYING = two_rods((2, 5, 4, 5), (12, 15, 14, 15))


def test_lost_rods_through_fixed_boundary_is_an_error(tmp_path):
    proc = run(tmp_path, script("f f p", "velocity all set 50 0 0 units box"), FLYING)
    assert proc.returncode == 1
    errors = [l for l in proc.stderr.splitlines() if l.startswith("ERROR")]
    assert len(errors) == 1 and "Lost atoms: original 2 current 1" in errors[0]


def test_lost_rods_warn(tmp_path):
    text = script("f f p", "velocity all set 50 0 0 units box\nthermo_modify lost warn")
    proc = run(tmp_path, text, FLYING)
    assert proc.returncode == 0, proc.stderr
    assert "WARNING: Lost atoms: original 2 current 1" in proc.stdout
    assert "Loop time" in proc.stdout


def test_lost_rods_ignore(tmp_path):
    text = script("f f p", "velocity all set 50 0 0 units box\nthermo_modify lost ignore")
    proc = run(tmp_path, text, FLYING)
    assert proc.returncode == 0 and "Lost atoms" not in proc.stdout + proc.stderr


def test_coincident_sub_particles_stop_with_step(tmp_path):
    # two crossing rods whose middle sub-particles sit on the same point
    data = two_rods((3, 5, 7, 5), (5, 3, 5, 7))
    proc = run(tmp_path, script(), data)
    assert proc.returncode == 1
    errors = [l for l in proc.stderr.splitlines() if l.startswith("ERROR")]
    assert len(errors) == 1 and "zero distance at step 0" in errors[0]
    assert "Traceback" not in proc.stderr


@pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")
def test_coincident_sub_particles_stop_with_step_on_two_ranks(tmp_path):
    """The rods sit on one rank; both ranks see the NaN force and agree on why."""
    data = two_rods((3, 5, 7, 5), (5, 3, 5, 7))
    (tmp_path / "in.run").write_text(script())
    (tmp_path / "data.rods").write_text(data)
    proc = subprocess.run([mpirun_path(), "-np", "2", sys.executable, "-m", "dem2d",
                           "in.run", "-log", "none"], cwd=tmp_path, capture_output=True,
                          text=True, env=dict(os.environ, PYTHONPATH=ROOT), timeout=120)
    assert proc.returncode != 0
    text = proc.stdout + proc.stderr
    errors = [l for l in text.splitlines() if l.startswith("ERROR")]
    assert len(errors) == 1 and "zero distance at step 0" in errors[0], text
    assert "Traceback" not in text


def test_dangerous_builds_are_counted(tmp_path):
    # fast rods, tiny skin, checks only every 20 steps: rods move > skin/2
    data = two_rods((2, 5, 4, 5), (2, 15, 4, 15))
    text = script("p p p", "velocity all set 3 0 0 units box\n"
                  "neighbor 0.05 bin\nneigh_modify delay 0 every 20 check yes", run=200)
    proc = run(tmp_path, text, data)
    assert proc.returncode == 0, proc.stderr
    line = [l for l in proc.stdout.splitlines() if l.startswith("Dangerous builds")][0]
    assert int(line.split("=")[1]) > 0


@pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")
@pytest.mark.parametrize("thermo", [10, 5])
def test_nonfinite_force_mid_run_same_error_on_one_and_two_ranks(tmp_path, thermo):
    """Gravity on rod 2 alone (the rank of x >= 10 on 2 ranks) turns infinite
    at step 25.  With thermo 10 nothing is written at step 25, so on 2 ranks
    the check rides on step 26's rebuild test (one collective per step); with
    thermo 5 step 25 has output and is checked at once.  Either way: the
    error names step 25 and rod 2, once, and nothing after step 20 (or 20, 25's
    thermo is not reached) is printed."""
    grav = ("group two id 2\nvariable g equal 10^(200*(step>=25))*10^(200*(step>=25))\n"
            "fix 2 two gravity v_g vector 0 -1 0")
    (tmp_path / "in.run").write_text(script(extra=grav).replace("thermo 10",
                                                                f"thermo {thermo}"))
    (tmp_path / "data.rods").write_text(FLYING)
    env = dict(os.environ, PYTHONPATH=ROOT)
    for nprocs in (1, 2):
        proc = subprocess.run([mpirun_path(), "-np", str(nprocs), sys.executable, "-m",
                               "dem2d", "in.run", "-log", "none"], cwd=tmp_path,
                              capture_output=True, text=True, env=env, timeout=120)
        text = proc.stdout + proc.stderr
        assert proc.returncode != 0, text
        errors = [l for l in text.splitlines() if l.startswith("ERROR")]
        assert errors == ["ERROR: Non-finite force or torque on atom 2 at step 25 "
                          "(in.run:13)"], text
        steps = [int(l.split()[0]) for l in proc.stdout.splitlines()
                 if l.strip() and l.split()[0].isdigit()]
        assert steps[-1] == 20 and "Traceback" not in text, text
