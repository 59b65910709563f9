"""``fix ID group deform N dim style args ... [remap x|v|none] [flip yes|no]
[units box|lattice]`` — change the box every N steps (LAMMPS semantics, 2D).

Dimensions ``x``, ``y`` with styles ``final lo hi``, ``delta dlo dhi``,
``scale f``, ``vel v``, ``erate r``, ``trate r``; tilt ``xy`` (triclinic box)
with ``final t``, ``delta dt``, ``vel v``, ``erate r``, ``trate r``.  Targets
are reached at the end of the run, measured from the box at the start of the
run (``final``/``delta``/``scale``/``vel``), or grow at a constant engineering
(``erate``: L = L0 (1 + r t); for xy: xy = xy0 + r t Ly) or true strain rate
(``trate``: L = L0 exp(r t)).

``remap x`` maps the centres of the group's rods affinely with the box
(fractional coordinates kept; theta unchanged); ``remap v`` leaves positions
alone but sets ``domain.deform_vremap``: a ghost image across a periodic
boundary gets velocity v + h_rate . n (Lees-Edwards for xy) and a rod wrapped
across it by ``pbc`` has its velocity shifted likewise; ``remap none`` does
neither.  ``units lattice`` is accepted with lattice spacing 1 (dem2d has no
lattice command).  With ``flip yes`` (default) a tilt beyond +-Lx/2 is
replaced by the equivalent tilt xy -+ Lx: the rods are re-wrapped into the
new box (image flags adjusted so unwrapped positions stay the same) and the
neighbor lists are rebuilt on the next step.
"""

import math

import numpy as np

from ..args import integer, number
from ..errors import DemError
from ..modify import Fix
from ..registry import register

DIM_STYLES = {"final": 2, "delta": 2, "scale": 1, "vel": 1, "erate": 1, "trate": 1}
TILT_STYLES = {"final": 1, "delta": 1, "vel": 1, "erate": 1, "trate": 1}


@register("fix", "deform")
class FixDeform(Fix):
    hooks = ("end_of_step",)

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        if not args:
            raise DemError("Illegal fix deform command: expected N")
        self.nevery = integer(args[0], "N", "fix deform", lo=1)
        self.set = {}
        self.remap = "x"
        self.flip = True
        i = 1
        while i < len(args):
            key = args[i]
            if key in ("x", "y", "xy"):
                table = TILT_STYLES if key == "xy" else DIM_STYLES
                if i + 1 >= len(args) or args[i + 1] not in table:
                    raise DemError(f"Illegal fix deform {key} style "
                                   f"{args[i + 1] if i + 1 < len(args) else ''}")
                style = args[i + 1]
                nv = table[style]
                if i + 2 + nv > len(args):
                    raise DemError(f"Illegal fix deform {key} {style}: missing values")
                vals = [number(w, f"{key} {style}", "fix deform")
                        for w in args[i + 2:i + 2 + nv]]
                self.set[key] = (style, vals)
                i += 2 + nv
            elif key == "z":
                raise DemError("Fix deform z cannot be used in a 2d simulation")
            elif key in ("xz", "yz"):
                raise DemError(f"Fix deform {key} cannot be used in a 2d simulation")
            elif key == "remap":
                if i + 1 >= len(args) or args[i + 1] not in ("x", "v", "none"):
                    raise DemError("Illegal fix deform remap: expected x, v or none")
                self.remap = args[i + 1]
                i += 2
            elif key == "flip":
                if i + 1 >= len(args) or args[i + 1] not in ("yes", "no"):
                    raise DemError("Illegal fix deform flip: expected yes or no")
                self.flip = args[i + 1] == "yes"
                i += 2
            elif key == "units":
                if i + 1 >= len(args) or args[i + 1] not in ("box", "lattice"):
                    raise DemError("Illegal fix deform units: expected box or lattice")
                i += 2
            else:
                raise DemError(f"Illegal fix deform keyword {key}")
        if not self.set:
            raise DemError("Illegal fix deform command: no dimension to deform")
        dom = sim.domain
        if "xy" in self.set and not dom.triclinic:
            raise DemError("Fix deform tilt factors require triclinic box "
                           "(use change_box all triclinic)")
        self.flip_k = 0
        self.restored = None
        self.initial = {"lo0": dom.boxlo.copy(), "hi0": dom.boxhi.copy(), "xy0": dom.xy}

    def init(self):
        sim = self.sim
        dom = sim.domain
        others = [f for f in sim.modify.fixes_by_style("deform") if f is not self]
        if others:
            raise DemError("More than one fix deform")
        dom.deform_vremap = self.remap == "v"
        dom.deform_groupbit = self.groupbit
        self.begin()

    def release(self):
        """unfix: the box stops deforming (no more velocity remap)."""
        dom = self.sim.domain
        dom.deform_vremap = False
        dom.h_rate = np.zeros(3)
        dom.h_ratelo = np.zeros(2)

    def setup(self):
        self.begin()                # the run's step range is known now

    def begin(self):
        """Targets count from the box at the start of the run; a run continued
        with ``run ... start S`` counts from the box at step S, as LAMMPS: the
        box when the fix was defined, or the one saved in a restart file by a
        deformation that started at S (so a restart continues exactly)."""
        sim = self.sim
        dom, up = sim.domain, sim.update
        self.start_step = up.beginstep
        ref = self.restored
        if up.ntimestep == up.beginstep:
            ref = {"lo0": dom.boxlo, "hi0": dom.boxhi, "xy0": dom.xy}
        elif ref is None or int(ref["start"]) != up.beginstep:
            ref = self.initial
        self.lo0 = np.array(ref["lo0"], float)
        self.hi0 = np.array(ref["hi0"], float)
        self.xy0 = float(ref["xy0"])
        elapsed = (up.ntimestep - self.start_step) * up.dt
        _, hi, xy_t, _ = self._targets(elapsed)
        # tilt flips done so far: the current tilt is the target minus k Lx
        self.flip_k = int(round((xy_t - dom.xy) / dom.prd[0])) if dom.triclinic else 0
        self._set_rates(elapsed)

    def write_restart_state(self):
        return {"start": int(self.start_step), "lo0": self.lo0, "hi0": self.hi0,
                "xy0": float(self.xy0)}

    def read_restart_state(self, state):
        self.restored = state

    # ---- targets ---------------------------------------------------------------
    def _total_time(self):
        up = self.sim.update
        return max(up.endstep - self.start_step, 0) * up.dt

    def _targets(self, elapsed):
        """Box (lo, hi, xy) at ``elapsed`` time units after the run start, and
        the rates (dLx, dLy, dxy, dlo_x, dlo_y)."""
        lo, hi = self.lo0.copy(), self.hi0.copy()
        rates = np.zeros(5)
        total = self._total_time()
        frac = elapsed / total if total > 0 else 0.0
        for d, key in enumerate("xy"):
            if key not in self.set:
                continue
            style, vals = self.set[key]
            lo0, hi0 = self.lo0[d], self.hi0[d]
            L0, mid = hi0 - lo0, 0.5 * (lo0 + hi0)
            if style in ("final", "delta", "scale", "vel"):
                if style == "final":
                    lo1, hi1 = vals
                elif style == "delta":
                    lo1, hi1 = lo0 + vals[0], hi0 + vals[1]
                elif style == "scale":
                    lo1, hi1 = mid - 0.5 * vals[0] * L0, mid + 0.5 * vals[0] * L0
                else:
                    lo1, hi1 = lo0 - 0.5 * vals[0] * total, hi0 + 0.5 * vals[0] * total
                lo[d] = lo0 + frac * (lo1 - lo0)
                hi[d] = hi0 + frac * (hi1 - hi0)
                if total > 0:
                    rates[d] = ((hi1 - lo1) - L0) / total
                    rates[3 + d] = (lo1 - lo0) / total
            elif style == "erate":
                L = L0 * (1.0 + vals[0] * elapsed)
                if L <= 0:
                    raise DemError("Final box dimension due to fix deform is < 0.0")
                lo[d], hi[d] = mid - 0.5 * L, mid + 0.5 * L
                rates[d] = vals[0] * L0
                rates[3 + d] = -0.5 * rates[d]
            else:                                   # trate
                L = L0 * math.exp(vals[0] * elapsed)
                lo[d], hi[d] = mid - 0.5 * L, mid + 0.5 * L
                rates[d] = vals[0] * L
                rates[3 + d] = -0.5 * rates[d]
        xy = self.xy0
        if "xy" in self.set:
            style, vals = self.set["xy"]
            ly = hi[1] - lo[1]
            if style in ("final", "delta"):
                xy1 = vals[0] if style == "final" else self.xy0 + vals[0]
                xy = self.xy0 + frac * (xy1 - self.xy0)
                rates[2] = (xy1 - self.xy0) / total if total > 0 else 0.0
            elif style == "vel":
                xy = self.xy0 + vals[0] * elapsed
                rates[2] = vals[0]
            elif style == "erate":
                xy = self.xy0 + vals[0] * elapsed * ly
                rates[2] = vals[0] * ly
            else:
                xy = self.xy0 * math.exp(vals[0] * elapsed)
                rates[2] = vals[0] * xy
        return lo, hi, xy, rates

    def _set_rates(self, elapsed):
        dom = self.sim.domain
        _, _, _, rates = self._targets(elapsed)
        dom.h_rate = rates[:3].copy()
        dom.h_ratelo = rates[3:].copy()

    # ---- the step --------------------------------------------------------------
    def end_of_step(self):
        sim = self.sim
        step = sim.update.ntimestep
        if step % self.nevery:
            return
        dom, atom = sim.domain, sim.atom
        elapsed = (step - self.start_step) * sim.update.dt
        lo, hi, xy_t, rates = self._targets(elapsed)
        if np.any(hi - lo <= 0):
            raise DemError("Final box dimension due to fix deform is < 0.0")
        dom.h_rate = rates[:3].copy()
        dom.h_ratelo = rates[3:].copy()
        lx = hi[0] - lo[0]
        xy = xy_t - self.flip_k * lx
        n = atom.nlocal
        if self.remap == "x":
            sel = (atom.mask[:n] & self.groupbit) != 0
            lam = dom.x2lamda(atom.x[:n][sel])
            bodies = [f for f in sim.modify.fixes.values() if hasattr(f, "deform_box")]
            for f in bodies:            # rigid body centres move with the box too
                f.deform_box(0)
            dom.change_box(lo, hi, xy)
            atom.x[:n][sel] = dom.lamda2x(lam)
            for f in bodies:
                f.deform_box(1)
        else:
            dom.change_box(lo, hi, xy)
        if self.flip and dom.triclinic:
            k = int(np.floor(xy_t / lx + 0.5)) if abs(xy) > 0.5 * lx else self.flip_k
            if k != self.flip_k:
                self.flip_tilt(k - self.flip_k, xy_t - k * lx)
                self.flip_k = k

    def flip_tilt(self, dk, new_xy):
        """Replace b by b - dk a: same lattice of images, new wrapping."""
        sim = self.sim
        dom, atom = sim.domain, sim.atom
        n = atom.nlocal
        dom.change_box(dom.boxlo, dom.boxhi, new_xy)
        atom.image[:n, 0] += dk * atom.image[:n, 1]
        dom.pbc(vremap=False)
        sim.neighbor.force_next = True
