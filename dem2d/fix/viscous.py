"""``fix ID group viscous gamma [scale type ratio] [angular gamma_r]`` — viscous damping.

F = -gamma v [gamma: force/velocity = mass/time], as LAMMPS; ``scale`` multiplies
gamma by ``ratio`` for rods of ``type``.  LAMMPS's fix viscous does not damp
rotation; dem2d's extension ``angular gamma_r`` adds the torque
-gamma_r omega [gamma_r: torque/angular velocity = mass distance^2/time]
(scaled by the same type ratios).
"""

import numpy as np

from ..args import integer, number
from ..errors import DemError
from ..jit import register_warmup
from ..kernels import body_forces
from ..modify import Fix
from ..registry import register


@register("fix", "viscous")
class FixViscous(Fix):
    hooks = ("post_force",)

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        if not args:
            raise DemError("Illegal fix viscous command: expected gamma")
        self.gamma = number(args[0], "gamma", "fix viscous")
        self.gamma_r = 0.0
        self.ratio = np.ones(sim.atom.ntypes + 1)
        i = 1
        while i < len(args):
            key = args[i]
            if key == "scale" and i + 2 < len(args):
                t = integer(args[i + 1], "scale type", "fix viscous")
                if not 1 <= t <= sim.atom.ntypes:
                    raise DemError("Illegal fix viscous scale type")
                self.ratio[t] = number(args[i + 2], "scale ratio", "fix viscous")
                i += 3
            elif key == "angular" and i + 1 < len(args):
                self.gamma_r = number(args[i + 1], "angular gamma_r", "fix viscous")
                i += 2
            else:
                raise DemError(f"Illegal fix viscous keyword {key}")
        if self.gamma < 0 or self.gamma_r < 0:
            raise DemError("Illegal fix viscous command: gamma must be >= 0")

    def setup(self):
        self.post_force()

    def post_force(self):
        atom = self.sim.atom
        body_forces.viscous(atom.f, atom.torque, atom.v, atom.omega, atom.type,
                            atom.mask, np.int64(self.groupbit), atom.nlocal,
                            float(self.gamma), float(self.gamma_r), self.ratio)


register_warmup("fix 4 all viscous 0.1 angular 0.1\n")
