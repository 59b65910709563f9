"""``compute ID group ke`` — translational kinetic energy (extensive)."""

import numpy as np

from ..errors import DemError
from ..modify import Compute
from ..registry import register


@register("compute", "ke")
class ComputeKE(Compute):
    scalar_flag = True
    extensive = True

    def __init__(self, sim, cid, group, args):
        super().__init__(sim, cid, group, args)
        if args:
            raise DemError("Illegal compute ke command: takes no arguments")

    def scalar(self):
        atom = self.sim.atom
        n = atom.nlocal
        sel = self.local_mask()
        v = atom.v[:n][sel]
        local = float(np.sum(atom.rmass[:n][sel] * np.einsum("ij,ij->i", v, v)))
        return 0.5 * self.sim.mvv2e * self.sim.world.allreduce(local)
