"""Dump styles and the dump, dump_modify and undump commands."""

from ..args import integer
from ..errors import DemError
from ..registry import lookup, register


@register("command", "dump")
def dump_command(sim, args):
    if len(args) < 5:
        raise DemError("Illegal dump command: expected ID group style N file ...")
    did, group, style = args[:3]
    if did in sim.output.dumps:
        raise DemError(f"Reuse of dump ID {did}")
    sim.group.find(group)
    every = integer(args[3], "frequency", "dump", lo=1)
    cls = lookup("dump", style)
    sim.output.dumps[did] = cls(sim, did, group, every, args[4], args[5:])


@register("command", "dump_modify")
def dump_modify(sim, args):
    if len(args) < 3:
        raise DemError("Illegal dump_modify command")
    dump = sim.output.dumps.get(args[0])
    if dump is None:
        raise DemError(f"Could not find dump_modify ID {args[0]}")
    dump.modify(args[1:])


@register("command", "undump")
def undump(sim, args):
    if len(args) != 1:
        raise DemError("Illegal undump command")
    dump = sim.output.dumps.pop(args[0], None)
    if dump is None:
        raise DemError(f"Could not find undump ID {args[0]}")
    dump.close()
