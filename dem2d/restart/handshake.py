"""Exact continuation after ``read_restart``: what the first run's setup
still has to give back (neighbor lists, forces, fix and pair state)."""


import numpy as np
from mpi4py import MPI

from .format import pair_signature


class RestartPending:
    """What the first run after read_restart still has to give back (see module doc)."""

    def __init__(self, sim, head, local, exact):
        self.sim = sim
        self.head = head
        self.exact = exact
        self.keep_forces = True
        self.tag = local["atoms/tag"].astype(np.int64)
        self.f = local["atoms/f"]
        self.torque = local["atoms/torque"]
        self.xhold = local.get("neighbor/xhold")
        self.thetahold = local.get("neighbor/thetahold")
        self.extras = local["extras"]
        self.fix_states = head["fix_states"]

    # ---- fixes defined after read_restart
    def restore_fix(self, fix):
        entry = self.fix_states.get(fix.id)
        if entry is None:
            return
        style, state = entry
        if style == fix.style:
            fix.read_restart_state(state)

    def _apply_extras(self, warn):
        sim = self.sim
        atom = sim.atom
        used = set()
        for fix in atom.extra:
            entry = self.extras.get(fix.id)
            if entry is None or entry[0] != fix.style:
                continue
            style, kind, data = entry
            used.add(fix.id)
            if kind == "records":
                fix.unpack_restart(data)
                continue
            # one row per rod, for fixes without pack_restart(): owned rods in order
            pos = atom.map_tags(data["tag"])
            keep = np.flatnonzero(pos >= 0)
            keep = keep[np.argsort(pos[keep], kind="stable")]
            if np.array_equal(pos[keep], np.arange(atom.nlocal)):
                fix.unpack_exchange(0, data["rows"][keep])
        if warn:
            for fid in self.extras:
                if fid not in used:
                    sim.warning(f"Restart file has per-atom state of fix {fid} "
                                f"({self.extras[fid][0]}) but no such fix is defined")

    def geometry_changed(self):
        """change_box moved the box or the rods: the written neighbor lists and
        forces no longer apply (fix and pair state still do)."""
        self.exact = False
        self.keep_forces = False

    def before_setup(self):
        """Give per-rod fix state to the fixes that carry it (before migration)."""
        self._apply_extras(warn=True)

    def same_force_field(self):
        sim = self.sim
        style, coeffs = pair_signature(sim)
        return (style == self.head["pair_style"] and coeffs == self.head["pair_coeffs"]
                and sim.update.dt == float(self.head["dt"])
                and sim.update.ntimestep == int(self.head["ntimestep"]))

    def setup_neighbors(self):
        """Rebuild ghosts and lists exactly as the writer had them; False if not possible."""
        sim = self.sim
        atom, nb, comm = sim.atom, sim.neighbor, sim.comm
        n = atom.nlocal
        nbh = self.head["neighbor"]
        ok = (self.exact and self.xhold is not None and bool(nbh.get("valid"))
              and self.same_force_field()
              and nbh.get("settings") == nb.restart_settings()
              and n == len(self.tag) and np.array_equal(atom.tag[:n], self.tag)
              and np.array_equal(sim.domain.boxlo, self.head["boxlo"])
              and np.array_equal(sim.domain.boxhi, self.head["boxhi"])
              and sim.domain.xy == float(self.head.get("xy", 0.0)))
        if not sim.world.allreduce(int(ok), op=MPI.MIN):
            return False
        x_now = atom.x[:n].copy()
        atom.x[:n] = self.xhold
        comm.borders()
        nb.build()
        atom.x[:n] = x_now
        comm.forward_comm()
        nb.restore_build(int(nbh["ago"]), int(nbh["lastcall"]), self.thetahold)
        return True

    def finish(self):
        """End of the first setup: forces, torques and fix state as written."""
        sim = self.sim
        sim.restart_pending = None
        if not self.same_force_field():
            return
        atom = sim.atom
        pos = atom.map_tags(self.tag)
        keep = (pos >= 0) & self.keep_forces
        atom.f[pos[keep]] = self.f[keep]
        atom.torque[pos[keep]] = self.torque[keep]
        self._apply_extras(warn=False)
        for fix in sim.modify.fixes.values():
            self.restore_fix(fix)
        pair = sim.force.pair
        if pair is not None and self.head["pair_state"] is not None:
            pair.read_restart_state(self.head["pair_state"])
