"""``fix ID group nve`` — velocity-Verlet of centres only (LAMMPS's fix nve).

Works on any particle, line or point: x and v are integrated with the
particle's mass; a rod's angle and angular velocity are left alone (LAMMPS
scripts use it for their point particles, and nve/line for the rods).
"""

from ..errors import DemError
from ..jit import preload, register_warmup
from ..kernels import integrate
from ..modify import Fix
from ..registry import register


@register("fix", "nve")
class FixNVE(Fix):
    hooks = ("initial_integrate", "final_integrate")
    time_integrate = True
    local_hooks = True

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        if args:
            raise DemError("Illegal fix nve command: takes no arguments")

    def init(self):
        sim = self.sim
        self.dtv = sim.update.dt
        self.dtf = 0.5 * sim.update.dt * sim.ftm2v

    def initial_integrate(self):
        integrate.nve_initial(*self._initial_args())

    def final_integrate(self):
        integrate.nve_final(*self._final_args())

    def preload(self):
        preload(integrate.nve_initial, self._initial_args())
        preload(integrate.nve_final, self._final_args())

    def _initial_args(self):
        atom = self.sim.atom
        return (atom.x, atom.v, atom.f, atom.rmass, atom.mask, self.groupbit, atom.nlocal,
                self.dtv, self.dtf)

    def _final_args(self):
        atom = self.sim.atom
        return (atom.v, atom.f, atom.rmass, atom.mask, self.groupbit, atom.nlocal,
                self.dtf)


register_warmup("fix 2 all nve\n", pair="lj")
