"""Tangential contact history of the granular rod pair styles (LAMMPS's NEIGH_HISTORY).

A pair is always computed on the rank owning its smaller-tag rod (see
kernels/neighbor.build_half), so each contact's history lives with that rod.
The store has two forms, and converts lazily between them:

- "neigh": per neighbor-list entry and term (what the pair kernel reads and
  writes every step, no searching): ``hdisp[4 jj + k]``, ``hact[4 jj + k]``;
- "atom": per owned rod, up to ``maxc`` rows (partner tag, term k, 2 floats of
  tangential displacement); this is what travels with a rod when it migrates
  (the ``Atom.extra`` protocol) and what survives a neighbor-list rebuild
  (partners are looked up by tag).

With ``newton off`` a pair with a ghost is computed on both sides, so a pair
of two owned rods also leaves a mirror copy (term k <-> k+2, displacement
negated) in the larger-tag rod's rows, ready if the pair becomes one with a
ghost (as LAMMPS's fix NEIGH_HISTORY does without newton).

Any ``Atom.extra`` call (copy, pack, unpack) first converts to rows; the pair
style calls ``prepare()`` before each force computation, which converts back
onto the current list when the list was rebuilt or rows were touched.

Restart hooks: ``pack_restart()`` -> dict of arrays by tag (tag, partner,
term, disp) for the owned rods of this rank; ``unpack_restart(data)`` takes
such arrays (from any rank split: entries whose ``tag`` is not owned here are
ignored) and replaces the stored history.
"""

import numpy as np

from ..kernels import contact_history as kernel
from ..modify import Fix

TERM = np.int8      # a term index 0..3 (restart files keep int64)


class FixContactHistory(Fix):
    ID = "CONTACT_HISTORY"
    hooks = ()
    per_atom = True

    def __init__(self, sim):
        super().__init__(sim, self.ID, "all", [])
        self.style = "contact/history"
        # rows per rod, grown on demand: a gas rod rarely touches more than
        # one other (two terms), a pile's rods widen the store as they need
        self.maxc = 2
        self.partner = np.full((0, self.maxc), -1, np.int64)
        self.term = np.zeros((0, self.maxc), TERM)
        self.disp = np.zeros((0, self.maxc, 2))
        self.state = "atom"
        self.built_for = -1
        self.nent = 0
        self.owner = np.zeros(0, np.int64)
        self.ptag = np.zeros(0, np.int64)
        self.otag = np.zeros(0, np.int64)
        self.mirror = np.zeros(0, np.int64)
        self.hdisp = np.zeros((0, 2))
        self.hact = np.zeros(0, np.int8)
        self.grow_arrays(sim.atom.nmax)

    # ---- registration (by the pair style) ----------------------------------
    @classmethod
    def install(cls, sim):
        fix = sim.modify.fixes.get(cls.ID)
        if not isinstance(fix, cls):
            fix = sim.modify.install_fix(cls(sim))
        return fix

    @classmethod
    def uninstall(cls, sim):
        if cls.ID in sim.modify.fixes:
            sim.modify.delete_fix(cls.ID)

    # ---- the two forms -----------------------------------------------------
    def prepare(self):
        """Make the per-entry arrays match the current neighbor list."""
        nb = self.sim.neighbor
        if self.state == "neigh" and self.built_for == nb.ncalls:
            return
        self._to_rows()
        atom = self.sim.atom
        n = atom.nlocal
        nent = int(nb.nneigh)
        self.hdisp = np.zeros((4 * nent, 2))
        self.hact = np.zeros(4 * nent, np.int8)
        kernel.from_rows(self.partner, self.term, self.disp, n, atom.tag, nb.neigh,
                         nb.firstneigh, nb.numneigh, self.hdisp, self.hact)
        self.partner[:] = -1
        # newton off computes a pair with a ghost on both sides: owned pairs
        # then keep a mirror copy with the partner too (LAMMPS does the same)
        self.owner, self.ptag, self.otag, self.mirror = kernel.entries(
            atom.tag, nb.neigh, nb.firstneigh, nb.numneigh, n, nent,
            bool(self.sim.force.newton_pair))
        self.nent = nent
        self.state = "neigh"
        self.built_for = nb.ncalls

    def _to_rows(self):
        if self.state != "neigh":
            return
        count = kernel.count_active(self.hact, self.owner, self.mirror, self.nent,
                                    self.partner.shape[0])
        need = int(count.max()) if len(count) else 0
        self._grow_columns(need)
        # the rows are empty: prepare() cleared them when it moved them onto
        # the list, and nothing writes rows in the "neigh" form
        kernel.to_rows(self.hdisp, self.hact, self.owner, self.ptag, self.mirror,
                       self.otag, self.nent, self.partner, self.term, self.disp)
        self.state = "atom"

    def _grow_columns(self, need, exact=False):
        """Room for ``need`` rows per rod: doubling for local growth, exactly
        ``need`` to match the width the ranks agreed on (doubling there would
        overshoot the other ranks, which then double past this one)."""
        if need <= self.maxc:
            return
        maxc = need if exact else max(need, 2 * self.maxc)
        nmax = self.partner.shape[0]
        partner = np.full((nmax, maxc), -1, np.int64)
        term = np.zeros((nmax, maxc), TERM)
        disp = np.zeros((nmax, maxc, 2))
        partner[:, :self.maxc] = self.partner
        term[:, :self.maxc] = self.term
        disp[:, :self.maxc] = self.disp
        self.partner, self.term, self.disp, self.maxc = partner, term, disp, maxc

    # ---- Atom.extra protocol -------------------------------------------------
    def grow_arrays(self, nmax):
        old = self.partner.shape[0]
        if nmax <= old:
            return
        partner = np.full((nmax, self.maxc), -1, np.int64)
        term = np.zeros((nmax, self.maxc), TERM)
        disp = np.zeros((nmax, self.maxc, 2))
        partner[:old] = self.partner
        term[:old] = self.term
        disp[:old] = self.disp
        self.partner, self.term, self.disp = partner, term, disp

    def copy_arrays(self, src):
        self._to_rows()
        k = len(src)
        self.partner[:k] = self.partner[src]
        self.term[:k] = self.term[src]
        self.disp[:k] = self.disp[src]
        self.partner[k:] = -1

    def pack_exchange(self, idx):
        """Rows of the rods ``idx``: [W, (partner, term, sx, sy) x W].

        Collective: all ranks agree on W (allreduce), since every rank's
        receive buffer has its own width.
        """
        self._to_rows()
        if self.sim.nprocs > 1:
            self._grow_columns(int(self.sim.world.allreduce(self.maxc, op=_MAX())),
                               exact=True)
        w = self.maxc
        buf = np.empty((len(idx), 1 + 4 * w))
        buf[:, 0] = w
        buf[:, 1::4] = self.partner[idx]
        buf[:, 2::4] = self.term[idx]
        buf[:, 3::4] = self.disp[idx, :, 0]
        buf[:, 4::4] = self.disp[idx, :, 1]
        return buf

    def unpack_exchange(self, first, buf):
        self._to_rows()
        if not len(buf):
            return 1 + 4 * self.maxc
        w = int(buf[0, 0])
        self._grow_columns(w, exact=True)
        n = len(buf)
        self.grow_arrays(first + n)
        rows = slice(first, first + n)
        self.partner[rows] = -1
        self.partner[rows, :w] = buf[:, 1:1 + 4 * w:4]
        self.term[rows, :w] = buf[:, 2:2 + 4 * w:4]
        self.disp[rows, :w, 0] = buf[:, 3:3 + 4 * w:4]
        self.disp[rows, :w, 1] = buf[:, 4:4 + 4 * w:4]
        return 1 + 4 * w

    # ---- restart accessors (by tag; not collective) ------------------------------
    def pack_restart(self):
        """History of this rank's owned rods: dict of equal-length arrays
        ``tag`` (owner rod), ``partner`` (tag), ``term`` (0..3), ``disp`` (m, 2)."""
        self._to_rows()
        n = self.sim.atom.nlocal
        i, s = np.nonzero(self.partner[:n] >= 0)
        return dict(tag=self.sim.atom.tag[i].astype(np.int64),
                    partner=self.partner[i, s].copy(),
                    term=self.term[i, s].astype(np.int64),
                    disp=self.disp[i, s].copy())

    def unpack_restart(self, data):
        """Replace the history with ``data`` (as from pack_restart, any ranks)."""
        atom = self.sim.atom
        self._to_rows()
        self.grow_arrays(atom.nmax)
        self.partner[:] = -1
        tags = np.asarray(data["tag"], np.int64)
        local = atom.map_tags(tags) if len(tags) else np.zeros(0, np.int64)
        keep = np.flatnonzero(local >= 0)
        owner = local[keep]
        order = np.argsort(owner, kind="stable")
        keep, owner = keep[order], owner[order]
        start = np.searchsorted(owner, owner, side="left")
        slot = np.arange(len(owner)) - start
        self._grow_columns(int(slot.max()) + 1 if len(slot) else 0)
        self.partner[owner, slot] = np.asarray(data["partner"], np.int64)[keep]
        self.term[owner, slot] = np.asarray(data["term"], np.int64)[keep]
        self.disp[owner, slot] = np.asarray(data["disp"], float).reshape(-1, 2)[keep]
        self.state = "atom"
        self.built_for = -1

    # ---- diagnostics ------------------------------------------------------------
    def count(self):
        """Touching contact terms with history on this rank."""
        if self.state == "neigh":
            return int(np.count_nonzero(self.hact))
        return int(np.count_nonzero(self.partner[:self.sim.atom.nlocal] >= 0))

    def scalar(self):
        return float(self.sim.world.allreduce(self.count()))

    def memory_usage(self):
        return (self.partner.nbytes + self.term.nbytes + self.disp.nbytes
                + self.hdisp.nbytes + self.hact.nbytes)


def _MAX():
    from mpi4py import MPI
    return MPI.MAX
