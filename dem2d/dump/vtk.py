"""ParaView trajectories: ``dump ID group vtk N FILE`` and ``dump ID group vtkhdf N FILE``.

Each rod is a 2-point line cell (end1, end2, z = 0) with cell data id, type,
mol, vx, vy, omegaz, fx, fy, tqz, length, theta and thickness (the per-type
thickness of a granular pair style, else 0).  Frames are gathered to rank 0
and sorted by id.

``vtk``: one VTK XML unstructured-grid file (``.vtu``, written by meshio) per
frame, ``*`` in FILE replaced by the step (without ``*``, ``_*`` goes before
the extension); each frame is written to a temporary name and renamed, and the
``.pvd`` index beside it (FILE without ``*`` and extension, + ``.pvd``; time =
simulation time) is rewritten the same way after every frame, so a run that
stops at any point leaves a series ParaView opens.  With
``dump_modify append yes`` the entries of an existing ``.pvd`` before the
current time are kept (a run restarted after a crash continues the series).

``vtkhdf``: one VTKHDF file (format 2.0, UnstructuredGrid with a ``Steps``
group: VTK >= 9.3, ParaView >= 5.12), one time step appended per frame.  The
step count (``Steps/NSteps``) is raised only after a frame's data is written
and the file is closed after every frame.
"""

import os
import xml.sax.saxutils as xml

import numpy as np

from ..errors import DemError
from ..files import (pending, real_target, space_error, temporary_name,
                     write_atomic)
from ..registry import register
from .custom import DumpCustom

FIELDS = ("id", "type", "mol", "vx", "vy", "omegaz", "fx", "fy", "tqz", "length",
          "theta", "end1x", "end1y", "end2x", "end2y", "x", "y")
CELL_FIELDS = ("id", "type", "mol", "vx", "vy", "omegaz", "fx", "fy", "tqz", "length",
               "theta")
INT_CELL = ("id", "type", "mol")
VTK_LINE = 3


def type_thickness(sim):
    """Per-type rod thickness (index = type), or None."""
    pair = sim.force.pair
    return None if pair is None else pair.extract("thickness")


class DumpRods(DumpCustom):
    """Shared part: fixed fields, one frame of rods (rank 0) per write."""

    def __init__(self, sim, did, group, every, filename, args):
        if args:
            raise DemError(f"Illegal dump {self.style} command: no fields are given "
                           "(the rod fields are fixed)")
        super().__init__(sim, did, group, every, filename, list(FIELDS))
        self.sort = True

    def frame(self):
        """Gathered rows sorted by id (rank 0) -> points (2n, 3), cell data dict."""
        data = self.gather()
        if self.sim.me != 0:
            return None, None
        return self.rod_cells(data)

    def rod_cells(self, data):
        """Points and cell data of gathered rows of FIELDS, sorted by id."""
        data = data[np.argsort(data[:, 0], kind="stable")]
        col = {f: data[:, k] for k, f in enumerate(FIELDS)}
        n = len(data)
        points = np.zeros((2 * n, 3))
        points[0::2, 0], points[0::2, 1] = col["end1x"], col["end1y"]
        points[1::2, 0], points[1::2, 1] = col["end2x"], col["end2y"]
        point = col["length"] == 0.0        # a point particle: both ends at its centre
        for end in (0, 1):
            points[end::2, 0][point] = col["x"][point]
            points[end::2, 1][point] = col["y"][point]
        cells = {f: col[f].astype(np.int64) if f in INT_CELL else col[f]
                 for f in CELL_FIELDS}
        thick = type_thickness(self.sim)
        types = cells["type"]
        if thick is not None and len(thick) > int(types.max(initial=0)):
            cells["thickness"] = thick[types]
        else:
            cells["thickness"] = np.zeros(n)
        return points, cells

    def time(self):
        return self.sim.output.thermo.keyword_value("time")


@register("dump", "vtk")
class DumpVTK(DumpRods):
    style = "vtk"
    extension = ".vtu"

    def __init__(self, sim, did, group, every, filename, args):
        if "*" not in filename:
            stem, ext = os.path.splitext(filename)
            filename = f"{stem}_*{ext or self.extension}"
        super().__init__(sim, did, group, every, filename, args)
        stem = os.path.splitext(filename.replace("*", ""))[0].rstrip("_.")
        self.pvd = (stem or "dump") + ".pvd"
        self.series = []          # (time, file name relative to the .pvd)

    def write(self):
        sim = self.sim
        step = sim.update.ntimestep
        self.last_step = step
        frame = self.frame()
        if sim.me != 0:
            return
        path = self.filename.replace("*", str(step))
        try:
            real = real_target(path)
            with pending(temporary_name(real)) as tmp:
                self.write_frame(tmp, *frame)
                os.replace(tmp, real)
            rel = os.path.relpath(path, os.path.dirname(os.path.abspath(self.pvd)))
            if self.append and not self.series:
                self.series = [s for s in read_pvd(self.pvd) if s[0] < self.time()]
            self.series = [s for s in self.series if s[1] != rel]
            self.series.append((self.time(), rel))
            write_atomic(self.pvd, self.pvd_text())
        except OSError as exc:
            raise DemError(f"Cannot write dump file {path}: {exc.strerror}",
                           collective=False)

    @staticmethod
    def write_frame(path, points, cells):
        """One frame as a .vtu file (meshio): rod i is the line of points 2i, 2i+1."""
        import meshio
        n = len(points) // 2
        mesh = meshio.Mesh(points, [("line", np.arange(2 * n).reshape(n, 2))],
                           cell_data={k: [v] for k, v in cells.items()})
        meshio.write(path, mesh, file_format="vtu")

    def pvd_text(self):
        rows = "".join(f'    <DataSet timestep="{t!r}" group="" part="0" '
                       f'file={xml.quoteattr(f)}/>\n' for t, f in self.series)
        return ('<?xml version="1.0"?>\n'
                '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
                f"  <Collection>\n{rows}  </Collection>\n</VTKFile>\n")


def read_pvd(path):
    """(time, file) entries of an existing .pvd (none if it is missing or unreadable)."""
    import xml.etree.ElementTree as ET
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        return []
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


@register("dump", "vtkhdf")
class DumpVTKHDF(DumpRods):
    style = "vtkhdf"

    def __init__(self, sim, did, group, every, filename, args):
        if "*" in filename:
            raise DemError("Dump vtkhdf writes one file: no '*' in its name")
        super().__init__(sim, did, group, every, filename, args)
        self.created = False

    def write(self):
        import h5py
        sim = self.sim
        self.last_step = sim.update.ntimestep
        if self.append:
            raise DemError("Dump vtkhdf does not support dump_modify append "
                           "(it rewrites its file at the first frame)")
        points, cells = self.frame()
        if sim.me != 0:
            return
        # HDF5 on a full disk floods stderr, may crash at exit and leaves steps
        # without their data: a frame is written only when twice its size
        # plus room for one new chunk of every dataset is free
        need = 2 * (points.nbytes + sum(v.nbytes for v in cells.values())
                    + 41 * len(points)) + (1 << 20)
        err = space_error(self.filename, "dump", need)
        if err:
            raise DemError(err, collective=False)
        try:
            if not self.created:
                real_target(self.filename)        # refuse a device or a folder
                with h5py.File(self.filename, "w") as fh:
                    self._layout(fh, cells)
                self.created = True
            with h5py.File(self.filename, "a") as fh:
                self._append_step(fh["VTKHDF"], points, cells)
        except (OSError, RuntimeError, ValueError) as exc:
            raise DemError(f"Cannot write dump file {self.filename}: "
                           f"{' '.join(str(exc).split())}", collective=False)

    @staticmethod
    def _layout(fh, cells):
        g = fh.create_group("VTKHDF")
        g.attrs["Version"] = np.array([2, 0], np.int64)
        g.attrs.create("Type", np.bytes_("UnstructuredGrid"))

        def grow(group, name, shape, dtype):
            group.create_dataset(name, shape=(0,) + shape, maxshape=(None,) + shape,
                                 dtype=dtype, chunks=(max(1024, 1),) + shape)
        for name in ("NumberOfPoints", "NumberOfCells", "NumberOfConnectivityIds"):
            grow(g, name, (), np.int64)
        grow(g, "Points", (3,), np.float64)
        grow(g, "Types", (), np.uint8)
        grow(g, "Connectivity", (), np.int64)
        grow(g, "Offsets", (), np.int64)
        cd = g.create_group("CellData")
        steps = g.create_group("Steps")
        steps.attrs["NSteps"] = 0
        grow(steps, "Values", (), np.float64)
        for name in ("PartOffsets", "NumberOfParts", "PointOffsets", "CellOffsets",
                     "ConnectivityIdOffsets"):
            grow(steps, name, (), np.int64)
        cdo = steps.create_group("CellDataOffsets")
        steps.create_group("PointDataOffsets")
        for name, values in cells.items():
            grow(cd, name, (), values.dtype)
            grow(cdo, name, (), np.int64)

    def _append_step(self, g, points, cells):
        n = len(points) // 2
        steps = g["Steps"]
        cd, cdo = g["CellData"], steps["CellDataOffsets"]
        _append(steps["Values"], [self.time()])
        _append(steps["PartOffsets"], [len(g["NumberOfPoints"])])
        _append(steps["NumberOfParts"], [1])
        _append(steps["PointOffsets"], [len(g["Points"])])
        _append(steps["CellOffsets"], [len(g["Types"])])
        _append(steps["ConnectivityIdOffsets"], [len(g["Connectivity"])])
        for name, values in cells.items():
            _append(cdo[name], [len(cd[name])])
            _append(cd[name], values)
        _append(g["NumberOfPoints"], [2 * n])
        _append(g["NumberOfCells"], [n])
        _append(g["NumberOfConnectivityIds"], [2 * n])
        _append(g["Points"], points)
        _append(g["Types"], np.full(n, VTK_LINE, np.uint8))
        _append(g["Connectivity"], np.arange(2 * n, dtype=np.int64))
        _append(g["Offsets"], np.arange(0, 2 * n + 1, 2, dtype=np.int64))
        steps.attrs["NSteps"] = len(steps["Values"])


def _append(ds, values):
    values = np.asarray(values)
    k = len(ds)
    ds.resize(k + len(values), axis=0)
    ds[k:] = values
