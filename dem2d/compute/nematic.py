"""``compute ID group nematic`` (dem2d extension) — 2D nematic order of rods.

Global vector [S, phi]: Q = <exp(2 i theta)> over the group's rods (point
particles are skipped), S = |Q| in [0, 1] and the director angle
phi = arg(Q) / 2 in (-pi/2, pi/2].  Use as c_ID[1], c_ID[2] in thermo.
"""

import math

import numpy as np

from ..errors import DemError
from ..modify import Compute
from ..registry import register


@register("compute", "nematic")
class ComputeNematic(Compute):
    vector_flag = True
    size_vector = 2

    def __init__(self, sim, cid, group, args):
        super().__init__(sim, cid, group, args)
        if args:
            raise DemError("Illegal compute nematic command: takes no arguments")

    def vector(self):
        atom = self.sim.atom
        n = atom.nlocal
        sel = self.local_mask() & (atom.line[:n] >= 0)
        th = atom.avec.property("theta", n)[sel]
        local = np.array([np.cos(2 * th).sum(), np.sin(2 * th).sum(), float(len(th))])
        total = np.zeros(3)
        self.sim.world.Allreduce(local, total)
        if total[2] == 0:
            return np.zeros(2)
        c, s = total[0] / total[2], total[1] / total[2]
        phi = 0.5 * math.atan2(s, c)
        if phi <= -0.5 * math.pi:
            phi += math.pi
        return np.array([math.hypot(c, s), phi])
