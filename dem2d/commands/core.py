"""Script commands that configure the simulation, each a thin call into its owner.

Registered by LAMMPS keyword; the input reader looks them up by name.
"""

from .. import units as _units
from ..args import integer, number
from ..errors import DemError
from ..registry import register


def _exactly(args, n, name):
    if len(args) != n:
        raise DemError(f"Illegal {name} command: expected {n} argument(s)")


@register("command", "units")
def _units_cmd(sim, args):
    _exactly(args, 1, "units")
    if sim.domain.box_exist:
        raise DemError("Units command after simulation box is defined")
    _units.set_units(sim, args[0])


@register("command", "dimension")
def _dimension(sim, args):
    _exactly(args, 1, "dimension")
    if sim.domain.box_exist:
        raise DemError("Dimension command after simulation box is defined")
    if args[0] != "2":
        raise DemError("dem2d is a 2d code: use 'dimension 2'")
    sim.dimension = 2


@register("command", "atom_style")
def _atom_style(sim, args):
    if not args:
        raise DemError("Illegal atom_style command")
    if sim.domain.box_exist:
        raise DemError("Atom_style command after simulation box is defined")
    sim.atom.set_style(args[0])


@register("command", "atom_modify")
def _atom_modify(sim, args):
    """``atom_modify sort Nfreq binsize`` (map and first are accepted, no effect)."""
    if not args:
        raise DemError("Illegal atom_modify command")
    i = 0
    while i < len(args):
        key = args[i]
        if key == "sort":
            if i + 2 >= len(args):
                raise DemError("Illegal atom_modify sort command: needs Nfreq binsize")
            sim.atom.sortfreq = integer(args[i + 1], "sort Nfreq", "atom_modify")
            sim.atom.sortbin = number(args[i + 2], "sort binsize", "atom_modify")
            if sim.atom.sortfreq < 0 or sim.atom.sortbin < 0:
                raise DemError("Illegal atom_modify sort values: must be >= 0")
            i += 3
        elif key in ("map", "first", "id"):
            if i + 1 >= len(args):
                raise DemError(f"Illegal atom_modify {key} command")
            i += 2
        else:
            raise DemError(f"Illegal atom_modify keyword {key}")


@register("command", "pair_coeff")
def _pair_coeff(sim, args):
    sim.require_box("Pair_coeff")
    if sim.force.pair is None:
        raise DemError("Pair_coeff command without a pair style")
    sim.force.pair_coeff(args)


@register("command", "fix")
def _fix(sim, args):
    sim.modify.add_fix(args)


@register("command", "unfix")
def _unfix(sim, args):
    _exactly(args, 1, "unfix")
    sim.modify.delete_fix(args[0])


@register("command", "compute")
def _compute(sim, args):
    sim.modify.add_compute(args)


@register("command", "uncompute")
def _uncompute(sim, args):
    _exactly(args, 1, "uncompute")
    sim.modify.delete_compute(args[0])


@register("command", "info")
def _info(sim, args):
    if args == ["styles"]:
        return _info_styles(sim)
    if args:
        raise DemError(f"info {' '.join(args)} is not supported by dem2d "
                       "(use 'info' or 'info styles')")
    atom = sim.atom
    sim.message("Info-Info-Info-Info-Info-Info-Info-Info-Info-Info-Info")
    sim.message(f"Units = {sim.units}, dimension = {sim.dimension}, "
                f"atom style = {atom.style}")
    if sim.domain.box_exist:
        dom = sim.domain
        sim.message(f"Box = ({dom.boxlo[0]:g} {dom.boxlo[1]:g}) to "
                    f"({dom.boxhi[0]:g} {dom.boxhi[1]:g}), boundary "
                    f"{dom.boundary_string()}, {atom.count_global()} atoms, "
                    f"{atom.ntypes} types")
    sim.message(f"Pair style = {sim.force.pair_style}")
    sim.message("Fixes = " + ", ".join(f"{f.id} {f.style}" for f in
                                        sim.modify.fixes.values()))
    sim.message("Computes = " + ", ".join(f"{c.id} {c.style}" for c in
                                           sim.modify.computes.values()))
    sim.message("Info-Info-Info-Info-Info-Info-Info-Info-Info-Info-Info")


@register("command", "thermo_style")
def _thermo_style(sim, args):
    sim.require_box("Thermo_style")       # LAMMPS refuses it before the box too
    sim.output.thermo.set_style(args)
def _info_styles(sim):
    """Every registered style and command, by kind, as LAMMPS's ``info styles``."""
    from ..registry import known
    sim.message("Info-Info-Info-Info-Info-Info-Info-Info-Info-Info-Info")
    titles = (("Atom styles", ["line"]), ("Pair styles", known("pair")),
              ("Fix styles", known("fix")), ("Compute styles", known("compute")),
              ("Dump styles", known("dump")), ("Command styles", known("command")))
    for title, names in titles:     # LAMMPS's layout: cells of 16, 32... in 80
        sim.message(f"\n{title}:\n")
        row = ""
        for name in names:
            cell = name.ljust(16 * (len(name) // 16 + 1))
            if row and len(row) + len(cell) > 80:
                sim.message(row)
                row = ""
            row += cell
        if row:
            sim.message(row)
    sim.message("Info-Info-Info-Info-Info-Info-Info-Info-Info-Info-Info")


@register("command", "timer")
def _timer(sim, args):
    """``timer`` levels are accepted; dem2d always keeps the section timings."""
    for word in args:
        if word not in ("off", "loop", "normal", "full", "sync", "nosync"):
            raise DemError(f"Illegal timer keyword {word} (timeout is not supported)")


@register("command", "boundary")
def _boundary(sim, args):
    sim.domain.set_boundary(args)


@register("command", "group")
def _group(sim, args):
    sim.group.command(args)


@register("command", "timestep")
def _timestep(sim, args):
    sim.update.set_timestep(args)


@register("command", "reset_timestep")
def _reset_timestep(sim, args):
    sim.update.reset_timestep(args)


@register("command", "neighbor")
def _neighbor(sim, args):
    sim.neighbor.set(args)


@register("command", "neigh_modify")
def _neigh_modify(sim, args):
    sim.neighbor.modify_params(args)


@register("command", "comm_modify")
def _comm_modify(sim, args):
    sim.comm.modify_params(args)


@register("command", "processors")
def _processors(sim, args):
    sim.comm.set_processors(args)


@register("command", "newton")
def _newton(sim, args):
    sim.force.set_newton(args)


@register("command", "pair_style")
def _pair_style(sim, args):
    sim.force.set_pair_style(args)


@register("command", "thermo")
def _thermo(sim, args):
    sim.output.set_thermo_every(args)


@register("command", "thermo_modify")
def _thermo_modify(sim, args):
    sim.output.thermo.modify(args)
