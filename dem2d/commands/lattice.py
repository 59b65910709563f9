"""``lattice style scale [origin x y z] [orient dim i j k] [spacing x y z] [a1|a2|a3 x y z] [basis x y z]``.

LAMMPS's Lattice for a 2D box: styles ``none``, ``sq``, ``sq2``, ``hex`` and
``custom`` (the 3D styles are refused as LAMMPS refuses them in 2D).  In lj
units the scale is the reduced density rho* and the lattice constant is
(nbasis / (area of the unit cell * rho*))^(1/2); in other units it is the
lattice constant.  Box coordinates of lattice point (i, j, k) + basis b are
``R * scale * P * ((i, j, k) + b) + spacing * origin`` with P the primitive
vectors as columns and R the normalised orient vectors as rows; the spacings
are the extent of the unit cell in box coordinates (or ``spacing`` times the
scale).  ``units lattice`` in region, create_atoms, displace_atoms ... means
these spacings (``spacing(sim)``); without a lattice command they are 1.
"""

import numpy as np

from ..args import Args
from ..errors import DemError
from ..registry import register

BASIS = {"sq": [(0.0, 0.0, 0.0)], "sq2": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0)],
         "hex": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0)], "custom": []}
STYLES_3D = ("sc", "bcc", "fcc", "hcp", "diamond")


class Lattice:
    def __init__(self, sim, words):
        a = Args(words, "lattice")
        self.style = a.word("lattice style")
        if self.style == "none":
            self.spacing = (a.number("spacing", lo=0.0, lo_open=True),) * 3
            a.done()
            self.basis = np.zeros((0, 3))
            return
        if self.style in STYLES_3D:
            raise DemError("Lattice style incompatible with simulation dimension")
        if self.style not in BASIS:
            raise a.error(f"unknown lattice style '{self.style}'")
        if sim.dimension != 2:
            raise DemError("Lattice style incompatible with simulation dimension")
        scale = a.number("scale", lo=0.0, lo_open=True)
        basis = list(BASIS[self.style])
        origin = np.zeros(3)
        orient = np.eye(3, dtype=np.int64)
        prim = np.eye(3)
        if self.style == "hex":
            prim[1, 1] = np.sqrt(3.0)
        spacing = None
        while a.more():
            key = a.word("keyword")
            if key == "origin":
                origin = np.array([a.number("origin", lo=0.0) for _ in range(3)])
                if np.any(origin >= 1.0):
                    raise a.error("origin values must be >= 0 and < 1")
            elif key == "orient":
                dim = a.choice("orient dimension", ("x", "y", "z"))
                orient["xyz".index(dim)] = [a.integer("orient component") for _ in range(3)]
            elif key == "spacing":
                spacing = np.array([a.number("spacing") for _ in range(3)])
            elif key in ("a1", "a2", "a3"):
                if self.style != "custom":
                    raise DemError("Invalid option in lattice command for non-custom style")
                prim[:, int(key[1]) - 1] = [a.number(key) for _ in range(3)]
            elif key == "basis":
                if self.style != "custom":
                    raise DemError("Invalid option in lattice command for non-custom style")
                b = [a.number("basis coordinate") for _ in range(3)]
                if min(b) < 0.0 or max(b) >= 1.0:
                    raise a.error("basis coordinates must be >= 0 and < 1")
                basis.append(tuple(b))
            elif key == "triclinic/general":
                raise a.error("keyword 'triclinic/general' is not supported by dem2d")
            else:
                a.unknown(key)
        if not basis:
            raise DemError("No basis atoms in lattice")
        _check_orient(orient)
        for p, q in ((0, 1), (1, 2), (0, 2)):
            if not np.any(np.cross(prim[:, p], prim[:, q])):
                raise DemError("Lattice primitive vectors are collinear")
        if (origin[2] != 0.0 or orient[0, 2] or orient[1, 2] or orient[2, 0]
                or orient[2, 1] or prim[2, 0] or prim[2, 1] or prim[0, 2] or prim[1, 2]):
            raise DemError("Lattice settings are not compatible with 2d simulation")
        if spacing is not None and np.any(spacing <= 0.0):
            raise DemError("Lattice spacings are invalid")
        if sim.units == "lj":
            volume = float(np.dot(prim[:, 0], np.cross(prim[:, 1], prim[:, 2])))
            scale = (len(basis) / volume / scale) ** 0.5
        self.scale = scale
        self.basis = np.array(basis, float)
        self.prim = prim
        self.origin = origin
        self.rotate = orient / np.sqrt((orient * orient).sum(axis=1))[:, None]
        if spacing is None:
            self.spacing = (0.0, 0.0, 0.0)
            corners = np.array([(i, j, k) for k in (0, 1) for j in (0, 1) for i in (0, 1)],
                               float)
            box = self.lattice2box(corners)
            self.spacing = tuple(float(v) for v in box.max(axis=0) - box.min(axis=0))
        else:
            self.spacing = tuple(float(v) * scale for v in spacing)

    def lattice2box(self, pts):
        """Box coordinates of lattice-coordinate points (n, 3), as LAMMPS computes them."""
        p, r = self.prim, self.rotate
        x1 = (p[0, 0] * pts[:, 0] + p[0, 1] * pts[:, 1] + p[0, 2] * pts[:, 2]) * self.scale
        y1 = (p[1, 0] * pts[:, 0] + p[1, 1] * pts[:, 1] + p[1, 2] * pts[:, 2]) * self.scale
        z1 = (p[2, 0] * pts[:, 0] + p[2, 1] * pts[:, 1] + p[2, 2] * pts[:, 2]) * self.scale
        out = np.empty_like(pts)
        for d in range(3):
            out[:, d] = (r[d, 0] * x1 + r[d, 1] * y1 + r[d, 2] * z1
                         + self.spacing[d] * self.origin[d])
        return out

    def box2lattice(self, pts):
        """Lattice coordinates of box points (n, 3) (inverse of lattice2box)."""
        x1 = (pts - np.asarray(self.spacing) * self.origin) @ self.rotate / self.scale
        return x1 @ np.linalg.inv(self.prim).T


def _check_orient(o):
    if o[0] @ o[1] or o[1] @ o[2] or o[0] @ o[2]:
        raise DemError("Lattice orient vectors are not orthogonal")
    if np.cross(o[0], o[1]) @ o[2] <= 0:
        raise DemError("Lattice orient vectors are not right-handed")
    if np.any((o * o).sum(axis=1) == 0):
        raise DemError("Zero-length lattice orient vector")


def spacing(sim):
    """(xlattice, ylattice, zlattice): what ``units lattice`` means now."""
    lat = sim.domain.lattice
    return (1.0, 1.0, 1.0) if lat is None else lat.spacing


@register("command", "lattice")
def lattice_command(sim, args):
    lat = Lattice(sim, args)
    sim.domain.lattice = lat
    if lat.style != "none":
        x, y, z = lat.spacing
        sim.message(f"Lattice spacing in x,y,z = {x:.8g} {y:.8g} {z:.8g}")
