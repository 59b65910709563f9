"""``create_box N region-ID`` and the box setup shared with read_data."""

from ..args import integer
from ..errors import DemError
from ..registry import register


def setup_box(sim, ntypes, lo, hi, zlo=-0.5, zhi=0.5):
    if sim.dimension != 2:
        raise DemError("dem2d needs 'dimension 2' before the box is created")
    if not sim.domain.periodicity[2]:
        raise DemError("Must use periodic z boundary for 2d simulations")
    if sim.atom.avec is None:
        sim.atom.set_style("line")
    sim.domain.set_box(lo, hi, zlo, zhi)
    sim.atom.ntypes = int(ntypes)
    sim.comm.set_proc_grid()


@register("command", "create_box")
def create_box(sim, args):
    if sim.domain.box_exist:
        raise DemError("Cannot create_box after simulation box is defined")
    if len(args) < 2:
        raise DemError("Illegal create_box command: expected N region-ID")
    ntypes = integer(args[0], "number of types", "create_box", lo=1)
    region = sim.domain.regions.get(args[1])
    if region is None:
        raise DemError(f"Create_box region {args[1]} does not exist")
    if region.style != "block" or region.interior is False:
        raise DemError("Create_box region must be a block with side in")
    lo, hi = region.lo, region.hi
    if any(abs(v) == float("inf") for v in (*lo, *hi)):
        raise DemError("Create_box region extent must be finite")
    sim.message(f"Created orthogonal box = ({lo[0]:g} {lo[1]:g} {region.zlo:g}) to "
                f"({hi[0]:g} {hi[1]:g} {region.zhi:g})")
    setup_box(sim, ntypes, lo, hi, region.zlo, region.zhi)
