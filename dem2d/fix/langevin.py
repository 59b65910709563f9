"""``fix ID group langevin T_start T_stop damp seed [angmom factor|no] [zero yes|no]
[scale type ratio]`` — Langevin thermostat (LAMMPS semantics, applied in post_force).

Drag -m/damp v plus a uniform random force of LAMMPS's variance
24 kB T m / (damp dt) (uniform in +-1/2 times its square root), T ramped
linearly from T_start to T_stop over the run; ``angmom factor`` also
thermostats the rotation, torque -factor/damp I w + random (I = m l^2/12).
``zero yes`` removes the net random force of the group each step.
``scale type ratio`` makes the damping time damp*ratio for that type.
Random numbers are a hash of (seed, rod id, step): results do not depend on
the number of ranks.  LAMMPS's own random streams are not reproduced.
"""

import numpy as np

from ..args import integer, number
from ..errors import DemError
from ..jit import register_warmup
from ..kernels import langevin as kernel
from ..modify import Fix
from ..registry import register


@register("fix", "langevin")
class FixLangevin(Fix):
    hooks = ("post_force",)

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        if len(args) < 4:
            raise DemError("Illegal fix langevin command: expected T_start T_stop "
                           "damp seed")
        self.t_start = number(args[0], "T_start", "fix langevin")
        self.t_stop = number(args[1], "T_stop", "fix langevin")
        self.t_period = number(args[2], "damp", "fix langevin")
        self.seed = integer(args[3], "seed", "fix langevin")
        if self.t_period <= 0 or self.seed <= 0 or min(self.t_start, self.t_stop) < 0:
            raise DemError("Illegal fix langevin command: damp and seed must be > 0, "
                           "temperatures >= 0")
        self.angmom = False
        self.ascale = 0.0
        self.zero = False
        self.ratio = np.ones(sim.atom.ntypes + 1)
        i = 4
        while i < len(args):
            key = args[i]
            val = args[i + 1] if i + 1 < len(args) else None
            if val is None:
                raise DemError(f"Illegal fix langevin {key}: missing value")
            if key == "angmom":
                if val != "no":
                    self.ascale = number(val, "angmom factor", "fix langevin")
                    if self.ascale <= 0:
                        raise DemError("Illegal fix langevin angmom factor: must be > 0")
                    self.angmom = True
                i += 2
            elif key == "zero":
                if val not in ("yes", "no"):
                    raise DemError("Illegal fix langevin zero value")
                self.zero = val == "yes"
                i += 2
            elif key == "scale":
                if i + 2 >= len(args):
                    raise DemError("Illegal fix langevin scale: needs type and ratio")
                t = integer(val, "scale type", "fix langevin")
                if not 1 <= t <= sim.atom.ntypes:
                    raise DemError("Illegal fix langevin scale type")
                self.ratio[t] = number(args[i + 2], "scale ratio", "fix langevin")
                if self.ratio[t] <= 0:
                    raise DemError("Illegal fix langevin scale ratio: must be > 0")
                i += 3
            elif key in ("omega", "tally", "gjf"):
                raise DemError(f"Fix langevin {key} is not supported by dem2d")
            else:
                raise DemError(f"Illegal fix langevin keyword {key}")
        self.fran = np.zeros((0, 2))

    def init(self):
        sim = self.sim
        self.count = sim.group.count(self.group)
        if self.angmom:
            n = sim.atom.nlocal
            sel = (sim.atom.mask[:n] & self.groupbit) != 0
            if sim.world.allreduce(int(np.any(sim.atom.line[:n][sel] < 0))):
                raise DemError("Fix langevin angmom requires line particles")

    def temperature(self):
        up = self.sim.update
        delta = up.ntimestep - up.beginstep
        if delta != 0:
            delta /= max(up.endstep - up.beginstep, 1)
        return self.t_start + delta * (self.t_stop - self.t_start)

    def setup(self):
        self.post_force()

    def post_force(self):
        sim = self.sim
        atom = sim.atom
        n = atom.nlocal
        if len(self.fran) < n:
            self.fran = np.zeros((atom.nmax, 2))
        tsqrt = float(np.sqrt(self.temperature()))
        sx, sy = kernel.apply(atom.v, atom.omega, atom.f, atom.torque, atom.rmass,
                              atom.line, atom.avec.length, atom.tag, atom.type,
                              atom.mask, np.int64(self.groupbit), n, self.ratio,
                              tsqrt, float(self.t_period), float(sim.update.dt),
                              float(sim.boltz), float(sim.mvv2e), float(sim.ftm2v),
                              np.int64(self.seed), np.int64(sim.update.ntimestep),
                              bool(self.angmom), float(self.ascale), self.fran)
        if self.zero and self.count:
            total = np.zeros(2)
            sim.world.Allreduce(np.array([sx, sy]), total)
            sel = np.flatnonzero(atom.mask[:n] & self.groupbit)
            atom.f[sel] -= total / self.count


register_warmup("fix 5 all langevin 1.0 1.0 1.0 5 angmom 1.0 zero yes\n")
