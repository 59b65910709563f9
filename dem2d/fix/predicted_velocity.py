"""Predicted end-of-step velocities for granular damping (``dissipation predicted``).

Velocity Verlet computes forces at x_(n+1) while rods carry v_(n+1/2) =
v_n + dt/2 a_n: a damping force built from it lags half a step, which makes
damped contacts first order in dt.  The end-of-step velocity is predicted
as v_pred = v_n + dt a_n = 2 v_(n+1/2) - v_n (error dt^2/2 da/dt, as the
second kick's), for v and omega alike, whatever integrator (nve/line, rigid)
made v_(n+1/2).  This fix keeps v_n, the velocity at the end of the last
step (taken at setup and at end_of_step), for each owned rod; the increment
v_(n+1/2) - v_n is sent to the ghosts (no periodic shift: it is a
difference).  Rods inserted during a run have no v_n yet (NaN) and use their
current velocity.

Shared by the line/gran pair styles and fix wall/gran (``install(sim,
user)``/``uninstall(sim, user)``, user = the style object: the fix is
removed with its last user).
The stored v_n travels with migrating rods (``Atom.extra``); restarts need
none of it, because v_n at the end of a run is the velocity the restart
holds, and setup takes it again.
"""

import numpy as np

from ..modify import Fix


class FixPredictedVelocity(Fix):
    ID = "PREDICTED_VELOCITY"
    hooks = ("end_of_step",)
    per_atom = True

    def __init__(self, sim):
        super().__init__(sim, self.ID, "all", [])
        self.style = "predicted/velocity"
        self.users = set()
        self.vprev = np.full((0, 3), np.nan)
        self.key = None
        self.grow_arrays(sim.atom.nmax)

    @classmethod
    def install(cls, sim, user):
        fix = sim.modify.fixes.get(cls.ID)
        if not isinstance(fix, cls):
            fix = sim.modify.install_fix(cls(sim))
        fix.users.add(user)
        return fix

    @classmethod
    def uninstall(cls, sim, user):
        fix = sim.modify.fixes.get(cls.ID)
        if isinstance(fix, cls):
            fix.users.discard(user)
            if not fix.users:
                sim.modify.delete_fix(cls.ID)

    def _capture(self):
        atom = self.sim.atom
        n = atom.nlocal
        self.vprev[:n, :2] = atom.v[:n]
        self.vprev[:n, 2] = atom.omega[:n]
        self.key = None

    def setup(self):
        self._capture()

    def end_of_step(self):
        self._capture()

    def velocities(self):
        """(v_pred (nall, 2), omega_pred (nall,)) for this step's forces
        (computed once per step, for every user)."""
        sim = self.sim
        atom = sim.atom
        key = (sim.update.ntimestep, atom.nlocal, atom.nall)
        if key != self.key:
            n, nall = atom.nlocal, atom.nall
            dv = np.zeros((nall, 3))
            dv[:n, :2] = atom.v[:n] - self.vprev[:n, :2]
            dv[:n, 2] = atom.omega[:n] - self.vprev[:n, 2]
            dv[:n][np.isnan(dv[:n])] = 0.0
            sim.comm.forward_comm_array(dv)     # collective: every rank
            self.vpred = atom.v[:nall] + dv[:, :2]
            self.wpred = atom.omega[:nall] + dv[:, 2]
            self.key = key
        return self.vpred, self.wpred

    # ---- Atom.extra protocol ---------------------------------------------------
    def grow_arrays(self, nmax):
        old = len(self.vprev)
        if nmax > old:
            new = np.full((nmax, 3), np.nan)
            new[:old] = self.vprev
            self.vprev = new

    def copy_arrays(self, src):
        k = len(src)
        self.vprev[:k] = self.vprev[src]
        self.vprev[k:] = np.nan
        self.key = None

    def pack_exchange(self, idx):
        return self.vprev[idx].copy()

    def unpack_exchange(self, first, buf):
        n = len(buf)
        if n:
            self.grow_arrays(first + n)
            self.vprev[first:first + n] = buf[:, :3]
        self.key = None
        return 3

    def pack_restart(self):
        """Nothing to save: setup takes v_n from the restored velocities."""
        return dict(tag=np.zeros(0, np.int64))

    def unpack_restart(self, data):
        pass
