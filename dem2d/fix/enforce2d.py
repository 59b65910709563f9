"""``fix ID group enforce2d`` — accepted for LAMMPS scripts; dem2d is 2D by construction."""

from ..errors import DemError
from ..modify import Fix
from ..registry import register


@register("fix", "enforce2d")
class FixEnforce2D(Fix):
    """Our state is 2D by construction (no z, only omega_z); like LAMMPS's fix it
    zeroes the out-of-plane parts, which here do not exist, so it only checks."""

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        if args:
            raise DemError("Illegal fix enforce2d command: takes no arguments")
        if sim.dimension != 2:
            raise DemError("Cannot use fix enforce2d with 3d simulation")
