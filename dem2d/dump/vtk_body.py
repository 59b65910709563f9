"""``dump ID group vtk/body N FILE rigidID`` — ParaView frames of rigid bodies.

One VTK XML PolyData file (``.vtp``) per frame, in the ``.pvd`` series of
``dump vtk`` (``*`` in FILE is the step, the same temporary-name-then-rename
writes).  Each body of fix ``rigidID`` with a rod in the dump group is one
``<Piece>`` of the file: its rods as 2-point lines (end1, end2, z = 0), with
cell data ``body`` (body number 1..N, the same on all of a body's edges: colour
by it), ``mol``, ``id``, ``type``, ``thickness`` and the body's state
``body_x body_y`` (unwrapped centre), ``body_theta`` (angle), ``body_vx
body_vy body_omegaz``.  Rods of the group in no body form one last piece with
``body`` 0 (body values 0).  VTK's XML reader merges the pieces into one
polydata; ``vtkXMLPolyDataReader.GetNumberOfPieces()`` is the body count.
"""

import base64

import numpy as np

from ..errors import DemError
from ..registry import register
from .vtk import DumpVTK

BODY_FIELDS = ("body_x", "body_y", "body_theta", "body_vx", "body_vy", "body_omegaz")
VTK_TYPES = {np.dtype(np.int64): "Int64", np.dtype(np.float64): "Float64"}


@register("dump", "vtk/body")
class DumpVTKBody(DumpVTK):
    style = "vtk/body"
    extension = ".vtp"

    def __init__(self, sim, did, group, every, filename, args):
        if len(args) != 1:
            raise DemError("Illegal dump vtk/body command: expected one rigid fix ID "
                           "after the file name")
        self.fix_id = args[0]
        super().__init__(sim, did, group, every, filename, [])

    def setup(self):
        fix = self.sim.modify.get_fix(self.fix_id)
        if not hasattr(fix, "body_rows"):
            raise DemError(f"Dump vtk/body {self.id}: fix {self.fix_id} is not a "
                           "rigid fix")
        self.fix = fix

    def columns(self):
        """The rod fields of dump vtk plus each rod's body index (-1: none)."""
        rods = super().columns()
        atom = self.sim.atom
        n = atom.nlocal
        sel = (atom.mask[:n] & self.groupbit) != 0
        return np.column_stack([rods, self.fix.body[:n][sel].astype(float)])

    def frame(self):
        data = self.gather()
        if self.sim.me != 0:
            return (None,)
        data = data[np.argsort(data[:, 0], kind="stable")]
        body = data[:, -1].astype(np.int64)
        points, cells = self.rod_cells(data[:, :-1])
        rows = self.fix.body_rows()
        state = np.column_stack([rows["x"], rows["angle"], rows["v"], rows["omega"]])
        inside = body >= 0
        cells["body"] = np.where(inside, body + 1, 0)
        for k, name in enumerate(BODY_FIELDS):
            cells[name] = np.where(inside, state[np.maximum(body, 0), k], 0.0)
        # pieces: the bodies in increasing order, then the free rods
        order = np.argsort(np.where(inside, body, np.iinfo(np.int64).max), kind="stable")
        key = cells["body"][order]
        cuts = np.flatnonzero(np.diff(key)) + 1
        pieces = np.split(order, cuts) if len(order) else [order]
        return points, cells, pieces

    @staticmethod
    def write_frame(path, points, cells, pieces):
        parts = ['<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" '
                 'byte_order="LittleEndian" header_type="UInt64">\n<PolyData>\n']
        for rods in pieces:
            k = len(rods)
            pts = np.stack([points[2 * rods], points[2 * rods + 1]], axis=1).reshape(-1, 3)
            parts.append(f'<Piece NumberOfPoints="{2 * k}" NumberOfVerts="0" '
                         f'NumberOfLines="{k}" NumberOfStrips="0" NumberOfPolys="0">\n'
                         f'<Points>{_array(pts, None, 3)}</Points>\n<Lines>'
                         f'{_array(np.arange(2 * k, dtype=np.int64), "connectivity")}'
                         f'{_array(np.arange(2, 2 * k + 1, 2, dtype=np.int64), "offsets")}'
                         '</Lines>\n<CellData>')
            parts.extend(_array(np.asarray(v)[rods], name) for name, v in cells.items())
            parts.append('</CellData>\n</Piece>\n')
        parts.append('</PolyData>\n</VTKFile>\n')
        with open(path, "w") as fh:
            fh.write("".join(parts))


def _array(values, name, ncomp=1):
    """A DataArray in VTK's inline binary form (base64 of a UInt64 byte count
    followed by the little-endian values)."""
    values = np.ascontiguousarray(values, dtype=np.float64 if values.dtype.kind == "f"
                                  else np.int64)
    raw = values.astype(values.dtype.newbyteorder("<")).tobytes()
    blob = base64.b64encode(np.uint64(len(raw)).astype("<u8").tobytes() + raw).decode()
    label = f' Name="{name}"' if name else ""
    return (f'<DataArray type="{VTK_TYPES[values.dtype]}"{label} '
            f'NumberOfComponents="{ncomp}" format="binary">{blob}</DataArray>')
