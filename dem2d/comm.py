"""MPI decomposition and ghost traffic (LAMMPS's CommBrick), 2D.

A Px x Py Cartesian grid of equal subdomains.  ``exchange`` migrates owned rods
whose centres left the subdomain; ``borders`` builds ghosts as a sequence of
swaps (per dimension, per hop, left then right); ``forward_comm`` replays the
swaps to refresh ghost x and theta (and v, omega with ``comm_modify vel yes``);
``reverse_comm`` replays them backwards to sum ghost forces and torques onto
their owners.  One rank runs the same swaps, sending to itself without MPI;
consecutive swaps to the rank itself are replayed by one kernel call, with no
buffers (``SelfRun``), and the two swaps of a hop to the same other rank (2
ranks along a periodic dimension) travel as one message each way (``Remote``).

Triclinic boxes (tilt xy) are cut in fractional ("lamda") coordinates, as
LAMMPS does: ``sublo``/``subhi`` are then lamda bounds, subdomains are slabs of
the parallelogram, and exchange/borders compare ``domain.owner_coords(x)``.
The ghost cutoff in lamda units is the Cartesian cutoff times the norm of the
corresponding row of h^-1 (distance between planes of constant lamda).
Every swap remembers its periodic image offset ``pbc`` (integers); the
Cartesian shift (n_x Lx + n_y xy, n_y Ly) and, with ``fix deform remap v``, the
velocity shift (h_rate . n) are recomputed from the current box at each
forward_comm, so a deforming box needs no re-borders for them to be right.

Cuts between subdomains are per-dimension arrays of split fractions
(``splits[d]``, P_d + 1 increasing values from 0 to 1, LAMMPS's xsplit/ysplit),
uniform unless ``balance``/``fix balance`` moved them; ``migrate`` then sends
every rod straight to its owner (all-to-all), however far the cuts moved.
"""

import math

import numpy as np
from mpi4py import MPI

from .errors import DemError
from .jit import register_warmup_call
from .kernels import comm as kcomm


class Swap:
    __slots__ = ("sendproc", "recvproc", "sendlist", "pbc", "first", "nrecv", "hop")

    def __init__(self, sendproc, recvproc, sendlist, pbc, first, nrecv, hop):
        self.sendproc = sendproc
        self.recvproc = recvproc
        self.sendlist = sendlist
        self.pbc = pbc
        self.first = first
        self.nrecv = nrecv
        self.hop = hop          # (dimension, hop): the two swaps of a hop share it


class SwapRun:
    """Consecutive swaps as flat arrays: their send lists one after another
    (``start``: where each swap's begins), first ghost and image of each."""
    __slots__ = ("swaps", "sendlist", "start", "first", "pbc")

    def __init__(self, swaps):
        self.swaps = swaps
        # unsigned: the pack loops index with them and no wrap-around test
        self.sendlist = np.concatenate([s.sendlist for s in swaps]).astype(np.uint64)
        self.start = np.cumsum([0] + [len(s.sendlist) for s in swaps]).astype(np.uint64)
        self.first = np.array([s.first for s in swaps], np.uint64)
        self.pbc = np.array([s.pbc for s in swaps], float).reshape(len(swaps), 2)


class Remote(SwapRun):
    """A run of swaps exchanged with one other rank as one message each way:
    one swap, or the two swaps of a hop when both go to and come from the
    same rank (a periodic dimension cut in two; the second swap's atoms were
    never received by the first, and the other rank bundles the same two in
    the same order).  Flat send lists and buffers kept from borders to the
    next borders, so forward and reverse comm are one pack kernel, one
    Sendrecv and one unpack kernel each, with nothing allocated per step."""
    __slots__ = ("dest", "src", "rstart", "nsend", "nrecv", "fsend", "frecv", "rsend",
                 "rrecv")

    def __init__(self, swaps):
        super().__init__(swaps)
        self.dest, self.src = swaps[0].sendproc, swaps[0].recvproc
        self.rstart = np.cumsum([0] + [s.nrecv for s in swaps]).astype(np.uint64)
        self.nsend, self.nrecv = int(self.start[-1]), int(self.rstart[-1])
        self.fsend, self.frecv = None, None
        self.rsend, self.rrecv = np.empty((self.nrecv, 3)), np.empty((self.nsend, 3))

    def forward_buffers(self, width):
        """Send and receive buffers of forward comm (3 or 6 columns)."""
        if self.fsend is None or self.fsend.shape[1] != width:
            self.fsend = np.empty((self.nsend, width))
            self.frecv = np.empty((self.nrecv, width))
        return self.fsend, self.frecv


class SelfRun(SwapRun):
    """Consecutive swaps a rank sends to itself, so that forward and reverse
    comm replay them in one kernel call each (and each swap as a Remote to
    itself, for the velocity shifts of ``fix deform remap v``, which go
    through a buffer)."""
    __slots__ = ("_singles",)

    def __init__(self, swaps):
        super().__init__(swaps)
        self._singles = None

    @property
    def singles(self):
        """The swaps as Remotes to this rank, made when first needed."""
        if self._singles is None:
            self._singles = tuple(Remote([s]) for s in self.swaps)
        return self._singles


class Comm:
    def __init__(self, sim):
        self.sim = sim
        self.world = sim.world
        self.me = sim.me
        self.nprocs = sim.nprocs
        self.user_procgrid = [0, 0]
        self.ghost_velocity = False
        self.cutghostuser = 0.0
        self.procgrid = None
        self.splits = None
        self.swaps = []
        self.plan = []
        self.cutghost = 0.0

    # ---- commands --------------------------------------------------------
    def set_processors(self, args):
        if self.sim.domain.box_exist:
            raise DemError("Processors command after simulation box is defined")
        if len(args) < 2:
            raise DemError("Illegal processors command")
        grid = []
        for word in args[:2]:
            if word == "*":
                grid.append(0)
            else:
                try:
                    grid.append(int(word))
                except ValueError:
                    raise DemError(f"Illegal processors value {word}")
                if grid[-1] < 1:
                    raise DemError("Illegal processors value {word}")
        if len(args) >= 3 and args[2] not in ("1", "*"):
            raise DemError("Processors z must be 1 for 2d simulation")
        self.user_procgrid = grid

    def modify_params(self, args):
        i = 0
        while i < len(args):
            key = args[i]
            if i + 1 >= len(args):
                raise DemError(f"Illegal comm_modify command: {key} needs a value")
            val = args[i + 1]
            if key == "vel":
                if val not in ("yes", "no"):
                    raise DemError("Illegal comm_modify vel value")
                self.ghost_velocity = val == "yes"
            elif key == "cutoff":
                try:
                    self.cutghostuser = float(val)
                except ValueError:
                    raise DemError(f"Illegal comm_modify cutoff {val}")
                if not 0 <= self.cutghostuser < math.inf:
                    raise DemError("Invalid cutoff in comm_modify command")
            elif key == "mode":
                if val != "single":
                    raise DemError("comm_modify mode multi is not supported")
            else:
                raise DemError(f"Illegal comm_modify keyword {key}")
            i += 2

    # ---- grid --------------------------------------------------------------
    def set_proc_grid(self):
        """Choose Px x Py (fewest subdomain edges for this box) and the Cartesian comm."""
        prd = self.sim.domain.prd
        px, py = self.user_procgrid
        best = None
        for a in range(self.nprocs, 0, -1):
            if self.nprocs % a:
                continue
            b = self.nprocs // a
            if (px and a != px) or (py and b != py):
                continue
            cost = (a - 1) * prd[1] + (b - 1) * prd[0]   # total length of cuts
            if best is None or cost < best[0] - 1e-12:
                best = (cost, a, b)
        if best is None:
            raise DemError(f"Processors grid {px}x{py} does not match "
                           f"{self.nprocs} MPI tasks")
        self.procgrid = [best[1], best[2]]
        periods = [bool(self.sim.domain.periodicity[0]),
                   bool(self.sim.domain.periodicity[1])]
        self.cart = self.world.Create_cart(self.procgrid, periods=periods,
                                           reorder=False)
        self.myloc = list(self.cart.Get_coords(self.cart.Get_rank()))
        self.procneigh = [self.cart.Shift(d, 1) for d in range(2)]
        self.rankgrid = np.array([[self.cart.Get_cart_rank([i, j])
                                   for j in range(self.procgrid[1])]
                                  for i in range(self.procgrid[0])], np.int64)
        self.splits = [self.uniform_split(d) for d in range(2)]
        self.set_subdomain()
        self.sim.message(f"  {self.procgrid[0]} by {self.procgrid[1]} by 1 MPI "
                         "processor grid")

    def uniform_split(self, d):
        p = self.procgrid[d]
        return np.arange(p + 1) / p

    def set_splits(self, splits):
        """New cut fractions (one array per dimension); subdomains follow.
        Owned rods must then be moved with ``migrate``."""
        for d in range(2):
            s = np.asarray(splits[d], float)
            if (len(s) != self.procgrid[d] + 1 or s[0] != 0.0 or s[-1] != 1.0
                    or np.any(np.diff(s) <= 0)):
                raise DemError("Invalid sub-domain splits")
            self.splits[d] = s.copy()
        self.set_subdomain()

    def cut_bounds(self, d):
        """Sub-domain boundaries along d in owner coordinates (P_d + 1 values)."""
        dom = self.sim.domain
        s = self.splits[d]
        if dom.triclinic:
            return s.copy()
        b = dom.boxlo[d] + dom.prd[d] * s
        b[0], b[-1] = dom.boxlo[d], dom.boxhi[d]
        return b

    def set_subdomain(self):
        if self.splits is None:
            return
        lo, hi = np.empty(2), np.empty(2)
        for d in range(2):
            b = self.cut_bounds(d)
            lo[d], hi[d] = b[self.myloc[d]], b[self.myloc[d] + 1]
        self.sublo, self.subhi = lo, hi

    def min_width(self, d):
        """Thinnest subdomain along d, in owner coordinates (for the ghost hops)."""
        return float(np.diff(self.cut_bounds(d)).min())

    def owner_ranks(self, x):
        """Rank that owns each centre x (n, 2) under the current cuts; centres
        outside the box in a non-periodic dimension go to the edge rank."""
        xo = self.sim.domain.owner_coords(x)
        loc = []
        for d in range(2):
            b = self.cut_bounds(d)
            i = np.searchsorted(b[1:-1], xo[:, d], side="right")
            loc.append(i)
        return self.rankgrid[loc[0], loc[1]]

    # ---- migrate (all-to-all) ------------------------------------------------
    def migrate(self):
        """Send every owned rod straight to the rank whose subdomain holds its
        centre (one all-to-all), e.g. after the cuts moved.  Clears ghosts."""
        atom, avec = self.sim.atom, self.sim.atom.avec
        atom.nghost = 0
        avec.clear_bonus()
        self.swaps = []
        self.plan = []
        if self.nprocs == 1:
            return 0
        n = atom.nlocal
        dest = self.owner_ranks(atom.x[:n])
        me = self.cart.Get_rank()
        leave = dest != me
        idx = np.flatnonzero(leave)
        idx = idx[np.argsort(dest[idx], kind="stable")]
        buf = np.ascontiguousarray(avec.pack_exchange(idx), dtype=float)
        width = buf.shape[1]
        if len(idx):
            avec.copy(np.flatnonzero(~leave))
        scount = np.bincount(dest[idx], minlength=self.nprocs).astype(np.int64)
        rcount = np.empty_like(scount)
        self.cart.Alltoall(scount, rcount)
        sdispl = np.concatenate([[0], np.cumsum(scount)[:-1]])
        rdispl = np.concatenate([[0], np.cumsum(rcount)[:-1]])
        rbuf = np.empty((int(rcount.sum()), width))
        self.cart.Alltoallv([buf, scount * width, sdispl * width, MPI.DOUBLE],
                            [rbuf, rcount * width, rdispl * width, MPI.DOUBLE])
        if len(rbuf):
            avec.unpack_exchange(rbuf)
        return int(self.world.allreduce(len(idx)))

    # ---- exchange ------------------------------------------------------------
    def exchange(self):
        """Move owned rods whose centre left the subdomain to the neighbour that owns it.

        Rods outside the box in a non-periodic dimension are dropped (lost).
        """
        atom, avec = self.sim.atom, self.sim.atom.avec
        atom.nghost = 0
        avec.clear_bonus()
        dom = self.sim.domain
        for d in range(2):
            n = atom.nlocal
            xd = dom.owner_coords(atom.x[:n])[:, d]
            leave = (xd < self.sublo[d]) | (xd >= self.subhi[d])
            if not leave.any() and self.procgrid[d] == 1:
                continue
            idx = np.flatnonzero(leave)
            buf = avec.pack_exchange(idx) if self.procgrid[d] > 1 else None
            if len(idx):
                avec.copy(np.flatnonzero(~leave))
            if self.procgrid[d] == 1:
                continue
            lo_proc, hi_proc = self.procneigh[d]
            received = [self._sendrecv(buf, lo_proc, hi_proc, 10 + d)]
            # both directions, unless both neighbours are the same rank
            # (periodic, 2 ranks); with a fixed boundary one side is PROC_NULL
            if lo_proc != hi_proc:
                received.append(self._sendrecv(buf, hi_proc, lo_proc, 20 + d))
            for rbuf in received:
                if rbuf is None or not len(rbuf):
                    continue
                xr = dom.owner_coords(rbuf[:, 0:2])[:, d]
                keep = (xr >= self.sublo[d]) & (xr < self.subhi[d])
                avec.unpack_exchange(rbuf[keep])

    # ---- ghosts --------------------------------------------------------------
    def borders(self):
        """Build all ghosts as swaps and remember them for forward/reverse comm."""
        atom, avec = self.sim.atom, self.sim.atom.avec
        dom = self.sim.domain
        vel = self.ghost_velocity
        pack = avec.pack_border_vel if vel else avec.pack_border
        atom.nghost = 0
        avec.clear_bonus()
        self.swaps = []
        cuts = self.ghost_cutoffs()
        me = self.cart.Get_rank()
        for d in range(2):
            c = cuts[d]
            # the same number of hops on every rank: the thinnest slab decides
            width = self.min_width(d)
            need = int(math.ceil(c / width)) if c > 0 else 0
            if not dom.periodicity[d]:
                need = min(need, self.procgrid[d] - 1)
            cand_lo = cand_hi = np.arange(atom.nall)
            lo_proc, hi_proc = self.procneigh[d]
            at_lo = self.myloc[d] == 0
            at_hi = self.myloc[d] == self.procgrid[d] - 1
            for hop in range(need):
                new = []
                for sign, cand in ((-1, cand_lo), (+1, cand_hi)):
                    # one column, not the (n, 2) rows (5x cheaper), unless
                    # a tilted box needs both coordinates for its lamda
                    xd = dom.owner_coords(atom.x[cand])[:, d] if dom.triclinic \
                        else atom.x[cand, d]
                    if sign < 0:
                        sel = cand[xd < self.sublo[d] + c]
                        edge, dest, src = at_lo, lo_proc, hi_proc
                    else:
                        sel = cand[xd >= self.subhi[d] - c]
                        edge, dest, src = at_hi, hi_proc, lo_proc
                    pbc = np.zeros(2, np.int64)
                    if edge:
                        if not dom.periodicity[d]:
                            sel = sel[:0]
                        pbc[d] = -sign
                    vs = self.vshift(pbc, sel) if vel else None
                    first = atom.nall
                    if dest == src == me:
                        avec.copy_border(sel, self.shift(pbc), vs, vel)
                    else:
                        buf = pack(sel, self.shift(pbc), vs) if vel else \
                            pack(sel, self.shift(pbc))
                        rbuf = self._sendrecv(buf, dest, src, 30 + d)
                        if rbuf is not None and len(rbuf):
                            avec.unpack_border(rbuf, vel=vel)
                    nrecv = atom.nall - first
                    self.swaps.append(Swap(dest, src, sel, pbc, first, nrecv, (d, hop)))
                    new.append(np.arange(first, first + nrecv))
                # next hop forwards what arrived from the opposite side:
                # down what came from above (new[0]), up what came from below
                cand_lo, cand_hi = new[0], new[1]
        self.plan = self._make_plan()

    def _make_plan(self):
        """The swaps in order, runs of swaps to this rank itself merged into
        one SelfRun each (the only kind on one rank), every other swap a
        Remote, the two swaps of a hop to and from one other rank one Remote."""
        me = self.cart.Get_rank()
        plan, run, remote = [], [], []
        for sw in self.swaps:
            if sw.sendproc == me and sw.recvproc == me:
                run.append(sw)
                continue
            if run:
                plan.append(SelfRun(run))
                run = []
            last = remote[-1] if remote and plan and plan[-1] is remote[-1] else None
            if last is not None and len(last) == 1 and last[0].hop == sw.hop and \
                    last[0].sendproc == last[0].recvproc == sw.sendproc == sw.recvproc:
                last.append(sw)
                continue
            remote.append([sw])
            plan.append(remote[-1])
        if run:
            plan.append(SelfRun(run))
        return [Remote(p) if isinstance(p, list) else p for p in plan]

    def forward_comm(self):
        """Refresh ghost x, theta (and v, omega if ghost velocities are on)."""
        atom = self.sim.atom
        theta = atom.avec.theta
        dom = self.sim.domain
        vel = self.ghost_velocity
        vremap = vel and dom.deform_vremap
        lx, ly = dom.prd
        for s in self.plan:
            if isinstance(s, SelfRun) and not vremap:
                kcomm.forward_self(atom.x, atom.v, atom.omega, atom.line, theta,
                                   s.sendlist, s.start, s.first, s.pbc, lx, ly, dom.xy,
                                   vel)
                continue
            # swap by swap: a later swap to the rank itself may send ghosts
            # an earlier one made
            for r in (s.singles if isinstance(s, SelfRun) else (s,)):
                self._forward_remote(r, vel, vremap, lx, ly)

    def _forward_remote(self, r, vel, vremap, lx, ly):
        """One Remote's forward comm: pack, (velocity shifts,) send, unpack."""
        atom = self.sim.atom
        theta = atom.avec.theta
        xy = self.sim.domain.xy
        send, recv = r.forward_buffers(6 if vel else 3)
        kcomm.pack_forward(atom.x, atom.v, atom.omega, atom.line, theta, r.sendlist,
                           r.start, r.pbc, lx, ly, xy, vel, send)
        if vremap:
            for k, sw in enumerate(r.swaps):
                vs = self.vshift(sw.pbc, sw.sendlist)
                if vs is not None:
                    send[r.start[k]:r.start[k + 1], 3:5] += vs
        if r.dest == r.src == self.cart.Get_rank():
            recv = send
        else:
            self.cart.Sendrecv(send, dest=r.dest, sendtag=40, recvbuf=recv,
                               source=r.src, recvtag=40)
        kcomm.unpack_forward(atom.x, atom.v, atom.omega, atom.line, theta, r.first,
                             r.rstart, recv, vel)

    def ghost_cutoffs(self):
        """Ghost cutoff per dimension in the units of sublo/subhi."""
        dom = self.sim.domain
        c = self.cutghost
        if not dom.triclinic:
            return (c, c)
        lx, ly = dom.prd
        # rows of h^-1: (1/Lx, -xy/(Lx Ly)) and (0, 1/Ly)
        return (c * math.hypot(1.0 / lx, dom.xy / (lx * ly)), c / ly)

    def shift(self, pbc):
        """Cartesian shift (n_x Lx + n_y xy, n_y Ly) of a swap's images, as two
        floats (no arrays: forward comm asks for it every step and swap)."""
        dom = self.sim.domain
        lx, ly = dom.prd
        nx, ny = int(pbc[0]), int(pbc[1])
        return (nx * lx + ny * dom.xy, ny * ly)

    def vshift(self, pbc, sendlist):
        """Velocity shift of a swap's images with ``fix deform remap v``."""
        dom = self.sim.domain
        if not dom.deform_vremap or not (pbc[0] or pbc[1]):
            return None
        dv = dom.velocity_shift(pbc)
        mask = self.sim.atom.mask[sendlist]
        ingroup = (mask & dom.deform_groupbit) != 0
        if ingroup.all():
            return dv
        return dv[None, :] * ingroup[:, None]

    def forward_comm_array(self, arr):
        """Copy owned rows of a per-atom array (nall, k) onto their ghosts
        (values that need no periodic shift, e.g. velocity increments)."""
        for s in self.swaps:
            buf = np.ascontiguousarray(arr[s.sendlist])
            rbuf = self._exchange_known(buf, s.sendproc, s.recvproc, s.nrecv, 70)
            if s.nrecv:
                arr[s.first:s.first + s.nrecv] = rbuf

    def reverse_comm_array(self, arr):
        """Sum ghost rows of a per-atom array (nall, k) onto their owners."""
        for s in reversed(self.swaps):
            buf = np.ascontiguousarray(arr[s.first:s.first + s.nrecv])
            rbuf = self._exchange_known(buf, s.recvproc, s.sendproc,
                                        len(s.sendlist), 60)
            if len(s.sendlist):
                np.add.at(arr, s.sendlist, rbuf)

    def reverse_comm(self):
        """Sum ghost forces and torques back onto the atoms they are images of."""
        atom = self.sim.atom
        for s in reversed(self.plan):
            if isinstance(s, SelfRun):
                kcomm.reverse_self(atom.f, atom.torque, s.sendlist, s.start, s.first)
                continue
            kcomm.pack_reverse(atom.f, atom.torque, s.first, s.rstart, s.rsend)
            self.cart.Sendrecv(s.rsend, dest=s.src, sendtag=50, recvbuf=s.rrecv,
                               source=s.dest, recvtag=50)
            kcomm.unpack_reverse(atom.f, atom.torque, s.sendlist, s.start, s.rrecv)

    # ---- transport -------------------------------------------------------------
    def allreduce_scalar(self, value, op):
        """One number reduced over all ranks through a buffer (the pickling
        ``allreduce`` costs about 3x as much per call; this one runs every step)."""
        buf = np.array([value])
        self.world.Allreduce(MPI.IN_PLACE, buf, op=op)
        return buf[0].item()

    def allreduce_max(self, values):
        """Several numbers maximised over all ranks in one message."""
        buf = np.array(values, float)
        self.world.Allreduce(MPI.IN_PLACE, buf, op=MPI.MAX)
        return tuple(buf.tolist())

    def _sendrecv(self, buf, dest, source, tag):
        """Send rows to ``dest`` and receive rows from ``source`` (self: a copy)."""
        me = self.cart.Get_rank()
        if dest == me and source == me:
            return buf
        width = buf.shape[1] if buf is not None else 0
        nsend = np.array([len(buf) if buf is not None else 0], np.int64)
        nrecv = np.zeros(1, np.int64)
        self.cart.Sendrecv(nsend, dest=dest, sendtag=tag, recvbuf=nrecv,
                           source=source, recvtag=tag)
        if source == MPI.PROC_NULL:
            nrecv[0] = 0
        rbuf = np.empty((int(nrecv[0]), width))
        sbuf = buf if buf is not None else np.empty((0, width))
        self.cart.Sendrecv(np.ascontiguousarray(sbuf), dest=dest, sendtag=tag + 1,
                           recvbuf=rbuf, source=source, recvtag=tag + 1)
        return rbuf

    def _exchange_known(self, buf, dest, source, nrecv, tag):
        """Sendrecv when the receive count is known from borders (one message)."""
        if dest == source == self.cart.Get_rank():
            return buf
        rbuf = np.empty((nrecv, buf.shape[1]))
        self.cart.Sendrecv(buf, dest=dest, sendtag=tag, recvbuf=rbuf, source=source,
                           recvtag=tag)
        return rbuf

    def memory_usage(self):
        return sum(s.sendlist.nbytes for s in self.swaps)


def _warm_remote():
    """Forward and reverse comm's kernels for another rank (a Remote), with
    the types of its calls: no one-rank warm-up scene reaches them."""
    x, v, omega, theta = np.zeros((1, 2)), np.zeros((1, 2)), np.zeros(1), np.zeros(1)
    line = np.zeros(1, np.int32)
    none, one = np.zeros(0, np.uint64), np.zeros(1, np.uint64)
    lx, ly = np.ones(2)
    for vel in (False, True):
        buf = np.empty((0, 6 if vel else 3))
        kcomm.pack_forward(x, v, omega, line, theta, none, one, np.zeros((0, 2)), lx, ly,
                           0.0, vel, buf)
        kcomm.unpack_forward(x, v, omega, line, theta, none, one, buf, vel)
    kcomm.pack_reverse(x, omega, none, one, np.empty((0, 3)))
    kcomm.unpack_reverse(x, omega, none, one, np.empty((0, 3)))


register_warmup_call(_warm_remote)
