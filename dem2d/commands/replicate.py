"""``replicate nx ny nz [bbox]`` — LAMMPS's replicate in 2D (nz must be 1).

The box grows to nx x ny copies (a tilt xy to ny xy).  Every atom is copied
from its unwrapped centre (x + image shifts) to ix Lx + iy xy, iy Ly, then
wrapped into the new box, so its image flags are those of the copy in the
new box, as in LAMMPS.  The copy (ix, iy) of atom ID t gets ID
t + (iy nx + ix) * maxID; molecule IDs, types, groups, masses, velocities
and rod lengths and orientations are copied unchanged (LAMMPS offsets
molecule IDs only for molecular atom styles with bonds).  ``bbox`` only picks
LAMMPS's algorithm and is accepted; ``bond/periodic`` is refused by name.
"""

import numpy as np

from ..args import Args
from .build import gather_rows, replace_all
from ..errors import DemError
from ..registry import register


@register("command", "replicate")
def replicate(sim, args):
    dom, atom = sim.domain, sim.atom
    if not dom.box_exist:
        raise DemError("Replicate command before simulation box is defined")
    a = Args(args, "replicate")
    nx, ny, nz = (a.integer(w, lo=1) for w in ("nx", "ny", "nz"))
    while a.more():
        key = a.word("keyword")
        if key == "bbox":
            continue
        if key == "bond/periodic":
            raise a.error("keyword 'bond/periodic' is not supported by dem2d")
        a.unknown(key)
    if nz != 1:
        raise DemError("Cannot replicate 2d simulation in z dimension")
    if atom.extra:
        raise DemError("Cannot replicate with fixes that store per-atom quantities")
    nrep = nx * ny
    sim.message(f"Replication is creating a {nx}x{ny}x{nz} = {nrep} times larger system...")
    for d, n in enumerate((nx, ny)):
        if n > 1 and not dom.periodicity[d]:
            sim.warning("Replicating in a non-periodic dimension")
            break
    rows, cols = gather_rows(sim)
    maxtag = int(rows[:, cols["tag"]].max(initial=0))
    if maxtag * nrep >= 2**53:
        raise DemError("Replicated system atom IDs are too big")
    x = dom.unmap(rows[:, cols["x"]], rows[:, cols["image"]])
    prd, xy = dom.prd.copy(), dom.xy
    dom.change_box(dom.boxlo, dom.boxlo + prd * (nx, ny), xy * ny)
    copies = []
    for iy in range(ny):
        for ix in range(nx):
            r = rows.copy()
            r[:, cols["tag"]] += (iy * nx + ix) * maxtag
            xc = x + (ix * prd[0] + iy * xy, iy * prd[1])
            image = np.zeros((len(r), 2), np.int64)
            dom.wrap_arrays(xc, image)
            r[:, cols["x"]] = xc
            r[:, cols["image"]] = image
            copies.append(r)
    allrows = np.concatenate(copies) if copies else rows
    replace_all(sim, allrows, cols)
    sim.message(f"  {atom.natoms} atoms")
