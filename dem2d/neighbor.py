"""Neighbor lists and the decision to rebuild them (LAMMPS's Neighbor).

A rebuild happens on reneighboring steps chosen by ``neigh_modify delay every
check``; with ``check yes`` only when some rod moved more than half the skin
since the last build (for granular styles: some rod end, counting rotation).
A pair style that skips listed pairs still beyond its cutoff (line/lj) gets a
list pruned by segment distance within its sub-cutoff plus a segment skin of
SEGMENT_SKIN x the skin, and a rebuild also when some rod end moved more than
half of that.
"""

import math

import numpy as np

from .args import integer, number
from .errors import DemError
from .jit import preload
from .kernels import neighbor as kn
from .kernels.geometry import rod_ends

# Rod ends move faster than centres (rotation): with the centre skin for the
# segment-pruned list too, line/lj rebuilt it about twice as often as LAMMPS's
# centre criterion; 2.5x the skin for the segments keeps the end trigger rarer
# than the centre one for thermal rods of aspect ratio 5 (a few more listed
# pairs, which the kernel skips while their segments are still far apart).
SEGMENT_SKIN = 2.5


class Neighbor:
    def __init__(self, sim):
        self.sim = sim
        self.skin = 0.3
        self.style = "bin"
        self.delay = 0
        self.every = 1
        self.dist_check = True
        self.once = False
        self.exclude_groups = []      # neigh_modify exclude molecule/intra
        self.exclude_types = []
        self.ago = -1
        self.ncalls = 0
        self.ndanger = 0
        self.lastcall = -1
        self.neigh = np.zeros(1024, np.int64)
        # squared segment distance per entry at the build, and how much closer
        # any two listed rods' segments may have come since (inf: unknown);
        # kept only for pair styles that skip pairs still beyond their cutoff
        self.track_segments = False
        self.segd2 = np.zeros(0)
        self.drift = math.inf
        self.drift_one = math.inf     # how far any one rod point moved (all ranks)
        self.numneigh = np.zeros(0, np.int64)
        self.firstneigh = np.zeros(0, np.int64)
        self.xhold = np.zeros((0, 2))
        self.thetahold = np.zeros(0)
        self.boxhold = None
        self.force_next = False       # set by a tilt flip: rebuild next step
        self.cutneighmax = -1.0       # known at init
        self.rotation = False
        self.skin_seg = self.skin     # segment skin, set at init
        self._bins = None             # bin sort buffers, reused between builds
        self._cand = np.zeros(0, np.uint64)  # one row's centre-cutoff survivors
        self._pairq = None            # build_half's queue of pairs to measure

    def restart_settings(self) -> dict:
        """What the lists were built with, for a restart file: an exact
        continuation needs the same (with the newton and ghost settings)."""
        sim = self.sim
        return dict(skin=self.skin, style=self.style, delay=self.delay, every=self.every,
                    check=bool(self.dist_check), once=bool(self.once),
                    cutneighmax=float(self.cutneighmax), rotation=bool(self.rotation),
                    newton=bool(sim.force.newton_pair), vel=bool(sim.comm.ghost_velocity),
                    cutghost=float(sim.comm.cutghost))

    def restore_build(self, ago: int, lastcall: int, thetahold) -> None:
        """After rebuilding the lists from a restart's positions at the writer's
        last build: the writer's build counters and rod angles at that build."""
        self.ago = ago
        self.lastcall = lastcall
        if thetahold is not None:
            self.thetahold = thetahold.copy()

    # ---- commands --------------------------------------------------------
    def set(self, args):
        if len(args) != 2:
            raise DemError("Illegal neighbor command: expected skin and style")
        self.skin = number(args[0], "skin", "neighbor")
        if self.skin < 0:
            raise DemError("Invalid neighbor skin: must be >= 0")
        if args[1] not in ("bin", "nsq"):
            raise DemError(f"Unknown neighbor style {args[1]}")
        self.style = args[1]

    def modify_params(self, args):
        i = 0
        while i < len(args):
            key = args[i]
            if key in ("delay", "every", "one", "page", "binsize"):
                self.delay_every(key, args[i + 1:i + 2])
                i += 2
            elif key in ("check", "once", "cluster"):
                if i + 1 >= len(args) or args[i + 1] not in ("yes", "no"):
                    raise DemError(f"Illegal neigh_modify {key}: expected yes or no")
                if key == "check":
                    self.dist_check = args[i + 1] == "yes"
                elif key == "once":
                    self.once = args[i + 1] == "yes"
                i += 2
            elif key == "exclude":
                i = self._exclude(args, i + 1)
            else:
                raise DemError(f"Illegal neigh_modify keyword {key}")

    def delay_every(self, key, vals):
        if not vals:
            raise DemError(f"Illegal neigh_modify {key}: missing value")
        parse = number if key == "binsize" else integer
        value = parse(vals[0], key, "neigh_modify")
        if key == "delay":
            if value < 0:
                raise DemError("Illegal neigh_modify delay: must be >= 0")
            self.delay = value
        elif key == "every":
            if value <= 0:
                raise DemError("Illegal neigh_modify every: must be > 0")
            self.every = value

    def _exclude(self, args, i):
        if i >= len(args):
            raise DemError("Illegal neigh_modify exclude")
        kind = args[i]
        # "molecule" is the name LAMMPS gave molecule/intra before 2017; its
        # own examples/ASPHERE/line scripts still use it
        if kind in ("molecule/intra", "molecule"):
            if i + 1 >= len(args):
                raise DemError(f"Illegal neigh_modify exclude {kind}: needs a group")
            self.exclude_groups.append(args[i + 1])
            return i + 2
        if kind == "type":
            if i + 2 >= len(args):
                raise DemError("Illegal neigh_modify exclude type: needs two types")
            a, b = (integer(w, "exclude type", "neigh_modify") for w in args[i + 1:i + 3])
            self.exclude_types.append((a, b))
            return i + 3
        if kind == "none":
            self.exclude_groups, self.exclude_types = [], []
            return i + 1
        raise DemError(f"neigh_modify exclude {kind} is not supported "
                       "(use molecule/intra, type, none)")

    # ---- setup -----------------------------------------------------------------
    def init(self):
        sim = self.sim
        atom, pair = sim.atom, sim.force.pair
        nt = atom.ntypes
        cut = pair.centre_cutoff() if pair is not None else np.zeros((nt + 1, nt + 1))
        self.cutneigh = np.where(cut > 0, cut + self.skin, 0.0)
        self.cutneighsq = self.cutneigh ** 2
        self.cutneighmax = float(self.cutneigh.max()) if cut.size else self.skin
        # pair styles whose terms live on the segments can also prune by
        # segment distance; then rotation moves the ends and counts for the skin
        nt1 = nt + 1
        cutseg = pair.segment_cutoff() if pair is not None else np.zeros((nt1, nt1))
        self.rotation = (pair is not None and pair.needs_rotation_check) or \
            bool(np.any(cutseg > 0))
        self.track_segments = pair is not None and pair.skips_far_pairs and \
            bool(np.any(cutseg > 0))
        self.skin_seg = SEGMENT_SKIN * self.skin if self.track_segments else self.skin
        self.cutsegsq = np.where(cutseg > 0, (cutseg + self.skin_seg) ** 2, 0.0)
        if not self.track_segments:
            self.segd2 = np.zeros(0)
        self.exclude_type = np.zeros((nt + 1, nt + 1), np.bool_)
        for a, b in self.exclude_types:
            if not (1 <= a <= nt and 1 <= b <= nt):
                raise DemError("Invalid atom type in neigh_modify exclude type")
            self.exclude_type[a, b] = self.exclude_type[b, a] = True
        self.exclude_mol_bits = 0
        for name in self.exclude_groups:
            self.exclude_mol_bits |= sim.group.bitmask(name)
        self.newton = sim.force.newton_pair
        self.ago = -1

    # ---- decide / build ----------------------------------------------------------
    def decide(self):
        """True when this step must reneighbor (LAMMPS's Neighbor::decide)."""
        self.ago += 1
        self.drift = self.drift_one = math.inf
        if self.force_next:
            self.force_next = False
            return True
        if self.ago >= self.delay and self.ago % self.every == 0:
            if self.once:
                return False
            if not self.dist_check:
                return True
            return self.check_distance()
        return False

    def checked_every_step(self):
        """Whether every step tests the rebuild distance (``every 1 delay 0
        check yes``, not ``once``): then no centre is more than half the skin
        from where it was at the last build."""
        return self.dist_check and self.every == 1 and self.delay == 0 and not self.once

    def checks_next_step(self):
        """Whether the next decide() reduces the rebuild test over the ranks."""
        ago = self.ago + 1
        return (not self.force_next and self.dist_check and not self.once
                and ago >= self.delay and ago % self.every == 0)

    def preload(self):
        """Load the rebuild test's kernel before the loop (jit.preload)."""
        if self.dist_check:
            preload(kn.max_displacements, self._displacement_args())

    def _displacement_args(self):
        atom = self.sim.atom
        return (atom.x, self.xhold, atom.line, atom.avec.theta, self.thetahold,
                atom.radius, atom.nlocal, self.rotation)

    def check_distance(self):
        dcen, dend = kn.max_displacements(*self._displacement_args())
        skin, skin_seg = self.skin, self.skin_seg
        dbox = self._box_motion()
        if dbox > 0.0:
            # images of rods moved with the box: the pair budget shrinks
            skin, skin_seg = max(skin - dbox, 0.0), max(skin_seg - dbox, 0.0)
        if self.sim.nprocs > 1:
            # with a finite-force check of the last step deferred to here
            # (integrate): whether any rank found a non-finite force
            report = float(self.sim.update.nonfinite_report is not None)
            dcen, dend, report = self.sim.comm.allreduce_max((dcen, dend, report))
            if report:
                from .integrate import raise_reported_nonfinite
                raise_reported_nonfinite(self.sim)
        if not math.isfinite(dend):
            from .integrate import raise_nonfinite
            raise_nonfinite(self.sim, self.sim.update.ntimestep)
        # centres within half the skin keep the centre-cutoff list valid
        # (LAMMPS's test); rod ends within half the segment skin the pruning
        flag = int(dcen > 0.25 * skin * skin or dend > 0.25 * skin_seg * skin_seg)
        self.drift_one = math.sqrt(dend) + dbox
        self.drift = 2.0 * math.sqrt(dend) + dbox
        if flag and self.ago == max(self.every, self.delay):
            self.ndanger += 1
        return bool(flag)

    def _box_state(self):
        dom = self.sim.domain
        lo, hi = dom.boxlo, dom.boxhi
        return (float(lo[0]), float(lo[1]), float(hi[0] - lo[0]), float(hi[1] - lo[1]),
                float(dom.xy))

    def _box_motion(self):
        """Largest change of a periodic image offset (a, b edge vectors) since
        the last build (0 for a box that did not change)."""
        now = self._box_state()
        if self.boxhold is None or now == self.boxhold:
            return 0.0
        d = [a - b for a, b in zip(now, self.boxhold)]
        return abs(d[2]) + math.hypot(d[3], d[4])

    def build(self):
        """Rebuild the half list from the current owned and ghost centres."""
        sim = self.sim
        atom = sim.atom
        n, nall = atom.nlocal, atom.nall
        self.ago = 0
        self.ncalls += 1
        self.drift = self.drift_one = 0.0
        self.lastcall = sim.update.ntimestep
        self.boxhold = self._box_state()
        self.xhold = atom.x[:n].copy()
        self.thetahold = kn.rod_angles(atom.line, atom.avec.theta, n)
        if len(self.numneigh) < n:
            self.numneigh = np.zeros(atom.nmax, np.int64)
            self.firstneigh = np.zeros(atom.nmax, np.int64)
        x = atom.x[:nall]
        if self.cutneighmax <= 0.0:          # no pair style: nothing to list
            self.numneigh[:n] = 0
            self.firstneigh[:n] = 0
            self.nneigh = 0
            return
        if nall:
            lo, hi = kn.bounds(x, nall)
            lo -= 1e-9
            span = hi - lo + 1e-9
        else:
            lo, span = np.zeros(2), np.ones(2)
        binsize = max(self.cutneighmax, 1e-9) if self.style == "bin" else \
            float(span.max()) + 1.0
        nb = np.maximum(np.ceil(span / binsize).astype(np.int64), 1)
        # cap the bin count for sparse or huge boxes
        while nb[0] * nb[1] > 4 * nall + 64:
            binsize *= 2.0
            nb = np.maximum(np.ceil(span / binsize).astype(np.int64), 1)
        bins = self._bin_buffers(nall, int(nb[0] * nb[1]))
        full = kn.bin_atoms(x, atom.tag, nall, lo, binsize, nb[0], nb[1], *bins)
        if len(self._cand) < 9 * full:
            self._cand = np.zeros(9 * full, np.uint64)
        queue = self._queue(2 * len(self._cand))
        ends = rod_ends(atom.x, atom.line, atom.avec.length, atom.avec.theta, nall)
        while True:
            if self.track_segments and len(self.segd2) != len(self.neigh):
                self.segd2 = np.zeros(len(self.neigh))
            need = kn.build_half(x, atom.tag, atom.type, atom.molecule, atom.mask, n,
                                 self.cutneighsq, self.cutneighmax ** 2, *bins,
                                 nb[0], nb[1], self.newton,
                                 self.exclude_mol_bits, self.exclude_type, ends,
                                 self.cutsegsq, self._cand, *queue, self.neigh,
                                 self.numneigh, self.firstneigh, self.segd2)
            if need <= len(self.neigh):
                break
            self.neigh = np.zeros(int(need * 1.2) + 1024, np.int64)
        self.nneigh = need

    def _bin_buffers(self, nall, nbin):
        """The bin sort's arrays (atombin, binstart, order, xb, tagb),
        kept between builds and grown by a quarter when too small."""
        b = self._bins
        if b is None or len(b[0]) < nall or len(b[1]) < nbin + 1:
            na, nbn = nall + nall // 4 + 64, nbin + nbin // 4 + 65
            # order unsigned: the build indexes with it and no wrap-around test
            b = self._bins = (np.zeros(na, np.int64), np.zeros(nbn, np.int64),
                              np.zeros(na, np.uint64), np.zeros((na, 2)),
                              np.zeros(na, np.int64))
        return b

    def _queue(self, need):
        """The pair queue of build_half (segment ends 8 x room, partner,
        segment cutoff, distance): a few thousand pairs, reused."""
        if self._pairq is None or self._pairq[1].shape[0] < need:
            room = max(need, 4096)
            self._pairq = (np.zeros((8, room)), np.zeros(room, np.int64),
                           np.zeros(room), np.zeros(room))
        return self._pairq

    def total_neighbors(self):
        return int(self.sim.world.allreduce(int(self.nneigh)))

    def memory_usage(self):
        return (self.neigh.nbytes + self.numneigh.nbytes + self.firstneigh.nbytes
                + self.segd2.nbytes + self._cand.nbytes
                + sum(a.nbytes for a in (self._bins or ()) + (self._pairq or ())))
