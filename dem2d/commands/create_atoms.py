"""``create_atoms type box|region ID|single x y z|random N seed region-ID|NULL [keywords]``.

LAMMPS's create_atoms for atom style line: every created particle is a point
(lineflag 0) of diameter 1 and density 1 (mass pi/6), molecule 0, at rest;
``set ... length`` turns points into rods.  Keywords: ``basis M type``,
``units box|lattice`` (default lattice: ``single`` coordinates and
``overlap`` are multiplied by the lattice spacings), ``var v set x|y name``
(a point is made only where the equal-style v is non-zero with the internal
variables set to its coordinates), ``remap yes|no`` (a
``single`` point outside a periodic box is wrapped in), ``overlap D`` and
``maxtry N`` (``random``: a candidate closer than D to any particle, periodic
images included, is redrawn, at most N times, default 1000).  ``mol``,
``rotate``, ``subset``, ``ratio``, ``radscale``, ``meshmode`` are refused by
name.  In a tilted (triclinic) box points are
tested in lamda coordinates, as LAMMPS; ``overlap`` is refused there.

The atoms are found as LAMMPS finds them on one rank (lattice points in k, j,
i, basis order over the whole box; ``random`` draws three numbers of a Park
generator warmed up by 30 draws per candidate), numbered in that order after
the largest existing ID, and each rank keeps those its subdomain owns, so the
same atoms with the same IDs come out on any number of ranks.
"""

import numpy as np

from ..args import Args
from .build import add_points, clear_ghosts, max_tag
from ..errors import DemError
from .lattice import spacing
from ..random_park import RanPark
from ..registry import register

EPSILON = 1.0e-6
REFUSED = ("mol", "rotate", "subset", "ratio", "radscale", "meshmode")


@register("command", "create_atoms")
def create_atoms(sim, args):
    if not sim.domain.box_exist:
        raise DemError("Create_atoms command before simulation box is defined")
    a = Args(args, "create_atoms")
    atom, dom = sim.atom, sim.domain
    itype = a.integer("atom type")
    style = a.choice("style", ("box", "region", "single", "random", "mesh"))
    region = None
    if style == "mesh":
        raise a.error("style 'mesh' is not supported by dem2d")
    if style == "region":
        region = _region(sim, a.word("region ID"))
    elif style == "single":
        xone = np.array([a.number("x"), a.number("y"), a.number("z")])
    elif style == "random":
        nrandom = a.integer("N")
        seed = a.integer("seed")
        rid = a.word("region ID")
        region = None if rid == "NULL" else _region(sim, rid)
    lat = dom.lattice
    nbasis = 0 if lat is None or lat.style == "none" else len(lat.basis)
    basistype = [itype] * nbasis
    scaled, remap, overlap, maxtry = True, False, None, 1000
    vname, setvars = None, {}
    while a.more():
        key = a.word("keyword")
        if key == "basis":
            m, t = a.integer("basis atom"), a.integer("basis type")
            if not (1 <= m <= nbasis and 1 <= t <= atom.ntypes):
                raise DemError("Invalid basis setting in create_atoms command")
            basistype[m - 1] = t
        elif key == "units":
            scaled = a.choice("units", ("box", "lattice")) == "lattice"
        elif key == "remap":
            remap = a.yes_no("remap")
        elif key == "overlap":
            overlap = a.number("overlap", lo=0.0, lo_open=True)
        elif key == "maxtry":
            maxtry = a.integer("maxtry", lo=1)
        elif key == "var":
            vname = a.word("variable name")
        elif key == "set":
            dim = a.choice("set dimension", ("x", "y", "z"))
            setvars[dim] = a.word("variable name")
        elif key in REFUSED:
            raise a.error(f"keyword '{key}' is not supported by dem2d")
        else:
            a.unknown(key)
    if not 1 <= itype <= atom.ntypes:
        raise DemError("Invalid atom type in create_atoms command")
    if overlap is not None and style != "random":
        raise DemError("Create_atoms overlap can only be used with random style")
    if style == "random" and (nrandom < 0 or seed <= 0):
        raise a.error("N must be >= 0 and seed > 0")
    if vname is not None and style == "single":
        raise DemError("Cannot use 'var' keyword with 'single' style for create_atoms")
    test = _variable_test(sim, vname, setvars)
    xl = spacing(sim) if scaled else (1.0, 1.0, 1.0)
    if overlap is not None:
        overlap *= xl[0]
    clear_ghosts(sim)
    before = atom.count_global()
    if style in ("box", "region"):
        if nbasis == 0:
            raise DemError("Cannot create atoms with undefined lattice")
        x, types = _lattice_points(sim, lat, region, basistype)
        if test is not None:
            keep = np.array([test(px, py) for px, py in x.tolist()], bool).reshape(-1)
            x, types = x[keep], types[keep]
    elif style == "single":
        x, types = _single(sim, xone * xl, remap, itype)
    else:
        x = _random(sim, nrandom, seed, region, overlap, maxtry, test)
        types = np.full(len(x), itype)
    first = max_tag(sim) + 1
    add_points(sim, x, types, first + np.arange(len(x), dtype=np.int64))
    sim.message(f"Created {atom.natoms - before} atoms")


def _variable_test(sim, vname, setvars):
    """LAMMPS's ``var``/``set`` test: the internal variables get the candidate's
    x, y, z (z = 0) and the equal-style variable must be non-zero."""
    if vname is None and not setvars:
        return None
    if vname is None or not setvars:
        raise DemError("Incomplete use of variables in create_atoms command")
    var = sim.variable
    for name, style in [(vname, "equal")] + [(n, "internal") for n in setvars.values()]:
        if not var.exists(name):
            raise DemError("Variable name for create_atoms does not exist")
        if var.style_of(name) != style:
            raise DemError("Variable for create_atoms is invalid style")

    def test(x, y):
        for dim, value in (("x", x), ("y", y), ("z", 0.0)):
            if dim in setvars:
                var.set_internal(setvars[dim], value)
        return var.compute_equal(vname) != 0.0
    return test


def _region(sim, rid):
    region = sim.domain.regions.get(rid)
    if region is None:
        raise DemError(f"Create_atoms region {rid} does not exist")
    return region


def _bounds(sim, lattice):
    """The one-rank insertion box, in box coordinates (lamda for x, y of a
    triclinic box): on a lattice it is shrunk by EPSILON (times L when
    orthogonal) at periodic upper ends and grown at the lower ends, so that a
    point on a periodic boundary is made once, as LAMMPS does."""
    dom = sim.domain
    if dom.triclinic:
        lo, hi = np.array([0.0, 0.0, dom.zlo]), np.array([1.0, 1.0, dom.zhi])
        eps = np.array([EPSILON, EPSILON, (dom.zhi - dom.zlo) * EPSILON])
    else:
        lo = np.array([dom.boxlo[0], dom.boxlo[1], dom.zlo])
        hi = np.array([dom.boxhi[0], dom.boxhi[1], dom.zhi])
        eps = (hi - lo) * EPSILON
    if lattice:
        for d in range(3):
            if dom.periodicity[d]:
                lo[d] -= eps[d]
                hi[d] -= 2.0 * eps[d]
    return lo, hi


def _in_box(sim, x, lo, hi):
    """Mask of box points x (n, 2) inside [lo, hi) (lamda when triclinic)."""
    xo = sim.domain.owner_coords(x)
    return np.all((xo >= lo[:2]) & (xo < hi[:2]), axis=1)


def _bbox(dom):
    """Bounding box of the (possibly tilted) box in box coordinates."""
    xy = dom.xy if dom.triclinic else 0.0
    return ([dom.boxlo[0] + min(0.0, xy), dom.boxlo[1], dom.zlo],
            [dom.boxhi[0] + max(0.0, xy), dom.boxhi[1], dom.zhi])


def _lattice_points(sim, lat, region, basistype):
    lo, hi = _bounds(sim, lattice=True)
    blo, bhi = _bbox(sim.domain)
    corners = np.array([(x, y, z) for z in (blo[2], bhi[2]) for y in (blo[1], bhi[1])
                        for x in (blo[0], bhi[0])])
    lc = lat.box2lattice(corners)
    cmin, cmax = lc.min(axis=0), lc.max(axis=0)
    ilo = np.trunc(cmin).astype(int) - 1 - (cmin < 0.0)
    ihi = np.trunc(cmax).astype(int) + 1
    k, j, i = np.meshgrid(np.arange(ilo[2], ihi[2] + 1), np.arange(ilo[1], ihi[1] + 1),
                          np.arange(ilo[0], ihi[0] + 1), indexing="ij")
    cells = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1).astype(float)
    pts = (cells[:, None, :] + lat.basis[None, :, :]).reshape(-1, 3)
    types = np.tile(np.asarray(basistype), len(cells))
    x = lat.lattice2box(pts)
    keep = _in_box(sim, x[:, :2], lo, hi) & (x[:, 2] >= lo[2]) & (x[:, 2] < hi[2])
    if region is not None:
        keep &= region.match(x[:, :2]) & _zmatch(region, x[:, 2])
    return x[keep, :2].copy(), types[keep]


def _zmatch(region, z):
    return (z >= region.zlo) & (z <= region.zhi) if region.interior else \
        np.ones(len(z), bool)


def _single(sim, xone, remap, itype):
    dom = sim.domain
    x = xone[None, :2].copy()
    if remap:
        dom.wrap_arrays(x, np.zeros((1, 2), np.int64))
    lo, hi = _bounds(sim, lattice=False)
    if not (_in_box(sim, x, lo, hi)[0] and lo[2] <= xone[2] < hi[2]):
        return np.zeros((0, 2)), np.zeros(0, int)
    return x, np.array([itype])


def _random(sim, n, seed, region, overlap, maxtry, test):
    """LAMMPS's candidate stream: 30 warm-up draws, then x, y, z per candidate
    in the box (narrowed to a side-in block region); a candidate outside the
    region or closer than ``overlap`` to any particle is redrawn."""
    dom = sim.domain
    if dom.triclinic and overlap is not None:
        raise DemError("create_atoms random overlap: triclinic boxes are not supported "
                       "by dem2d")
    rng = RanPark(seed)
    for _ in range(30):
        rng.uniform()
    lo, hi = _bbox(dom)
    if region is not None and region.interior:
        lo = [max(a, b) for a, b in zip(lo, (region.lo[0], region.lo[1], region.zlo))]
        hi = [min(a, b) for a, b in zip(hi, (region.hi[0], region.hi[1], region.zhi))]
    lo = [float(v) for v in lo]
    span = [float(h) - a for a, h in zip(lo, hi)]
    zmid = 0.5 * (dom.zlo + dom.zhi)
    inside = _block_test(region, zmid)
    if dom.triclinic:                          # candidates must be inside the tilted box
        inside = _in_tilted(dom, inside)
    near = None if overlap is None else _Neighbours(sim, overlap)
    placed, failed = [], 0
    uniform = rng.uniform
    for _ in range(n):
        for _try in range(maxtry):
            x = lo[0] + uniform() * span[0]
            y = lo[1] + uniform() * span[1]
            uniform()                          # z: drawn, then set to the middle
            if inside is not None and not inside(x, y):
                continue
            if test is not None and not test(x, y):
                continue
            if near is not None and near.close(x, y):
                continue
            break
        else:
            failed += 1
            continue
        placed.append((x, y))
        if near is not None:
            near.add(x, y)
    if failed:
        sim.warning(f"Only inserted {n - failed} particles out of {n}")
    x = np.array(placed, float).reshape(-1, 2)
    lo_box, hi_box = _bounds(sim, lattice=False)
    return x[_in_box(sim, x, lo_box, hi_box)]


def _in_tilted(dom, test):
    xlo, ylo = float(dom.boxlo[0]), float(dom.boxlo[1])
    lx, ly, xy = float(dom.prd[0]), float(dom.prd[1]), float(dom.xy)

    def inside(x, y):
        sy = (y - ylo) / ly
        sx = (x - xlo - xy * sy) / lx
        return 0.0 <= sx < 1.0 and 0.0 <= sy < 1.0 and (test is None or test(x, y))
    return inside


def _block_test(region, z):
    """Scalar form of RegionBlock.match (bounds inclusive) at height z, or None."""
    if region is None:
        return None
    (x0, y0), (x1, y1) = region.lo.tolist(), region.hi.tolist()
    zin = region.zlo <= z <= region.zhi
    if region.interior:
        return lambda x, y: zin and x0 <= x <= x1 and y0 <= y <= y1
    return lambda x, y: not (zin and x0 <= x <= x1 and y0 <= y <= y1)


class _Neighbours:
    """Particles on a grid of cells at least ``cut`` wide, for the overlap test
    (squared minimum-image distance < cut^2, as LAMMPS)."""

    def __init__(self, sim, cut):
        dom = sim.domain
        self.dom = dom
        self.cut2 = cut * cut
        self.lo = dom.boxlo.tolist()
        self.prd = dom.prd.tolist()
        self.per = [bool(dom.periodicity[0]), bool(dom.periodicity[1])]
        nc = [max(int(p // cut), 1) for p in self.prd]
        self.nc = [c if c >= 3 else 1 for c in nc]
        self.cells = {}
        for x, y in _all_centres(sim).tolist():
            self.add(x, y)

    def _cell(self, x, y):
        return tuple(min(max(int((v - lo) / p * c), 0), c - 1) for v, lo, p, c in
                     zip((x, y), self.lo, self.prd, self.nc))

    def add(self, x, y):
        self.cells.setdefault(self._cell(x, y), []).append((x, y))

    def close(self, x, y):
        cx, cy = self._cell(x, y)
        (nx, ny), (px, py) = self.nc, self.prd
        for jy in ((cy - 1, cy, cy + 1) if ny > 1 else (cy,)):
            if self.per[1]:
                jy %= ny
            for jx in ((cx - 1, cx, cx + 1) if nx > 1 else (cx,)):
                if self.per[0]:
                    jx %= nx
                for qx, qy in self.cells.get((jx, jy), ()):
                    dx, dy = x - qx, y - qy
                    if self.per[0]:
                        dx -= px * round(dx / px)
                    if self.per[1]:
                        dy -= py * round(dy / py)
                    if dx * dx + dy * dy < self.cut2:
                        return True
        return False


def _all_centres(sim):
    atom = sim.atom
    x = atom.x[:atom.nlocal].copy()
    return np.concatenate(sim.world.allgather(x)) if sim.nprocs > 1 else x
