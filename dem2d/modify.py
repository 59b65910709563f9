"""Fixes and computes (LAMMPS's Modify), with per-hook fix lists.

A fix lists the hooks it implements in ``hooks``; ``Modify.init`` builds one
list per hook so the step loop only calls fixes that asked.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from .errors import DemError
from .registry import lookup

if TYPE_CHECKING:
    from .simulation import Simulation

HOOKS = ("initial_integrate", "post_integrate", "pre_exchange", "pre_neighbor",
         "pre_force", "post_force", "final_integrate", "end_of_step",
         "setup_pre_exchange", "setup_pre_neighbor")


class Fix:
    """Base for fixes: ``hooks`` lists the step hooks a fix implements; every
    other capability is a method here with a do-nothing default."""

    style = ""
    hooks = ()
    time_integrate = False
    extensive = False
    extvector = None                # vector extensive, if it differs from the scalar
    extlist = None                  # per-element extensive flags (LAMMPS's extlist)
    per_atom = False    # per-rod state carried through Atom.extra (Modify registers it)
    # its final_integrate / end_of_step touch this rank's rods only: no
    # message, no output, no error (a finite-force check may be deferred past it)
    local_hooks = False

    def __init__(self, sim: Simulation, fid: str, group: str, args: Sequence[str]):
        self.sim = sim
        self.id = fid
        self.group = group
        self.groupbit = sim.group.bitmask(group)
        self.args = args

    def init(self) -> None:
        pass

    def setup(self) -> None:
        """Called at the end of run setup (forces known), e.g. enforce2d."""

    def preload(self) -> None:
        """Load the kernels the step hooks call and setup did not (jit.preload)."""

    def release(self) -> None:
        """Undo what the fix set outside itself; Modify calls it on unfix or replacement."""

    def energy_global(self) -> float:
        """This fix's contribution to ``compute pe ... fix`` (LAMMPS's fix_modify energy)."""
        return 0.0

    def extract(self, name: str) -> Any:
        """A named quantity other styles may ask for (LAMMPS's Fix::extract), or
        None.  ``"max_length"``: longest rod the fix will insert (fix pour)."""
        return None

    def lost_atoms_hint(self) -> str:
        """Why rods may have been lost, for the 'Lost atoms' error (or "")."""
        return ""

    def scalar(self) -> float:
        raise DemError(f"Fix {self.id} does not compute a scalar")

    def dof_remove(self, groupbit: int) -> int:
        """Degrees of freedom this fix removes from a temperature of the group
        with mask ``groupbit`` (LAMMPS's Fix::dof; collective)."""
        return 0

    def vector(self) -> list[float]:
        raise DemError(f"Fix {self.id} does not compute a vector")

    # ---- restart files (dem2d/restart/__init__.py describes the protocol)
    def write_restart_state(self) -> dict | None:
        """Global state for a restart file (LAMMPS's Fix::write_restart), or None."""
        return None

    def read_restart_state(self, state: dict) -> None:
        """Take back ``write_restart_state()``'s value (idempotent)."""

    def pack_restart(self) -> dict | None:
        """Per-rod records with a ``tag`` column for a restart file, or None:
        the fix's ``pack_exchange`` rows are written instead."""
        return None

    def unpack_restart(self, data: dict) -> None:
        """Replace the per-rod state by ``pack_restart()`` records read back."""


class Compute:
    """Base for computes: flags say what the compute gives (LAMMPS's names)."""

    style = ""
    scalar_flag = vector_flag = peratom_flag = local_flag = False
    tempflag = pressflag = False    # a temperature / pressure compute
    pressatomflag = False           # needs the pair's per-rod virial (vflag_atom)
    extra_dof = None                # compute_modify extra/dof (None: the dimension)
    dynamic_dof = False             # compute_modify dynamic/dof
    extensive = False
    extvector = None                # vector extensive, if it differs from the scalar
    extlist = None                  # per-element extensive flags (LAMMPS's extlist)
    extra_dof = None                # compute_modify extra/dof (None: the dimension)
    dynamic_dof = False             # compute_modify dynamic/dof

    def __init__(self, sim: Simulation, cid: str, group: str, args: Sequence[str]):
        self.sim = sim
        self.id = cid
        self.group = group
        self.groupbit = sim.group.bitmask(group)
        self.args = args

    def init(self) -> None:
        pass

    def scalar(self) -> float:
        raise DemError(f"Compute {self.id} does not compute a scalar")

    def vector(self) -> np.ndarray:
        raise DemError(f"Compute {self.id} does not compute a vector")

    def peratom(self) -> np.ndarray:
        raise DemError(f"Compute {self.id} does not compute per-atom values")

    def velocity_bias(self) -> np.ndarray | None:
        """Streaming velocity removed before thermal quantities (temp/deform), or None."""
        return None

    def local_mask(self) -> np.ndarray:
        atom = self.sim.atom
        return (atom.mask[: atom.nlocal] & self.groupbit) != 0


class Modify:
    def __init__(self, sim: Simulation):
        self.sim = sim
        self.fixes: dict[str, Fix] = {}
        self.computes: dict[str, Compute] = {}
        self.lists = {h: [] for h in HOOKS}

    # ---- fixes --------------------------------------------------------------
    def add_fix(self, args: Sequence[str]) -> None:
        if len(args) < 3:
            raise DemError("Illegal fix command: expected ID group style")
        fid, group, style = args[:3]
        self.sim.require_box(f"Fix {style}")
        self.sim.group.find(group)
        old = self.fixes.get(fid)
        if old is not None and old.style != style:
            raise DemError("Replacing a fix, but new style != old style")
        cls = lookup("fix", style)
        fix = cls(self.sim, fid, group, args[3:])
        if old is not None and old.group != group:
            self.sim.warning("Replacing a fix, but new group != old group")
        self.install_fix(fix)
        pending = getattr(self.sim, "restart_pending", None)
        if pending is not None:         # state from read_restart, as LAMMPS
            pending.restore_fix(fix)

    def install_fix(self, fix: Fix) -> Fix:
        """Register a built fix (a user's or a style's internal one) under its ID.

        A fix it replaces is released first and keeps its place in the order, as
        LAMMPS; per-rod state of ``per_atom`` fixes joins ``atom.extra`` here."""
        old = self.fixes.get(fix.id)
        if old is not None:
            self._release(old)
        self.fixes[fix.id] = fix
        if fix.per_atom:
            self.sim.atom.extra.append(fix)
        return fix

    def delete_fix(self, fid: str) -> None:
        if fid not in self.fixes:
            raise DemError(f"Could not find fix ID {fid} to delete")
        self._release(self.fixes.pop(fid))

    def _release(self, fix: Fix) -> None:
        fix.release()
        extra = self.sim.atom.extra
        extra[:] = [f for f in extra if f is not fix]

    def fixes_by_style(self, style: str) -> list[Fix]:
        """The fixes of one style, in order (as LAMMPS's get_fix_by_style)."""
        return [f for f in self.fixes.values() if f.style == style]

    def get_fix(self, fid: str) -> Fix:
        if fid not in self.fixes:
            raise DemError(f"Could not find fix ID {fid}")
        return self.fixes[fid]

    # ---- computes -----------------------------------------------------------
    def add_compute(self, args: Sequence[str]) -> None:
        if len(args) < 3:
            raise DemError("Illegal compute command: expected ID group style")
        cid, group, style = args[:3]
        if cid in self.computes:
            raise DemError(f"Reuse of compute ID {cid}")
        self.sim.group.find(group)
        cls = lookup("compute", style)
        comp = cls(self.sim, cid, group, args[3:])
        self.computes[cid] = comp

    def delete_compute(self, cid: str) -> None:
        if cid not in self.computes:
            raise DemError(f"Could not find compute ID {cid} to delete")
        comp = self.computes.pop(cid)
        if hasattr(comp, "release"):    # e.g. per-rod state in atom.extra
            comp.release()

    def get_compute(self, cid: str) -> Compute:
        if cid not in self.computes:
            raise DemError(f"Could not find compute ID {cid}")
        return self.computes[cid]

    # ---- run-time --------------------------------------------------------------
    def init(self) -> None:
        self.lists = {h: [f for f in self.fixes.values() if h in f.hooks]
                      for h in HOOKS}
        for fix in self.fixes.values():
            fix.init()
        for comp in self.computes.values():
            comp.init()

    def setup(self) -> None:
        for fix in self.fixes.values():
            fix.setup()

    def preload(self) -> None:
        for fix in self.fixes.values():
            fix.preload()

    def call(self, hook: str) -> None:
        for fix in self.lists[hook]:
            getattr(fix, hook)()

    def has(self, hook: str) -> bool:
        return bool(self.lists[hook])

    def extra_dof(self, groupbit: int) -> int:
        """Degrees of freedom removed by fixes (LAMMPS's Modify::net_dof)."""
        return sum(fix.dof_remove(groupbit) for fix in self.fixes.values())
