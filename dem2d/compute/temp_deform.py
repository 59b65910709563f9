"""``compute ID group temp/deform`` — temperature after removing the streaming
velocity of the deforming box (LAMMPS's compute temp/deform, 2D).

The bias is the affine velocity field of the box, u(r) = h_ratelo + h_rate .
lamda(r) in fractional coordinates (``Domain.streaming_velocity``), set by
``fix deform``; the temperature and the kinetic-energy tensor are those of
v - u, with the dof of ``compute temp``.  Used as the temperature of compute
pressure, stress/atom or thermo (``thermo_modify temp ID``), this is the
kinetic part of a sheared system's stress without the flow.
"""

import numpy as np

from ..errors import DemError
from ..registry import register
from .temp import ComputeTemp


@register("compute", "temp/deform")
class ComputeTempDeform(ComputeTemp):
    def __init__(self, sim, cid, group, args):
        if args:
            raise DemError("Illegal compute temp/deform command: takes no arguments")
        super().__init__(sim, cid, group, args)

    def init(self):
        deform = self.sim.modify.fixes_by_style("deform")
        if not deform:
            self.sim.warning("Using compute temp/deform with no fix deform defined")
        elif any(f.remap != "v" for f in deform):
            self.sim.warning("Using compute temp/deform with inconsistent fix deform "
                             "remap option")

    def velocity_bias(self):
        """Streaming velocity at the owned rods' centres (nlocal, 2)."""
        atom = self.sim.atom
        return self.sim.domain.streaming_velocity(atom.x[:atom.nlocal])

    def _thermal(self):
        atom = self.sim.atom
        n = atom.nlocal
        sel = self.local_mask()
        return (atom.v[:n] - self.velocity_bias())[sel], atom.rmass[:n][sel]

    def scalar(self):
        self.refresh_dof()
        v, m = self._thermal()
        local = float(np.sum(m * np.einsum("ij,ij->i", v, v)))
        return self.sim.world.allreduce(local) * self.tfactor

    def vector(self):
        """Kinetic energy tensor of the thermal velocities, xx yy zz xy xz yz."""
        v, m = self._thermal()
        local = np.array([np.sum(m * v[:, 0] ** 2), np.sum(m * v[:, 1] ** 2), 0.0,
                          np.sum(m * v[:, 0] * v[:, 1]), 0.0, 0.0])
        total = np.zeros(6)
        self.sim.world.Allreduce(local, total)
        return total * self.sim.mvv2e
