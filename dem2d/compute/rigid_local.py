"""``compute ID group rigid/local rigidID input1 input2 ...`` — one row per rigid
body of ``fix rigidID`` (LAMMPS's compute rigid/local, 2D), for ``dump local``.

Inputs: ``id`` (body number 1..N; LAMMPS's rigid/small numbers a body by its
owning atom), ``mol`` (the molecule ID of molecule bodies, else the body
number), ``mass``, ``x y z`` (centre in the box), ``xu yu zu`` (unwrapped),
``ix iy iz``, ``vx vy vz``, ``fx fy fz``, ``omegax omegay omegaz``,
``angmomx angmomy angmomz``, ``quatw quati quatj quatk``, ``tqx tqy tqz``,
``inertiax inertiay inertiaz`` (z components of in-plane vectors are 0, as
are x and y of rotations; ``inertiax``/``inertiay`` are not computed in 2D and
refused), and ``theta`` (dem2d: the body angle, the angle of the body's x axis in
(-pi, pi], 0 at setup).  Body state is on every rank; rank 0 gives the rows of the bodies
with at least one rod in the compute's group.
"""

import numpy as np

from ..errors import DemError
from ..modify import Compute
from ..registry import register

INPUTS = ("id", "mol", "mass", "x", "y", "z", "xu", "yu", "zu", "ix", "iy", "iz",
          "vx", "vy", "vz", "fx", "fy", "fz", "omegax", "omegay", "omegaz",
          "angmomx", "angmomy", "angmomz", "quatw", "quati", "quatj", "quatk",
          "tqx", "tqy", "tqz", "inertiaz", "theta")
INT_INPUTS = ("id", "mol", "ix", "iy", "iz")


@register("compute", "rigid/local")
class ComputeRigidLocal(Compute):
    local_flag = True

    def __init__(self, sim, cid, group, args):
        super().__init__(sim, cid, group, args)
        if len(args) < 2:
            raise DemError("Illegal compute rigid/local command: expected rigidID "
                           "and inputs")
        self.fix_id = args[0]
        for word in args[1:]:
            if word not in INPUTS:
                raise DemError(f"Invalid keyword {word} in compute rigid/local command"
                               f" (use {' '.join(INPUTS)})")
        self.keywords = list(args[1:])
        self.size_local_cols = 0 if len(self.keywords) == 1 else len(self.keywords)

    def init(self):
        fix = self.sim.modify.get_fix(self.fix_id)
        if not hasattr(fix, "body_rows"):
            raise DemError(f"Compute rigid/local {self.id}: fix {self.fix_id} is not a "
                           "rigid fix")
        self.fix = fix

    def _columns(self):
        fix = self.fix
        rows = fix.body_rows()
        nb = len(rows["id"])
        zero = np.zeros(nb)
        wrapped = fix.xcm
        cols = {"id": rows["id"], "mol": fix.body_keys(), "mass": rows["mass"],
                "x": wrapped[:, 0], "y": wrapped[:, 1], "z": zero,
                "xu": rows["x"][:, 0], "yu": rows["x"][:, 1], "zu": zero,
                "ix": fix.imagebody[:, 0], "iy": fix.imagebody[:, 1], "iz": zero,
                "vx": rows["v"][:, 0], "vy": rows["v"][:, 1], "vz": zero,
                "fx": fix.fcm[:, 0], "fy": fix.fcm[:, 1], "fz": zero,
                "omegax": zero, "omegay": zero, "omegaz": rows["omega"],
                "angmomx": zero, "angmomy": zero, "angmomz": fix.angmom,
                "quatw": fix.quat[:, 0], "quati": zero, "quatj": zero,
                "quatk": fix.quat[:, 1], "tqx": zero, "tqy": zero, "tqz": fix.torque,
                "inertiaz": rows["izz"], "theta": rows["angle"]}
        return np.column_stack([np.asarray(cols[k], float) for k in self.keywords])

    def local(self):
        fix = self.fix
        atom = self.sim.atom
        n = len(fix.body)
        mine = fix.body[(atom.mask[:n] & self.groupbit) != 0]
        present = np.zeros(fix.nbody, np.int64)
        present[np.unique(mine[mine >= 0])] = 1
        total = np.zeros_like(present)
        self.sim.world.Allreduce(present, total)
        data = self._columns()[total > 0] if self.sim.me == 0 else \
            np.zeros((0, len(self.keywords)))
        return data[:, 0] if self.size_local_cols == 0 else data

    def int_column(self, k):
        return self.keywords[k] in INT_INPUTS
