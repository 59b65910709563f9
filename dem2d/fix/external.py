"""``fix ID group external pf/callback Ncall Napply`` | ``pf/array Napply``.

LAMMPS's fix external: forces computed by the driving Python program.  With
``pf/callback`` the function given to ``Dem2D.set_fix_external_callback`` is
called on every rank on steps that are multiples of Ncall (and at the setup of
every run) as ``callback(caller, step, nlocal, tag, x, fext)``, where ``tag``,
``x`` (nlocal, 2) are views of the owned rods and ``fext`` (nlocal, 3) is this
fix's array to fill: columns fx, fy [force] and tqz [torque] (2D rods have no
fz; LAMMPS's third column is fz, which a 2D LAMMPS run keeps at zero).  With
``pf/array`` the program fills ``Dem2D.fix_external_get_force(ID)`` itself.
On steps that are multiples of Napply, fext is added to the force and torque
of the group's rods (in post_force, as LAMMPS).  fext is per-rod state: it
migrates with its rod between ranks, so it stays attached to the right rod
between a call and the steps it is applied on.  ``f_ID`` is the energy set by
``Dem2D.fix_external_set_energy_global`` (not part of ``pe``, as LAMMPS
without ``fix_modify energy yes``).
"""

import numpy as np

from ..args import Args
from ..errors import DemError
from ..modify import Fix
from ..registry import register


@register("fix", "external")
class FixExternal(Fix):
    hooks = ("post_force",)

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        a = Args(args, "fix external")
        self.mode = a.choice("mode", ("pf/callback", "pf/array"))
        self.ncall = a.integer("Ncall", lo=1) if self.mode == "pf/callback" else 0
        self.napply = a.integer("Napply", lo=1)
        a.done()
        self.callback = None
        self.caller = None
        self.user_energy = 0.0
        self.fext = np.zeros((0, 3))
        self.grow_arrays(sim.atom.nmax)
        old = sim.modify.fixes.get(fid)          # a fix redefined with its ID
        if old is not None and old in sim.atom.extra:
            sim.atom.extra.remove(old)
        sim.atom.extra.append(self)

    def set_callback(self, callback, caller):
        if self.mode != "pf/callback":
            raise DemError(f"Fix external {self.id} is not in pf/callback mode")
        if not callable(callback):
            raise DemError(f"Fix external {self.id}: the callback is not callable")
        self.callback, self.caller = callback, caller

    def init(self):
        if self.mode == "pf/callback" and self.callback is None:
            raise DemError(f"Fix external {self.id} callback function not set")

    def setup(self):
        self.post_force()

    def post_force(self):
        atom = self.sim.atom
        n = atom.nlocal
        step = self.sim.update.ntimestep
        if self.ncall and step % self.ncall == 0:
            try:
                self.callback(self.caller, step, n, atom.tag[:n], atom.x[:n],
                              self.fext[:n])
            except DemError:
                raise
            except Exception as exc:
                raise DemError(f"Fix external {self.id}: callback raised "
                               f"{type(exc).__name__}: {exc}", collective=False) from exc
        if step % self.napply == 0:
            sel = (atom.mask[:n] & self.groupbit) != 0
            atom.f[:n][sel] += self.fext[:n, :2][sel]
            atom.torque[:n][sel] += self.fext[:n, 2][sel]

    def scalar(self):
        return self.user_energy

    # ---- Atom.extra protocol: fext travels with its rod ------------------------
    def grow_arrays(self, nmax):
        if nmax > len(self.fext):
            new = np.zeros((nmax, 3))
            new[:len(self.fext)] = self.fext
            self.fext = new

    def copy_arrays(self, src):
        self.fext[:len(src)] = self.fext[src]

    def pack_exchange(self, idx):
        return self.fext[idx]

    def unpack_exchange(self, first, buf):
        n = len(buf)
        self.grow_arrays(first + n)
        self.fext[first:first + n] = buf[:, :3]
        return 3
