"""``compute ID group temp`` — translational temperature (LAMMPS dof rules, 2D)."""

import numpy as np

from ..errors import DemError
from ..modify import Compute
from ..registry import register


@register("compute", "temp")
class ComputeTemp(Compute):
    scalar_flag = vector_flag = True
    tempflag = True
    extvector = True            # the KE tensor is extensive (thermo normalises it)

    def __init__(self, sim, cid, group, args):
        super().__init__(sim, cid, group, args)
        if args:
            raise DemError("Illegal compute temp command: takes no arguments")

    def dof_compute(self):
        """dof = dim N - extra/dof (compute_modify; the dimension by default) - fix dof."""
        sim = self.sim
        natoms = self.natoms_temp = sim.group.count(self.group)
        dim = sim.dimension
        extra = self.extra_used = dim if self.extra_dof is None else self.extra_dof
        self.fix_dof = sim.modify.extra_dof(self.groupbit)
        self.dof = dim * natoms - extra - self.fix_dof
        self.tfactor = (sim.mvv2e / (self.dof * sim.boltz)) if self.dof > 0 else 0.0

    def init(self):
        self.dof_compute()

    def refresh_dof(self):
        """Recount the group each time with ``dynamic/dof yes``, else once a run (LAMMPS)."""
        if self.dynamic_dof or getattr(self, "dof", None) is None:
            self.dof_compute()

    def scalar(self):
        self.refresh_dof()
        if self.dof < 0 and self.natoms_temp > 0:   # e.g. rods of rigid bodies (LAMMPS)
            dim = self.sim.dimension
            raise DemError(
                f"Temperature compute degrees of freedom < 0 (compute {self.id}: "
                f"{dim} x {self.natoms_temp} rods - {self.extra_used:g} extra - "
                f"{self.fix_dof} removed by fixes = {self.dof:g}; LAMMPS stops here too: a rigid body of M rods "
                "removes 3M - 3; give thermo a temperature of a group with free rods "
                "(thermo_modify temp) or a thermo_style without temp and ke)")
        atom = self.sim.atom
        n = atom.nlocal
        sel = self.local_mask()
        v = atom.v[:n][sel]
        local = float(np.sum(atom.rmass[:n][sel] * np.einsum("ij,ij->i", v, v)))
        return self.sim.world.allreduce(local) * self.tfactor

    def vector(self):
        """Kinetic energy tensor xx yy zz xy xz yz [energy]."""
        atom = self.sim.atom
        n = atom.nlocal
        sel = self.local_mask()
        v = atom.v[:n][sel]
        m = atom.rmass[:n][sel]
        local = np.array([np.sum(m * v[:, 0] ** 2), np.sum(m * v[:, 1] ** 2), 0.0,
                          np.sum(m * v[:, 0] * v[:, 1]), 0.0, 0.0])
        total = np.zeros(6)
        self.sim.world.Allreduce(local, total)
        return total * self.sim.mvv2e
