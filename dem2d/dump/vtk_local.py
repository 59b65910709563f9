"""``dump ID group vtk/local N FILE c_ID`` — ParaView force chains.

One VTK XML unstructured-grid file (``.vtu``) per frame in which each contact
of ``compute ID contact/local`` is a 2-point line cell from the centre of rod 1
to the centre of rod 2 (rod 2 at its periodic image nearest rod 1, so a chain
never spans the box), with the compute's keywords as cell data (ids and types
as integers), rows sorted by (id1, id2).  File naming, the atomic write of
each frame and the ``.pvd`` time series are those of ``dump vtk``
(dem2d/dump/vtk.py): ``*`` in FILE is the step (``_*`` is added before the
extension when missing) and FILE without ``*`` and extension + ``.pvd`` is the
index; colour the lines by ``fn`` and set their width to show the chains.
"""

import numpy as np

from ..compute.contact_local import ComputeContactLocal
from ..errors import DemError
from ..kernels.contact_local import COLUMNS
from ..registry import register
from .local import local_compute
from .vtk import DumpVTK

CENTRES = [COLUMNS.index(c) for c in ("x1", "y1", "x2", "y2")]
ORDER = [COLUMNS.index(c) for c in ("id2", "id1")]


@register("dump", "vtk/local")
class DumpVTKLocal(DumpVTK):
    style = "vtk/local"

    def __init__(self, sim, did, group, every, filename, args):
        if len(args) != 1 or not args[0].startswith("c_"):
            raise DemError("Illegal dump vtk/local command: expected one c_ID of a "
                           "compute contact/local")
        comp = local_compute(sim, args[0][2:], "dump vtk/local")
        if not isinstance(comp, ComputeContactLocal):
            raise DemError(f"Dump vtk/local needs a compute contact/local, "
                           f"{comp.id} is {comp.style}")
        super().__init__(sim, did, group, every, filename, [])
        self.compute = comp
        self.fields = list(COLUMNS)

    def columns(self):
        return self.compute.rows()

    def frame(self):
        """Line cells between rod centres, the compute's keywords as cell data."""
        data = self.gather()
        if self.sim.me != 0:
            return None, None
        data = data[np.lexsort(data[:, ORDER].T)]
        n = len(data)
        points = np.zeros((2 * n, 3))
        c = data[:, CENTRES]
        points[0::2, :2] = c[:, :2]
        points[1::2, :2] = c[:, 2:]
        comp = self.compute
        cells = {}
        for k, (word, col) in enumerate(zip(comp.keywords, comp.cols)):
            values = data[:, col]
            cells[word] = values.astype(np.int64) if comp.int_column(k) else values
        return points, cells
