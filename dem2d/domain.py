"""Simulation box, boundaries and periodic images (LAMMPS's Domain), 2D.

Orthogonal boxes only for now; z bounds are kept for file formats.
"""

import numpy as np

from .errors import DemError


class Domain:
    def __init__(self, sim):
        self.sim = sim
        self.box_exist = False
        self.boundary = [["p", "p"], ["p", "p"], ["p", "p"]]
        self.periodicity = [True, True, True]
        self.boxlo = np.zeros(2)
        self.boxhi = np.ones(2)
        self.zlo, self.zhi = -0.5, 0.5
        self.regions = {}

    # ---- commands --------------------------------------------------------
    def set_boundary(self, args):
        if self.box_exist:
            raise DemError("Boundary command after simulation box is defined")
        if len(args) != 3:
            raise DemError("Illegal boundary command: expected 3 arguments")
        for dim, word in enumerate(args):
            if len(word) == 1:
                word = word * 2
            if len(word) != 2 or any(c not in "pfsm" for c in word):
                raise DemError(f"Illegal boundary style {word}")
            if ("p" in word) and word != "pp":
                raise DemError("Both sides of boundary must be periodic")
            if dim < 2 and any(c in "sm" for c in word):
                raise DemError(f"Boundary style {word} is not supported by dem2d "
                               "(use p or f)")
            self.boundary[dim] = list(word)
            self.periodicity[dim] = word == "pp"
        if not self.periodicity[2] and self.sim.dimension == 2:
            raise DemError("Must use periodic z boundary for 2d simulations")

    def set_box(self, lo, hi, zlo=-0.5, zhi=0.5):
        lo = np.asarray(lo, float)
        hi = np.asarray(hi, float)
        if np.any(~(hi > lo)):
            raise DemError("Box bounds are invalid or missing")
        self.boxlo, self.boxhi = lo, hi
        self.zlo, self.zhi = zlo, zhi
        self.box_exist = True

    @property
    def prd(self):
        return self.boxhi - self.boxlo

    @property
    def volume(self):
        p = self.prd
        return p[0] * p[1]

    # ---- periodic wrapping -------------------------------------------------
    def pbc(self):
        """Wrap owned centres back into periodic dimensions, updating images."""
        atom = self.sim.atom
        n = atom.nlocal
        x = atom.x[:n]
        for d in range(2):
            if not self.periodicity[d]:
                continue
            lo, hi, p = self.boxlo[d], self.boxhi[d], self.prd[d]
            below = x[:, d] < lo
            if below.any():
                x[below, d] += p
                atom.image[:n][below, d] -= 1
                # a value within round-off below lo can land exactly on hi
                x[below & (x[:, d] >= hi), d] = lo
            above = x[:, d] >= hi
            if above.any():
                x[above, d] -= p
                x[above & (x[:, d] < lo), d] = lo
                atom.image[:n][above, d] += 1

    def unmap(self, x, image):
        return x + image * self.prd

    def inside(self, x):
        """Boolean per centre: inside the box (in non-periodic dimensions)."""
        ok = np.ones(len(x), bool)
        for d in range(2):
            if not self.periodicity[d]:
                ok &= (x[:, d] >= self.boxlo[d]) & (x[:, d] < self.boxhi[d])
        return ok

    def minimum_image(self, dx):
        for d in range(2):
            if self.periodicity[d]:
                p = self.prd[d]
                dx[..., d] -= p * np.round(dx[..., d] / p)
        return dx

    def boundary_string(self):
        return " ".join("".join(b) for b in self.boundary)
