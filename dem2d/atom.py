"""Per-rod arrays (structure of arrays) and the bookkeeping around them.

The first ``nlocal`` entries are owned rods, the next ``nghost`` are ghosts.
Arrays grow in chunks; anything holding an array must re-read it from ``Atom``
after a call that may grow (``grow``), as in LAMMPS.  ``x`` and ``v`` are
``(n, 2)``; ``omega`` and ``torque`` are the z components only (2D).
"""

import numpy as np

from .errors import DemError

# name: (dtype, columns); columns 0 means a 1-D array
PERATOM = {
    "tag": (np.int64, 0),
    "type": (np.int32, 0),
    "mask": (np.int32, 0),
    "image": (np.int32, 2),
    "x": (np.float64, 2),
    "v": (np.float64, 2),
    "f": (np.float64, 2),
    "molecule": (np.int64, 0),
    "rmass": (np.float64, 0),
    "radius": (np.float64, 0),
    "omega": (np.float64, 0),
    "torque": (np.float64, 0),
    "line": (np.int32, 0),
}

CHUNK = 1024
NO_TAG = 2 ** 62                # "no rod": above every tag (first_nonfinite)


class Atom:
    def __init__(self, sim):
        self.sim = sim
        self.style = None
        self.avec = None
        self.nlocal = 0
        self.nghost = 0
        self.nmax = 0
        self.natoms = 0          # global count
        self.ntypes = 0
        self.tag_enable = True
        self.extra = []          # fixes carrying per-atom state (history, ...)
        for name, (dtype, cols) in PERATOM.items():
            setattr(self, name, np.zeros((0, cols) if cols else 0, dtype))
        self.sortfreq = 1000         # atom_modify sort, LAMMPS's default
        self.sortbin = 0.0           # 0: half the neighbor cutoff
        self.nextsort = 0            # first reneighbor sorts; saved in restarts

    # ---- storage -------------------------------------------------------
    def grow(self, n):
        """Make room for at least ``n`` atoms in every per-atom array."""
        if n <= self.nmax:
            return
        nmax = max(n, self.nmax + self.nmax // 2, CHUNK)
        for name in PERATOM:
            old = getattr(self, name)
            shape = (nmax,) + old.shape[1:]
            new = np.zeros(shape, old.dtype)
            new[: len(old)] = old
            setattr(self, name, new)
        self.nmax = nmax
        for fix in self.extra:
            fix.grow_arrays(nmax)

    def sort(self):
        """Reorder owned rods by spatial bin (LAMMPS's Atom::sort) so that rods
        near in space are near in memory; the order is a function of the
        positions only, so runs that sort at the same steps stay identical."""
        n = self.nlocal
        if n < 2 or self.nghost:
            return
        comm = self.sim.comm
        binsize = self.sortbin or 0.5 * self.sim.neighbor.cutneighmax
        if binsize <= 0:
            return
        lo, hi = comm.sublo, comm.subhi
        dom = self.sim.domain
        if dom.triclinic:           # sub-box bounds are fractional there
            binsize = binsize / dom.prd
        nb = np.maximum(((hi - lo) / binsize).astype(np.int64), 1)
        xs = dom.owner_coords(self.x[:n])
        ib = np.clip(((xs - lo) / (hi - lo) * nb).astype(np.int64), 0, nb - 1)
        key = ib[:, 1] * nb[0] + ib[:, 0]
        order = np.lexsort((self.tag[:n], key))
        if np.any(order != np.arange(n)):
            self.avec.copy(order)

    def sort_due(self, step):
        return self.sortfreq > 0 and step >= self.nextsort

    def schedule_sort(self, step):
        if self.sortfreq > 0:
            self.nextsort = (step // self.sortfreq) * self.sortfreq + self.sortfreq

    @property
    def nall(self):
        return self.nlocal + self.nghost

    def set_style(self, name):
        from .atom_vec_line import AtomVecLine
        if name != "line":
            raise DemError(f"Unknown atom style {name} (dem2d supports: line)")
        # the dimension is checked when the box is made (LAMMPS: at init), so
        # `atom_style line` may come before `dimension 2`
        self.style = name
        self.avec = AtomVecLine(self)

    # ---- global information ---------------------------------------------
    def count_owned(self):
        """Rods owned by all ranks now (collective; ``natoms`` is unchanged)."""
        return int(self.sim.world.allreduce(self.nlocal))

    def first_nonfinite(self, forces=True):
        """(what, smallest tag) of the first non-finite per-rod state, in the
        order of causes: velocity, position or angle, force or torque; None if
        all is finite (collective)."""
        from mpi4py import MPI
        for what, tag in self.nonfinite_tags(forces):
            bad = int(self.sim.world.allreduce(tag, op=MPI.MIN))
            if bad != NO_TAG:
                return what, bad
        return None

    def nonfinite_tags(self, forces=True):
        """[(what, smallest tag of an owned rod with that state non-finite, or
        NO_TAG)] in the order of causes, on this rank alone."""
        from .kernels.integrate import nonfinite_tag
        from .kernels.neighbor import rod_angles
        n = self.nlocal
        theta = rod_angles(self.line, self.avec.theta, n)
        checks = [("velocity", self.v, self.omega), ("position", self.x, theta)]
        if forces:
            checks.append(("force or torque", self.f, self.torque))
        return [(what, int(nonfinite_tag(a, b, self.tag, n, NO_TAG)))
                for what, a, b in checks]

    def require_writable(self, what):
        """Writers refuse a system that lost rods unnoticed while lost rods are
        errors (LAMMPS: "Atom count is inconsistent, cannot write restart
        file"; with ``thermo_modify lost warn|ignore`` the file holds the rods
        there are) or that holds a NaN or infinite value."""
        now = self.count_owned()
        if now != self.natoms:
            if self.sim.output.thermo.lost == "error":
                raise DemError(f"Atom count is inconsistent, cannot write {what} file")
            self.natoms = now
        bad = self.first_nonfinite(forces=what == "restart")   # a restart holds f
        if bad is not None:
            raise DemError(f"Non-finite {bad[0]} of atom {bad[1]}, cannot write {what} file")

    def count_global(self):
        self.natoms = int(self.sim.world.allreduce(self.nlocal))
        return self.natoms

    def map_tags(self, tags):
        """Local indices (owned) of the given global tags, -1 where absent."""
        order = np.argsort(self.tag[: self.nlocal], kind="stable")
        sorted_tags = self.tag[: self.nlocal][order]
        pos = np.searchsorted(sorted_tags, tags)
        pos = np.minimum(pos, max(self.nlocal - 1, 0))
        found = (self.nlocal > 0) & (sorted_tags[pos] == tags) if self.nlocal else \
            np.zeros(len(tags), bool)
        return np.where(found, order[pos], -1)

    def peratom(self, word):
        """Owned per-atom values by LAMMPS name (used by atom-style variables)."""
        n = self.nlocal
        avec = self.avec
        simple = {"id": self.tag, "type": self.type, "mol": self.molecule,
                  "mass": self.rmass, "radius": self.radius,
                  "omegaz": self.omega, "tqz": self.torque}
        if word in simple:
            return simple[word][:n].astype(np.float64)
        vec = {"x": (self.x, 0), "y": (self.x, 1), "vx": (self.v, 0),
               "vy": (self.v, 1), "fx": (self.f, 0), "fy": (self.f, 1)}
        if word in vec:
            arr, col = vec[word]
            return arr[:n, col].copy()
        if word in ("z", "vz", "fz"):
            return np.zeros(n)
        if avec is not None:
            value = avec.property(word, n)
            if value is not None:
                return value
        raise DemError(f"Invalid per-atom keyword {word}")
