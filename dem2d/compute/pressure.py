"""``compute ID all pressure temp-ID`` — pressure from kinetic term and pair virial.

2D: P = (N_dof k T + W_xx + W_yy) / (2 A), A = box area; the virial is
sum over pairs of (r_i - r_j) . F_ij with centres r (LAMMPS's f dot r).
"""

import numpy as np

from ..errors import DemError
from ..modify import Compute
from ..registry import register


@register("compute", "pressure")
class ComputePressure(Compute):
    scalar_flag = vector_flag = True
    pressflag = True
    needs_energy = True

    def __init__(self, sim, cid, group, args):
        super().__init__(sim, cid, group, args)
        if group != "all":
            raise DemError("Compute pressure must use group all")
        if not args:
            raise DemError("Illegal compute pressure command: needs a temperature "
                           "compute ID or NULL")
        self.temp_id = None if args[0] == "NULL" else args[0]
        for word in args[1:]:
            if word not in ("ke", "pair", "virial"):
                raise DemError(f"Illegal compute pressure keyword {word}")

    def _virial(self):
        sim = self.sim
        if sim.update.eflag_step != sim.update.ntimestep:
            raise DemError("Virial was not tallied on needed timestep "
                           f"{sim.update.ntimestep}")
        local = np.zeros(3)
        if sim.force.pair is not None:
            local += sim.force.pair.virial
        total = np.zeros(3)
        sim.world.Allreduce(local, total)
        return total

    def scalar(self):
        sim = self.sim
        w = self._virial()
        kin = 0.0
        if self.temp_id is not None:
            temp = sim.modify.get_compute(self.temp_id)
            t = temp.scalar()
            kin = temp.dof * sim.boltz * t
        return (kin + w[0] + w[1]) / (2.0 * sim.domain.volume) * sim.nktv2p

    def vector(self):
        sim = self.sim
        w = self._virial()
        ke = np.zeros(6)
        if self.temp_id is not None:
            ke = sim.modify.get_compute(self.temp_id).vector()
        p = np.array([ke[0] + w[0], ke[1] + w[1], 0.0, ke[3] + w[2], 0.0, 0.0])
        return p / sim.domain.volume * sim.nktv2p
