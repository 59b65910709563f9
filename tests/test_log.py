"""The log file (default log.dem2d, -log, the log command) parses with the
lammps-logfile package, several runs included; the live progress line appears
only on a terminal and never in the log."""

import os
import pty
import re
import subprocess
import sys

import numpy as np
import pytest

from lammps_ref import read_thermo
from scenes import ROOT, jittered_rods, write_scene

lammps_logfile = pytest.importorskip("lammps_logfile")

SCRIPT = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
pair_style line/lj 7.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
neighbor 0.5 bin
fix 1 all nve/line
compute rke all erotate/asphere
thermo_style custom step temp ke pe etotal press c_rke
thermo 20
timestep 0.002
run 60
thermo 10
run 30
{switch}run 20
"""


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    work = tmp_path_factory.mktemp("log")
    rods = jittered_rods(10, 12, 5.0, 0.35, seed=6)
    write_scene(str(work / "data.rods"), rods, temperature=1.0, seed=7)
    return work


def _run(work, script, args=(), stdout=subprocess.PIPE):
    (work / "in.log").write_text(script)
    env = dict(os.environ, PYTHONPATH=ROOT)
    env.pop("DEM2D_PROGRESS", None)
    return subprocess.run([sys.executable, "-m", "dem2d", "in.log", *args], cwd=work,
                          env=env, stdout=stdout, stderr=subprocess.STDOUT, text=True,
                          timeout=300)


def test_default_log_parses_with_lammps_logfile(work):
    proc = _run(work, SCRIPT.format(switch=""))
    assert proc.returncode == 0, proc.stdout
    log = work / "log.dem2d"
    assert log.exists()
    parsed = lammps_logfile.File(str(log))
    ours = read_thermo(str(log))
    assert len(ours) == 3
    expect_steps = [np.arange(0, 61, 20), np.arange(60, 91, 10), np.arange(90, 111, 10)]
    for run, steps in enumerate(expect_steps):
        np.testing.assert_array_equal(parsed.get("Step", run_num=run), steps)
        for key in ("Temp", "KinEng", "PotEng", "TotEng", "Press", "c_rke"):
            np.testing.assert_array_equal(parsed.get(key, run_num=run), ours[run][key])
    # the screen shows the same thermo lines as the log
    assert [ln for ln in proc.stdout.splitlines() if ln.startswith("       100")] == \
        [ln for ln in log.read_text().splitlines() if ln.startswith("       100")]
    assert "\r" not in log.read_text() and "\r" not in proc.stdout


def test_log_option_and_log_command(work):
    script = SCRIPT.format(switch="log second.log\n")
    proc = _run(work, script, args=("-log", "first.log"))
    assert proc.returncode == 0, proc.stdout
    first = lammps_logfile.File(str(work / "first.log"))
    second = lammps_logfile.File(str(work / "second.log"))
    np.testing.assert_array_equal(first.get("Step", run_num=1), np.arange(60, 91, 10))
    np.testing.assert_array_equal(second.get("Step"), np.arange(90, 111, 10))
    assert "Loop time" in (work / "second.log").read_text()
    (work / "none.log").unlink(missing_ok=True)
    proc = _run(work, SCRIPT.format(switch=""), args=("-log", "none"))
    assert proc.returncode == 0 and not (work / "none").exists()


def test_progress_line_only_on_a_terminal(work):
    # long enough (a few seconds) for the line, redrawn every 1/4 s, to show
    script = SCRIPT.format(switch="").replace("run 60", "thermo 4000\nrun 15000")
    master, slave = pty.openpty()
    (work / "in.log").write_text(script)
    env = dict(os.environ, PYTHONPATH=ROOT)
    env.pop("DEM2D_PROGRESS", None)
    proc = subprocess.Popen([sys.executable, "-m", "dem2d", "in.log", "-log", "tty.log"],
                            cwd=work, env=env, stdout=slave, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    assert proc.wait(timeout=300) == 0
    screen = b"".join(chunks).decode()
    lines = [p for p in screen.split("\r") if " steps/s  ETA" in p]
    assert lines, screen[-2000:]
    assert "ETA" in lines[0] and "%" in lines[0]
    # each progress line is followed by a carriage return: the next one, or the
    # erase before the next thermo line
    ends = [m.end() for m in re.finditer(r"ETA \d+:\d\d:\d\d\x1b\[K", screen)]
    assert ends and all(screen[k] == "\r" for k in ends)
    log = (work / "tty.log").read_text()
    assert "ETA" not in log and "\r" not in log
