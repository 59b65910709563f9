"""``compute ID group erotate/asphere`` — rotational kinetic energy of rods.

E = sum 1/2 I w^2 with I = m l^2 / 12 (extensive); point particles carry none.
"""

import numpy as np

from ..errors import DemError
from ..modify import Compute
from ..registry import register


@register("compute", "erotate/asphere")
class ComputeERotateAsphere(Compute):
    scalar_flag = True
    extensive = True

    def __init__(self, sim, cid, group, args):
        super().__init__(sim, cid, group, args)
        if args:
            raise DemError("Illegal compute erotate/asphere command")

    def scalar(self):
        atom = self.sim.atom
        n = atom.nlocal
        length = atom.avec.property("length", n)
        sel = self.local_mask() & (atom.line[:n] >= 0)
        inertia = atom.rmass[:n][sel] * length[sel] ** 2 / 12.0
        local = float(np.sum(inertia * atom.omega[:n][sel] ** 2))
        return 0.5 * self.sim.mvv2e * self.sim.world.allreduce(local)
