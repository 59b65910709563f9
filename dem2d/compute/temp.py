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
        self.warned_dof = False

    def dof_compute(self):
        """dof = dim N - extra/dof (compute_modify; the dimension by default) - fix dof."""
        sim = self.sim
        natoms = sim.group.count(self.group)
        dim = sim.dimension
        extra = dim if self.extra_dof is None else self.extra_dof
        self.dof = dim * natoms - extra - sim.modify.extra_dof(self.groupbit)
        self.negative_dof = self.dof < 0 and natoms > 0
        self.tfactor = (sim.mvv2e / (self.dof * sim.boltz)) if self.dof > 0 else 0.0

    def init(self):
        self.dof_compute()

    def refresh_dof(self):
        """Recount the group each time with ``dynamic/dof yes``, else once a run (LAMMPS)."""
        if self.dynamic_dof or getattr(self, "dof", None) is None:
            self.dof_compute()
        if self.negative_dof and not self.warned_dof:
            # LAMMPS stops here (bodies of 3+ lines: fix rigid removes 3M - 3 of
            # their 2M dof), so LAMMPS's own examples/ASPHERE/line cannot run;
            # dem2d says so once and reports 0, as for no dof
            self.sim.warning(f"Temperature compute {self.id} degrees of freedom < 0 "
                             f"({self.dof:g}): temperature reported as 0")
            self.warned_dof = True

    def scalar(self):
        self.refresh_dof()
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
