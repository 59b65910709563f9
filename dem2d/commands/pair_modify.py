"""``pair_modify keyword value ...`` — passed to the pair style (LAMMPS's Pair::modify_params).

Styles that take options implement ``modify_params(args)`` (consuming one
keyword and its value from the Args cursor); any other style refuses them.
"""

from ..args import Args
from ..errors import DemError
from ..registry import register


@register("command", "pair_modify")
def pair_modify(sim, args):
    pair = sim.force.pair
    if pair is None:
        raise DemError("Pair_modify command before pair_style is defined")
    a = Args(args, "pair_modify")
    if not a.more():
        raise a.error("missing keyword")
    if not hasattr(pair, "modify_params"):
        raise DemError(f"pair_modify {a.peek()} is not supported by pair style "
                       f"{sim.force.pair_style}")
    while a.more():
        pair.modify_params(a)
