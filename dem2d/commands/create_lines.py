"""``create_lines`` (dem2d extension: LAMMPS cannot create line particles).

    create_lines N type T length L [dist uniform LMIN LMAX] thickness D
                 density RHO [region ID] seed S [overlap yes|no]
                 [arrange random|lattice]

Places N rods of type T, length L (or uniform in [LMIN, LMAX]), line density
RHO (mass = RHO x length) at rest inside region ID (default: the whole box;
a static block, or with ``arrange random`` any region that can be a wall,
region_shapes.rods_fit):

* ``arrange random`` (default): random sequential addition — centres uniform
  in the region, angles uniform in [-pi, pi); a rod is kept only if its
  segment is at least D from every rod already there (rods read or created
  before count, as if of thickness D) and, where the region does not span a
  periodic box dimension, if the whole rod (with D/2 around it) lies inside the
  region.  ``overlap yes`` skips the distance test (rods may cross).
* ``arrange lattice``: rods along x on a grid of cells (Lmax + D) wide, the
  rows spread evenly over the region's height (at least D apart).

The placement is computed identically on every rank from a Philox stream keyed
by S (candidates in fixed-size batches, tested in order on a cell grid by a
Numba kernel), so the rods, their order and their IDs do not depend on the
number of ranks; each rank keeps the rods whose centre is in its subdomain.
IDs continue after the largest existing one; each rod is its own molecule
(molecule ID = atom ID).
"""

import math
import os

import numpy as np
from mpi4py import MPI

from ..args import integer, number
from ..errors import DemError
from ..kernels import placement as kernel
from ..region_shapes import rods_fit, wall_extent
from ..registry import register


def parse(args):
    if len(args) < 1:
        raise DemError("Illegal create_lines command: expected N type T length L "
                       "thickness D density RHO seed S")
    opts = dict(n=integer(args[0], "N", "create_lines"), type=None, lmin=None, lmax=None,
                thickness=None, density=None, region=None, seed=None, overlap=False,
                arrange="random")
    i = 1
    need = {"type": 1, "length": 1, "dist": 3, "thickness": 1, "density": 1,
            "region": 1, "seed": 1, "overlap": 1, "arrange": 1}
    while i < len(args):
        key = args[i]
        if key not in need:
            raise DemError(f"Illegal create_lines keyword {key}")
        vals = args[i + 1:i + 1 + need[key]]
        if len(vals) < need[key]:
            raise DemError(f"Illegal create_lines {key}: missing value")
        if key == "type":
            opts["type"] = integer(vals[0], "type", "create_lines")
        elif key == "length":
            opts["lmin"] = opts["lmax"] = number(vals[0], "length", "create_lines")
        elif key == "dist":
            if vals[0] != "uniform":
                raise DemError("Illegal create_lines dist: only 'uniform LMIN LMAX'")
            opts["lmin"] = number(vals[1], "dist LMIN", "create_lines")
            opts["lmax"] = number(vals[2], "dist LMAX", "create_lines")
        elif key in ("thickness", "density"):
            opts[key] = number(vals[0], key, "create_lines")
        elif key == "region":
            opts["region"] = vals[0]
        elif key == "seed":
            opts["seed"] = integer(vals[0], "seed", "create_lines")
        elif key == "overlap":
            if vals[0] not in ("yes", "no"):
                raise DemError("Illegal create_lines overlap: yes or no")
            opts["overlap"] = vals[0] == "yes"
        elif key == "arrange":
            if vals[0] not in ("random", "lattice"):
                raise DemError("Illegal create_lines arrange: random or lattice")
            opts["arrange"] = vals[0]
        i += 1 + need[key]
    for key, word in (("type", "type T"), ("lmin", "length L"),
                      ("thickness", "thickness D"), ("density", "density RHO"),
                      ("seed", "seed S")):
        if opts[key] is None:
            raise DemError(f"Illegal create_lines command: missing {word}")
    if opts["n"] < 0 or opts["seed"] <= 0:
        raise DemError("Illegal create_lines command: N >= 0 and seed > 0 needed")
    if not (0 < opts["lmin"] <= opts["lmax"]):
        raise DemError("Illegal create_lines length: need 0 < LMIN <= LMAX")
    if opts["thickness"] < 0 or not opts["density"] > 0:
        raise DemError("Illegal create_lines command: thickness >= 0, density > 0")
    return opts


@register("command", "create_lines")
def create_lines(sim, args):
    sim.require_box("Create_lines")
    opts = parse(args)
    atom, dom = sim.atom, sim.domain
    if not 1 <= opts["type"] <= atom.ntypes:
        raise DemError(f"Invalid atom type {opts['type']} in create_lines command "
                       f"(atom types = {atom.ntypes})")
    _require_memory(sim, opts["n"], atom.natoms)
    lo, hi = dom.boxlo.copy(), dom.boxhi.copy()
    fit = None                 # a region other than a static block: rods must fit in it
    if opts["region"] is not None:
        region = dom.regions.get(opts["region"])
        if region is None:
            raise DemError(f"Create_lines region {opts['region']} does not exist")
        if region.style == "block" and not getattr(region, "dynamic", False) \
                and region.interior:
            lo, hi = np.maximum(lo, region.lo), np.minimum(hi, region.hi)
        else:
            if opts["arrange"] == "lattice":
                raise DemError("Create_lines arrange lattice needs a static block region "
                               "with side in")
            fit = region
            ext = wall_extent(region)
            lo, hi = np.maximum(lo, ext[0]), np.minimum(hi, ext[1])
        if np.any(lo >= hi):
            raise DemError("Create_lines region does not overlap the box")
    wrap = np.array([bool(dom.periodicity[d]) and lo[d] <= dom.boxlo[d]
                     and hi[d] >= dom.boxhi[d] for d in range(2)])
    t0 = MPI.Wtime()
    if opts["arrange"] == "lattice":
        x, theta, length = _lattice(opts, lo, hi)
    else:
        x, theta, length = _random(sim, opts, lo, hi, wrap, fit)
    _add(sim, opts, x, theta, length)
    sim.message(f"Created {len(x)} lines ({opts['arrange']}) in "
                f"{MPI.Wtime() - t0:.3g} s; {atom.natoms} atoms in total")


BYTES_PER_ROD = 500   # placement arrays on every rank + per-rod state, generously


def _require_memory(sim, n, nold):
    """Refuse a request the machine cannot hold (instead of a MemoryError or
    the kernel's out-of-memory killer midway)."""
    need = (n + nold) * BYTES_PER_ROD
    try:
        with open("/proc/meminfo") as fh:
            info = dict(line.split(":", 1) for line in fh)
        avail = int(info["MemAvailable"].split()[0]) * 1024
    except (OSError, KeyError, ValueError):
        avail = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    avail = sim.world.allreduce(avail, op=MPI.MIN)      # the same answer everywhere
    if need > avail:
        raise DemError(f"Create_lines of {n} rods needs about {need / 1e9:.3g} GB of "
                       f"memory, {avail / 1e9:.3g} GB available")


def _lengths(rng, opts, m):
    if opts["lmin"] == opts["lmax"]:
        return np.full(m, float(opts["lmin"]))
    return opts["lmin"] + (opts["lmax"] - opts["lmin"]) * rng.random(m)


def _random(sim, opts, lo, hi, wrap, fit=None):
    n = opts["n"]
    dmin = 0.0 if opts["overlap"] else float(opts["thickness"])
    rng = np.random.Generator(np.random.Philox(key=opts["seed"]))
    old_x, old_t, old_l = _existing(sim)
    nold = len(old_x)
    total = nold + n
    x = np.zeros((total, 2))
    theta = np.zeros(total)
    length = np.zeros(total)
    x[:nold], theta[:nold], length[:nold] = old_x, old_t, old_l
    radius = np.full(total, 0.5 * dmin)
    # centres closer than (l_i + l_j)/2 + D: one cell of the grid at most
    reach = max(float(opts["lmax"]), float(old_l.max(initial=0.0))) + dmin
    span = hi - lo
    nc = np.maximum(np.floor(span / max(reach, 1e-12)), 1).astype(np.int64)
    nc = np.minimum(nc, int(math.sqrt(4 * total + 64)))
    csize = span / nc
    head = np.full(int(nc[0] * nc[1]), -1, np.int64)
    nxt = np.full(total, -1, np.int64)
    kernel.insert_many(x, nold, head, nxt, lo, csize, nc)
    inside = ~wrap           # whole rods inside the region where it has edges
    nacc, tried = nold, 0
    limit = 200 * n + 100000
    batch = int(min(max(2 * n, 4096), 1 << 20))
    while nacc < total:
        if tried >= limit:
            raise DemError(f"create_lines placed only {nacc - nold} of {n} rods after "
                           f"{tried} attempts: the region is too full for random "
                           "placement (try arrange lattice, fewer or shorter rods)")
        cand = np.empty((batch, 4))
        cand[:, 0:2] = lo + span * rng.random((batch, 2))
        cand[:, 2] = rng.uniform(-np.pi, np.pi, batch)
        cand[:, 3] = _lengths(rng, opts, batch)
        if fit is not None:
            keep = rods_fit(fit, cand[:, 0:2], cand[:, 2], cand[:, 3],
                            0.5 * float(opts["thickness"]))
            tried += int(np.count_nonzero(~keep))
            cand = cand[keep]
        nacc, used = kernel.place(cand, total, x, theta, length, radius, nacc, head,
                                  nxt, lo, csize, nc, wrap, sim.domain.prd.copy(), dmin,
                                  lo, hi, inside)
        tried += used
    return x[nold:], theta[nold:], length[nold:]


def _existing(sim):
    """Centres (wrapped), angles and lengths of every rod that exists (all ranks)."""
    atom, avec = sim.atom, sim.atom.avec
    n = atom.nlocal
    x = atom.x[:n].copy()
    sim.domain.wrap_arrays(x, np.zeros((n, 2), np.int64))
    rows = np.column_stack([x, avec.property("theta", n), avec.property("length", n)])
    rows = np.concatenate(sim.world.allgather(rows)) if sim.nprocs > 1 else rows
    return rows[:, 0:2].copy(), rows[:, 2].copy(), rows[:, 3].copy()


def _lattice(opts, lo, hi):
    n, d, lmax = opts["n"], float(opts["thickness"]), float(opts["lmax"])
    span = hi - lo
    ncol = int(math.floor(span[0] / (lmax + d)))
    if n and ncol < 1:
        raise DemError("Create_lines lattice: region narrower than one rod")
    nrow = int(math.ceil(n / ncol)) if n else 0
    if nrow and span[1] / nrow < max(d, 1e-300):
        raise DemError(f"Create_lines lattice: {n} rods need {nrow} rows, only "
                       f"{int(span[1] / d) if d > 0 else 0} fit in the region")
    k = np.arange(n)
    col, row = k % max(ncol, 1), k // max(ncol, 1)
    x = np.column_stack([lo[0] + (col + 0.5) * span[0] / max(ncol, 1),
                         lo[1] + (row + 0.5) * span[1] / max(nrow, 1)])
    rng = np.random.Generator(np.random.Philox(key=opts["seed"]))
    return x, np.zeros(n), _lengths(rng, opts, n)


def _add(sim, opts, x, theta, length):
    """Append the rods whose centre is in this rank's subdomain, IDs in order."""
    atom, avec, comm, dom = sim.atom, sim.atom.avec, sim.comm, sim.domain
    n = len(x)
    maxtag = int(sim.world.allreduce(int(atom.tag[:atom.nlocal].max(initial=0)),
                                     op=MPI.MAX))
    tags = maxtag + 1 + np.arange(n, dtype=np.int64)
    xw = x.copy()
    image = np.zeros((n, 2), np.int64)
    dom.wrap_arrays(xw, image)
    xo = dom.owner_coords(xw)
    mine = np.all((xo >= comm.sublo) & (xo < comm.subhi), axis=1)
    idx = np.flatnonzero(mine)
    t = np.stack([np.cos(theta[idx]), np.sin(theta[idx])], axis=1) * \
        (0.5 * length[idx])[:, None]
    ends = np.hstack([xw[idx] - t, xw[idx] + t])
    first = atom.nlocal
    values = np.column_stack([tags[idx], np.full(len(idx), opts["type"]),
                              np.ones(len(idx)), np.full(len(idx), opts["density"])])
    avec.data_atom(tags[idx], values.astype(float), xw[idx])
    avec.data_atom_bonus(first + np.arange(len(idx)), ends)
    atom.count_global()
