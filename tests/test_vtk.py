"""ParaView output: dump vtk (.vtu per frame + .pvd) and dump vtkhdf (one file),
read back with VTK's own readers (and meshio)."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from lammps_ref import mpirun_path, read_dump
from scenes import jittered_rods, run_dem2d, write_scene

vtk = pytest.importorskip("vtk")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

DT = 0.002
SCRIPT = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
{pair}
neighbor 0.5 bin
fix 1 all nve/line
timestep {dt}
dump v all vtk 20 out/rods_*.vtu
dump h all vtkhdf 20 rods.vtkhdf
dump c all custom 20 c.dump id end1x end1y end2x end2y vx omegaz
dump_modify c format float %.17g
run 60
"""
LJ = "pair_style line/lj 7.5\npair_coeff * * 1.0 1.0 1.0 1.0 2.5"
GRAN = "pair_style line/gran/hooke 2000 NULL 50 NULL 0.0 1\npair_coeff * * 0.8 0.8"


@pytest.fixture(scope="module", params=["line_lj", "granular"])
def run(request, tmp_path_factory):
    work = tmp_path_factory.mktemp("vtk_" + request.param)
    rods = jittered_rods(12, 16, 5.0, 0.35, seed=4)
    write_scene(str(work / "data.rods"), rods, temperature=1.0, seed=5)
    (work / "out").mkdir()
    pair = LJ if request.param == "line_lj" else GRAN
    nprocs = 2 if mpirun_path() else 1
    run_dem2d(SCRIPT.format(pair=pair, dt=DT), str(work), nprocs=nprocs)
    return work, read_dump(str(work / "c.dump")), request.param


def _cells(grid, name):
    return vtk_to_numpy(grid.GetCellData().GetArray(name))


def _check_frame(grid, frame, scene):
    n = len(frame["data"])
    assert grid.GetNumberOfCells() == n
    assert all(grid.GetCellType(i) == vtk.VTK_LINE for i in (0, n // 2, n - 1))
    pts = vtk_to_numpy(grid.GetPoints().GetData())
    ids = _cells(grid, "id")
    order = np.argsort(ids)
    data = frame["data"]                        # sorted by id
    np.testing.assert_array_equal(ids[order], data[:, 0])
    ends = np.stack([pts[0::2, 0], pts[0::2, 1], pts[1::2, 0], pts[1::2, 1]], axis=1)
    assert np.abs(ends[order] - data[:, 1:5]).max() <= 1e-12
    assert np.all(pts[:, 2] == 0.0)
    assert np.abs(_cells(grid, "vx")[order] - data[:, 5]).max() <= 1e-12
    assert np.abs(_cells(grid, "omegaz")[order] - data[:, 6]).max() <= 1e-12
    length = _cells(grid, "length")
    assert np.abs(length - np.hypot(ends[:, 2] - ends[:, 0],
                                    ends[:, 3] - ends[:, 1])).max() <= 1e-9
    thick = _cells(grid, "thickness")
    assert np.all(thick == (0.8 if scene == "granular" else 0.0))
    names = {grid.GetCellData().GetArrayName(i)
             for i in range(grid.GetCellData().GetNumberOfArrays())}
    assert names == {"id", "type", "mol", "vx", "vy", "omegaz", "fx", "fy", "tqz",
                     "length", "theta", "thickness"}


def test_vtu_frames_read_by_vtk(run):
    work, frames, scene = run
    assert sorted(frames) == [0, 20, 40, 60]
    for step, frame in frames.items():
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(str(work / "out" / f"rods_{step}.vtu"))
        reader.Update()
        _check_frame(reader.GetOutput(), frame, scene)
    assert not list((work / "out").glob("*.tmp*"))


def test_pvd_lists_every_frame_with_time(run):
    work, frames, _ = run
    root = ET.parse(work / "out" / "rods.pvd").getroot()
    sets = root.find("Collection").findall("DataSet")
    assert [d.get("file") for d in sets] == [f"rods_{s}.vtu" for s in sorted(frames)]
    times = [float(d.get("timestep")) for d in sets]
    np.testing.assert_allclose(times, [s * DT for s in sorted(frames)], rtol=1e-12)
    reader = vtk.vtkPVDReader() if hasattr(vtk, "vtkPVDReader") else None
    if reader is not None:       # ParaView's reader, not in every VTK build
        reader.SetFileName(str(work / "out" / "rods.pvd"))
        reader.Update()


def test_meshio_reads_vtu(run):
    import meshio
    work, frames, _ = run
    mesh = meshio.read(work / "out" / "rods_60.vtu")
    assert len(mesh.cells_dict["line"]) == len(frames[60]["data"])


def test_vtkhdf_single_file_read_by_vtk(run):
    work, frames, scene = run
    reader = vtk.vtkHDFReader()
    reader.SetFileName(str(work / "rods.vtkhdf"))
    reader.UpdateInformation()
    assert reader.GetNumberOfSteps() == len(frames)
    for k, step in enumerate(sorted(frames)):
        reader.SetStep(k)
        reader.Update()
        assert abs(reader.GetTimeValue() - step * DT) <= 1e-12
        _check_frame(reader.GetOutput(), frames[step], scene)
