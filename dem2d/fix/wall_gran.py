"""``fix ID group wall/gran model Kn Kt gamma_n gamma_t xmu dampflag [limit_damping]
[damping coeff_restitution] xplane|yplane lo hi [keyword values ...]`` —
frictional flat walls for rods (LAMMPS's fix wall/gran), at rest or moving.

``model`` is hooke, hooke/history or hertz/history, with the coefficients of
the pair styles (dem2d/granular.py); ``lo``/``hi`` are the wall positions
(NULL: no wall on that side; ``v_name``: an equal-style variable evaluated
every step, as LAMMPS's fix wall/reflect).  Rods touch a wall with their end
discs (up to two contacts per rod and wall; kernels/wall_gran.py); the rod
thickness is the type's thickness from the line/gran ``pair_coeff``.  m_eff
is the rod mass, the Hertz R_eff the rod's half-thickness.  A rod end past
the wall is pushed back (signed distance).

Wall motion (the wall velocity enters the contact's relative velocity, so
damping and friction see it); t is the time since the fix was defined:
  ``wiggle dim A period``  both walls at p0 + A sin(2 pi t/period) (LAMMPS;
                           dim = the wall normal);
  ``shear dim vshear``     both walls slide at vshear along dim (LAMMPS;
                           dim = along the wall); combines with any other;
  ``move vel V``           both walls at p0 + V t (dem2d);
  ``v_name`` lo or hi      p = the variable, velocity (p_n - p_n-1)/dt (0 at
                           the first setup);
  ``piston lo|hi M P``     (dem2d) that wall has mass M and is pushed into the
                           box by P L (L = the box extent along the wall) and
                           by the rods, integrated by velocity Verlet in step
                           with the rods (its weight is not included).
One normal motion per wall: wiggle and move apply to every wall, so they
exclude v_ walls and pistons.

Output: ``f_ID`` is the elastic wall energy (a dem2d extension, not in
thermo ``pe``); ``f_ID[i]`` (dem2d): [1, 2] force of the lo wall on the
rods (x, y), [3, 4] of the hi wall, [5, 6] lo and hi positions, [7, 8] their
normal velocities (0 for a NULL wall), summed over ranks.

History (history models with xmu > 0): two floats per rod, end and wall,
carried with the rod through the ``Atom.extra`` protocol.  Restart hooks:
``pack_restart()`` -> dict(tag, hist (n, 8)); ``unpack_restart(data)``;
``write_restart_state``/``read_restart_state``: the time origin, wall
positions and velocities, the piston force and the last wall forces, so a
restarted run continues bit for bit.
"""

import math

import numpy as np
from mpi4py import MPI

from ..args import number
from ..errors import DemError
from .predicted_velocity import FixPredictedVelocity
from ..granular import GranModel, report_contact_time
from ..jit import register_warmup
from ..kernels import wall_gran as kernel
from ..modify import Fix
from ..registry import register

NHIST = 8
FIXED, WIGGLE, MOVE, VARIABLE, PISTON = range(5)


@register("fix", "wall/gran")
class FixWallGran(Fix):
    hooks = ("post_force",)
    nhist = NHIST          # history floats per rod (fix wall/gran/region: per term)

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
        self.mode = [FIXED, FIXED]
        self.varname = [None, None]
        for w, word in enumerate(args[at + 1:at + 3]):
            if word == "NULL":
                continue
            self.has[w] = 1
            if word.startswith("v_") and len(word) > 2:
                self.mode[w] = VARIABLE
                self.varname[w] = word[2:]
                continue
            self.walls[w] = number(word, f"{wall} position", "fix wall/gran")
        if self.has.all() and FIXED == self.mode[0] == self.mode[1] \
                and self.walls[0] >= self.walls[1]:
            raise DemError("Illegal fix wall/gran command: lo must be below hi")
        self.origin = self.walls.copy()
        self.wvel = np.zeros((2, 2))       # wall velocities (x, y)
        self._keywords(args[at + 3:], wall)
        # walls at rest need no per-step update (nor the order check, whose
        # NumPy reduction cost more than a floor's contacts on a pile)
        self.at_rest = all(m == FIXED for m in self.mode)
        self.both = bool(self.has.all())
        self.prev = np.full(2, np.nan)     # v_ walls: position at the last step
        self.t0 = self._time()
        self._install_history()
        self.ewall = 0.0
        self.fw = np.zeros(4)              # this rank's wall forces on rods
        self.fsum = np.zeros(4)            # summed over ranks (pistons: every step)
        self.fpiston = 0.0
        self.rods_for = None               # (neighbor build, nlocal) of self.rods

    def _install_history(self):
        """Per-rod history arrays (Modify puts a fix with ``per_atom`` in Atom.extra)."""
        sim = self.sim
        self.history = self.model.history and self.model.xmu > 0.0
        self.predictor = FixPredictedVelocity.install(sim, self) \
            if self.model.predicted and self.model.damped else None
        self.hist = np.zeros((0, self.nhist))
        self.no_hist = np.zeros((0, self.nhist))
        self.per_atom = self.history
        if self.history:
            self.grow_arrays(sim.atom.nmax)

    def _keywords(self, words, wall):
        axes = {"x": 0, "y": 1}
        normal = "xy"[self.dim]
        k = 0
        while k < len(words):
            key = words[k]
            need = {"wiggle": 3, "shear": 2, "move": 2, "piston": 3}.get(key)
            if need is None:
                raise DemError(f"Illegal fix wall/gran command: unknown keyword {key} "
                               "(expected wiggle, shear, move or piston)")
            vals = words[k + 1:k + 1 + need]
            if len(vals) < need:
                raise DemError(f"Illegal fix wall/gran {key} command: expected "
                               f"{need} values")
            k += 1 + need
            if key == "shear":
                if axes.get(vals[0]) != 1 - self.dim:
                    raise DemError(f"Invalid shear direction {vals[0]} for fix wall/gran "
                                   f"{wall} (must be along the wall)")
                self.wvel[:, 1 - self.dim] = number(vals[1], "vshear", "fix wall/gran")
                continue
            if key == "piston":
                if vals[0] not in ("lo", "hi"):
                    raise DemError("Illegal fix wall/gran piston command: expected "
                                   f"lo or hi, got {vals[0]}")
                w = 0 if vals[0] == "lo" else 1
                self.pmass = number(vals[1], "piston mass", "fix wall/gran")
                self.pressure = number(vals[2], "piston pressure", "fix wall/gran")
                if not self.pmass > 0.0:
                    raise DemError("Illegal fix wall/gran piston command: mass must "
                                   "be > 0")
                if PISTON in self.mode:
                    raise DemError("Fix wall/gran: only one piston per fix")
                if not self.has[w] or self.mode[w] != FIXED:
                    raise DemError(f"Fix wall/gran piston {vals[0]}: that wall must "
                                   "be given by a number (and not wiggle or move)")
                self.piston = w
                self.mode[w] = PISTON
                self.hooks = ("initial_integrate", "post_force", "final_integrate")
                continue
            if any(m != FIXED for m in self.mode):
                raise DemError(f"Fix wall/gran {key} moves both walls: it excludes "
                               "v_ walls, pistons and another wiggle or move")
            if key == "wiggle":
                if axes.get(vals[0]) != self.dim:
                    raise DemError(f"Invalid wiggle direction {vals[0]} for fix "
                                   f"wall/gran {wall} (must be {normal})")
                self.amplitude = number(vals[1], "wiggle amplitude", "fix wall/gran")
                period = number(vals[2], "wiggle period", "fix wall/gran")
                if not period > 0.0:
                    raise DemError("Illegal fix wall/gran wiggle command: period must "
                                   "be > 0")
                self.omega = 2.0 * math.pi / period
                motion = WIGGLE
            else:
                if vals[0] != "vel":
                    raise DemError(f"Illegal fix wall/gran move command: expected vel, "
                                   f"got {vals[0]}")
                self.speed = number(vals[1], "move velocity", "fix wall/gran")
                motion = MOVE
            self.mode = [motion if h else FIXED for h in self.has]

    def _time(self):
        update = self.sim.update
        return update.atime + (update.ntimestep - update.atimestep) * update.dt

    def release(self):
        FixPredictedVelocity.uninstall(self.sim, self)

    def lost_atoms_hint(self):
        return " (rods left the box, e.g. through a wall: reduce the timestep)"

    def init(self):
        sim = self.sim
        atom = sim.atom
        thick = sim.force.pair.extract("thickness") if sim.force.pair else None
        if thick is None or not np.all(thick[1:] > 0):
            raise DemError("Fix wall/gran needs the rod thickness of every type: "
                           "define a line/gran pair style and its pair_coeff first")
        for name in self.varname:
            if name is None:
                continue
            if not sim.variable.exists(name):
                raise DemError(f"Variable {name} for fix wall/gran does not exist")
            if sim.variable.is_atom_style(name):
                raise DemError(f"Variable {name} for fix wall/gran is invalid style "
                               "(must be equal-style)")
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
        self.rods_for = None           # the group or the rods may have changed
        self._apply(update=False)

    def initial_integrate(self):
        """Piston: half kick with the last force, then drift."""
        dt = self.sim.update.dt
        w, d = self.piston, self.dim
        self.wvel[w, d] += 0.5 * dt * self.fpiston / self.pmass
        self.walls[w] += dt * self.wvel[w, d]

    def post_force(self):
        self._apply(update=True)

    def final_integrate(self):
        dt = self.sim.update.dt
        self.wvel[self.piston, self.dim] += 0.5 * dt * self.fpiston / self.pmass

    def _move(self, update):
        """Wall positions and normal velocities at the current step."""
        if self.at_rest:
            return
        sim = self.sim
        d = self.dim
        t = self._time() - self.t0
        for w in range(2):
            mode = self.mode[w]
            if mode == WIGGLE:
                arg = self.omega * t
                self.walls[w] = self.origin[w] + self.amplitude * math.sin(arg)
                self.wvel[w, d] = self.amplitude * self.omega * math.cos(arg)
            elif mode == MOVE:
                self.walls[w] = self.origin[w] + self.speed * t
                self.wvel[w, d] = self.speed
            elif mode == VARIABLE:
                pos = sim.variable.compute_equal(self.varname[w])
                if update and not np.isnan(self.prev[w]):
                    self.wvel[w, d] = (pos - self.prev[w]) / sim.update.dt
                self.walls[w] = self.prev[w] = pos
        if self.both and self.walls[0] >= self.walls[1]:
            raise DemError(f"Fix wall/gran {self.id}: lo wall {self.walls[0]:g} is no "
                           f"longer below hi wall {self.walls[1]:g} at step "
                           f"{sim.update.ntimestep}")

    def _rods(self, hist):
        """The rods the kernel visits, renewed at each neighbor build: those
        within h + r + skin of a wall at rest when the list is checked every
        step (a centre then moves less than half the skin from a build, so
        less than the skin from the build or run setup that chose them; on a
        pile most rods are far above the floor), else the whole group."""
        sim = self.sim
        atom, nb = sim.atom, sim.neighbor
        key = (nb.ncalls, atom.nlocal)
        if key != self.rods_for:
            margin = nb.skin if self.at_rest and nb.checked_every_step() else math.inf
            self.rods = kernel.near_rods(atom.x, atom.line, atom.avec.length, atom.type,
                                         self.rad, atom.mask, np.int64(self.groupbit),
                                         atom.nlocal, np.int64(self.dim), self.walls,
                                         self.has, margin, bool(self.history), hist)
            self.rods_for = key
        return self.rods

    def _apply(self, update):
        sim = self.sim
        atom = sim.atom
        avec = atom.avec
        self._move(update)
        hist = self.hist if self.history else self.no_hist
        vd, wd = self.predictor.velocities() if self.predictor and update \
            else (atom.v, atom.omega)
        self.ewall, deep = kernel.compute(atom.x, atom.v, atom.omega, vd, wd, atom.f,
                                          atom.torque, atom.line, avec.length,
                                          avec.theta, atom.type, atom.rmass,
                                          self._rods(hist), self.rad,
                                          np.int64(self.dim), self.walls, self.has,
                                          self.wvel, self.mflag, self.coef,
                                          bool(self.history), bool(update),
                                          float(sim.update.dt), hist, self.fw)
        if deep >= 0:
            raise DemError(f"Rod {int(atom.tag[deep])} has an end past the plane of "
                           f"wall {self.id} at step {sim.update.ntimestep}: it is "
                           "going through the wall (reduce the timestep or raise Kn)",
                           collective=False)
        if PISTON in self.mode:
            # rank 0's sum everywhere: every rank moves the piston identically
            sim.world.Reduce(self.fw, self.fsum, op=MPI.SUM, root=0)
            sim.world.Bcast(self.fsum, root=0)
            w, d = self.piston, self.dim
            dom = sim.domain
            length = dom.boxhi[1 - d] - dom.boxlo[1 - d]
            push = self.pressure * length * (1.0 if w == 0 else -1.0)
            self.fpiston = push - self.fsum[2 * w + d]

    def scalar(self):
        return float(self.sim.world.allreduce(self.ewall))

    def vector(self):
        if PISTON not in self.mode:
            self.sim.world.Allreduce(self.fw, self.fsum, op=MPI.SUM)
        return [float(f) for f in self.fsum] + \
            [float(p) if h else 0.0 for p, h in zip(self.walls, self.has)] + \
            [float(u) if h else 0.0 for u, h in zip(self.wvel[:, self.dim], self.has)]

    # ---- restart state (positions, velocities, piston force) ------------------
    def write_restart_state(self):
        return dict(mode=list(self.mode), t0=self.t0, walls=self.walls.copy(),
                    wvel=self.wvel.copy(), prev=self.prev.copy(),
                    fpiston=self.fpiston, fsum=self.fsum.copy())

    def read_restart_state(self, state):
        """Same wall motions only: a fix redefined differently starts afresh."""
        if list(state["mode"]) != list(self.mode):
            return
        self.t0 = float(state["t0"])
        self.prev[:] = state["prev"]
        if PISTON in self.mode:
            self.walls[:] = state["walls"]
            self.wvel[:] = state["wvel"]
            self.fpiston = float(state["fpiston"])
            self.fsum[:] = state["fsum"]

    # ---- Atom.extra protocol (history models only) ---------------------------
    def grow_arrays(self, nmax):
        old = len(self.hist)
        if nmax > old:
            new = np.zeros((nmax, self.nhist))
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
            self.hist[first:first + n] = buf[:, :self.nhist]
        return self.nhist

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
        self.hist[local[keep]] = np.asarray(data["hist"], float).reshape(-1, self.nhist)[keep]


register_warmup("fix 2 all wall/gran hooke/history 1000 NULL 1.0 NULL 0.5 1 yplane 0.6 NULL\n")
