"""``compute ID group contact/local keyword ...`` — one row per rod-rod contact.

A local compute (as LAMMPS's ``compute pair/local``) of the granular rod pair
styles (``pair_style line/gran/*``).  A row is a touching rod pair, listed once
on the rank that owns its smaller-tag rod (where the pair is computed and its
friction history lives), when both rods are in the group.  Keywords (any
order, each a column; one keyword gives a local vector, several an array):

  id1 id2        tags of rod 1 (the smaller tag) and rod 2
  type1 type2    their types
  x y            contact point: the elastic-force-weighted mean of the
                 contact points (middle of each overlap) of the touching terms
  nx ny          unit normal, from rod 2 towards rod 1 (force-weighted mean of
                 the terms' normals)
  fn ft          total force of rod 2 on rod 1 along n (> 0 pushes apart) and
                 along t = z x n (signed)
  fx fy          the same total force in x and y
  overlap        largest overlap (contact distance minus segment distance) of
                 the pair's terms
  slide          1 if some term is at its Coulomb limit (sliding), else 0
  power          rate of energy dissipation (>= 0): normal damping, and the
                 tangential force times the tangential relative velocity (for
                 a Cundall-Strack spring that sticks only its viscous part;
                 the spring's share is stored, not dissipated)
  energy         elastic energy of the pair (its share of ``pe``)
  x1 y1 x2 y2    rod centres, rod 2 at its image nearest rod 1

Why one row per pair and not per term: the pair energy is a sum of
vertex-segment terms minus vertex-vertex terms (kernels/line_gran.py), so one
end-to-end touch is two vertex-segment terms minus one vertex-vertex term;
single terms are not physical contacts and can carry negative force.  Their
sum is, and it is the force one rod exerts on the other: the force-chain
quantity (summed over a rod's rows it gives the pair force on the rod).  Side
by side rods touching at both ends give one row with the summed force and a
contact point between the two touches.

Values come from the current positions, velocities and friction history (read,
not advanced) with the pair style's own force law, when an output (dump local,
dump vtk/local) asks on its step.  Ghost velocities are refreshed first, so
damping uses the full-step velocities of both rods.  At a run's setup step
(``run 0``) the forces equal what the pair style applied; inside a run the
pair style used half-step velocities, so the damping parts differ by the
half-step velocity change.
"""

import numpy as np

from ..errors import DemError
from ..jit import register_warmup
from ..kernels import contact_local as kernel
from ..modify import Compute
from ..registry import register

INT_COLUMNS = ("id1", "id2", "type1", "type2", "slide")


@register("compute", "contact/local")
class ComputeContactLocal(Compute):
    local_flag = True

    def __init__(self, sim, cid, group, args):
        super().__init__(sim, cid, group, args)
        if not args:
            raise DemError("Illegal compute contact/local command: no keywords "
                           f"(use {' '.join(kernel.COLUMNS)})")
        for word in args:
            if word not in kernel.COLUMNS:
                raise DemError(f"Invalid keyword {word} in compute contact/local "
                               f"command (use {' '.join(kernel.COLUMNS)})")
        self.keywords = list(args)
        self.cols = np.array([kernel.COLUMNS.index(w) for w in args], np.int64)
        self.size_local_cols = 0 if len(args) == 1 else len(args)

    def init(self):
        pair = self.sim.force.pair
        if pair is None or not pair.contacts_enable:
            raise DemError(f"Compute contact/local {self.id} requires a line/gran "
                           "pair style")

    def rows(self):
        """All COLUMNS of this rank's contacts, shape (m, NCOL), from the pair style."""
        return self.sim.force.pair.contacts(self.groupbit)

    def local(self):
        """The keywords' columns of this rank's contacts: (m,) or (m, k)."""
        data = self.rows()[:, self.cols]
        return data[:, 0] if self.size_local_cols == 0 else data

    def int_column(self, k):
        """Column k (0-based) holds integers (ids, types, flags)."""
        return self.keywords[k] in INT_COLUMNS


register_warmup("compute cl all contact/local fn x\n"
                "dump cl all local 1 {tmp}/contacts c_cl[1] c_cl[2]\n")
