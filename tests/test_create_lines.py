"""create_lines: random non-overlapping rods (or a lattice) in a region, the same on
any number of ranks, IDs after the existing ones."""

import numpy as np
import pytest

from tools import rodgen
from lammps_ref import mpirun_path
from scenes import data_sections, run_dem2d

HEAD = """units lj
dimension 2
atom_style line
boundary {boundary}
region box block 0 {lx} 0 {ly} -0.5 0.5
create_box 2 box
"""


def read_rods(path):
    """Atoms and Lines rows of a written data file (same ids, same order)."""
    sections = data_sections(path)
    atoms, lines = sections["Atoms"], sections["Lines"]
    assert np.array_equal(atoms[:, 0], lines[:, 0])
    return atoms, lines


def geometry(lines):
    e1, e2 = lines[:, 1:3], lines[:, 3:5]
    d = e2 - e1
    return 0.5 * (e1 + e2), np.arctan2(d[:, 1], d[:, 0]), np.hypot(d[:, 0], d[:, 1])


SCRIPT = HEAD + """create_lines 600 type 1 length 5.0 thickness 1.0 density 1.0 seed 7
region inner block 10 50 10 40 -0.5 0.5
create_lines 150 type 2 dist uniform 2 4 thickness 0.5 density 2.0 region inner seed 8
write_data out{np}.data
"""


@pytest.mark.parametrize("boundary", ["p p p", "f f p"])
def test_same_rods_on_any_rank_count(tmp_path, boundary):
    ranks = [1, 2, 3] if mpirun_path() else [1]
    texts = []
    for np_ in ranks:
        run_dem2d(SCRIPT.format(boundary=boundary, lx=120, ly=100, np=np_), str(tmp_path),
                  nprocs=np_)
        texts.append((tmp_path / f"out{np_}.data").read_text())
    assert all(t == texts[0] for t in texts[1:])
    atoms, lines = read_rods(tmp_path / "out1.data")
    assert len(atoms) == 750
    np.testing.assert_array_equal(atoms[:, 0], np.arange(1, 751))
    np.testing.assert_array_equal(atoms[:, 1], atoms[:, 0])          # molecule = id
    np.testing.assert_array_equal(atoms[:, 2], [1] * 600 + [2] * 150)
    np.testing.assert_array_equal(atoms[:, 4], [1.0] * 600 + [2.0] * 150)
    x, theta, length = geometry(lines)
    assert np.all(np.abs(length[:600] - 5.0) < 1e-12)
    assert length[600:].min() >= 2.0 - 1e-12 and length[600:].max() <= 4.0 + 1e-12
    assert length[600:].std() > 0.3
    # the second set lies wholly inside its region (rods and half thickness)
    ends = lines[600:, 1:5]
    assert ends[:, [0, 2]].min() >= 10.25 - 1e-9 and ends[:, [0, 2]].max() <= 50 - 0.25 + 1e-9
    assert ends[:, [1, 3]].min() >= 10.25 - 1e-9 and ends[:, [1, 3]].max() <= 40 - 0.25 + 1e-9
    if boundary == "f f p":
        e = lines[:, 1:5]
        assert e[:, [0, 2]].min() >= 0.5 - 1e-9 and e[:, [0, 2]].max() <= 119.5 + 1e-9
    # no two segments closer than the thickness of the later one
    big = {"box": (0, 120, 0, 100), "x": x[:600], "theta": theta[:600],
           "length": length[:600]}
    if boundary == "f f p":
        big["box"] = (0, 1e6, 0, 1e6)      # no periodic images
    assert rodgen.min_pair_distance_bruteforce(big) >= 1.0 - 1e-9
    all_rods = dict(big, x=x, theta=theta, length=length)
    assert rodgen.min_pair_distance_bruteforce(all_rods) >= 0.5 - 1e-9


def test_ids_continue_and_existing_rods_are_avoided(tmp_path):
    rods = rodgen.random_rods(200, 5.0, 0.2, thickness=1.0, seed=3)
    rodgen.write_data(str(tmp_path / "data.rods"), rods, density=1.0)
    lx = rods["box"][1]
    run_dem2d("""units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
create_lines 300 type 1 length 3.0 thickness 1.0 density 1.0 seed 5
write_data out.data
""", str(tmp_path))
    atoms, lines = read_rods(tmp_path / "out.data")
    np.testing.assert_array_equal(atoms[:, 0], np.arange(1, 501))
    x, theta, length = geometry(lines)
    d = rodgen.min_pair_distance_bruteforce({"box": (0, lx, 0, lx), "x": x,
                                             "theta": theta, "length": length})
    assert d >= 1.0 - 1e-9


def test_lattice_and_errors(tmp_path):
    text = HEAD.format(boundary="f f p", lx=60, ly=20) + \
        "create_lines 40 type 1 length 4.0 thickness 1.0 density 1.0 seed 1 " \
        "arrange lattice\nwrite_data lat.data\n"
    run_dem2d(text, str(tmp_path))
    atoms, lines = read_rods(tmp_path / "lat.data")
    x, theta, length = geometry(lines)
    assert len(x) == 40 and np.all(theta == 0.0)
    assert len(np.unique(x[:, 1])) == 4          # 12 per row of 60 / (4 + 1)
    too_many = HEAD.format(boundary="p p p", lx=20, ly=20) + \
        "create_lines 400 type 1 length 5.0 thickness 1.0 density 1.0 seed 1\n"
    proc = run_dem2d(too_many, str(tmp_path), check=False)
    assert proc.returncode != 0
    errs = [ln for ln in (proc.stdout + proc.stderr).splitlines() if ln.startswith("ERROR")]
    assert len(errs) == 1 and "placed only" in errs[0]
    bad = HEAD.format(boundary="p p p", lx=20, ly=20) + \
        "create_lines 4 type 3 length 5.0 thickness 1.0 density 1.0 seed 1\n"
    proc = run_dem2d(bad, str(tmp_path), check=False)
    assert "Invalid atom type 3" in proc.stdout + proc.stderr
