"""``create_polygons`` (dem2d extension): N rigid polygons made of rods.

    create_polygons N type T (sides S side L | rect W H | shape FILE) thickness D
                    density RHO [region ID] seed SEED

Each polygon is a closed chain of rods (one per edge, type T, line density
RHO), all with a new molecule ID, so ``fix rigid molecule`` (or
``rigid/small``) glues them into a body.  Shapes: a regular S-gon of side L,
a W x H rectangle, or the polygon of a molecule file's Coords (see
``read_shape``).  Centres are drawn uniformly in the region (default:
the whole box) and angles uniformly in [-pi, pi); a polygon is kept only if
its circumscribed disc, widened by D/2, stays D/2 clear of every disc kept
before and of every existing rod (taken as a disc of its half-length + D/2)
and, across a non-periodic or partial region side, inside the region.  The
draw (dem2d.polygons.place_polygons) is the same on every rank, so scenes do
not depend on the rank count; each rank keeps the rods whose centre is in its
subdomain.  Rods of a polygon straddling a periodic boundary get image flags
that unwrap the polygon.  Atom IDs and molecule IDs continue after the largest
existing ones.
"""

import numpy as np
from mpi4py import MPI

from .. import polygons
from ..args import Args
from ..errors import DemError
from ..files import read_text_shared
from ..registry import register


@register("command", "create_polygons")
def create_polygons(sim, args):
    sim.require_box("Create_polygons")
    a = Args(args, "create_polygons")
    count = a.integer("N", lo=0)
    opts = {"region": None}
    vertices = None
    while a.more():
        key = a.word("keyword")
        if key == "type":
            opts["type"] = a.integer("type", lo=1, hi=sim.atom.ntypes)
        elif key == "sides":
            nsides = a.integer("sides", lo=3)
            if a.word("keyword") != "side":
                raise a.error("sides S must be followed by side L")
            vertices = polygons.regular_vertices(nsides, a.number("side", lo=0,
                                                                  lo_open=True))
        elif key == "shape":
            vertices = read_shape(sim, a.word("shape file"))
        elif key == "rect":
            vertices = polygons.rectangle_vertices(a.number("W", lo=0, lo_open=True),
                                                   a.number("H", lo=0, lo_open=True))
        elif key in ("thickness", "density"):
            opts[key] = a.number(key, lo=0, lo_open=key == "density")
        elif key == "region":
            opts["region"] = a.word("region ID")
        elif key == "seed":
            opts["seed"] = a.integer("seed", lo=1)
        else:
            a.unknown(key)
    for key in ("type", "thickness", "density", "seed"):
        if key not in opts:
            raise a.error(f"missing keyword {key}")
    if vertices is None:
        raise a.error("missing shape (sides S side L, rect W H, or shape FILE)")
    dom = sim.domain
    lo, hi = dom.boxlo.copy(), dom.boxhi.copy()
    if opts["region"] is not None:
        region = dom.regions.get(opts["region"])
        if region is None:
            raise DemError(f"Create_polygons region {opts['region']} does not exist")
        if region.style != "block" or not region.interior:
            raise DemError("Create_polygons region must be a block with side in")
        lo, hi = np.maximum(lo, region.lo), np.minimum(hi, region.hi)
    if dom.triclinic:
        raise DemError("Create_polygons is not supported in a tilted box")
    wrap = tuple(bool(dom.periodicity[d]) and lo[d] <= dom.boxlo[d]
                 and hi[d] >= dom.boxhi[d] for d in range(2))
    d = opts["thickness"]
    radius = float(np.hypot(vertices[:, 0], vertices[:, 1]).max()) + 0.5 * d
    old_x, old_r = _existing(sim, d)
    box = (lo[0], hi[0], lo[1], hi[1])
    t0 = MPI.Wtime()
    try:
        centres, angles = polygons.place_polygons(count, radius, box, seed=opts["seed"],
                                                  gap=0.0, periodic=wrap,
                                                  existing=(old_x, old_r))
    except ValueError as e:
        raise DemError(f"Create_polygons: {e} (region too full)")
    _add(sim, opts, polygons.polygon_rods(vertices, centres, angles,
                                          first_molecule=_max(sim, sim.atom.molecule) + 1))
    sim.message(f"Created {count} polygons ({count * len(vertices)} lines) in "
                f"{MPI.Wtime() - t0:.3g} s; {sim.atom.natoms} atoms in total")


def read_shape(sim, path):
    """Body-frame vertices of a polygon from a LAMMPS molecule file subset: a
    title line, the header ``K atoms``, and a ``Coords`` section of K lines
    ``id x y z`` (z = 0): the vertices in id order around the polygon, closed
    by an edge from the last to the first.  The vertices are shifted so that
    the rods' mass centre (uniform rods) is the polygon's centre."""
    text = read_text_shared(sim, path, "create_polygons shape file")
    lines = [ln.split("#", 1)[0].split() for ln in text.splitlines()]
    count, k = None, 1
    while k < len(lines) and (not lines[k] or lines[k][0][0] in "0123456789+-."):
        if lines[k]:
            where = f"create_polygons shape {path}:{k + 1}"
            if lines[k][1:] != ["atoms"]:
                raise DemError(f"{where}: only the header 'K atoms' is used")
            count = Args(lines[k][:1], where).integer("atom count", lo=3)
        k += 1
    if count is None:
        raise DemError(f"create_polygons shape {path}: no 'K atoms' header")
    coords = {}
    while k < len(lines):
        if not lines[k]:
            k += 1
            continue
        section, where = " ".join(lines[k]), f"create_polygons shape {path}:{k + 1}"
        if section != "Coords":
            raise DemError(f"{where}: section {section} is not supported (a polygon "
                           "shape is a Coords section)")
        k += 1
        while k < len(lines) and len(coords) < count:
            if lines[k]:
                c = Args(lines[k], f"create_polygons shape {path}:{k + 1}")
                vid = c.integer("vertex id", lo=1, hi=count)
                xyz = [c.number(name) for name in "xyz"]
                c.done()
                if xyz[2] != 0.0 or vid in coords:
                    raise c.error(f"vertex {vid}: z must be 0 and ids unique")
                coords[vid] = xyz[:2]
            k += 1
    if len(coords) != count:
        raise DemError(f"create_polygons shape {path}: Coords has {len(coords)} of "
                       f"{count} vertices")
    v = np.array([coords[i] for i in range(1, count + 1)], float)
    edge = np.roll(v, -1, axis=0) - v
    length = np.hypot(edge[:, 0], edge[:, 1])
    if not np.all(length > 0):
        raise DemError(f"create_polygons shape {path}: two consecutive vertices coincide")
    mid = v + 0.5 * edge
    return v - (length[:, None] * mid).sum(0) / length.sum()


def _max(sim, arr):
    atom = sim.atom
    return int(sim.world.allreduce(int(arr[:atom.nlocal].max(initial=0)), op=MPI.MAX))


def _existing(sim, thickness):
    """Centres and exclusion radii (half-length + D/2) of every existing rod."""
    atom = sim.atom
    n = atom.nlocal
    rows = np.column_stack([atom.x[:n], 0.5 * atom.avec.property("length", n)
                            + 0.5 * thickness])
    rows = np.concatenate(sim.world.allgather(rows)) if sim.nprocs > 1 else rows
    return rows[:, :2].copy(), rows[:, 2].copy()


def _add(sim, opts, rods):
    """Append the rods whose (wrapped) centre is in this rank's subdomain."""
    atom, avec, comm, dom = sim.atom, sim.atom.avec, sim.comm, sim.domain
    n = len(rods["x"])
    tags = _max(sim, atom.tag) + 1 + np.arange(n, dtype=np.int64)
    xw = rods["x"].copy()
    image = np.zeros((n, 2), np.int32)
    dom.wrap_arrays(xw, image)
    mine = np.flatnonzero(np.all((xw >= comm.sublo) & (xw < comm.subhi), axis=1))
    theta, length = rods["theta"][mine], rods["length"][mine]
    t = np.stack([np.cos(theta), np.sin(theta)], axis=1) * (0.5 * length)[:, None]
    ends = np.hstack([xw[mine] - t, xw[mine] + t])
    first = atom.nlocal
    values = np.column_stack([rods["molecule"][mine], np.full(len(mine), opts["type"]),
                              np.ones(len(mine)), np.full(len(mine), opts["density"])])
    avec.data_atom(tags[mine], values.astype(float), xw[mine])
    avec.data_atom_bonus(first + np.arange(len(mine)), ends)
    atom.image[first:first + len(mine)] = image[mine]
    atom.count_global()
