"""The sub-particle pair lists of pair line/lj: their buffers, built once
per neighbor build, and the step that evaluates them
(kernels/line_lj_sublist.py)."""

from contextlib import contextmanager

import numpy as np

from ..jit import preload
from ..kernels import line_lj_sublist as kernel


@contextmanager
def at_neighbor_build(sim):
    """The owned rods put back where they were at the last neighbor build
    (its xhold, thetahold) and the ghosts onto their images (a forward
    comm), then restored; nothing to do on the build's own step (the same
    on every rank), where they are there."""
    atom, nb = sim.atom, sim.neighbor
    if sim.update.ntimestep == nb.lastcall:
        yield
        return
    n, nall = atom.nlocal, atom.nall
    theta = atom.avec.theta
    x_now, theta_now = atom.x[:nall].copy(), theta.copy()
    rods = atom.line[:n] >= 0
    atom.x[:n] = nb.xhold
    theta[atom.line[:n][rods]] = nb.thetahold[rods]
    sim.comm.forward_comm()
    try:
        yield
    finally:
        atom.x[:nall] = x_now
        theta[:] = theta_now


class TermList:
    """One list's rows (``start``, ``tier_end``: one per owned rod), the two
    sub-particles of each entry (``row``, ``partner``) and slots."""

    def __init__(self):
        self.row = np.zeros(1024, np.uint32)
        self.partner = np.zeros(1024, np.uint32)
        self.kind = np.zeros(1024, np.int32)

    def reset(self, nlocal, typed):
        """Rows for ``nlocal`` owned rods; a slot per entry if ``typed``."""
        # unsigned: the step's loop indexes with no wrap-around test
        self.start = np.zeros(nlocal + 1, np.uint32)
        self.tier_end = np.zeros((nlocal, kernel.TIERS), np.uint32)
        nkind = len(self.partner) if typed else 1       # 1: no slot per entry
        if len(self.kind) != nkind:
            self.kind = np.zeros(nkind, np.int32)

    def fits(self, nent, typed):
        """Whether ``nent`` entries were written; else grow for the next try."""
        if nent <= len(self.partner):
            return True
        self.partner = np.zeros(int(nent * 1.2) + 1024, np.uint32)
        self.row = np.zeros(len(self.partner), np.uint32)
        if typed:
            self.kind = np.zeros(len(self.partner), np.int32)
        return False

    def arrays(self):
        return self.start, self.tier_end, self.row, self.partner, self.kind


class SubPairList:
    """The terms of rod pairs that need no centre test and of those that do
    (two lists, one kernel call per step)."""

    def __init__(self):
        self.key = None                      # (neighbor build, nall) it was built for
        self.plain = TermList()
        self.tested = TermList()

    def compute(self, pair, eflag=False):
        """Add the forces and torques of this step's terms (each rod's row
        to the tier its and the others' drift since the build needs), and
        with ``eflag`` (newton on) their energy and virial to pair.out."""
        fn, args = self._call(pair, eflag)
        fn(*args)

    def preload(self, pair):
        """Build the list for the setup's neighbor list and load the step's
        kernels, before the loop (jit.preload)."""
        preload(*self._call(pair))
        if pair.sim.force.newton_pair:
            preload(*self._call(pair, True))

    def _call(self, pair, eflag=False):
        """The step's kernel and its arguments (the list built if stale)."""
        sim = pair.sim
        atom, nb = sim.atom, sim.neighbor
        nall = atom.nall
        if self.key != (nb.ncalls, nall):
            self.build(pair, nall)
        nrod = nall if sim.force.newton_pair else atom.nlocal
        if len(self.coeffs[0]) == 1:
            fn = kernel.compute_uniform_energy if eflag else kernel.compute_uniform
        else:
            fn = kernel.compute_typed_energy if eflag else kernel.compute_typed
        dnum, dfirst, _, _, sx, sy = pair._subparticles(nall)
        return fn, (atom.x, atom.f, atom.torque, atom.line, self.dl, atom.avec.theta, nall,
                    nrod, dnum, dfirst, sx, sy, self.sfx, self.sfy, nb.xhold,
                    nb.thetahold, atom.radius, atom.nlocal, nb.drift_one,
                    nb.skin_seg / kernel.TIERS, self.tier, *self.plain.arrays(),
                    *self.tested.arrays(), self.rod, *self.coeffs, pair.out)

    def build(self, pair, nall):
        """Both lists, from the rods where they were at the neighbor build
        (at_neighbor_build): the tiers count each rod's drift from there
        (rod_tiers), and a run read from a restart builds the list its
        writer had (the entries' order, and so the sums, follow from the
        positions it is built from), wherever the build falls."""
        with at_neighbor_build(pair.sim):
            self._build(pair, nall)

    def _build(self, pair, nall):
        atom, nb = pair.sim.atom, pair.sim.neighbor
        n = atom.nlocal
        sub = pair._subparticles(nall)
        dnum, dfirst = sub[:2]
        self.coeffs = self.coefficient_slots(pair, nall)
        typed = len(self.coeffs[0]) > 1
        shape = kernel.geometry(atom.x, atom.line, atom.avec.length, atom.avec.theta, nall,
                                *sub)
        ok = False
        while not ok:                 # until both lists fit
            self.plain.reset(n, typed)
            self.tested.reset(n, typed)
            nent = kernel.build(atom.x, atom.line, atom.avec.length, atom.type, n,
                                nb.neigh, nb.firstneigh, nb.numneigh, pair.cut,
                                pair.cutsub, nb.skin_seg, dnum, dfirst, sub[4], sub[5],
                                *shape, *self.plain.arrays(), *self.tested.arrays())
            ok = self.plain.fits(nent[0], typed) & self.tested.fits(nent[1], typed)
        nsub = int(dnum.sum())
        self.rod = np.repeat(np.arange(nall), dnum).astype(np.int64)
        self.sfx = np.zeros(nsub)
        self.sfy = np.zeros(nsub)
        self.tier = np.zeros(n, np.int64)       # per owned rod, each step
        self.dl = kernel.scaled_offsets(atom.line, atom.avec.length, nall, dnum, dfirst)
        self.key = (nb.ncalls, nall)

    @staticmethod
    def coefficient_slots(pair, nall):
        """(csq, term1, term2, centsq) per slot of ``kind``, or one slot when
        every pair that can occur on this rank has the same values (one type,
        say): then no entry stores a slot and the kernel reads none."""
        atom = pair.sim.atom
        slots = kernel.coefficient_slots(pair.cutsq, pair.cutsubsq, pair.epsilon,
                                         pair.sigma)
        nt1 = pair.cutsq.shape[0]
        types = np.flatnonzero(np.bincount(atom.type[:nall], minlength=nt1))
        pairs = (types[:, None] * nt1 + types[None, :]).ravel()
        if np.any(atom.line[:nall] < 0):
            pairs = np.concatenate([pairs, nt1 * nt1 + pairs])
        values = np.stack([v[pairs] for v in slots])
        if len(pairs) and np.all(values == values[:, :1]):
            s = int(pairs[0])
            return tuple(v[s:s + 1] for v in slots)
        return slots
