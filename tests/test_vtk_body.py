"""dump vtk/body: one .vtp per frame, each rigid body one polydata piece, read
back with VTK's own XML reader and checked against the rods of dump custom and
the bodies of compute rigid/local (2 ranks)."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from lammps_ref import mpirun_path, read_dump
from rigid_scenes import polygon_gas
from scenes import run_dem2d

vtk = pytest.importorskip("vtk")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

NBODY, NFREE = 8, 5
SCRIPT = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.gas
pair_style line/lj 2.5
pair_coeff * * 0.25 0.25 1.0 0.25 2.5
neigh_modify exclude molecule/intra all
group bodies molecule <= {nbody}
group free subtract all bodies
fix 1 bodies rigid/small molecule
fix 2 free nve/line
timestep 0.002
dump v all vtk/body 100 out/bodies_*.vtp 1
dump c all custom 100 rods.dump id mol end1x end1y end2x end2y theta
dump_modify c format float %.17g
compute b bodies rigid/local 1 id mol xu yu theta vx vy omegaz
dump b all local 100 bodies.dump c_b[1] c_b[2] c_b[3] c_b[4] c_b[5] c_b[6] c_b[7] c_b[8]
dump_modify b format float %.17g
run 300
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    work = tmp_path_factory.mktemp("vtk_body")
    polygon_gas(str(work / "data.gas"), nbody=NBODY, nfree=NFREE, seed=4)
    (work / "out").mkdir()
    run_dem2d(SCRIPT.format(nbody=NBODY), str(work), nprocs=2 if mpirun_path() else 1)
    return work, read_dump(str(work / "rods.dump")), _local_frames(work / "bodies.dump")


def _local_frames(path):
    frames, lines = {}, open(path).read().splitlines()
    i = 0
    while i < len(lines):
        step, n = int(lines[i + 1]), int(lines[i + 3])
        start = i + 9
        rows = np.array([[float(w) for w in ln.split()] for ln in lines[start:start + n]])
        frames[step] = rows[np.argsort(rows[:, 0])]
        i = start + n
    return frames


def _cells(poly, name):
    return vtk_to_numpy(poly.GetCellData().GetArray(name))


def test_each_body_is_one_piece(run):
    work, rods, bodies = run
    assert sorted(rods) == sorted(bodies) == [0, 100, 200, 300]
    offsets = {}
    for step in sorted(rods):
        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(work / "out" / f"bodies_{step}.vtp"))
        reader.Update()
        assert reader.GetNumberOfPieces() == NBODY + 1          # bodies + free rods
        poly = reader.GetOutput()
        data = rods[step]["data"]                               # sorted by id
        assert poly.GetNumberOfCells() == poly.GetNumberOfLines() == len(data)
        ids = _cells(poly, "id")
        order = np.argsort(ids)
        np.testing.assert_array_equal(ids[order], data[:, 0])
        pts = vtk_to_numpy(poly.GetPoints().GetData())
        ends = np.column_stack([pts[0::2, :2], pts[1::2, :2]])
        assert np.abs(ends[order] - data[:, 2:6]).max() <= 1e-12
        body = _cells(poly, "body")[order]
        mol = data[:, 1].astype(int)
        np.testing.assert_array_equal(body, np.where(mol <= NBODY, mol, 0))
        # pieces in order: body values are sorted, each body's rods contiguous
        raw = _cells(poly, "body")
        assert np.all(np.diff(np.where(raw == 0, NBODY + 1, raw)) >= 0)
        # the body values are compute rigid/local's rows of the same step
        table = bodies[step]                                     # id mol xu yu theta vx vy w
        inb = body > 0
        for k, name in enumerate(("body_x", "body_y", "body_theta", "body_vx", "body_vy",
                                  "body_omegaz")):
            got = _cells(poly, name)[order]
            np.testing.assert_allclose(got[inb], table[body[inb] - 1, k + 2],
                                       rtol=0, atol=1e-14)
            assert np.all(got[~inb] == 0.0)
        # every rod keeps its angle relative to its body (rods turn with bodies)
        off = np.angle(np.exp(1j * (data[inb, 6] - _cells(poly, "body_theta")[order][inb])))
        offsets[step] = off
    assert np.abs(bodies[300][:, 4] - bodies[0][:, 4]).max() > 0.1      # bodies turned
    for step in offsets:
        assert np.abs(np.angle(np.exp(1j * (offsets[step] - offsets[0])))).max() < 1e-9


def test_pvd_series_of_body_frames(run):
    work, rods, _ = run
    root = ET.parse(work / "out" / "bodies.pvd").getroot()
    files = [d.get("file") for d in root.iter("DataSet")]
    assert files == [f"bodies_{s}.vtp" for s in sorted(rods)]
    assert not list((work / "out").glob("*.tmp*"))


def test_vtk_body_needs_a_rigid_fix(tmp_path):
    from scenes import run_dem2d as run_script
    polygon_gas(str(tmp_path / "data.gas"), nbody=2, seed=4)
    text = SCRIPT.format(nbody=2).replace("vtk/body 100 out/bodies_*.vtp 1",
                                          "vtk/body 100 b.vtp 2")
    proc = run_script(text, str(tmp_path), check=False)
    assert proc.returncode != 0
    assert "ERROR: Dump vtk/body v: fix 2 is not a rigid fix" in proc.stdout + proc.stderr
