"""``dump atom`` and ``dump xyz`` — LAMMPS's two fixed-column text dumps.

``atom``: columns ``id type xs ys zs`` (coordinates scaled to the box, the
LAMMPS default), ``x y z`` with ``dump_modify scale no``, plus ``ix iy iz``
with ``dump_modify image yes``; the ``dump custom`` header.  ``xyz``: the XYZ
format (count line, ``Atoms. Timestep: N`` line, ``type x y z`` rows sorted
by id), with ``dump_modify element`` naming the types.
"""

import numpy as np

from ..args import Args, yes_no
from ..errors import DemError
from ..registry import register
from .custom import DumpCustom


class _FixedColumns(DumpCustom):
    """A dump custom whose columns are fixed by the style (no field list)."""

    style = ""

    def __init__(self, sim, did, group, every, filename, fields):
        if fields:
            raise DemError(f"Illegal dump {self.style} command: unexpected argument "
                           f"'{fields[0]}'")
        super().__init__(sim, did, group, every, filename, ["id", "type", "x", "y", "z"])

    def modify(self, args):
        rest = []
        a = Args(args, "dump_modify")
        while a.more():
            key = a.word("keyword")
            if not self.modify_style(key, a):
                rest.append(key)
                if a.more():
                    rest.append(a.word(f"{key} value"))
                if key == "format" and a.more() and rest[-1] in ("float", "int", "line"):
                    rest.append(a.word("format string"))
        if rest:
            super().modify(rest)

    def modify_style(self, key, a):
        return False


@register("dump", "atom")
class DumpAtom(_FixedColumns):
    style = "atom"

    def __init__(self, sim, did, group, every, filename, fields):
        super().__init__(sim, did, group, every, filename, fields)
        self.scale = True
        self.image = False
        self._set_fields()

    def _set_fields(self):
        xyz = ["xs", "ys", "zs"] if self.scale else ["x", "y", "z"]
        self.fields = ["id", "type"] + xyz + (["ix", "iy", "iz"] if self.image else [])

    def modify_style(self, key, a):
        if key not in ("scale", "image"):
            return False
        setattr(self, key, yes_no(a.word(f"{key} value"), key, "dump_modify"))
        self._set_fields()
        return True

    def columns(self):
        sim = self.sim
        atom, dom = sim.atom, sim.domain
        n = atom.nlocal
        sel = (atom.mask[:n] & self.groupbit) != 0
        x = atom.x[:n, :2][sel]
        z = np.zeros(len(x))
        if self.scale:
            if dom.triclinic:
                x = dom.x2lamda(x)
            else:
                x = (x - dom.boxlo[:2]) * (1.0 / np.asarray(dom.prd[:2]))
            z = (z - dom.zlo) * (1.0 / (dom.zhi - dom.zlo))
        cols = [atom.tag[:n][sel], atom.type[:n][sel], x[:, 0], x[:, 1], z]
        if self.image:
            img = atom.image[:n][sel]
            cols += [img[:, 0], img[:, 1], np.zeros(len(x))]
        return np.stack([np.asarray(c, float) for c in cols], axis=1)


@register("dump", "xyz")
class DumpXYZ(_FixedColumns):
    style = "xyz"

    def __init__(self, sim, did, group, every, filename, fields):
        super().__init__(sim, did, group, every, filename, fields)
        self.sort = True                        # LAMMPS sorts xyz by id
        self.elements = [str(t) for t in range(1, sim.atom.ntypes + 1)]

    def modify_style(self, key, a):
        if key != "element":
            return False
        ntypes = self.sim.atom.ntypes
        names = a.remaining()[:ntypes]
        if len(names) < ntypes:
            raise DemError("Dump modify element names do not match atom types")
        a.i += ntypes
        self.elements = names
        return True

    def frame_text(self, step, data):
        fmt = self.format_line or "%s %g %g %g"
        names = [self.elements[int(t) - 1] for t in data[:, 1]]
        try:
            rows = [fmt % (name, *row) for name, row in zip(names, data[:, 2:].tolist())]
        except (TypeError, ValueError):
            raise DemError(f"Invalid dump_modify format '{fmt}'")
        return f"{len(data)}\n Atoms. Timestep: {step}\n" + "".join(r + "\n" for r in rows)
