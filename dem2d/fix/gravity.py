"""``fix ID group gravity magnitude vector x y z`` — uniform gravity (LAMMPS semantics).

F = m g ĝ on every rod of the group, ĝ the normalised (x, y) direction
(z must be 0 in 2d).  ``magnitude`` [force/mass = acceleration] may be an
equal-style variable ``v_name``, evaluated every step.  As in LAMMPS, the
gravitational energy is not part of ``pe``; the fix's scalar (``f_ID``) is
-sum m g ĝ.x (unwrapped positions), LAMMPS's egrav.
"""

import numpy as np

from ..args import number
from ..errors import DemError
from ..jit import register_warmup
from ..kernels import body_forces
from ..modify import Fix
from ..registry import register


@register("fix", "gravity")
class FixGravity(Fix):
    hooks = ("post_force",)

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        if len(args) < 2:
            raise DemError("Illegal fix gravity command: expected magnitude style ...")
        self.var = args[0][2:] if args[0].startswith("v_") else None
        self.magnitude = 0.0 if self.var else number(args[0], "magnitude", "fix gravity")
        style = args[1]
        if style in ("chute", "spherical"):
            raise DemError(f"Fix gravity {style} is not supported in dem2d "
                           "(use vector x y 0)")
        if style != "vector" or len(args) != 5:
            raise DemError("Illegal fix gravity command: expected "
                           "magnitude vector x y z")
        vec = np.array([number(w, "vector component", "fix gravity") for w in args[2:5]])
        if vec[2] != 0.0:
            raise DemError("Gravity must point in the xy plane for 2d models")
        norm = float(np.hypot(vec[0], vec[1]))
        if norm == 0.0:
            raise DemError("Illegal fix gravity command: zero direction vector")
        self.direction = vec[:2] / norm
        # a constant magnitude: the acceleration as two floats, once (the
        # per-step call is then the kernel alone)
        self.const = None if self.var else self._acc()

    def _acc(self):
        g = self.sim.variable.compute_equal(self.var) if self.var else self.magnitude
        return float(g * self.direction[0]), float(g * self.direction[1])

    def setup(self):
        self.post_force()

    def post_force(self):
        atom = self.sim.atom
        ax, ay = self.const or self._acc()
        body_forces.gravity(atom.f, atom.rmass, atom.mask, self.groupbit, atom.nlocal,
                            ax, ay)

    def scalar(self):
        sim = self.sim
        atom = sim.atom
        n = atom.nlocal
        sel = (atom.mask[:n] & self.groupbit) != 0
        x = sim.domain.unmap(atom.x[:n][sel], atom.image[:n][sel])
        local = -float(np.sum(atom.rmass[:n][sel] * (x @ np.array(self._acc()))))
        return float(sim.world.allreduce(local))


register_warmup("fix 3 all gravity 1.0 vector 0 -1 0\n")
