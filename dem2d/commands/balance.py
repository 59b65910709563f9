"""Load balance: the ``balance`` command and ``fix balance`` (LAMMPS syntax).

Both move the cuts between subdomains of the Px x Py grid (``Comm.splits``,
fractions of the box along each dimension; lamda fractions for a triclinic
box) and then migrate the rods to their new owners.  The load is the number of
owned rods.

* ``x uniform`` / ``y uniform`` / ``x f1 .. f_{Px-1}`` / ``y ...``: set cuts.
* ``shift dimstr Niter stopthresh``: for each dimension named in dimstr in
  order, each cut is bisected (at most Niter times) towards the position where
  the number of rods below it is the even share, until the slab counts along
  that dimension have max/avg <= stopthresh.
* ``thresh`` (first argument): nothing happens unless the current imbalance
  factor (max over ranks of owned rods / average) exceeds it.
"""

import numpy as np
from mpi4py import MPI

from ..args import integer, number
from ..errors import DemError
from ..modify import Fix
from ..registry import register


def parse_styles(sim, args, what, allow_set=True):
    """The style part of a balance command line: a list of operations."""
    ops = []
    i = 0
    grid = sim.comm.procgrid
    while i < len(args):
        word = args[i]
        if word in ("x", "y") and allow_set:
            d = "xy".index(word)
            if i + 1 < len(args) and args[i + 1] == "uniform":
                ops.append(("set", d, None))
                i += 2
                continue
            n = grid[d] - 1
            vals = [number(w, f"{word} fraction", what) for w in args[i + 1:i + 1 + n]]
            if len(vals) != n:
                raise DemError(f"Illegal {what} command: {word} needs uniform or "
                               f"{n} fractions")
            split = np.array([0.0] + vals + [1.0])
            if np.any(np.diff(split) <= 0):
                raise DemError(f"Illegal {what} command: {word} fractions must "
                               "increase strictly between 0 and 1")
            ops.append(("set", d, split))
            i += 1 + n
        elif word == "z":
            raise DemError("Cannot balance in z dimension for 2d simulation")
        elif word == "shift":
            if i + 3 >= len(args):
                raise DemError(f"Illegal {what} command: shift dimstr Niter stopthresh")
            dimstr = args[i + 1]
            if not dimstr or any(c not in "xy" for c in dimstr) or \
                    len(set(dimstr)) != len(dimstr):
                if "z" in dimstr:
                    raise DemError("Cannot balance in z dimension for 2d simulation")
                raise DemError(f"Illegal {what} shift dimension string {dimstr}")
            niter = integer(args[i + 2], "shift Niter", what)
            stop = number(args[i + 3], "shift stopthresh", what)
            if niter <= 0:
                raise DemError(f"Illegal {what} command: Niter must be > 0")
            if stop < 1.0:
                raise DemError(f"Illegal {what} command: stopthresh must be >= 1.0")
            ops.append(("shift", ["xy".index(c) for c in dimstr], (niter, stop)))
            i += 4
        elif word in ("rcb", "out", "weight"):
            raise DemError(f"{what} {word} is not supported by dem2d (use shift)")
        else:
            raise DemError(f"Illegal {what} keyword {word}")
    if not ops:
        raise DemError(f"Illegal {what} command: no balance style")
    return ops


class Balancer:
    def __init__(self, sim):
        self.sim = sim
        self.niter = 0
        self.migrated = 0

    def imbalance(self):
        """(max owned rods over ranks, imbalance factor max/avg)."""
        sim = self.sim
        n = sim.atom.nlocal
        nmax = sim.world.allreduce(n, op=MPI.MAX)
        total = sim.world.allreduce(n)
        if total == 0:
            return nmax, 1.0
        return nmax, nmax / (total / sim.nprocs)

    def fractions(self, d):
        """Sorted fractional positions of the owned centres along d (in [0, 1])."""
        sim = self.sim
        dom = sim.domain
        n = sim.atom.nlocal
        x = sim.atom.x[:n]
        if dom.triclinic:
            f = dom.x2lamda(x)[:, d]
        else:
            f = (x[:, d] - dom.boxlo[d]) / dom.prd[d]
        return np.sort(np.clip(f, 0.0, 1.0))

    def shift(self, dims, niter, stop, splits):
        """Bisect the cuts of each dimension in ``dims`` towards even slab counts."""
        sim = self.sim
        total = sim.world.allreduce(sim.atom.nlocal)
        self.niter = 0
        if total == 0:
            return
        for d in dims:
            p = sim.comm.procgrid[d]
            if p == 1:
                continue
            f = self.fractions(d)
            target = total * np.arange(1, p) / p
            lo, hi = np.zeros(p - 1), np.ones(p - 1)
            split = splits[d].copy()
            for it in range(niter + 1):
                below = np.searchsorted(f, split[1:-1], side="left").astype(np.int64)
                sim.world.Allreduce(MPI.IN_PLACE, below, op=MPI.SUM)
                slab = np.diff(np.concatenate([[0], below, [total]]))
                if slab.max() / (total / p) <= stop or it == niter:
                    break
                self.niter += 1
                short = below < target
                lo = np.where(short, split[1:-1], lo)
                hi = np.where(short, hi, split[1:-1])
                split[1:-1] = 0.5 * (lo + hi)
            # keep every slab open (equal targets can bisect to one point)
            minw = 1e-6
            for k in range(1, p):
                split[k] = max(split[k], split[k - 1] + minw)
            for k in range(p - 1, 0, -1):
                split[k] = min(split[k], split[k + 1] - minw)
            splits[d] = split

    def apply(self, ops, thresh):
        """Run the operations if the imbalance exceeds thresh; migrate rods.
        Returns (imbalance before, after, max before, max after, balanced?)."""
        sim = self.sim
        comm = sim.comm
        sim.domain.pbc()
        max0, imb0 = self.imbalance()
        self.niter = 0
        if imb0 <= thresh:
            return imb0, imb0, max0, max0, False
        splits = [s.copy() for s in comm.splits]
        for kind, a, b in ops:
            if kind == "set":
                splits[a] = comm.uniform_split(a) if b is None else b
            else:
                self.shift(a, b[0], b[1], splits)
        comm.set_splits(splits)
        self.migrated = comm.migrate()
        max1, imb1 = self.imbalance()
        return imb0, imb1, max0, max1, True


def _format_cuts(split):
    return " ".join(f"{v:.6g}" for v in split)


@register("command", "balance")
def balance_command(sim, args):
    """``balance thresh style args ...``"""
    sim.require_box("Balance")
    if sim.atom.avec is None:
        raise DemError("Balance command before atom style is defined")
    if not args:
        raise DemError("Illegal balance command")
    thresh = number(args[0], "thresh", "balance")
    if thresh < 1.0:
        raise DemError("Illegal balance command: thresh must be >= 1.0")
    ops = parse_styles(sim, args[1:], "balance")
    t0 = MPI.Wtime()
    bal = Balancer(sim)
    imb0, imb1, max0, max1, done = bal.apply(ops, thresh)
    sim.atom.count_global()
    dt = MPI.Wtime() - t0
    comm = sim.comm
    sim.message("Balancing ...")
    if not done:
        sim.message(f"  imbalance factor {imb0:.6g} <= thresh {thresh:g}: "
                    "sub-domains unchanged")
    sim.message(f"  rebalancing time: {dt:.3f} seconds")
    sim.message(f"  iteration count = {bal.niter}")
    sim.message(f"  initial/final maximal load/proc = {max0} {max1}")
    sim.message(f"  initial/final imbalance factor  = {imb0:.6g} {imb1:.6g}")
    sim.message(f"  x cuts: {_format_cuts(comm.splits[0])}")
    sim.message(f"  y cuts: {_format_cuts(comm.splits[1])}")


@register("fix", "balance")
class FixBalance(Fix):
    """``fix ID group balance Nfreq thresh shift dimstr Niter stopthresh``.

    Rebalances at run setup and every Nfreq steps (forcing a reneighbor on
    those steps), before the rods are exchanged.  f_ID = imbalance factor after
    the last rebalance; f_ID[1] max rods per rank, f_ID[2] iterations,
    f_ID[3] imbalance factor before the last rebalance."""

    hooks = ("setup_pre_exchange", "pre_exchange", "end_of_step")

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        if len(args) < 3:
            raise DemError("Illegal fix balance command: Nfreq thresh style args")
        self.nfreq = integer(args[0], "Nfreq", "fix balance")
        if self.nfreq < 0:
            raise DemError("Illegal fix balance command: Nfreq must be >= 0")
        self.thresh = number(args[1], "thresh", "fix balance")
        if self.thresh < 1.0:
            raise DemError("Illegal fix balance command: thresh must be >= 1.0")
        self.ops = parse_styles(sim, args[2:], "fix balance", allow_set=False)
        self.balancer = Balancer(sim)
        self.last = (1.0, 1.0, 0, 0)
        self.nbalance = 0
        self.nmigrated = 0      # rods moved to another rank by rebalancing

    def _rebalance(self):
        imb0, imb1, max0, max1, done = self.balancer.apply(self.ops, self.thresh)
        self.last = (imb0, imb1, max1, self.balancer.niter)
        self.nbalance += int(done)
        if done:
            self.nmigrated += self.balancer.migrated

    def setup_pre_exchange(self):
        self._rebalance()

    def pre_exchange(self):
        if self.nfreq and self.sim.update.ntimestep % self.nfreq == 0:
            self._rebalance()

    def end_of_step(self):
        if self.nfreq and (self.sim.update.ntimestep + 1) % self.nfreq == 0:
            self.sim.neighbor.force_next = True

    def scalar(self):
        return float(self.last[1])

    def vector(self):
        return [float(self.last[2]), float(self.last[3]), float(self.last[0])]
