"""``fix ID group wall/gran model Kn Kt gamma_n gamma_t xmu dampflag [limit_damping]
[damping coeff_restitution] xplane|yplane lo hi`` — frictional flat walls for rods (LAMMPS's fix wall/gran).

``model`` is hooke, hooke/history or hertz/history, with the coefficients of
the pair styles (dem2d/granular.py); ``lo``/``hi`` are the wall positions
(NULL: no wall on that side).  Rods touch a wall with their end discs (up to
two contacts per rod and wall; kernels/wall_gran.py); the rod thickness is the
type's thickness from the line/gran ``pair_coeff``.  m_eff is the rod mass,
the Hertz R_eff the rod's half-thickness.  A rod end past the wall is pushed
back (signed distance).  The fix's scalar (``f_ID``) is the elastic wall
energy, a dem2d extension (not in thermo ``pe``).

History (history models with xmu > 0): two floats per rod, end and wall,
carried with the rod through the ``Atom.extra`` protocol.  Restart hooks:
``pack_restart()`` -> dict(tag, hist (n, 8)); ``unpack_restart(data)``.
"""

import numpy as np
from mpi4py import MPI

from ..errors import DemError
from ..granular import GranModel, report_contact_time
from ..kernels import wall_gran as kernel
from ..modify import Fix
from ..registry import register

NHIST = 8


@register("fix", "wall/gran")
class FixWallGran(Fix):
    hooks = ("post_force",)

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        what = "fix wall/gran"
        if not args:
            raise DemError("Illegal fix wall/gran command: missing model")
        styles = [k for k, w in enumerate(args) if w in ("xplane", "yplane", "zplane",
                                                          "zcylinder", "region")]
        if not styles:
            raise DemError("Illegal fix wall/gran command: expected xplane or yplane")
        at = styles[0]
        self.model = GranModel(args[0], args[1:at], what)
        wall = args[at]
        if wall not in ("xplane", "yplane"):
            raise DemError(f"Fix wall/gran {wall} is not supported in 2d "
                           "(use xplane or yplane)")
        if len(args) < at + 3:
            raise DemError(f"Illegal fix wall/gran command: {wall} needs lo hi")
        self.dim = 0 if wall == "xplane" else 1
        self.walls = np.zeros(2)
        self.has = np.zeros(2, np.int64)
        for w, word in enumerate(args[at + 1:at + 3]):
            if word == "NULL":
                continue
            try:
                self.walls[w] = float(word)
            except ValueError:
                raise DemError(f"Illegal fix wall/gran {wall} position {word}")
            self.has[w] = 1
        if self.has.all() and self.walls[0] >= self.walls[1]:
            raise DemError("Illegal fix wall/gran command: lo must be below hi")
        if len(args) > at + 3:
            raise DemError(f"Fix wall/gran keyword {args[at + 3]} is not supported "
                           "(walls are at rest)")
        self.history = self.model.history and self.model.xmu > 0.0
        self.hist = np.zeros((0, NHIST))
        self.no_hist = np.zeros((0, NHIST))
        old = sim.modify.fixes.get(fid)
        if old is not None and old in sim.atom.extra:
            sim.atom.extra.remove(old)
        if self.history:
            self.grow_arrays(sim.atom.nmax)
            sim.atom.extra.append(self)
        self.ewall = 0.0

    def init(self):
        sim = self.sim
        atom = sim.atom
        thick = atom.type_thickness
        if thick is None or not np.all(thick[1:] > 0):
            raise DemError("Fix wall/gran needs the rod thickness of every type: "
                           "define a line/gran pair style and its pair_coeff first")
        self.rad = 0.5 * np.asarray(thick, float)
        n = atom.nlocal
        sel = (atom.mask[:n] & self.groupbit) != 0
        if sim.world.allreduce(int(np.any(atom.line[:n][sel] < 0))):
            raise DemError("Fix wall/gran requires line particles")
        self.coef = self.model.coef
        self.mflag = np.int64(self.model.model)
        light = float(atom.rmass[:n][sel].min()) if sel.any() else np.inf
        light = sim.world.allreduce(light, op=MPI.MIN)
        if np.isfinite(light):
            rmin = float(self.rad[1:].min())
            # a rod end hitting the wall responds with m/4 (see pair line/gran)
            tc, over = self.model.contact_time(0.25 * light, rmin, rmin)
            report_contact_time(sim, f"fix {self.id} wall/gran", tc, over,
                                f"m_eff = {0.25 * light:.6g} (end of the lightest "
                                "rod, m/4)")

    def setup(self):
        self._apply(update=False)

    def post_force(self):
        self._apply(update=True)

    def _apply(self, update):
        sim = self.sim
        atom = sim.atom
        avec = atom.avec
        hist = self.hist if self.history else self.no_hist
        self.ewall, deep = kernel.compute(atom.x, atom.v, atom.omega, atom.f, atom.torque,
                                    atom.line, avec.length, avec.theta, atom.type,
                                    atom.rmass, atom.mask, np.int64(self.groupbit),
                                    atom.nlocal, self.rad, np.int64(self.dim),
                                    self.walls, self.has, self.mflag, self.coef,
                                    bool(self.history), bool(update),
                                    float(sim.update.dt), hist)
        if deep >= 0:
            raise DemError(f"Rod {int(atom.tag[deep])} has an end past the plane of "
                           f"wall {self.id} at step {sim.update.ntimestep}: it is "
                           "going through the wall (reduce the timestep or raise Kn)",
                           collective=False)

    def scalar(self):
        return float(self.sim.world.allreduce(self.ewall))

    # ---- Atom.extra protocol (history models only) ---------------------------
    def grow_arrays(self, nmax):
        old = len(self.hist)
        if nmax > old:
            new = np.zeros((nmax, NHIST))
            new[:old] = self.hist
            self.hist = new

    def copy_arrays(self, src):
        k = len(src)
        self.hist[:k] = self.hist[src]
        self.hist[k:] = 0.0

    def pack_exchange(self, idx):
        return self.hist[idx].copy()

    def unpack_exchange(self, first, buf):
        n = len(buf)
        if n:
            self.grow_arrays(first + n)
            self.hist[first:first + n] = buf[:, :NHIST]
        return NHIST

    # ---- restart accessors (by tag; not collective) -----------------------------
    def pack_restart(self):
        atom = self.sim.atom
        n = atom.nlocal
        live = np.flatnonzero(np.any(self.hist[:n] != 0.0, axis=1)) if self.history \
            else np.zeros(0, np.int64)
        return dict(tag=atom.tag[live].astype(np.int64), hist=self.hist[live].copy())

    def unpack_restart(self, data):
        if not self.history:
            return
        atom = self.sim.atom
        self.grow_arrays(atom.nmax)
        self.hist[:] = 0.0
        tags = np.asarray(data["tag"], np.int64)
        local = atom.map_tags(tags) if len(tags) else np.zeros(0, np.int64)
        keep = local >= 0
        self.hist[local[keep]] = np.asarray(data["hist"], float).reshape(-1, NHIST)[keep]
