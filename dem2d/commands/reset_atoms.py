"""``reset_atoms id [sort yes|no]`` and the older ``reset_atom_ids [sort yes|no]``.

IDs become 1..N.  ``sort yes`` numbers atoms by LAMMPS's spatial sort (bins
of about 10 atoms over the atoms' bounding box grown by 0.01 %, bins in y-x
order, inside a bin by x then y), which LAMMPS computes the same on any number
of ranks.  ``sort no`` (the default) keeps the order of the old IDs: LAMMPS
numbers by storage order on each rank, which is the old-ID order on one rank
for a scene built by read_data/create_atoms, and depends on the rank count
otherwise; dem2d gives the one-rank answer on every rank count.
"""

import numpy as np

from ..args import Args
from .build import clear_ghosts, refuse_renumber
from ..errors import DemError
from ..registry import register

PERBIN = 10


def new_ids(sim, sort):
    """New tag of every owned atom (1..N over all ranks)."""
    atom = sim.atom
    n = atom.nlocal
    rows = np.column_stack([atom.tag[:n], atom.x[:n]]).astype(float)
    allrows = np.concatenate(sim.world.allgather(rows)) if sim.nprocs > 1 else rows
    if sort:
        order = spatial_order(allrows[:, 1:3], len(allrows))
    else:
        order = np.argsort(allrows[:, 0], kind="stable")
    rank = np.empty(len(allrows), np.int64)
    rank[order] = np.arange(1, len(allrows) + 1)
    tags = allrows[:, 0].astype(np.int64)
    by_tag = np.argsort(tags)
    return rank[by_tag][np.searchsorted(tags[by_tag], atom.tag[:n])]


def spatial_order(x, natoms):
    lo = x.min(axis=0) if len(x) else np.zeros(2)
    hi = x.max(axis=0) if len(x) else np.zeros(2)
    same = lo == hi
    lo = np.where(same, lo - 0.5, lo)
    hi = np.where(same, hi + 0.5, hi)
    lo = lo - 0.0001 * (hi - lo)
    hi = hi + 0.0001 * (hi - lo)
    estimate = natoms // PERBIN + 1
    binsize = ((hi[0] - lo[0]) * (hi[1] - lo[1]) / estimate) ** 0.5
    nbin = ((hi - lo) / binsize).astype(np.int64) + 1
    ib = ((x - lo) * (1.0 / (hi - lo)) * nbin).astype(np.int64)
    key = ib[:, 1] * nbin[0] + ib[:, 0]
    return np.lexsort((x[:, 1], x[:, 0], key))


def _reset(sim, args, name):
    if not sim.domain.box_exist:
        raise DemError(f"{name} command before simulation box is defined")
    a = Args(args, name)
    sort = False
    while a.more():
        key = a.word("keyword")
        if key == "sort":
            sort = a.yes_no("sort")
        else:
            a.unknown(key)
    refuse_renumber(sim, name)
    clear_ghosts(sim)
    sim.message("Resetting atom IDs ...")
    sim.atom.tag[:sim.atom.nlocal] = new_ids(sim, sort)


@register("command", "reset_atoms")
def reset_atoms(sim, args):
    a = Args(args, "reset_atoms")
    what = a.word("style")
    if what != "id":
        raise a.error(f"style '{what}' is not supported by dem2d (only 'id')")
    _reset(sim, a.remaining(), "reset_atoms id")


@register("command", "reset_atom_ids")
def reset_atom_ids(sim, args):
    _reset(sim, args, "reset_atom_ids")
