"""``write_dump group style file args... [modify dump_modify-args...]`` — one frame now.

As LAMMPS: a temporary dump of the style is made, given the ``modify``
words as ``dump_modify`` would, written once at the current step and closed.
"""

from ..errors import DemError
from ..registry import lookup, register


@register("command", "write_dump")
def write_dump(sim, args):
    sim.require_box("Write_dump")
    if len(args) < 3:
        raise DemError("Illegal write_dump command: expected group style file ...")
    group, style, filename = args[:3]
    sim.group.find(group)
    rest = args[3:]
    cut = rest.index("modify") if "modify" in rest else len(rest)
    dump = lookup("dump", style)(sim, "WRITE_DUMP", group, 1, filename, rest[:cut])
    try:
        if cut < len(rest):
            if cut + 1 == len(rest):
                raise DemError("Illegal write_dump command: modify needs keywords")
            dump.modify(rest[cut + 1:])
        dump.setup()
        dump.write()
    finally:
        dump.close()
