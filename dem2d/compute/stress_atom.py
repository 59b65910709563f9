"""``compute ID group stress/atom temp-ID|NULL [ke] [pair] [fix] [virial] ...``
— per-rod stress times area (LAMMPS's compute stress/atom, 2D).

Six columns xx yy zz xy xz yz in pressure*volume units (zz, xz, yz are 0):
  S_ab = -(m v_a v_b + W_ab) * nktv2p,
so that sum_i -(S_xx + S_yy) / (2 A) is compute pressure with the same
temperature compute.  The kinetic part is translational, as LAMMPS's and as
the kinetic part of compute pressure (the momentum flux of rigid rods is
carried by their centres; rotation enters through the contact forces, which
act at contact points away from the centres).  A temperature compute with a
velocity bias (``temp/deform``) has its streaming velocity removed first.

W is the pair virial with rod centres, half to each rod of a pair,
  W_i = 1/2 sum_j (r_i - r_j) (x) F_ij      (xy: 1/2 dx F_y, as the global
virial's xy), so sum_i W_i is exactly the virial in compute pressure.  It is
tallied when the forces are computed (``post_force`` of the output steps, with
the half-step velocities the damping forces saw), from each listed pair's own
force evaluated by the pair style's kernel; with ``newton on`` the halves that
land on ghosts are summed back onto their owners.  (LAMMPS's pair line/lj
tallies its per-atom virial from one sub-particle pair per rod pair, so its
per-atom values do not add up to its pressure: dem2d uses the definition.)
dem2d fixes add no virial (as in compute pressure), so ``fix`` adds nothing;
``bond angle dihedral improper kspace`` are accepted and add nothing either.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import DemError
from ..modify import Compute, Fix
from ..registry import register

KEYWORDS = ("ke", "pair", "fix", "virial", "bond", "angle", "dihedral", "improper",
            "kspace")


@register("compute", "stress/atom")
class ComputeStressAtom(Compute):
    peratom_flag = True
    size_peratom_cols = 6

    def __init__(self, sim, cid, group, args):
        super().__init__(sim, cid, group, args)
        if not args:
            raise DemError("Illegal compute stress/atom command: needs a temperature "
                           "compute ID or NULL")
        self.temp_id = None if args[0] == "NULL" else args[0]
        for word in args[1:]:
            if word not in KEYWORDS:
                raise DemError(f"Illegal compute stress/atom keyword {word}")
        words = set(args[1:])
        self.ke = not words or "ke" in words
        self.pair = not words or bool(words & {"pair", "virial"})
        self.tally = StressTally.install(sim, self)
        self.vatom = np.zeros((0, 3))
        self.tally_step = -1

    def init(self):
        if self.temp_id is not None:
            temp = self.sim.modify.computes.get(self.temp_id)
            if temp is None:
                raise DemError("Could not find compute stress/atom temperature "
                               f"compute ID {self.temp_id}")
            if not temp.tempflag:
                raise DemError(f"Compute stress/atom temperature ID {self.temp_id} "
                               "does not compute temperature")

    # ---- the pair virial, at force time ------------------------------------------
    def tally_virial(self):
        """Per-rod virial (xx, yy, xy) of the current forces, owned rods."""
        sim = self.sim
        atom = sim.atom
        n, nall = atom.nlocal, atom.nall
        w = np.zeros((nall, 3))
        pair = sim.force.pair
        if self.pair and pair is not None and n:
            i, j, fij = pair_forces(sim, pair)
            dx = atom.x[i] - atom.x[j]
            half = 0.5 * np.stack([dx[:, 0] * fij[:, 0], dx[:, 1] * fij[:, 1],
                                   dx[:, 0] * fij[:, 1]], axis=1)
            np.add.at(w, i, half)
            to_j = j < n if not sim.force.newton_pair else np.ones(len(j), bool)
            np.add.at(w, j[to_j], half[to_j])
        if sim.force.newton_pair:
            sim.comm.reverse_comm_array(w)
        self.vatom = w[:n]
        self.tally_step = sim.update.ntimestep

    # ---- output ----------------------------------------------------------------
    def peratom(self):
        sim = self.sim
        atom = sim.atom
        n = atom.nlocal
        if self.tally_step != sim.update.ntimestep or len(self.vatom) != n:
            raise DemError("Per-atom virial was not tallied on needed timestep "
                           f"{sim.update.ntimestep} (compute stress/atom values are "
                           "available on thermo and dump steps)")
        s = np.zeros((n, 6))
        if self.pair:
            s[:, 0] = self.vatom[:, 0]
            s[:, 1] = self.vatom[:, 1]
            s[:, 3] = self.vatom[:, 2]
        if self.ke:
            v = atom.v[:n]
            if self.temp_id is not None:
                bias = sim.modify.get_compute(self.temp_id).velocity_bias()
                if bias is not None:
                    v = v - bias
            m = atom.rmass[:n] * sim.mvv2e
            s[:, 0] += m * v[:, 0] * v[:, 0]
            s[:, 1] += m * v[:, 1] * v[:, 1]
            s[:, 3] += m * v[:, 0] * v[:, 1]
        s *= -sim.nktv2p
        s[~self.local_mask()] = 0.0
        return s


class StressTally(Fix):
    """Runs the per-rod virial tally of the stress/atom computes right after the
    force computation of every step whose output may need it (and at setup)."""

    ID = "STRESS_ATOM_TALLY"
    hooks = ("post_force",)

    def __init__(self, sim):
        super().__init__(sim, self.ID, "all", [])
        self.style = "stress/atom/tally"
        self.computes = []

    @classmethod
    def install(cls, sim, compute):
        fix = sim.modify.fixes.get(cls.ID)
        if not isinstance(fix, cls):
            fix = cls(sim)
            sim.modify.fixes[cls.ID] = fix
        fix.computes.append(compute)
        return fix

    def _live(self):
        """Computes still defined (uncompute drops them)."""
        table = self.sim.modify.computes
        self.computes = [c for c in self.computes if table.get(c.id) is c]
        return self.computes

    def setup(self):
        for c in self._live():
            c.tally_virial()

    def post_force(self):
        sim = self.sim
        step = sim.update.ntimestep
        out = sim.output
        if not (out.thermo_step(step) or any(d.due(step) for d in out.dumps.values())):
            return
        for c in self._live():
            c.tally_virial()


def pair_forces(sim, pair):
    """(i, j, F_ij) for every entry of the neighbor list: F_ij is the force of
    rod j on rod i, from the pair style's own kernel (``Pair.pair_forces``).

    The kernel is run on an extended copy of the rods: one 'owned' copy of
    rod i per list entry, whose only neighbor is the (unowned) copy of rod j,
    with newton off, so each copy's force is exactly one pair's force (the
    same arithmetic as in the step).  Friction history is read, not advanced.
    """
    atom, nb = sim.atom, sim.neighbor
    n, nall = atom.nlocal, atom.nall
    num = nb.numneigh[:n]
    npair = int(num.sum())
    i = np.repeat(np.arange(n), num)
    start = np.repeat(nb.firstneigh[:n] - np.concatenate(([0], np.cumsum(num)[:-1])), num)
    entry = start + np.arange(npair)
    j = nb.neigh[entry]
    if npair == 0:
        return i, j, np.zeros((0, 2))
    idx = np.concatenate((i, np.arange(nall)))
    x = np.ascontiguousarray(atom.x[idx])
    copy = PairCopy(idx=idx, entry=entry, npair=npair, nall=len(idx), x=x,
                    f=np.zeros_like(x), torque=np.zeros(len(idx)),
                    neigh=(npair + j).astype(np.int64),
                    first=np.arange(npair, dtype=np.int64),
                    ones=np.ones(npair, np.int64),
                    line=np.ascontiguousarray(atom.line[idx]),
                    type=np.ascontiguousarray(atom.type[idx]))
    pair.pair_forces(copy)
    return i, j, copy.f[:npair]


@dataclass
class PairCopy:
    """The extended rods of ``pair_forces``: copy k < npair of rod idx[k] (list
    entry entry[k]) has one neighbor, neigh[k]; per-rod arrays are indexed by
    copy.  A pair style's ``pair_forces`` runs its kernel on it (newton off)
    and leaves the forces in ``f``."""

    idx: np.ndarray
    entry: np.ndarray
    npair: int
    nall: int
    x: np.ndarray
    f: np.ndarray
    torque: np.ndarray
    neigh: np.ndarray
    first: np.ndarray
    ones: np.ndarray
    line: np.ndarray
    type: np.ndarray
