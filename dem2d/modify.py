"""Fixes and computes (LAMMPS's Modify), with per-hook fix lists.

A fix lists the hooks it implements in ``hooks``; ``Modify.init`` builds one
list per hook so the step loop only calls fixes that asked.
"""

from .errors import DemError
from .registry import lookup

HOOKS = ("initial_integrate", "post_integrate", "pre_exchange", "pre_force",
         "post_force", "final_integrate", "end_of_step", "setup_pre_exchange")


class Fix:
    hooks = ()
    time_integrate = False
    per_atom = False    # per-rod state carried through Atom.extra (Modify registers it)

    def __init__(self, sim, fid, group, args):
        self.sim = sim
        self.id = fid
        self.group = group
        self.groupbit = sim.group.bitmask(group)
        self.args = args

    def init(self):
        pass

    def setup(self):
        """Called at the end of run setup (forces known), e.g. enforce2d."""

    def release(self):
        """Undo what the fix set outside itself; Modify calls it on unfix or replacement."""

    def energy_global(self):
        """This fix's contribution to ``compute pe ... fix`` (LAMMPS's fix_modify energy)."""
        return 0.0

    def scalar(self):
        raise DemError(f"Fix {self.id} does not compute a scalar")

    def vector(self):
        raise DemError(f"Fix {self.id} does not compute a vector")


class Compute:
    scalar_flag = vector_flag = peratom_flag = False
    extensive = False

    def __init__(self, sim, cid, group, args):
        self.sim = sim
        self.id = cid
        self.group = group
        self.groupbit = sim.group.bitmask(group)
        self.args = args

    def init(self):
        pass

    def scalar(self):
        raise DemError(f"Compute {self.id} does not compute a scalar")

    def vector(self):
        raise DemError(f"Compute {self.id} does not compute a vector")

    def peratom(self):
        raise DemError(f"Compute {self.id} does not compute per-atom values")

    def local_mask(self):
        atom = self.sim.atom
        return (atom.mask[: atom.nlocal] & self.groupbit) != 0


class Modify:
    def __init__(self, sim):
        self.sim = sim
        self.fixes = {}
        self.computes = {}
        self.lists = {h: [] for h in HOOKS}

    # ---- fixes --------------------------------------------------------------
    def add_fix(self, args):
        if len(args) < 3:
            raise DemError("Illegal fix command: expected ID group style")
        fid, group, style = args[:3]
        self.sim.require_box("Fix")
        self.sim.group.find(group)
        old = self.fixes.get(fid)
        if old is not None and old.style != style:
            raise DemError("Replacing a fix, but new style != old style")
        cls = lookup("fix", style)
        fix = cls(self.sim, fid, group, args[3:])
        fix.style = style
        if old is not None and old.group != group:
            self.sim.warning("Replacing a fix, but new group != old group")
        self.install_fix(fix)
        pending = getattr(self.sim, "restart_pending", None)
        if pending is not None:         # state from read_restart, as LAMMPS
            pending.restore_fix(fix)

    def install_fix(self, fix):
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

    def delete_fix(self, fid):
        if fid not in self.fixes:
            raise DemError(f"Could not find fix ID {fid} to delete")
        self._release(self.fixes.pop(fid))

    def _release(self, fix):
        fix.release()
        extra = self.sim.atom.extra
        extra[:] = [f for f in extra if f is not fix]

    def get_fix(self, fid):
        if fid not in self.fixes:
            raise DemError(f"Could not find fix ID {fid}")
        return self.fixes[fid]

    # ---- computes -----------------------------------------------------------
    def add_compute(self, args):
        if len(args) < 3:
            raise DemError("Illegal compute command: expected ID group style")
        cid, group, style = args[:3]
        self.sim.require_box("Compute")
        if cid in self.computes:
            raise DemError(f"Reuse of compute ID {cid}")
        self.sim.group.find(group)
        cls = lookup("compute", style)
        comp = cls(self.sim, cid, group, args[3:])
        comp.style = style
        self.computes[cid] = comp

    def delete_compute(self, cid):
        if cid not in self.computes:
            raise DemError(f"Could not find compute ID {cid} to delete")
        del self.computes[cid]

    def get_compute(self, cid):
        if cid not in self.computes:
            raise DemError(f"Could not find compute ID {cid}")
        return self.computes[cid]

    # ---- run-time --------------------------------------------------------------
    def init(self):
        self.lists = {h: [f for f in self.fixes.values() if h in f.hooks]
                      for h in HOOKS}
        for fix in self.fixes.values():
            fix.init()
        for comp in self.computes.values():
            comp.init()

    def setup(self):
        for fix in self.fixes.values():
            fix.setup()

    def call(self, hook):
        for fix in self.lists[hook]:
            getattr(fix, hook)()

    def has(self, hook):
        return bool(self.lists[hook])

    def extra_dof(self, groupbit):
        """Degrees of freedom removed by fixes (none of ours remove any yet)."""
        return 0
