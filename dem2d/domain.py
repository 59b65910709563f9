"""Simulation box, boundaries and periodic images (LAMMPS's Domain), 2D.

Orthogonal or triclinic (tilt xy only, as a 2D LAMMPS box) boxes; z bounds are
kept for file formats.  Edge vectors a = (Lx, 0), b = (xy, Ly); fractional
("lamda") coordinates s with x = lo + s_x a + s_y b are used by Comm to cut a
triclinic box into subdomains.  ``fix deform`` changes the box through
``change_box``/``set_tilt`` and sets ``h_rate`` = (dLx/dt, dLy/dt, dxy/dt) and
``h_ratelo`` (rate of boxlo), used for the velocity remap of ghosts and of rods
wrapped across a periodic boundary when ``deform_vremap`` is set.
"""

import json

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
        self.lattice = None             # dem2d/commands/lattice.py; None is 'none 1.0'
        self.xy = 0.0
        self.triclinic = False
        self.h_rate = np.zeros(3)       # dLx/dt, dLy/dt, dxy/dt
        self.h_ratelo = np.zeros(2)
        self.deform_vremap = False
        self.deform_groupbit = 0

    # ---- restart files -----------------------------------------------------
    def restart_attrs(self) -> dict:
        """The box and boundary for a restart file's header."""
        return dict(boxlo=self.boxlo, boxhi=self.boxhi, triclinic=int(self.triclinic),
                    xy=float(self.xy), zlo=self.zlo, zhi=self.zhi,
                    boundary=json.dumps(self.boundary))

    def read_restart_attrs(self, head: dict) -> None:
        """Boundary and tilt from a restart header (boundary already parsed);
        the box itself is set by create_box's setup, as for read_data."""
        self.set_boundary(["".join(b) for b in head["boundary"]])
        if int(head.get("triclinic", 0)):
            self.triclinic = True
            self.set_tilt(float(head.get("xy", 0.0)))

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

    def set_tilt(self, xy):
        xy = float(xy)
        if xy != 0.0 and not self.triclinic:
            raise DemError("Cannot set a non-zero xy tilt for an orthogonal box "
                           "(use change_box all triclinic)")
        if xy != 0.0 and not self.periodicity[1]:
            raise DemError("Triclinic box with xy tilt requires a periodic y dimension")
        self.xy = xy

    def change_box(self, lo, hi, xy=None):
        """New bounds (and tilt) during a run; subdomains follow."""
        self.boxlo = np.asarray(lo, float).copy()
        self.boxhi = np.asarray(hi, float).copy()
        if xy is not None:
            self.xy = float(xy)
        self.sim.comm.set_subdomain()

    # ---- fractional coordinates ---------------------------------------------
    def x2lamda(self, x):
        lam = np.empty_like(x)
        p = self.prd
        lam[:, 1] = (x[:, 1] - self.boxlo[1]) / p[1]
        lam[:, 0] = (x[:, 0] - self.boxlo[0] - self.xy * lam[:, 1]) / p[0]
        return lam

    def lamda2x(self, lam):
        x = np.empty_like(lam)
        p = self.prd
        x[:, 0] = self.boxlo[0] + lam[:, 0] * p[0] + lam[:, 1] * self.xy
        x[:, 1] = self.boxlo[1] + lam[:, 1] * p[1]
        return x

    def owner_coords(self, x):
        """The coordinates Comm's sublo/subhi are expressed in (x, or lamda)."""
        return self.x2lamda(x) if self.triclinic else x

    def image_shift(self, pbc):
        """Cartesian shift of a periodic image with image offsets pbc (.., 2)."""
        pbc = np.asarray(pbc, float)
        p = self.prd
        out = np.empty(pbc.shape)
        out[..., 0] = pbc[..., 0] * p[0] + pbc[..., 1] * self.xy
        out[..., 1] = pbc[..., 1] * p[1]
        return out

    def velocity_shift(self, pbc):
        """Streaming-velocity jump of a periodic image (``fix deform remap v``)."""
        pbc = np.asarray(pbc, float)
        h = self.h_rate
        out = np.empty(pbc.shape)
        out[..., 0] = pbc[..., 0] * h[0] + pbc[..., 1] * h[2]
        out[..., 1] = pbc[..., 1] * h[1]
        return out

    def streaming_velocity(self, x):
        """Affine velocity field of the deforming box at centres x (n, 2)."""
        lam = self.x2lamda(x)
        h = self.h_rate
        out = np.empty_like(x)
        out[:, 0] = self.h_ratelo[0] + lam[:, 0] * h[0] + lam[:, 1] * h[2]
        out[:, 1] = self.h_ratelo[1] + lam[:, 1] * h[1]
        return out

    @property
    def prd(self):
        return self.boxhi - self.boxlo

    @property
    def volume(self):
        p = self.prd
        return p[0] * p[1]

    # ---- periodic wrapping -------------------------------------------------
    def pbc(self, vremap=True):
        """Wrap owned centres back into periodic dimensions, updating images
        (and, with ``fix deform remap v``, velocities of rods in its group)."""
        atom = self.sim.atom
        n = atom.nlocal
        self.wrap_arrays(atom.x[:n], atom.image[:n],
                         atom.v[:n] if (vremap and self.deform_vremap) else None,
                         (atom.mask[:n] & self.deform_groupbit) != 0
                         if (vremap and self.deform_vremap) else None)

    def wrap_arrays(self, x, image, v=None, vsel=None):
        """pbc on arrays (in place): y first (it moves x by the tilt), then x."""
        order = (1, 0) if self.triclinic else (0, 1)
        for d in order:
            if not self.periodicity[d]:
                continue
            lo, hi, p = self.boxlo[d], self.boxhi[d], self.prd[d]
            if self.triclinic and d == 0:
                xd = x[:, 0] - self.xy * (x[:, 1] - self.boxlo[1]) / self.prd[1]
            else:
                xd = x[:, d]
            below = xd < lo
            if below.any():
                x[below, d] += p
                if self.triclinic and d == 1:
                    x[below, 0] += self.xy
                image[below, d] -= 1
                if v is not None:
                    pbc = np.zeros(2)
                    pbc[d] = 1
                    v[below & vsel] += self.velocity_shift(pbc)
                # a value within round-off below lo can land exactly on hi
                if not self.triclinic:
                    x[below & (x[:, d] >= hi), d] = lo
            if self.triclinic and d == 0:
                xd = x[:, 0] - self.xy * (x[:, 1] - self.boxlo[1]) / self.prd[1]
            else:
                xd = x[:, d]
            above = xd >= hi
            if above.any():
                x[above, d] -= p
                if self.triclinic and d == 1:
                    x[above, 0] -= self.xy
                if not self.triclinic:
                    x[above & (x[:, d] < lo), d] = lo
                image[above, d] += 1
                if v is not None:
                    pbc = np.zeros(2)
                    pbc[d] = -1
                    v[above & vsel] += self.velocity_shift(pbc)

    def unmap(self, x, image):
        return x + self.image_shift(image)

    def inside(self, x):
        """Boolean per centre: inside the box (in non-periodic dimensions)."""
        ok = np.ones(len(x), bool)
        for d in range(2):
            if not self.periodicity[d]:
                ok &= (x[:, d] >= self.boxlo[d]) & (x[:, d] < self.boxhi[d])
        return ok

    def minimum_image(self, dx):
        if self.triclinic:
            if self.periodicity[1]:
                k = np.round(dx[..., 1] / self.prd[1])
                dx[..., 1] -= k * self.prd[1]
                dx[..., 0] -= k * self.xy
            if self.periodicity[0]:
                dx[..., 0] -= self.prd[0] * np.round(dx[..., 0] / self.prd[0])
            return dx
        for d in range(2):
            if self.periodicity[d]:
                p = self.prd[d]
                dx[..., d] -= p * np.round(dx[..., d] / p)
        return dx

    def boundary_string(self):
        return " ".join("".join(b) for b in self.boundary)
