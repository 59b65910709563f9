"""``pair_style line/gran/hooke | line/gran/hooke/history | line/gran/hertz/history``.

Granular rods: each rod is a stadium (its segment swept by a disc of the
type's thickness d).  Arguments as LAMMPS's pair gran styles:
``Kn Kt gamma_n gamma_t xmu dampflag [limit_damping] [damping coeff_restitution]``
(see dem2d/granular.py for the force laws, units and restitution input).  ``pair_coeff I J d_I d_J`` sets the thickness
[distance] of types I and J; two rods touch when their segments are closer
than R_ij = (d_I + d_J)/2.  The contact geometry is in kernels/line_gran.py.

Effective mass m_eff = m_i m_j / (m_i + m_j) (rod masses); Hertz effective
radius R_eff = r_i r_j / (r_i + r_j) with r = d/2, as LAMMPS's gran/hertz for
discs of those diameters.  ``pe`` is the elastic normal energy U.
"""

import numpy as np
from mpi4py import MPI

from ..args import number
from ..errors import DemError
from ..fix.contact_history import FixContactHistory
from ..fix.predicted_velocity import FixPredictedVelocity
from ..force import Pair
from ..granular import GranModel, report_contact_time
from ..jit import preload, register_warmup
from ..kernels import contact_local as contact_kernel
from ..kernels import line_gran as kernel
from ..kernels.geometry import rod_ends
from ..kernels.sweep import fast_rods, sweep_fast
from ..registry import register


class PairLineGran(Pair):
    model_name = None
    needs_rotation_check = True
    needs_ghost_velocity = True
    contacts_enable = True
    vatom_enable = True

    def __init__(self, sim, args):
        super().__init__(sim)
        style = f"pair_style line/gran/{self.model_name}"
        self.model = GranModel(self.model_name, args, style)
        # friction history only where it can matter
        self.history = self.model.history and self.model.xmu > 0.0
        self.store = FixContactHistory.install(sim) if self.history else None
        if not self.history:
            FixContactHistory.uninstall(sim)
        self.predictor = FixPredictedVelocity.install(sim, self) \
            if self.model.predicted and self.model.damped else None
        self.out = np.zeros(kernel.NOUT)
        self.flags = np.zeros(3, np.int64)
        self.empty_disp = np.zeros((0, 2))
        self.empty_act = np.zeros(0, np.int8)

    def allocate(self, n):
        self.thickness = np.zeros(n)

    def release(self):
        FixContactHistory.uninstall(self.sim)
        FixPredictedVelocity.uninstall(self.sim, self)

    def extract(self, name):
        return self.thickness if name == "thickness" else None

    def contacts(self, groupbit):
        """compute contact/local's rows (all COLUMNS) of this rank's touching pairs,
        from the current state with the friction history read, not advanced."""
        sim = self.sim
        atom, nb = sim.atom, sim.neighbor
        sim.comm.forward_comm()
        if self.history:
            self.store.prepare()
            hdisp, hact = self.store.hdisp, self.store.hact
        else:
            hdisp, hact = self.empty_disp, self.empty_act
        out = np.empty((int(nb.nneigh), contact_kernel.NCOL))
        ends = rod_ends(atom.x, atom.line, atom.avec.length, atom.avec.theta, atom.nall)
        m = contact_kernel.contacts(atom.x, atom.v, atom.omega, ends, atom.type,
                                    atom.rmass, atom.tag, atom.mask, groupbit,
                                    atom.nlocal, nb.neigh, nb.firstneigh, nb.numneigh,
                                    bool(sim.force.newton_pair), self.rad, self.mflag,
                                    self.coef, bool(self.history), hdisp, hact, out)
        return out[:m]

    def coeff(self, args):
        if len(args) != 4:
            raise DemError("Incorrect args for pair coefficients: line/gran needs "
                           "I J d_I d_J (rod thicknesses)")
        d_i = number(args[2], "thickness", "pair_coeff")
        d_j = number(args[3], "thickness", "pair_coeff")
        if not (d_i > 0 and d_j > 0):
            raise DemError("Invalid rod thickness in pair_coeff: must be > 0")
        for i, j in self.type_pairs(args[0], args[1]):
            for t, d in ((i, d_i), (j, d_j)):
                if self.thickness[t] not in (0.0, d):
                    raise DemError(f"Inconsistent thickness for atom type {t} in "
                                   f"pair_coeff: {self.thickness[t]:g} and {d:g}")
                self.thickness[t] = d
            self.setflag[i, j] = True

    def check_coeffs(self):
        missing = [t for t in range(1, self.ntypes + 1) if not self.thickness[t] > 0]
        if missing:
            raise DemError("All pair coeffs are not set (no thickness for atom "
                           f"type {missing[0]})")

    def init(self):
        sim = self.sim
        self.check_coeffs()
        atom = sim.atom
        n = atom.nlocal
        if sim.world.allreduce(int(np.any(atom.line[:n] < 0))):
            raise DemError(f"Pair style line/gran/{self.model_name} requires line "
                           "particles (lineflag 1) only")
        self.rad = 0.5 * self.thickness
        lengths = atom.avec.property("length", n)
        self.maxlen = float(sim.world.allreduce(float(lengths.max()) if n else 0.0,
                                                op=MPI.MAX))
        # rods a fix will insert (fix pour) count too, as LAMMPS's pair gran
        # asks fix pour for its largest radius
        for fix in sim.modify.fixes.values():
            length = fix.extract("max_length")
            if length is not None:
                self.maxlen = max(self.maxlen, length)
        self.rsum = self.rad[:, None] + self.rad[None, :]
        self.rmin = float(self.rsum[1:, 1:].min())
        self.coef = self.model.coef
        self.mflag = np.int64(self.model.model)
        self._report_contact_time()

    def centre_cutoff(self):
        """Centres farther apart than R_ij + longest rod cannot touch."""
        cut = self.rsum + self.maxlen
        cut[0, :] = cut[:, 0] = 0.0
        return cut

    def report_overlaps(self):
        """At run setup: how many contacts overlap and by how much (initial
        overlaps in a data file or a created scene show up here)."""
        from mpi4py import MPI
        sim = self.sim
        n = int(sim.world.allreduce(int(self.out[kernel.OUT_NOVERLAP])))
        worst = float(sim.world.allreduce(float(self.out[kernel.OUT_MAXOVER]), op=MPI.MAX))
        sim.message(f"  pair line/gran: {n} overlapping contacts at setup, largest "
                    f"overlap {100 * worst:.3g}% of the contact distance")
        if worst > 0.1:
            sim.warning(f"Initial overlaps up to {100 * worst:.3g}% of the contact "
                        "distance: rods will be pushed apart violently")

    def segment_cutoff(self):
        """Rods whose segments are R_ij apart or more do not touch (the
        neighbor list also prunes by segment distance, rotation-aware)."""
        cut = self.rsum.copy()
        cut[0, :] = cut[:, 0] = 0.0
        return cut

    def _report_contact_time(self):
        """t_c of the stiffest type pair, with the lightest rods of each type.

        A rod struck at its end, perpendicular to its axis, responds with
        mass m/4 (1/m + (l/2)^2/I = 4/m): that end-on-end contact is the
        fastest binary one, so t_c uses m_eff = m_i m_j / (4 (m_i + m_j)),
        half the time of a collinear collision.  (The force law itself uses
        the LAMMPS m_eff = m_i m_j / (m_i + m_j).)
        """
        sim = self.sim
        atom = sim.atom
        n = atom.nlocal
        nt = self.ntypes
        lightest = np.full(nt + 1, np.inf)
        np.minimum.at(lightest, atom.type[:n], atom.rmass[:n])
        glob = np.empty_like(lightest)
        sim.world.Allreduce(lightest, glob, op=MPI.MIN)
        best = None
        for i in range(1, nt + 1):
            for j in range(i, nt + 1):
                mi, mj = glob[i], glob[j]
                if not (np.isfinite(mi) and np.isfinite(mj)):
                    continue
                meff = 0.25 * mi * mj / (mi + mj)
                ri, rj = self.rad[i], self.rad[j]
                tc, over = self.model.contact_time(meff, ri * rj / (ri + rj), ri + rj)
                if best is None or tc < best[0]:
                    best = (tc, over, i, j, meff)
        if best is None:
            return
        tc, over, i, j, meff = best
        report_contact_time(sim, f"pair line/gran/{self.model_name}", tc, over,
                            f"types {i} {j}, m_eff = {meff:.6g} (ends of the lightest "
                            "rods, m/4 each)")

    def compute(self, eflag):
        sim = self.sim
        atom, nb = sim.atom, sim.neighbor
        avec = atom.avec
        if self.history:
            self.store.prepare()
            hdisp, hact = self.store.hdisp, self.store.hact
        else:
            hdisp, hact = self.empty_disp, self.empty_act
        # as LAMMPS: the setup force computation does not advance history
        update = sim.update.ntimestep != sim.update.firststep
        ends = rod_ends(atom.x, atom.line, avec.length, avec.theta, atom.nall)
        vd, wd = self.predictor.velocities() if self.predictor and update \
            else (atom.v, atom.omega)
        kernel.compute(atom.x, atom.v, atom.omega, vd, wd, atom.f, atom.torque, ends,
                       atom.type, atom.rmass, atom.tag,
                       atom.nlocal, nb.neigh, nb.firstneigh, nb.numneigh,
                       bool(sim.force.newton_pair), self.rad, self.mflag, self.coef,
                       bool(self.history), bool(update), float(sim.update.dt),
                       hdisp, hact, bool(eflag), self.out, self.flags, self.vatom)
        if update and not self.flags[0]:
            dt = float(sim.update.dt)
            fast = fast_rods(atom.v, atom.omega, ends, atom.nall, dt,
                             0.5 * (self.rmin + nb.skin))
            if len(fast):
                sweep_fast(atom.x, atom.v, atom.omega, ends, atom.type, self.rad,
                           atom.tag, atom.nlocal, atom.nall, fast, dt, self.flags)
        if self.flags[0]:
            raise DemError(f"Crossing rods at step {sim.update.ntimestep}: "
                           f"{int(self.flags[0])} pair(s) of segments intersect, "
                           "overlap by more than 3/4 of the contact distance or "
                           "passed that close during the step, "
                           f"first rods {int(self.flags[1])} and {int(self.flags[2])} "
                           "(rods tunnelled through each other: reduce the timestep "
                           "or raise Kn)", collective=False)
        if eflag:
            self.eng_vdwl = self.out[0]
            self.virial[:] = self.out[1:4]

    def preload(self):
        """The swept test's kernels, which the setup's compute skips."""
        sim = self.sim
        atom = sim.atom
        avec = atom.avec
        ends = rod_ends(atom.x, atom.line, avec.length, avec.theta, atom.nall)
        dt = float(sim.update.dt)
        preload(fast_rods, (atom.v, atom.omega, ends, atom.nall, dt, 0.5 * self.rmin))
        preload(sweep_fast, (atom.x, atom.v, atom.omega, ends, atom.type, self.rad,
                             atom.tag, atom.nlocal, atom.nall, np.zeros(0, np.int64), dt,
                             self.flags))


@register("pair", "line/gran/hooke")
class PairLineGranHooke(PairLineGran):
    model_name = "hooke"


@register("pair", "line/gran/hooke/history")
class PairLineGranHookeHistory(PairLineGran):
    model_name = "hooke/history"


@register("pair", "line/gran/hertz/history")
class PairLineGranHertzHistory(PairLineGran):
    model_name = "hertz/history"


register_warmup(pair="gran")
# a rod moving more than half its reach per step: the swept crossing test
register_warmup("group fast id 3\nvelocity fast set 0 700 0\n")
