"""``pair_style line/lj cutoff`` — LAMMPS's pair line/lj.

``pair_coeff I J sizeI sizeJ epsilon sigma cutsub [cutoff]``: sub-particle
sizes of types I and J [distance], LJ epsilon [energy] and sigma [distance]
between sub-particles, the sub-particle cutoff [distance] and the optional
centre-to-centre cutoff [distance] (default: the global one).
"""

import math

import numpy as np

from ..args import number
from ..errors import DemError
from ..force import Pair
from ..jit import HEAD, PAIRS, register_warmup
from ..kernels import line_lj as kernel
from .line_lj_sublist import SubPairList
from ..registry import register


def _max():
    from mpi4py import MPI
    return MPI.MAX


@register("pair", "line/lj")
class PairLineLJ(Pair):
    skips_far_pairs = True      # the neighbor list keeps segment distances
    vatom_enable = True

    def __init__(self, sim, args):
        super().__init__(sim)
        if len(args) != 1:
            raise DemError("Illegal pair_style line/lj command: expected one cutoff")
        self.cut_global = number(args[0], "cutoff", "pair_style line/lj")
        if self.cut_global <= 0:
            raise DemError("Illegal pair_style line/lj cutoff: must be > 0")
        self.out = np.zeros(4)
        self._counted = None     # neighbor build the sub-particle counts are for
        self.sublist = SubPairList()

    def allocate(self, n):
        self.subsize = np.zeros(n)
        self.epsilon = np.zeros((n, n))
        self.sigma = np.zeros((n, n))
        self.cutsub = np.zeros((n, n))
        self.cut = np.zeros((n, n))

    def coeff(self, args):
        if len(args) not in (7, 8):
            raise DemError("Incorrect args for pair coefficients: line/lj needs "
                           "I J sizeI sizeJ epsilon sigma cutsub [cutoff]")
        vals = [number(w, "coefficient", "pair_coeff") for w in args[2:]]
        size_i, size_j, eps, sig, cutsub = vals[:5]
        cut = vals[5] if len(vals) == 6 else self.cut_global
        # size 0.0 is how LAMMPS scripts mark a point-particle type, and
        # cutsub 0.0 turns off the sub-particle terms (points keep theirs)
        if size_i < 0 or size_j < 0:
            raise DemError("Invalid sub-particle size in pair_coeff: must be >= 0")
        if sig <= 0 or cutsub < 0 or cut <= 0 or eps < 0:
            raise DemError("Invalid pair_coeff values: sigma and cutoff must be > 0, "
                           "cutsub >= 0")
        for i, j in self.type_pairs(args[0], args[1]):
            self.subsize[i] = size_i
            self.subsize[j] = size_j
            for a, b in ((i, j), (j, i)):
                self.epsilon[a, b] = eps
                self.sigma[a, b] = sig
                self.cutsub[a, b] = cutsub
                self.cut[a, b] = cut
            self.setflag[i, j] = True

    def init(self):
        self.check_coeffs()
        self._check_line_sizes()
        self.cutsq = self.cut ** 2
        self.cutsubsq = self.cutsub ** 2
        self._choose_kernel()

    def _check_line_sizes(self):
        """A line needs a sub-particle size > 0 for its type (0.0 is for points)."""
        atom = self.sim.atom
        n = atom.nlocal
        zero = self.subsize[atom.type[:n]] <= 0.0
        bad = atom.type[:n][zero & (atom.line[:n] >= 0)]
        worst = self.sim.world.allreduce(int(bad.min()) if len(bad) else 0, op=_max())
        if worst:
            raise DemError(f"Pair line/lj sub-particle size is 0.0 for atom type {worst}, "
                           "which has line particles")

    def _choose_kernel(self):
        """The specialised kernel when every rod has the same number of
        sub-particles (monodisperse scenes), else the general one."""
        from mpi4py import MPI
        from ..jit import compile_first
        sim = self.sim
        atom = sim.atom
        n = atom.nlocal
        avec = atom.avec
        counts = kernel.subcounts(atom.line, avec.length, atom.type, self.subsize, n)[0]
        lo = sim.world.allreduce(int(counts.min()) if n else 1 << 30, op=MPI.MIN)
        hi = sim.world.allreduce(int(counts.max()) if n else 0, op=MPI.MAX)
        self.kernel = kernel.specialised(lo) if lo == hi else kernel.compute
        if self.kernel is not kernel.compute:
            compile_first(sim, self.kernel, lambda: self._call(self.kernel, 0, 0, False))

    def centre_cutoff(self):
        return self.cut.copy()

    def segment_cutoff(self):
        """Rods whose segments are farther apart than cutsub cannot interact."""
        return self.cutsub.copy()

    def compute(self, eflag):
        """The sub-particle pair list, also on energy steps with newton on
        (its virial is LAMMPS's f dot r); the rod-pair kernel when a per-rod
        virial is tallied, for energy with newton off (owned-ghost pairs count
        half), and beyond the list's reach.  A step without a distance
        check (``neigh_modify delay``, ``every N``, ``check no``, ``once``)
        reads all of the list's tiers: the list then holds every term under
        the same bound the pruned rod-pair list relies on (no rod end moved
        more than half the segment skin since the build)."""
        sim = self.sim
        atom = sim.atom
        nb = sim.neighbor
        beyond = math.isfinite(nb.drift) and nb.drift * (1.0 + 1e-9) + 1e-12 >= nb.skin_seg
        if (eflag and not sim.force.newton_pair) or self.vatom.shape[0] or \
                not nb.track_segments or beyond:
            self._call(self.kernel, atom.nlocal, atom.nall, bool(eflag))
        else:
            self.sublist.compute(self, bool(eflag))
        if eflag:
            self.eng_vdwl = self.out[0]
            self.virial[:] = self.out[1:4]

    def preload(self):
        if self.sim.neighbor.track_segments and not self.vatom.shape[0]:
            self.sublist.preload(self)

    def _subparticles(self, nall):
        """Counts and buffers of the sub-particles, made anew only after a
        neighbor build (the only time rods or ghosts can change), so a step
        allocates nothing."""
        sim = self.sim
        key = (sim.neighbor.ncalls, nall)
        if self._counted != key:
            atom = sim.atom
            self._sub = kernel.subparticles(atom.line, atom.avec.length, atom.type,
                                            self.subsize, nall)
            self._counted = key
        return self._sub

    def skip_threshold(self, drift):
        """Squared build-time segment distance beyond which a listed pair has
        no term: sub-cutoff plus ``drift`` (how much closer two rods' segments
        may have come since the build), with a margin far above round-off."""
        if not np.isfinite(drift):
            return np.full_like(self.cutsub, np.inf)
        return (((self.cutsub + drift) * (1.0 + 1e-9) + 1e-9) ** 2)

    def _call(self, fn, nlocal, nall, eflag, drift=None):
        sim = self.sim
        atom, nb = sim.atom, sim.neighbor
        drift = nb.drift if drift is None else drift
        segd2 = nb.segd2 if nb.track_segments else np.zeros(len(nb.neigh))
        fn(atom.x, atom.f, atom.torque, atom.line, atom.avec.length, atom.avec.theta,
           atom.type, nlocal, nall, nb.neigh, nb.firstneigh, nb.numneigh,
           sim.force.newton_pair, self.cutsq, self.cutsubsq, self.epsilon, self.sigma,
           eflag, self.out, *self._subparticles(nall), segd2, self.skip_threshold(drift),
           self.vatom)

    def explain_nonfinite(self, comm):
        """The line/lj cause of a NaN or infinite force: two sub-particles at
        zero distance (on any rank of ``comm``)."""
        from mpi4py import MPI
        sim = self.sim
        atom, nb = sim.atom, sim.neighbor
        dnum, dfirst, _, _, sx, sy = self._subparticles(atom.nall)
        n = kernel.zero_distance_terms(atom.x, atom.type, atom.nlocal, nb.neigh,
                                       nb.firstneigh, nb.numneigh, self.cutsq, dnum,
                                       dfirst, sx, sy)
        if comm.allreduce(int(n), op=MPI.SUM):
            raise DemError("Two line/lj sub-particles are at zero distance at step "
                           f"{sim.update.ntimestep}")


register_warmup(pair="lj")
# steps without thermo output take the sub-particle pair list: one type of
# rods (one coefficient set), then a point particle (coefficients per term)
_PLAIN = "fix 1 all nve/line\ntimestep 0.001\nthermo 10\nrun 2\n"
register_warmup(script=HEAD + PAIRS["lj"] + _PLAIN)
register_warmup(script=HEAD + PAIRS["lj"] + "create_atoms 1 single 5.0 1.0 0.0\n"
                "group rods id 1 2 3\n" + _PLAIN.replace("all nve/line", "rods nve/line"))
