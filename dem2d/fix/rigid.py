"""``fix ID group rigid bodystyle args [keywords]`` and ``rigid/small`` — rods
glued into rigid bodies, integrated as LAMMPS's fix rigid NVE does in 2D.

Bodystyles: ``single``, ``molecule``, ``group N g1 .. gN``, ``custom v_name``
(an atom-style variable; its distinct values are the bodies);
``rigid/small`` takes ``molecule`` and ``custom``, as in LAMMPS.  Keywords:
``langevin Tstart Tstop Tperiod seed``, ``reinit yes|no``, ``infile FILE``,
``force M x y z`` and ``torque M x y z`` (on/off; z force and x/y torque must
be off in 2D).  Barostats and thermostats that LAMMPS offers only in other
fix styles (``temp``, ``iso``, ``aniso``, ``x``, ``y``, ``z``, ``couple``,
``tparam``, ``pchain``, ``dilate``) and ``mol`` (molecule templates) are
refused by name.

Mass properties come from the rods: mass = sum of rod masses, centre from
their unwrapped centres (image flags), moment Izz = sum m |d|^2 + m l^2/12
per rod (a rod is a uniform segment).  LAMMPS 22Jul2025 counts a line as a
sphere of radius l/2 here (m l^2/10) and leaves its angle fixed while its body
turns; dem2d turns every rod with its body (theta = body angle + offset).

Body state is replicated on every rank (LAMMPS's fix rigid layout) and the
per-rod body tables are kept by tag, so rods migrate between subdomains with
no extra exchange data; ``pre_neighbor`` refreshes the owned rods' views.
"""

import numpy as np
from mpi4py import MPI

from ..args import Args
from ..errors import DemError
from ..files import read_text_shared
from ..jit import HEAD, PAIRS, RUN, preload, register_warmup
from ..kernels import rigid as kr
from ..modify import Fix
from ..registry import register

REFUSED = ("temp", "iso", "aniso", "x", "y", "z", "couple", "tparam", "pchain",
           "dilate", "mol", "gravity")


@register("fix", "rigid")
class FixRigid(Fix):
    hooks = ("initial_integrate", "final_integrate", "pre_neighbor",
             "setup_pre_neighbor")
    time_integrate = True
    style_name = "rigid"
    bodystyles = ("single", "molecule", "group", "custom")

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        name = f"fix {self.__class__.style_name}"
        if sim.dimension != 2:
            raise DemError(f"{name} in dem2d needs dimension 2")
        a = Args(args, name)
        self.bodystyle = a.choice("bodystyle", self.bodystyles)
        self.groups = []
        self.custom = None
        if self.bodystyle == "group":
            n = a.integer("number of groups", lo=1)
            self.groups = [a.word("group ID") for _ in range(n)]
            for g in self.groups:
                sim.group.find(g)
        elif self.bodystyle == "custom":
            self.custom = a.word("custom property")
            if not self.custom.startswith("v_"):
                raise a.error(f"custom {self.custom} is not supported (use an "
                              "atom-style variable v_name)")
        self.langevin = None
        self.reinit = True
        self.infile = None
        self.flags = []
        while a.more():
            key = a.word("keyword")
            if key == "langevin":
                self.langevin = (a.number("Tstart", lo=0), a.number("Tstop", lo=0),
                                 a.number("Tperiod", lo=0, lo_open=True),
                                 a.integer("seed", lo=1))
            elif key == "reinit":
                self.reinit = a.yes_no("reinit")
            elif key == "infile":
                self.infile = a.word("infile name")
            elif key in ("force", "torque"):
                self.flags.append((key, a.word("body range"),
                                   [a.on_off(f"{key} {c}") for c in "xyz"]))
            elif key in REFUSED:
                raise a.error(f"keyword {key} is not supported by dem2d's fix rigid "
                              "(2D NVE rigid bodies only)")
            else:
                a.unknown(key)
        self.setupflag = False
        self.restored = False           # body state from a restart file
        self.state_read = False
        self.warned_partial = False
        self.nbody = 0
        self.hooks = self.hooks + (("post_force",) if self.langevin else ())

    # ---- body definition ------------------------------------------------------
    def _body_ids(self):
        """Body index of each owned rod (-1: none) and the body count, numbered
        as LAMMPS does (bodies in increasing molecule / value order)."""
        sim = self.sim
        atom = sim.atom
        n = atom.nlocal
        ingroup = (atom.mask[:n] & self.groupbit) != 0
        if self.bodystyle == "single":
            self.keys = np.array([1])
            return np.where(ingroup, 0, -1), 1
        if self.bodystyle == "group":
            body = np.full(n, -1, np.int64)
            count = np.zeros(n, np.int64)
            for k, g in enumerate(self.groups):
                sel = ingroup & ((atom.mask[:n] & sim.group.bitmask(g)) != 0)
                body[sel] = k
                count += sel
            if sim.world.allreduce(int(np.any(count > 1))):
                raise DemError("One or more atoms belong to multiple rigid bodies")
            self.keys = np.arange(1, len(self.groups) + 1)
            return body, len(self.groups)
        if self.bodystyle == "molecule":
            key = atom.molecule[:n].astype(np.int64)
        else:
            key = np.floor(sim.variable.compute_atom(self.custom[2:])).astype(np.int64)
        keys = np.unique(np.concatenate(sim.world.allgather(np.unique(key[ingroup]))))
        body = np.where(ingroup, np.searchsorted(keys, key), -1)
        self.keys = keys
        return body, len(keys)

    def _parse_flags(self):
        nb = self.nbody
        self.fflag = np.ones((nb, 2))
        self.tflag = np.ones(nb)
        for key, rng, (fx, fy, fz) in self.flags:
            lo, hi = _bounds(rng, nb, self.style)
            if key == "force":
                if fz:
                    raise DemError("Fix rigid z force cannot be on for 2d simulation")
                self.fflag[lo - 1:hi] = (float(fx), float(fy))
            else:
                if fx or fy:
                    raise DemError("Fix rigid xy torque cannot be on for 2d simulation")
                self.tflag[lo - 1:hi] = float(fz)

    def _box(self):
        dom = self.sim.domain
        p = dom.prd
        return float(p[0]), float(p[1]), float(dom.xy)

    def _sum_bodies(self, values, body):
        """Per-body sums over all ranks of per-rod columns ``values`` (n, k)."""
        out = np.zeros((self.nbody, values.shape[1]))
        sel = body >= 0
        np.add.at(out, body[sel], values[sel])
        total = np.empty_like(out)
        self.sim.world.Allreduce(out, total, op=MPI.SUM)
        return total

    def setup_bodies_static(self):
        sim = self.sim
        atom, dom = sim.atom, sim.domain
        n = atom.nlocal
        body, self.nbody = self._body_ids()
        if self.nbody == 0 or not sim.world.allreduce(int(np.any(body >= 0))):
            raise DemError("No rigid bodies defined")
        nb = self.nbody
        self._parse_flags()
        sel = body >= 0
        periodic = np.asarray(dom.periodicity[:2], bool)
        bad = sel & np.any((atom.image[:n] != 0) & ~periodic, axis=1)
        if sim.world.allreduce(int(bad.any())):
            raise DemError("Fix rigid atom has non-zero image flag in a non-periodic "
                           "dimension")
        m = atom.rmass[:n]
        length = np.where(atom.line[:n] >= 0, atom.avec.length[np.maximum(atom.line[:n], 0)],
                          0.0)
        xu = dom.unmap(atom.x[:n], atom.image[:n])
        s = self._sum_bodies(np.column_stack([m, m * xu[:, 0], m * xu[:, 1],
                                              np.ones(n)]), body)
        self.masstotal = s[:, 0].copy()
        self.nrigid = s[:, 3].astype(np.int64)
        self.xcm = s[:, 1:3] / self.masstotal[:, None]
        self.vcm = np.zeros((nb, 2))
        self.angmom = np.zeros(nb)
        self.imagebody = np.zeros((nb, 2), np.int32)
        self.inbody = np.zeros(nb, bool)
        self.izz_file = np.zeros(nb)
        if self.infile:
            self._read_infile()
        self.remap_centres()
        d = xu - dom.image_shift(self.imagebody[np.maximum(body, 0)]) - \
            self.xcm[np.maximum(body, 0)]
        d[~sel] = 0.0
        izz = self._sum_bodies((m * (d[:, 0] ** 2 + d[:, 1] ** 2)
                                + m * length ** 2 / 12.0)[:, None], body)[:, 0]
        self.izz = np.where(self.inbody, self.izz_file, izz)
        self.quat = np.zeros((nb, 2))
        self.quat[:, 0] = 1.0              # body frame = space frame at setup
        theta = np.where(atom.line[:n] >= 0, atom.avec.theta[np.maximum(atom.line[:n], 0)],
                         0.0)
        self._store_tables(atom.tag[:n][sel], body[sel], d[sel], theta[sel])
        self.omega = np.zeros(nb)
        self.fcm = np.zeros((nb, 2))
        self.torque = np.zeros(nb)
        self.langextra = np.zeros((nb, 3))
        self.sums = np.zeros((nb, 3))
        self.random = np.zeros((nb, 3))
        self.refresh_local()

    def _store_tables(self, tags, body, displace, theta):
        """Replicated per-tag tables (body, displace, orient) from every rank's rows."""
        world = self.sim.world
        rows = np.column_stack([tags, body, displace, theta]).astype(np.float64)
        allrows = np.concatenate(world.allgather(rows)) if world.Get_size() > 1 else rows
        maxtag = int(world.allreduce(int(self.sim.atom.tag[:self.sim.atom.nlocal].max(
            initial=0)), op=MPI.MAX))
        tag = allrows[:, 0].astype(np.int64)
        self.body_of = np.full(maxtag + 1, -1, np.int64)
        self.body_of[tag] = allrows[:, 1].astype(np.int64)
        self.displace_of = np.zeros((maxtag + 1, 2))
        self.displace_of[tag] = allrows[:, 2:4]
        self.orient_of = np.zeros(maxtag + 1)
        self.orient_of[tag] = allrows[:, 4]      # body angle 0 at setup

    def setup_bodies_dynamic(self):
        """vcm and angular momentum from the rods' velocities and spins."""
        atom = self.sim.atom
        n = atom.nlocal
        self.refresh_local()
        body = self.body
        m = atom.rmass[:n]
        length = np.where(atom.line[:n] >= 0, atom.avec.length[np.maximum(atom.line[:n], 0)],
                          0.0)
        d = self._unwrapped(n) - self.xcm[np.maximum(body, 0)]
        v = atom.v[:n]
        s = self._sum_bodies(np.column_stack([
            m * v[:, 0], m * v[:, 1],
            m * (d[:, 0] * v[:, 1] - d[:, 1] * v[:, 0]) + m * length ** 2 / 12.0
            * atom.omega[:n]]), body)
        self.vcm = s[:, :2] / self.masstotal[:, None]
        self.angmom = s[:, 2].copy()

    def _unwrapped(self, n):
        sim = self.sim
        return sim.atom.x[:n] + sim.domain.image_shift(self.xcmimage)

    def _read_infile(self):
        """LAMMPS's infile: a count N, then N lines ``id masstotal xcm ycm zcm
        ixx iyy izz ixy ixz iyz vxcm vycm vzcm lx ly lz ixcm iycm izcm``
        (id: molecule ID for molecule bodies, else the body number)."""
        sim = self.sim
        text = read_text_shared(sim, self.infile, "fix rigid infile")
        lines = [ln.split("#", 1)[0].split() for ln in text.splitlines()]
        lines = [w for w in lines if w]
        where = f"fix rigid infile {self.infile}"
        if not lines:
            raise DemError(f"{where}: no body count")
        count = Args(lines[0], where).integer("body count", lo=0)
        if len(lines) - 1 != count:
            raise DemError(f"{where}: expected {count} body lines, found {len(lines) - 1}")
        ids = self._infile_ids()
        for words in lines[1:]:
            a = Args(words, where)
            bid = a.integer("body id", lo=1)
            vals = [a.number("body value") for _ in range(16)]
            img = [a.integer("image flag") for _ in range(3)]
            a.done()
            b = ids.get(bid)
            if b is None:
                raise DemError(f"{where}: invalid body ID {bid}")
            mass, x, y, _z, _ixx, _iyy, izz, _ixy, ixz, iyz, vx, vy, _vz, lx, ly, lz = vals
            if ixz or iyz or lx or ly or img[2]:
                raise DemError(f"{where}: body {bid} is not planar (ixz, iyz, lx, ly, "
                               "izcm must be 0 in 2d)")
            if not mass > 0:
                raise DemError(f"{where}: body {bid} needs a positive mass")
            self.masstotal[b] = mass
            self.xcm[b] = (x, y)
            self.izz_file[b] = izz
            self.vcm[b] = (vx, vy)
            self.angmom[b] = lz
            self.imagebody[b] = img[:2]
            self.inbody[b] = True

    def _infile_ids(self):
        if self.bodystyle != "molecule":
            return {k + 1: k for k in range(self.nbody)}
        atom = self.sim.atom
        n = atom.nlocal
        sel = (atom.mask[:n] & self.groupbit) != 0
        mols = np.unique(np.concatenate(self.sim.world.allgather(
            np.unique(atom.molecule[:n][sel]))))
        return {int(m): k for k, m in enumerate(mols)}

    # ---- per-rank views -------------------------------------------------------
    def refresh_local(self):
        """Owned rods' body index, displacement, angle offset and image flags
        relative to their body (LAMMPS's image_shift), after rods moved."""
        atom = self.sim.atom
        n = atom.nlocal
        tag = atom.tag[:n]
        known = tag < len(self.body_of)
        self.body = np.where(known, self.body_of[np.where(known, tag, 0)], -1)
        self.displace = self.displace_of[np.where(known, tag, 0)]
        self.orient = self.orient_of[np.where(known, tag, 0)]
        self.xcmimage = (atom.image[:n] - self.imagebody[np.maximum(self.body, 0)]
                         ).astype(np.int64)
        self.xcmimage[self.body < 0] = 0

    def pre_neighbor(self):
        self.remap_centres()
        self.refresh_local()

    def remap_centres(self):
        """Body centres back into the box, images counted (LAMMPS's
        Domain::remap: a tilted box wraps in fractional coordinates, and its
        centres always go through x -> lamda -> x, as LAMMPS's do)."""
        dom = self.sim.domain
        if not dom.triclinic:
            dom.wrap_arrays(self.xcm, self.imagebody)
            return
        lam = dom.x2lamda(self.xcm)
        for d in range(2):
            if dom.periodicity[d]:
                shift = np.floor(lam[:, d]).astype(np.int32)
                lam[:, d] -= shift
                self.imagebody[:, d] += shift
                lam[:, d] = np.maximum(lam[:, d], 0.0)
        self.xcm = dom.lamda2x(lam)

    def setup_pre_neighbor(self):
        self.pre_neighbor()

    def deform_box(self, flag):
        """fix deform remap x: body centres to fractional coordinates of the old
        box (flag 0) and back into the new one (flag 1), as LAMMPS's deform()."""
        if not self.setupflag:
            return
        dom = self.sim.domain
        self.xcm = dom.x2lamda(self.xcm) if flag == 0 else dom.lamda2x(self.xcm)

    # ---- run ------------------------------------------------------------------------
    def init(self):
        sim = self.sim
        atom = sim.atom
        if atom.style != "line":
            raise DemError("Fix rigid in dem2d requires atom_style line")
        self.dtv = sim.update.dt
        self.dtf = 0.5 * sim.update.dt * sim.ftm2v
        self.dtq = 0.5 * sim.update.dt
        if (self.reinit and not self.restored) or not self.setupflag:
            self.setup_bodies_static()
            if not self.infile:         # as LAMMPS: unlisted bodies start at rest
                self.setup_bodies_dynamic()
            self.setupflag = True
        self.restored = False
        ndof = self.fflag.sum() + self.tflag.sum()
        self.tfactor = sim.mvv2e / (ndof * sim.boltz) if ndof > 0 else 0.0

    def setup(self):
        self.compute_forces_and_torques(langevin=False)
        self.langextra[:] = 0.0
        kr.set_omega(self.angmom, self.izz, self.quat, self.omega)
        self.set_xv(positions=False)

    def compute_forces_and_torques(self, langevin=True):
        atom = self.sim.atom
        h0, h1, hxy = self._box()
        kr.body_sums(atom.x, atom.f, atom.torque, self.body, self.xcmimage, self.xcm,
                     len(self.body), h0, h1, hxy, self.sums)
        total = np.empty_like(self.sums)
        self.sim.world.Allreduce(self.sums, total, op=MPI.SUM)
        self.fcm = total[:, :2].copy()
        self.torque = total[:, 2].copy()
        if langevin:
            self.fcm += self.langextra[:, :2]
            self.torque += self.langextra[:, 2]

    def set_xv(self, positions=True):
        atom = self.sim.atom
        h0, h1, hxy = self._box()
        kr.set_xv(atom.x, atom.v, atom.omega, atom.line, atom.avec.theta, self.body,
                  self.displace, self.orient, self.xcmimage, self.xcm, self.vcm,
                  self.omega, self.quat, len(self.body), h0, h1, hxy, positions)

    def initial_integrate(self):
        kr.initial_integrate(*self._initial_args())
        self.set_xv(positions=True)

    def preload(self):
        preload(kr.initial_integrate, self._initial_args())
        preload(kr.final_integrate, self._final_args())
        if self.langevin:
            preload(kr.uniforms, (self.langevin[3], self.sim.update.ntimestep,
                                  self.random))

    def _initial_args(self):
        return (self.masstotal, self.xcm, self.vcm, self.fcm, self.angmom, self.torque,
                self.omega, self.izz, self.quat, self.fflag, self.tflag, self.dtf,
                self.dtv, self.dtq)

    def _final_args(self):
        return (self.masstotal, self.vcm, self.fcm, self.angmom, self.torque, self.omega,
                self.izz, self.quat, self.fflag, self.tflag, self.dtf)

    def post_force(self):
        """LAMMPS's rigid-body Langevin thermostat on the 3 in-plane dof: drag
        -M/Tperiod vcm and -Izz/Tperiod w plus uniform random forces of variance
        24 kT M/(Tperiod dt) (resp. Izz); numbers hashed from (seed, body,
        step), so the same on every rank count."""
        sim = self.sim
        up = sim.update
        t_start, t_stop, t_period, seed = self.langevin
        delta = up.ntimestep - up.beginstep
        if delta:
            delta /= max(up.endstep - up.beginstep, 1)
        tsqrt = np.sqrt(t_start + delta * (t_stop - t_start))
        g2 = tsqrt * np.sqrt(24.0 * sim.boltz / t_period / up.dt / sim.mvv2e) / sim.ftm2v
        kr.uniforms(seed, up.ntimestep, self.random)
        r = self.random - 0.5
        m = self.masstotal
        self.langextra[:, 0] = -m / t_period / sim.ftm2v * self.vcm[:, 0] + \
            np.sqrt(m) * g2 * r[:, 0]
        self.langextra[:, 1] = -m / t_period / sim.ftm2v * self.vcm[:, 1] + \
            np.sqrt(m) * g2 * r[:, 1]
        self.langextra[:, 2] = -self.izz / t_period / sim.ftm2v * self.omega + \
            np.sqrt(self.izz) * g2 * r[:, 2]

    def final_integrate(self):
        self.compute_forces_and_torques()
        kr.final_integrate(*self._final_args())
        self.set_xv(positions=False)

    # ---- restart ------------------------------------------------------------------
    STATE = ("masstotal", "nrigid", "xcm", "vcm", "fcm", "angmom", "omega", "torque", "izz",
             "quat", "imagebody", "fflag", "tflag", "langextra", "inbody", "izz_file",
             "body_of", "displace_of", "orient_of", "keys")

    def write_restart_state(self):
        if not self.setupflag:
            return {"nbody": 0}
        state = {name: getattr(self, name) for name in self.STATE}
        state["nbody"] = self.nbody
        return state

    def read_restart_state(self, state):
        """Body state as written: the first run after read_restart continues it
        instead of recomputing the bodies from their rods (exact continuation)."""
        if not state.get("nbody"):
            return
        self.nbody = int(state["nbody"])
        for name in self.STATE:
            value = np.array(state[name])
            old = getattr(self, name, None)
            setattr(self, name, value.astype(old.dtype) if isinstance(old, np.ndarray)
                    else value)
        self.imagebody = self.imagebody.astype(np.int32)
        self.sums = np.zeros((self.nbody, 3))
        self.random = np.zeros((self.nbody, 3))
        self.setupflag = True
        self.restored = not self.state_read     # later calls: same state, no skip
        self.state_read = True
        self.refresh_local()            # the owned rods' body index (dof_remove needs it)

    # ---- output -----------------------------------------------------------------------
    def scalar(self):
        """Rigid-body temperature: translational + rotational KE over 3 dof per body."""
        if not self.setupflag:
            return 0.0
        t = np.sum(self.masstotal * (self.fflag[:, 0] * self.vcm[:, 0] ** 2
                                     + self.fflag[:, 1] * self.vcm[:, 1] ** 2))
        w = np.where(self.izz > 0, self.angmom / np.where(self.izz > 0, self.izz, 1), 0.0)
        t += np.sum(self.tflag * self.izz * w * w)
        return float(t * self.tfactor)

    def dof_remove(self, groupbit):
        """Degrees of freedom removed from a temperature of group ``groupbit``:
        3M - 3 for each body whose M rods are all in the group (LAMMPS counts
        every rod of atom_style line as finite-size, 3 dof in 2D)."""
        if not self.setupflag:
            self.sim.warning("Cannot count rigid body degrees-of-freedom before "
                             "bodies are initialized")
            return 0
        atom = self.sim.atom
        n = len(self.body)
        inside = ((atom.mask[:n] & groupbit) != 0).astype(float)
        count = self._sum_bodies(inside[:, None], self.body)[:, 0].astype(np.int64)
        if np.any((count > 0) & (count != self.nrigid)) and not self.warned_partial:
            self.sim.warning("Computing temperature of portions of rigid bodies")
            self.warned_partial = True
        whole = count == self.nrigid
        return int(np.sum(3 * count[whole] - 3))

    def body_keys(self):
        """Molecule ID (or custom value) of each body; body numbers otherwise."""
        return self.keys

    def body_rows(self):
        """Per-body state (rank-replicated): id, mass, xcm, ycm, vx, vy, angle, omega."""
        q0, q3 = self.quat[:, 0], self.quat[:, 1]
        angle = np.arctan2(2.0 * q0 * q3, q0 * q0 - q3 * q3)   # of ex, in (-pi, pi]
        unwrapped = self.xcm + self.sim.domain.image_shift(self.imagebody)
        return dict(id=np.arange(1, self.nbody + 1), mass=self.masstotal,
                    x=unwrapped, v=self.vcm, angle=angle, omega=self.omega,
                    izz=self.izz, image=self.imagebody)


@register("fix", "rigid/small")
class FixRigidSmall(FixRigid):
    style_name = "rigid/small"
    bodystyles = ("molecule", "custom")


def _bounds(word, n, style):
    """LAMMPS's bounds: ``*``, ``i``, ``i*``, ``*j``, ``i*j`` within 1..n."""
    try:
        if "*" in word:
            lo, hi = word.split("*", 1)
            lo = int(lo) if lo else 1
            hi = int(hi) if hi else n
        else:
            lo = hi = int(word)
    except ValueError:
        raise DemError(f"Illegal fix {style} body range {word}")
    if lo < 1 or hi > n or lo > hi:
        raise DemError(f"Illegal fix {style} body range {word} (bodies 1-{n})")
    return lo, hi


# the warm-up rods as rigid bodies (one per molecule), with a thermostat
register_warmup(script=HEAD + PAIRS["lj"] + RUN.replace(
    "fix 1 all nve/line", "fix 1 all rigid molecule langevin 1.0 1.0 1.0 5"))
