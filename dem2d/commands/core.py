"""Script commands that configure the simulation, each a thin call into its owner.

Registered by LAMMPS keyword; the input reader looks them up by name.
"""

from . import units as _units
from .args import integer, number
from .change_box import change_box
from .create_box import create_box
from .dump import dump_command, dump_modify, undump
from .errors import DemError
from .read_data import read_data
from .region import region_command
from .restart import read_restart, restart_command, write_restart_command
from .write_data import write_data
from .create_lines import create_lines
from .create_polygons import create_polygons
from .balance import balance_command
from .registry import register
from .update import run_command
from .velocity import velocity_command


def _exactly(args, n, name):
    if len(args) != n:
        raise DemError(f"Illegal {name} command: expected {n} argument(s)")


def _units_cmd(sim, args):
    _exactly(args, 1, "units")
    if sim.domain.box_exist:
        raise DemError("Units command after simulation box is defined")
    _units.set_units(sim, args[0])


def _dimension(sim, args):
    _exactly(args, 1, "dimension")
    if sim.domain.box_exist:
        raise DemError("Dimension command after simulation box is defined")
    if args[0] != "2":
        raise DemError("dem2d is a 2d code: use 'dimension 2'")
    sim.dimension = 2


def _atom_style(sim, args):
    if not args:
        raise DemError("Illegal atom_style command")
    if sim.domain.box_exist:
        raise DemError("Atom_style command after simulation box is defined")
    sim.atom.set_style(args[0])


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


def _pair_coeff(sim, args):
    sim.require_box("Pair_coeff")
    if sim.force.pair is None:
        raise DemError("Pair_coeff command without a pair style")
    sim.force.pair_coeff(args)


def _fix(sim, args):
    sim.modify.add_fix(args)


def _unfix(sim, args):
    _exactly(args, 1, "unfix")
    sim.modify.delete_fix(args[0])


def _compute(sim, args):
    sim.modify.add_compute(args)


def _uncompute(sim, args):
    _exactly(args, 1, "uncompute")
    sim.modify.delete_compute(args[0])


def _info(sim, args):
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


def _thermo_style(sim, args):
    sim.require_box("Thermo_style")       # LAMMPS refuses it before the box too
    sim.output.thermo.set_style(args)


def _timer(sim, args):
    """``timer`` levels are accepted; dem2d always keeps the section timings."""
    for word in args:
        if word not in ("off", "loop", "normal", "full", "sync", "nosync"):
            raise DemError(f"Illegal timer keyword {word} (timeout is not supported)")


TABLE = {
    "units": _units_cmd,
    "dimension": _dimension,
    "atom_style": _atom_style,
    "atom_modify": _atom_modify,
    "boundary": lambda sim, a: sim.domain.set_boundary(a),
    "region": region_command,
    "create_box": create_box,
    "read_data": read_data,
    "group": lambda sim, a: sim.group.command(a),
    "velocity": velocity_command,
    "timestep": lambda sim, a: sim.update.set_timestep(a),
    "reset_timestep": lambda sim, a: sim.update.reset_timestep(a),
    "neighbor": lambda sim, a: sim.neighbor.set(a),
    "neigh_modify": lambda sim, a: sim.neighbor.modify_params(a),
    "comm_modify": lambda sim, a: sim.comm.modify_params(a),
    "processors": lambda sim, a: sim.comm.set_processors(a),
    "newton": lambda sim, a: sim.force.set_newton(a),
    "pair_style": lambda sim, a: sim.force.set_pair_style(a),
    "pair_coeff": _pair_coeff,
    "fix": _fix,
    "unfix": _unfix,
    "compute": _compute,
    "uncompute": _uncompute,
    "thermo": lambda sim, a: sim.output.set_thermo_every(a),
    "thermo_style": _thermo_style,
    "thermo_modify": lambda sim, a: sim.output.thermo.modify(a),
    "dump": dump_command,
    "dump_modify": dump_modify,
    "undump": undump,
    "run": run_command,
    "info": _info,
    "timer": _timer,
    "change_box": change_box,
    "write_restart": write_restart_command,
    "restart": restart_command,
    "read_restart": read_restart,
    "write_data": write_data,
    "create_lines": create_lines,
    "create_polygons": create_polygons,
    "balance": balance_command,
}

for _name, _fn in TABLE.items():
    register("command", _name)(_fn)
