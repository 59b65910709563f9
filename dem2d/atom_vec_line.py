"""Atom style ``line``: rods with a bonus table (length, theta, ilocal).

Mirrors LAMMPS's AtomVecLine.  Every rod with ``line[i] >= 0`` owns bonus entry
``line[i]`` and ``ilocal[line[i]] == i`` always holds, for owned rods (entries
``[0, nlocal_bonus)``) and ghosts (the next ``nghost_bonus``).  Point particles
(lineflag 0 in a data file) have ``line == -1``.

Buffers are float64 arrays of shape ``(n, size)``, one row per atom; integer
fields travel as exact float64 values.  All methods take index arrays: there is
no per-rod Python loop.  The column layouts are declared as field lists, as in
LAMMPS's newer AtomVec styles:
"""

import numpy as np

from .errors import DemError
from .kernels import comm as kcomm

FIELDS_COMM = ("x", "theta")                     # kernels/comm.py packs these
FIELDS_COMM_VEL = ("x", "theta", "v", "omega")
FIELDS_REVERSE = ("f", "torque")
FIELDS_BORDER = ("x", "tag", "type", "mask", "molecule", "radius", "rmass",
                 "lineflag", "length", "theta")
FIELDS_BORDER_VEL = FIELDS_BORDER + ("v", "omega")
FIELDS_EXCHANGE = ("x", "tag", "type", "mask", "image", "v", "molecule",
                   "rmass", "radius", "omega", "lineflag", "length", "theta")
FIELDS_RESTART = FIELDS_EXCHANGE

WIDTH = {"x": 2, "v": 2, "f": 2, "image": 2}
BONUS_FIELDS = ("lineflag", "length", "theta")


def layout(fields):
    """Column slices of each field in a buffer row."""
    cols, m = {}, 0
    for name in fields:
        w = WIDTH.get(name, 1)
        cols[name] = slice(m, m + w) if w > 1 else m
        m += w
    return cols, m


class AtomVecLine:
    size_forward = layout(FIELDS_COMM)[1]
    size_reverse = layout(FIELDS_REVERSE)[1]
    size_border = layout(FIELDS_BORDER)[1]
    size_data_atom = 8       # id molecule type lineflag density x y z
    size_data_bonus = 5      # id x1 y1 x2 y2
    size_data_vel = 7        # id vx vy vz wx wy wz

    def __init__(self, atom):
        self.atom = atom
        self.nlocal_bonus = 0
        self.nghost_bonus = 0
        self.length = np.zeros(0)
        self.theta = np.zeros(0)
        self.ilocal = np.zeros(0, np.int64)
        self.grow_bonus(1)      # never empty: lookups of points index entry 0

    # ---- bonus storage ---------------------------------------------------
    def grow_bonus(self, n):
        if n <= len(self.length):
            return
        nmax = max(n, len(self.length) * 3 // 2, 1024)
        for name in ("length", "theta", "ilocal"):
            old = getattr(self, name)
            new = np.zeros(nmax, old.dtype)
            new[: len(old)] = old
            setattr(self, name, new)

    def _append_bonus(self, atoms, length, theta):
        """New bonus entries at the end of the table for local indices ``atoms``."""
        nb = self.nlocal_bonus + self.nghost_bonus
        k = len(atoms)
        self.grow_bonus(nb + k)
        self.length[nb:nb + k] = length
        self.theta[nb:nb + k] = theta
        self.ilocal[nb:nb + k] = atoms
        self.atom.line[atoms] = np.arange(nb, nb + k, dtype=np.int32)
        return k

    def clear_bonus(self):
        """Forget ghost bonus entries (called before borders are rebuilt)."""
        self.nghost_bonus = 0

    def copy(self, src):
        """Owned atoms become ``old[src]`` in that order (src: distinct owned
        indices); atoms not listed are deleted with their bonus entries.

        This is LAMMPS's copy() for a whole permutation or compaction at once
        (exchange, sorting); ghosts must have been cleared.
        """
        atom = self.atom
        if atom.nghost:
            raise RuntimeError("AtomVecLine.copy with ghosts present")
        src = np.asarray(src, np.int64)
        k = len(src)
        for name in _peratom_names():
            arr = getattr(atom, name)
            arr[:k] = arr[src]
        for fix in atom.extra:
            fix.copy_arrays(src)
        atom.nlocal = k
        has = atom.line[:k] >= 0
        self.copy_bonus(atom.line[:k][has], np.flatnonzero(has))

    def copy_bonus(self, entries, owners):
        """Owned bonus table becomes ``old[entries]``, owned by ``owners``."""
        entries = np.asarray(entries, np.int64)
        k = len(entries)
        self.length[:k] = self.length[entries]
        self.theta[:k] = self.theta[entries]
        self.ilocal[:k] = owners
        self.atom.line[owners] = np.arange(k, dtype=np.int32)
        self.nlocal_bonus = k
        self.nghost_bonus = 0

    def set_length(self, i, value):
        """Set rod length of owned atoms ``i`` (0 turns a rod into a point)."""
        atom = self.atom
        i = np.asarray(i, np.int64)
        value = np.broadcast_to(np.asarray(value, np.float64), i.shape)
        if self.nghost_bonus:
            raise RuntimeError("set_length with ghost bonus entries present")
        line = atom.line
        has = line[i] >= 0
        make = (~has) & (value > 0)
        keep = has & (value > 0)
        drop = has & (value == 0)
        self.length[line[i[keep]]] = value[keep]
        if make.any():
            self._append_bonus(i[make], value[make], 0.0)
            self.nlocal_bonus += int(make.sum())
        if drop.any():
            line[i[drop]] = -1
            live = np.flatnonzero(line[: atom.nlocal] >= 0)
            self.copy_bonus(line[live], live)
        atom.radius[i] = np.where(value > 0, 0.5 * value, 0.5)

    # ---- generic pack / unpack -------------------------------------------
    def _pack(self, fields, idx, shift=None, vshift=None):
        atom = self.atom
        cols, size = layout(fields)
        buf = np.empty((len(idx), size))
        line = atom.line[idx]
        isline = line >= 0
        for name in fields:
            c = cols[name]
            if name == "lineflag":
                buf[:, c] = isline
            elif name in ("length", "theta"):
                buf[:, c] = np.where(isline, getattr(self, name)[line], 0.0)
            else:
                buf[:, c] = getattr(atom, name)[idx]
        if shift is not None:
            buf[:, cols["x"]] += shift
        if vshift is not None and "v" in cols:
            buf[:, cols["v"]] += vshift
        return buf

    def _unpack_into(self, fields, first, buf):
        """Write buffer rows into atoms first..first+n (no bonus changes)."""
        atom = self.atom
        cols, _ = layout(fields)
        n = len(buf)
        for name in fields:
            if name in BONUS_FIELDS:
                continue
            arr = getattr(atom, name)
            arr[first:first + n] = buf[:, cols[name]]
        return cols

    # ---- borders (ghost creation) ----------------------------------------
    def pack_border(self, idx, shift=None):
        return self._pack(FIELDS_BORDER, idx, shift)

    def pack_border_vel(self, idx, shift=None, vshift=None):
        return self._pack(FIELDS_BORDER_VEL, idx, shift, vshift)

    def unpack_border(self, buf, vel=False):
        """Append ghosts; their bonus entries follow the existing ones."""
        atom = self.atom
        fields = FIELDS_BORDER_VEL if vel else FIELDS_BORDER
        first = atom.nall
        n = len(buf)
        atom.grow(first + n)
        cols = self._unpack_into(fields, first, buf)
        atom.nghost += n
        self._bonus_from_rows(first, buf, cols, ghost=True)

    def copy_border(self, idx, shift, vshift=None, vel=False):
        """Append ghosts that are images of this rank's own atoms ``idx`` (a
        swap to the rank itself): the border fields copied in one kernel
        (kernels/comm.copy_border, which lists them), the same values as
        unpack_border(pack_border(...)) without the buffer."""
        atom = self.atom
        first = atom.nall
        n = len(idx)
        atom.grow(first + n)
        nb = self.nlocal_bonus + self.nghost_bonus
        self.grow_bonus(nb + n)
        self.nghost_bonus += kcomm.copy_border(
            atom.x, atom.tag, atom.type, atom.mask, atom.molecule, atom.radius, atom.rmass,
            atom.v, atom.omega, atom.line, self.length, self.theta, self.ilocal,
            np.asarray(idx, np.int64), first, float(shift[0]), float(shift[1]), nb, vel)
        if vel and vshift is not None:
            atom.v[first:first + n] += vshift
        atom.nghost += n

    def _bonus_from_rows(self, first, buf, cols, ghost):
        atom = self.atom
        n = len(buf)
        flag = buf[:, cols["lineflag"]] != 0
        atom.line[first:first + n] = -1
        rows = np.flatnonzero(flag)
        k = self._append_bonus(first + rows, buf[rows, cols["length"]],
                               buf[rows, cols["theta"]])
        if ghost:
            self.nghost_bonus += k
        else:
            self.nlocal_bonus += k

    # ---- exchange (migration) and restart ------------------------------------
    def pack_exchange(self, idx):
        buf = self._pack(FIELDS_EXCHANGE, idx)
        extra = [fix.pack_exchange(idx) for fix in self.atom.extra]
        return np.hstack([buf] + extra) if extra else buf

    def unpack_exchange(self, buf):
        """Append migrated atoms as owned atoms (ghosts must be cleared)."""
        first = self.atom.nlocal
        n = self._append_owned(FIELDS_EXCHANGE, buf)
        m = layout(FIELDS_EXCHANGE)[1]
        for fix in self.atom.extra:
            m += fix.unpack_exchange(first, buf[:, m:])
        return n

    def _append_owned(self, fields, buf):
        atom = self.atom
        if atom.nghost:
            raise RuntimeError("appending owned atoms with ghosts present")
        first = atom.nlocal
        n = len(buf)
        atom.grow(first + n)
        cols = self._unpack_into(fields, first, buf)
        atom.nlocal += n
        self._bonus_from_rows(first, buf, cols, ghost=False)
        return n

    def pack_restart(self, idx):
        """Restart rows of owned atoms ``idx`` (FIELDS_RESTART columns).  Per-atom
        state of ``atom.extra`` fixes is written by dem2d/restart/ as tables
        keyed by tag (the fixes' own ``pack_restart()``)."""
        return self._pack(FIELDS_RESTART, idx)

    def unpack_restart(self, buf):
        """Append owned atoms from FIELDS_RESTART rows (per-atom fix state is
        given back by the restart reader once the fixes exist)."""
        return self._append_owned(FIELDS_RESTART, buf)

    # ---- data file -------------------------------------------------------------
    def data_atom(self, tags, values, coords):
        """Append owned atoms from ``Atoms # line`` rows.

        values: float array (n, 4) = molecule type lineflag density;
        coords: (n, 2).  Density stays in rmass until data_atom_bonus.
        """
        atom = self.atom
        n = len(tags)
        first = atom.nlocal
        atom.grow(first + n)
        sl = slice(first, first + n)
        mol, typ, flag, dens = values.T
        if np.any((typ < 1) | (typ > atom.ntypes)):
            raise DemError("Invalid atom type in Atoms section of data file")
        if np.any((flag != 0) & (flag != 1)):
            raise DemError("Invalid lineflag in Atoms section of data file")
        if np.any(~(dens > 0)):
            raise DemError("Invalid density in Atoms section of data file")
        atom.tag[sl] = tags
        atom.molecule[sl] = mol
        atom.type[sl] = typ
        atom.mask[sl] = 1
        atom.image[sl] = 0
        atom.x[sl] = coords
        atom.v[sl] = 0.0
        atom.omega[sl] = 0.0
        point = flag == 0
        atom.radius[sl] = np.where(point, 0.5, 0.0)
        atom.rmass[sl] = np.where(point, dens * 4.0 * np.pi / 3.0 * 0.125, dens)
        # lineflag 1 marks "expects a Lines entry": line = -2 until it arrives
        atom.line[sl] = np.where(point, -1, -2)
        atom.nlocal += n

    def data_atom_bonus(self, i, ends):
        """Attach ``Lines`` rows (x1 y1 x2 y2) to owned atoms ``i``."""
        atom = self.atom
        if np.any(atom.line[i] != -2):
            raise DemError("Assigning line parameters to non-line atom or twice")
        d = ends[:, 2:4] - ends[:, 0:2]
        length = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])   # as LAMMPS
        if np.any(~(length > 0)):
            raise DemError("Line segment of zero length in Lines section")
        # atan2, not LAMMPS's acos(dx/l): exact to an ulp near 0 and pi, where
        # acos loses ~1e-10 (write_data -> read_data keeps every rod)
        theta = np.arctan2(d[:, 1], d[:, 0])
        theta = np.where(theta == -np.pi, np.pi, theta)     # (-pi, pi]
        centre = 0.5 * (ends[:, 0:2] + ends[:, 2:4])
        delta = np.hypot(*(centre - atom.x[i]).T)
        if np.any(delta / length > 0.001):
            raise DemError("Inconsistent line segment in data file")
        atom.x[i] = centre
        atom.radius[i] = 0.5 * length
        atom.rmass[i] *= length
        self._append_bonus(i, length, theta)
        self.nlocal_bonus += len(i)

    def data_vel(self, i, values):
        """``Velocities`` rows: vx vy vz wx wy wz (z of v, x/y of omega unused)."""
        self.atom.v[i] = values[:, 0:2]
        self.atom.omega[i] = values[:, 5]

    def pack_data(self):
        """Rows for ``write_data``: tag, molecule, type, lineflag, density, x, y, image."""
        atom = self.atom
        n = atom.nlocal
        line = atom.line[:n]
        isline = line >= 0
        length = np.where(isline, self.length[np.maximum(line, 0)], 1.0)
        point_vol = 4.0 * np.pi / 3.0 * atom.radius[:n] ** 3
        dens = np.where(isline, atom.rmass[:n] / length, atom.rmass[:n] / point_vol)
        return dict(tag=atom.tag[:n].copy(), molecule=atom.molecule[:n].copy(),
                    type=atom.type[:n].copy(), lineflag=isline.astype(int),
                    density=dens, x=atom.x[:n].copy(), image=atom.image[:n].copy())

    # ---- derived per-atom quantities -------------------------------------------
    def endpoints(self, n):
        """end1, end2 of the first n atoms ((n, 2) each); points have end1 = end2 = x."""
        atom = self.atom
        line = atom.line[:n]
        isline = line >= 0
        half = np.where(isline, 0.5 * self.length[np.maximum(line, 0)], 0.0)
        th = np.where(isline, self.theta[np.maximum(line, 0)], 0.0)
        t = np.stack([np.cos(th), np.sin(th)], axis=1) * half[:, None]
        return atom.x[:n] - t, atom.x[:n] + t

    def property(self, word, n):
        """Per-atom bonus-derived values by compute property/atom name."""
        line = self.atom.line[:n]
        isline = line >= 0
        if word in ("length", "theta"):
            return np.where(isline, getattr(self, word)[np.maximum(line, 0)], 0.0)
        if word in ("end1z", "end2z"):          # every end lies in the plane z = 0
            return np.zeros(n)
        if word in ("end1x", "end1y", "end2x", "end2y"):
            e1, e2 = self.endpoints(n)
            e = e1 if word[3] == "1" else e2
            # LAMMPS reports 0 for a point particle's ends, not its centre
            return np.where(isline, e[:, 0 if word[-1] == "x" else 1], 0.0)
        return None

    def check_bonus(self):
        """The invariant ``ilocal[line[i]] == i`` for owned and ghost atoms."""
        atom = self.atom
        n = atom.nall
        line = atom.line[:n]
        has = np.flatnonzero(line >= 0)
        nb = self.nlocal_bonus + self.nghost_bonus
        ok = (len(has) == nb and np.all(line[has] < nb)
              and np.all(self.ilocal[line[has]] == has)
              and np.sum(line[: atom.nlocal] >= 0) == self.nlocal_bonus)
        return bool(ok)

    def memory_usage(self):
        atom = self.atom
        total = sum(getattr(atom, name).nbytes for name in _peratom_names())
        return total + self.length.nbytes + self.theta.nbytes + self.ilocal.nbytes


def _peratom_names():
    from .atom import PERATOM
    return tuple(PERATOM)
