"""create_polygons: closed polygons of rods, one molecule each, no two bodies
closer than the rod thickness, straddling polygons unwrapped by their image
flags, and the same scene on 1 and 3 ranks."""

import numpy as np
from lammps_ref import read_dump
from scenes import run_dem2d

from tools import rodgen

SCRIPT = """units lj
dimension 2
atom_style line
boundary p p p
region box block 0 40 0 40 -0.5 0.5
create_box 1 box
create_polygons 25 type 1 sides 3 side 2.0 thickness 0.5 density 1.0 seed 5
create_polygons 25 type 1 rect 3.0 1.0 thickness 0.5 density 1.0 seed 6
compute e all property/atom end1x end1y end2x end2y
dump 1 all custom 1 {dump} id mol x y c_e[1] c_e[2] c_e[3] c_e[4] ix iy
dump_modify 1 sort id format float %.17g
run 0
"""


def test_polygons_closed_apart_and_rank_independent(tmp_path):
    frames = {}
    for n in (1, 3):
        run_dem2d(SCRIPT.format(dump=f"p{n}.dump"), str(tmp_path), nprocs=n,
                  input_name=f"in.{n}")
        frames[n] = read_dump(str(tmp_path / f"p{n}.dump"))[0]["data"]
    a = frames[1]
    np.testing.assert_array_equal(a, frames[3])
    assert len(a) == 25 * 3 + 25 * 4
    mol = a[:, 1].astype(int)
    shift = a[:, 8:10] * 40.0
    e1, e2 = a[:, 4:6] + shift, a[:, 6:8] + shift
    straddle = 0
    for m in np.unique(mol):
        k = np.flatnonzero(mol == m)
        # closed chain: each edge ends where the next begins (unwrapped)
        np.testing.assert_allclose(e2[k], e1[np.roll(k, -1)], atol=1e-12)
        straddle += np.any(a[k, 8:10] != a[k[0], 8:10])
    assert straddle > 0
    # rods of different bodies are at least one thickness apart (periodic)
    p1, q1 = e1[:, None], e2[:, None]
    d = np.full((len(a), len(a)), np.inf)
    for sx in (-40, 0, 40):
        for sy in (-40, 0, 40):
            s = np.array([sx, sy])
            d = np.minimum(d, rodgen.segment_distance(p1, q1, e1[None] + s, e2[None] + s))
    other = mol[:, None] != mol[None, :]
    assert d[other].min() >= 0.5


L_SHAPE = """L-shaped hexagon (LAMMPS molecule file: Coords only)

6 atoms

Coords

1 0.0 0.0 0.0
2 3.0 0.0 0.0
3 3.0 1.0 0.0
4 1.0 1.0 0.0
5 1.0 2.5 0.0
6 0.0 2.5 0.0
"""


def test_polygons_from_a_molecule_file(tmp_path):
    """create_polygons shape FILE: every body is the file's (non-convex) polygon
    turned and moved, congruent to 1e-12 (all vertex distances), its rods'
    mass centre at fix rigid's body centre, the same on 1 and 3 ranks."""
    (tmp_path / "L.mol").write_text(L_SHAPE)
    text = SCRIPT.replace(
        "create_polygons 25 type 1 sides 3 side 2.0 thickness 0.5 density 1.0 seed 5\n"
        "create_polygons 25 type 1 rect 3.0 1.0 thickness 0.5 density 1.0 seed 6\n",
        "create_polygons 20 type 1 shape L.mol thickness 0.5 density 1.0 seed 5\n"
        "thermo_style custom step pe\nfix r all rigid/small molecule\n"
        "compute b all rigid/local r mol xu yu\n"
        "dump b all local 1 {dump}.bodies c_b[1] c_b[2] c_b[3]\n"
        "dump_modify b format float %.17g\n")
    frames = {}
    for n in (1, 3):
        run_dem2d(text.format(dump=f"s{n}.dump"), str(tmp_path), nprocs=n,
                  input_name=f"in.s{n}")
        frames[n] = read_dump(str(tmp_path / f"s{n}.dump"))[0]["data"]
    a = frames[1]
    np.testing.assert_array_equal(a, frames[3])
    assert len(a) == 20 * 6
    ref = np.array([[float(w) for w in ln.split()[1:3]] for ln in L_SHAPE.splitlines()[6:]])
    dist = np.hypot(*(ref[:, None] - ref[None]).transpose(2, 0, 1))
    rows = np.loadtxt(str(tmp_path / "s1.dump.bodies"), skiprows=9)
    centre = {int(r[0]): r[1:3] for r in rows}
    mol = a[:, 1].astype(int)
    e1 = a[:, 4:6] + a[:, 8:10] * 40.0
    length = np.hypot(*(a[:, 6:8] - a[:, 4:6]).T)
    for m in np.unique(mol):
        k = np.flatnonzero(mol == m)
        v = e1[k]
        got = np.hypot(*(v[:, None] - v[None]).transpose(2, 0, 1))
        np.testing.assert_allclose(got, dist, atol=1e-12)
        mid = a[k, 2:4] + a[k, 8:10] * 40.0
        np.testing.assert_allclose((length[k, None] * mid).sum(0) / length[k].sum(),
                                   centre[m], atol=1e-12)


def test_shape_file_errors(tmp_path):
    bad = L_SHAPE.replace("5 1.0 2.5 0.0", "5 1.0 2.5 0.5")
    for body, message in ((bad, "vertex 5: z must be 0"),
                          (L_SHAPE + "\nTypes\n\n1 1\n", "section Types is not supported"),
                          (L_SHAPE.replace("6 atoms", "6 atoms\n2 bonds"),
                           "only the header 'K atoms' is used")):
        (tmp_path / "b.mol").write_text(body)
        text = SCRIPT.format(dump="x.dump").replace(
            "sides 3 side 2.0", "shape b.mol")
        proc = run_dem2d(text, str(tmp_path), input_name="in.bad", check=False)
        assert proc.returncode != 0
        assert message in proc.stdout + proc.stderr, proc.stdout[-500:]
        assert "(in.bad:7)" in proc.stdout + proc.stderr
