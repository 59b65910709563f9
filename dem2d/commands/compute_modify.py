"""``compute_modify ID extra/dof N | dynamic/dof yes|no ...`` (LAMMPS's Compute::modify_params).

``extra/dof`` is the number of degrees of freedom a
temperature compute removes beyond those of fixes (LAMMPS's default: the
dimension, so 2 in 2D); ``dynamic/dof`` recounts the
group's rods at every evaluation instead of once a run.
"""

from ..args import Args
from ..errors import DemError
from ..registry import register


@register("command", "compute_modify")
def compute_modify(sim, args):
    a = Args(args, "compute_modify")
    cid = a.word("compute ID")
    if cid.startswith("thermo_") and sim.domain.box_exist:
        sim.output.ensure_default_computes()    # LAMMPS has them from the start
    comp = sim.modify.computes.get(cid)
    if comp is None:
        raise DemError(f"Could not find compute_modify ID {cid}")
    if not a.more():
        raise a.error("missing keyword")
    while a.more():
        key = a.word("keyword")
        if key == "extra/dof":
            comp.extra_dof = a.number("extra/dof")
        elif key == "dynamic/dof":
            comp.dynamic_dof = a.yes_no("dynamic/dof")
        else:
            raise DemError(f"Compute {cid} {comp.style} does not support compute_modify "
                           f"{key} command")
    if hasattr(comp, "dof"):
        comp.dof_compute()
