"""``region ID block xlo xhi ylo yhi zlo zhi [side in|out] [units box|lattice]``.

Numbers are in lattice spacings by default (``units lattice``, LAMMPS's
default; spacing 1 until a ``lattice`` command); EDGE and INF are not scaled.
"""

import numpy as np

from ..errors import DemError
from .lattice import spacing
from ..region_shapes import make_region
from ..registry import register

DYNAMIC = {"move", "rotate", "open"}      # a block with these is region_shapes'


class RegionBlock:
    style = "block"

    def __init__(self, sim, rid, args):
        if len(args) < 6:
            raise DemError("Illegal region block command: needs xlo xhi ylo yhi zlo zhi")
        vals, scaled = [], []
        dom = sim.domain
        for k, word in enumerate(args[:6]):
            if word in ("INF", "EDGE"):
                d = k // 2
                if word == "EDGE" and not dom.box_exist:
                    raise DemError("Cannot use region INF or EDGE when box does not exist")
                if d == 2:
                    vals.append(dom.zlo if k % 2 == 0 else dom.zhi) if word == "EDGE" \
                        else vals.append(-np.inf if k % 2 == 0 else np.inf)
                elif word == "EDGE":
                    vals.append(dom.boxlo[d] if k % 2 == 0 else dom.boxhi[d])
                else:
                    vals.append(-np.inf if k % 2 == 0 else np.inf)
            else:
                try:
                    vals.append(float(word))
                except ValueError:
                    raise DemError(f"Expected a number in region block, got '{word}'")
                scaled.append(k)
        units = "lattice"
        for k in range(6, len(args) - 1, 2):
            if args[k] == "units":
                units = args[k + 1]
        if units == "lattice":
            for k in scaled:
                vals[k] *= spacing(sim)[k // 2]
        self.lo = np.array([vals[0], vals[2]])
        self.hi = np.array([vals[1], vals[3]])
        self.zlo, self.zhi = vals[4], vals[5]
        if np.any(self.lo > self.hi) or self.zlo > self.zhi:
            raise DemError("Illegal region block: lo > hi")
        self.interior = True
        i = 6
        while i < len(args):
            key = args[i]
            val = args[i + 1] if i + 1 < len(args) else None
            if key == "side" and val in ("in", "out"):
                self.interior = val == "in"
            elif key == "units" and val in ("box", "lattice"):
                pass
            else:
                raise DemError(f"Illegal region keyword {key}")
            i += 2
        self.id = rid

    def match(self, x):
        inside = np.all((x >= self.lo) & (x <= self.hi), axis=1)
        return inside if self.interior else ~inside


@register("command", "region")
def region_command(sim, args):
    if len(args) < 2:
        raise DemError("Illegal region command")
    rid, style = args[0], args[1]
    if style == "delete":
        if rid not in sim.domain.regions:
            raise DemError(f"Delete region {rid} does not exist")
        del sim.domain.regions[rid]
        return
    if rid in sim.domain.regions:
        raise DemError(f"Reuse of region ID {rid}")
    if style == "block" and not DYNAMIC.intersection(args[2:]):
        sim.domain.regions[rid] = RegionBlock(sim, rid, args[2:])
    else:
        sim.domain.regions[rid] = make_region(sim, rid, style, args[2:])
