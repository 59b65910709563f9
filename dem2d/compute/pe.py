"""``compute ID group pe [pair] [fix]`` — potential energy (extensive, global)."""

from ..errors import DemError
from ..modify import Compute
from ..registry import register


@register("compute", "pe")
class ComputePE(Compute):
    scalar_flag = True
    extensive = True
    needs_energy = True

    def __init__(self, sim, cid, group, args):
        super().__init__(sim, cid, group, args)
        if group != "all":
            raise DemError("Compute pe must use group all")
        for word in args:
            if word not in ("pair", "fix"):
                raise DemError(f"Illegal compute pe keyword {word}")
        self.pair = not args or "pair" in args
        self.fix = not args or "fix" in args

    def scalar(self):
        sim = self.sim
        update = sim.update
        if update.eflag_step != update.ntimestep:
            raise DemError("Energy was not tallied on needed timestep "
                           f"{update.ntimestep}")
        local = 0.0
        if self.pair and sim.force.pair is not None:
            local += sim.force.pair.eng_vdwl
        if self.fix:
            for fix in sim.modify.fixes.values():
                local += fix.energy_global()
        return sim.world.allreduce(local)
