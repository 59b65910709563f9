"""``fix ID group nve/line`` — velocity-Verlet for rods (LAMMPS semantics)."""

from ..errors import DemError
from ..jit import preload
from ..kernels import integrate
from ..modify import Fix
from ..registry import register


@register("fix", "nve/line")
class FixNVELine(Fix):
    hooks = ("initial_integrate", "final_integrate")
    time_integrate = True
    local_hooks = True

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        if args:
            raise DemError("Illegal fix nve/line command: takes no arguments")
        if sim.dimension != 2:
            raise DemError("Fix nve/line can only be used for 2d simulations")

    def init(self):
        sim = self.sim
        atom = sim.atom
        n = atom.nlocal
        bad = (atom.mask[:n] & self.groupbit != 0) & (atom.line[:n] < 0)
        if sim.world.allreduce(int(bad.any())):
            raise DemError("Fix nve/line requires line particles")
        self.dtv = sim.update.dt
        self.dtf = 0.5 * sim.update.dt * sim.ftm2v

    def initial_integrate(self):
        integrate.nve_line_initial(*self._initial_args())

    def final_integrate(self):
        integrate.nve_line_final(*self._final_args())

    def preload(self):
        preload(integrate.nve_line_initial, self._initial_args())
        preload(integrate.nve_line_final, self._final_args())

    def _initial_args(self):
        atom = self.sim.atom
        avec = atom.avec
        return (atom.x, atom.v, atom.omega, atom.f, atom.torque, atom.rmass, atom.line,
                avec.length, avec.theta, atom.mask, self.groupbit, atom.nlocal,
                self.dtv, self.dtf)

    def _final_args(self):
        atom = self.sim.atom
        return (atom.v, atom.omega, atom.f, atom.torque, atom.rmass, atom.line,
                atom.avec.length, atom.mask, self.groupbit, atom.nlocal, self.dtf)
