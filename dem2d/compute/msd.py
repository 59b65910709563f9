"""``compute ID group msd [com yes|no] [average yes|no]`` — mean-squared displacement.

A global vector of 4 (intensive, as LAMMPS): <dx²>, <dy²>, <dz²> (0 in 2D)
and their sum over the group, from each rod's unwrapped centre relative to
its reference: where it was when the compute was defined (``com yes``: both
relative to the group's centre of mass), or, with ``average yes``, the
running mean of its positions at every invocation including this one.

The reference positions travel with the rods (the ``atom.extra`` protocol:
grown, copied, migrated with them), so results do not depend on the ranks.
"""

import numpy as np

from ..args import Args
from ..modify import Compute
from ..registry import register


class ReferencePositions:
    """Per-rod (x, y) rows that follow the rods (LAMMPS's fix STORE/ATOM)."""

    def __init__(self, nmax):
        self.x = np.zeros((nmax, 2))

    def grow_arrays(self, nmax):
        if nmax > len(self.x):
            grown = np.zeros((nmax, 2))
            grown[:len(self.x)] = self.x
            self.x = grown

    def copy_arrays(self, src):
        self.x[:len(src)] = self.x[src]

    def pack_exchange(self, idx):
        return self.x[idx].copy()

    def unpack_exchange(self, first, buf):
        self.grow_arrays(first + len(buf))
        self.x[first:first + len(buf)] = buf[:, :2]
        return 2


@register("compute", "msd")
class ComputeMSD(Compute):
    vector_flag = True
    extvector = False

    def __init__(self, sim, cid, group, args):
        super().__init__(sim, cid, group, args)
        a = Args(args, "compute msd")
        self.com = self.average = False
        while a.more():
            key = a.choice("keyword", ("com", "average"))
            setattr(self, key, a.yes_no(key))
        atom = sim.atom
        self.store = ReferencePositions(atom.nmax)
        n = atom.nlocal
        sel = self.local_mask()
        self.store.x[:n] = np.where(sel[:, None], self.unwrapped() - self.centre(), 0.0)
        atom.extra.append(self.store)
        self.naverage = 0
        self.last = None            # (step, vector) of the last invocation

    def unwrapped(self):
        atom = self.sim.atom
        n = atom.nlocal
        return self.sim.domain.unmap(atom.x[:n, :2], atom.image[:n])

    def centre(self):
        """The group's centre of mass (unwrapped), or 0 without ``com yes``."""
        if not self.com:
            return np.zeros(2)
        atom = self.sim.atom
        n = atom.nlocal
        sel = self.local_mask()
        m = atom.rmass[:n][sel]
        local = np.append(m @ self.unwrapped()[sel], m.sum())
        total = np.zeros(3)
        self.sim.world.Allreduce(local, total)
        return total[:2] / total[2]

    def vector(self):
        """Once per step (the average moves on each invocation, as LAMMPS's
        invoked flag makes thermo, fixes and variables share one)."""
        step = self.sim.update.ntimestep
        if self.last is None or self.last[0] != step:
            self.last = (step, self.invoke())
        return self.last[1]

    def invoke(self):
        sel = self.local_mask()
        xu = (self.unwrapped() - self.centre())[sel]
        ref = self.store.x[:len(sel)]
        if self.average:
            self.naverage += 1
            ref[sel] = (ref[sel] * self.naverage + xu) * (1.0 / (self.naverage + 1))
        d = xu - ref[sel]
        local = np.array([np.sum(d[:, 0] ** 2), np.sum(d[:, 1] ** 2), 0.0])
        total = np.zeros(3)
        self.sim.world.Allreduce(local, total)
        count = self.sim.group.count(self.group)
        out = np.append(total, total[0] + total[1])
        return out / count if count else out

    def release(self):
        if self.store in self.sim.atom.extra:
            self.sim.atom.extra.remove(self.store)
