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
