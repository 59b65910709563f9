"""Output and run-control commands against LAMMPS: the same script runs in
``lmp`` and in dem2d (1 and 2 ranks) and the text each writes is compared,
word by word, numbers to round-off."""

import os
import re

import numpy as np
import pytest
from lammps_ref import have_lmp, run_lmp
from scenes import jittered_rods, run_dem2d

from dem2d import rodgen

pytestmark = pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")

HEAD = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
pair_style line/lj 7.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
fix 1 all nve/line
timestep 0.002
"""

NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?,?$")


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    work = tmp_path_factory.mktemp("output")
    rods = jittered_rods(6, 8, 5.0, 0.45, seed=21)
    n = len(rods["x"])
    vel, omega = rodgen.thermal_velocities(n, 0.4, rods["length"], rods["length"], seed=9)
    types = np.random.default_rng(3).integers(1, 3, n)
    rodgen.write_data(str(work / "data.rods"), rods, velocities=vel, omega=omega,
                      types=types, density=1.0)
    return work


def run_both(scene, name, body, nprocs=(1, 2), lmp_procs=1):
    """Run ``body`` in lmp and dem2d; return the work dirs {"lmp": .., 1: .., 2: ..}."""
    dirs = {}
    for who in ("lmp",) + tuple(nprocs):
        d = scene / f"{name}-{who}"
        d.mkdir(exist_ok=True)
        os.symlink(scene / "data.rods", d / "data.rods")
        if who == "lmp":
            run_lmp(body, str(d), nprocs=lmp_procs, log_name="log.out")
        else:
            run_dem2d(body, str(d), nprocs=who, args=("-log", "log.out"))
        dirs[who] = d
    return dirs


def same_text(a, b, rtol=1e-10, skip_after=("CPU",)):
    """Texts equal word by word; numbers equal to rtol (relative to the column
    scale); the word after any of ``skip_after`` (a timing) is not compared."""
    la, lb = a.splitlines(), b.splitlines()
    assert len(la) == len(lb), (len(la), len(lb), a[-500:], b[-500:])
    for x, y in zip(la, lb):
        wx, wy = x.split(), y.split()
        assert len(wx) == len(wy), (x, y)
        skip = False
        for p, q in zip(wx, wy):
            if skip and p != "=":
                skip = False
                continue
            skip = skip or p in skip_after
            if NUMBER.match(p) and NUMBER.match(q):
                u, v = float(p.rstrip(",")), float(q.rstrip(","))
                assert abs(u - v) <= rtol * max(abs(u), 1.0), (x, y)
            else:
                assert p == q, (x, y)


THERMO_LINE = re.compile(r"^(-{12} Step|\w+ += |  - \[|---$|keywords: |data:$|\.\.\.$)")


def thermo_text(path):
    """The thermo lines of a log (multi banners and cells, yaml blocks)."""
    with open(path) as fh:
        return "\n".join(ln.rstrip("\n") for ln in fh if THERMO_LINE.match(ln))


def test_thermo_multi_and_yaml(scene):
    body = HEAD + """thermo 10
thermo_style multi
run 20
thermo_style yaml
run 20
thermo_modify line multi
run 10
thermo_style custom step temp pe c_thermo_temp
thermo_modify line yaml format float %.10g
run 10
thermo_style one
thermo_modify line multi format line "%d %.5f %.3e %g %g %g"
run 0
"""
    dirs = run_both(scene, "thermo", body)
    ref = thermo_text(dirs["lmp"] / "log.out")
    assert ref.count("------------ Step") == 3 + 2 + 1 and ref.count("...") == 2
    for n in (1, 2):
        same_text(ref, thermo_text(dirs[n] / "log.out"))


@pytest.mark.parametrize("line", ["thermo_style two",
                                  "thermo_modify line two"])
def test_thermo_style_errors(scene, line):
    body = HEAD + line + "\n"
    d = scene / "thermo_err"
    d.mkdir(exist_ok=True)
    if not (d / "data.rods").exists():
        os.symlink(scene / "data.rods", d / "data.rods")
    with pytest.raises(RuntimeError):
        run_lmp(body, str(d))
    proc = run_dem2d(body, str(d), check=False)
    assert proc.returncode != 0
    err = [ln for ln in (proc.stdout + proc.stderr).splitlines() if ln.startswith("ERROR")]
    assert len(err) == 1 and "Traceback" not in proc.stderr, proc.stderr


def sorted_frames(path):
    """A text dump's lines with each frame's atom rows sorted (rank order differs)."""
    out, rows = [], []
    with open(path) as fh:
        lines = fh.read().splitlines()
    for ln in lines:
        words = ln.split()
        is_row = words and not ln.startswith(("ITEM", " Atoms")) and len(words) > 2
        if is_row:
            rows.append(ln)
            continue
        out += sorted(rows, key=_row_id)
        rows = []
        out.append(ln)
    return "\n".join(out + sorted(rows, key=_row_id))


def _row_id(row):
    """Sort key: the atom id in the first column (xyz rows, already in id order, keep it)."""
    first = row.split()[0]
    return int(first) if first.isdigit() else 0


def test_dump_atom_xyz_and_write_dump(scene):
    body = HEAD + """dump 1 all atom 10 a.dump
dump 2 all xyz 10 a.xyz
dump 3 all atom 10 b.dump
dump_modify 3 scale no image yes sort id
dump 4 all xyz 5 b.xyz
dump_modify 4 element C N format line "%s %.12g %.12g %g"
run 20
write_dump all atom w.atom modify scale no image yes
write_dump all xyz w.xyz modify element Ar Kr
write_dump all custom w.custom id type x y vx modify format float %.12g
"""
    dirs = run_both(scene, "dumps", body)
    for name in ("a.dump", "a.xyz", "b.dump", "b.xyz", "w.atom", "w.xyz", "w.custom"):
        ref = sorted_frames(dirs["lmp"] / name)
        assert ref.count("\n") > 40
        for n in (1, 2):
            same_text(ref, sorted_frames(dirs[n] / name), rtol=2e-6)


def test_dump_atom_triclinic(scene):
    body = HEAD + """change_box all triclinic xy final 1.5 remap
dump 1 all atom 10 t.dump
dump_modify 1 sort id
run 10
"""
    dirs = run_both(scene, "dumptri", body)
    ref = sorted_frames(dirs["lmp"] / "t.dump")
    assert "xy xz yz" in ref
    for n in (1, 2):
        same_text(ref, sorted_frames(dirs[n] / "t.dump"), rtol=2e-6)
