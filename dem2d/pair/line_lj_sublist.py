"""The sub-particle pair list of pair line/lj: its buffers, built once per
neighbor build, and the step that evaluates it (kernels/line_lj_sublist.py)."""

import numpy as np

from ..kernels import line_lj as rodpair
from ..kernels import line_lj_sublist as kernel


class SubPairList:
    def __init__(self):
        self.key = None                      # (neighbor build, nall) it was built for
        self.partner = np.zeros(1024, np.uint32)
        self.kind = np.zeros(1024, np.int32)

    def compute(self, pair):
        """Add the forces and torques of this step's terms (the list's tiers
        the drift since the build needs, then the residual rod pairs)."""
        sim = pair.sim
        atom, nb = sim.atom, sim.neighbor
        nall = atom.nall
        if self.key != (nb.ncalls, nall):
            self.build(pair, nall)
        sub = pair._subparticles(nall)
        nrod = nall if sim.force.newton_pair else atom.nlocal
        fn = kernel.compute_uniform if len(self.coeffs[0]) == 1 else kernel.compute_typed
        fn(atom.x, atom.f, atom.torque, atom.line, atom.avec.length, atom.avec.theta,
           nall, nrod, *sub, self.sfx, self.sfy, self.start, self.tier_end,
           kernel.tier_needed(nb.drift, nb.skin_seg), self.partner, self.kind,
           *self.coeffs)
        if self.nres:
            rodpair.compute(atom.x, atom.f, atom.torque, atom.line, atom.avec.length,
                            atom.avec.theta, atom.type, atom.nlocal, nall, self.resid,
                            self.resid_first, self.resid_num, sim.force.newton_pair,
                            pair.cutsq, pair.cutsubsq, pair.epsilon, pair.sigma, False,
                            pair.out, *sub, np.zeros(self.nres), self.no_skip, pair.vatom)

    def build(self, pair, nall):
        """The list of this neighbor build (grown until it fits) and the
        residual rod pairs that need the centre test."""
        sim = pair.sim
        atom, nb = sim.atom, sim.neighbor
        n = atom.nlocal
        sub = pair._subparticles(nall)
        dnum, dfirst = sub[0], sub[1]
        nown = int(dfirst[n - 1] + dnum[n - 1]) if n else 0
        self.coeffs = self.coefficient_slots(pair, nall)
        nkind = 1 if len(self.coeffs[0]) == 1 else len(self.partner)
        if len(self.kind) != nkind:
            self.kind = np.zeros(nkind, np.int32)    # length 1: no slot per entry
        self.start = np.zeros(nown + 1, np.int64)
        self.tier_end = np.zeros((nown, kernel.TIERS), np.int64)
        self.resid = np.zeros(max(nb.nneigh, 1), np.int64)
        self.resid_first = np.zeros(n, np.int64)
        self.resid_num = np.zeros(n, np.int64)
        while True:
            nent, self.nres = kernel.build(
                atom.x, atom.line, atom.avec.length, atom.avec.theta, atom.type, n, nall,
                nb.neigh, nb.firstneigh, nb.numneigh, pair.cut, pair.cutsub, nb.skin_seg,
                *sub, self.start, self.tier_end, self.partner, self.kind, self.resid,
                self.resid_first, self.resid_num)
            if nent <= len(self.partner):
                break
            self.partner = np.zeros(int(nent * 1.2) + 1024, np.uint32)
            if len(self.kind) > 1:
                self.kind = np.zeros(len(self.partner), np.int32)
        self.sfx = np.zeros(len(sub[4]))
        self.sfy = np.zeros(len(sub[4]))
        self.no_skip = np.full_like(pair.cutsub, np.inf)
        self.key = (nb.ncalls, nall)

    @staticmethod
    def coefficient_slots(pair, nall):
        """(csq, term1, term2) per slot of ``kind``, or one slot when every
        pair that can occur on this rank has the same values (one type, say):
        then no entry stores a slot and the kernel reads none."""
        atom = pair.sim.atom
        csq, term1, term2 = kernel.coefficient_slots(pair.cutsq, pair.cutsubsq,
                                                     pair.epsilon, pair.sigma)
        nt1 = pair.cutsq.shape[0]
        types = np.flatnonzero(np.bincount(atom.type[:nall], minlength=nt1))
        pairs = (types[:, None] * nt1 + types[None, :]).ravel()
        if np.any(atom.line[:nall] < 0):
            pairs = np.concatenate([pairs, nt1 * nt1 + pairs])
        values = np.stack([csq[pairs], term1[pairs], term2[pairs]])
        if len(pairs) and np.all(values == values[:, :1]):
            s = int(pairs[0])
            return csq[s:s + 1], term1[s:s + 1], term2[s:s + 1]
        return csq, term1, term2
